//! Drawing numbered candidate paths on a camera frame.

use image::RgbImage;
use nalgebra::Point2;
use vltgs_core::draw::{Anchor, Stroke, disc, ink_size, polyline, ringed_disc, text};
use vltgs_core::{CandidateId, Path2};

use crate::OverlayCamera;
use crate::encode::resize_to_width;
use crate::{CameraModel, GroundProjection, OverlayError, OverlayStyle, ProjectedPath};

/// What was drawn for one candidate.
#[derive(Debug, Clone, PartialEq)]
pub struct Label {
    /// Index of the candidate in the slice given.
    pub candidate: usize,
    /// The number printed (`first_number + candidate`).
    pub number: usize,
    /// True for the selected candidate.
    pub selected: bool,
    /// Centre of the label disc, pixels; `None` when no part of the path is visible (then
    /// nothing was drawn for it and a VLM cannot pick it).
    pub center: Option<Point2<f64>>,
    /// The point of the path the label belongs to, pixels (see [`ProjectedPath::label_anchor`]).
    pub anchor: Option<Point2<f64>>,
    /// Radius of the label disc, pixels.
    pub radius: f64,
}

/// An overlay image and what it shows.
#[derive(Debug, Clone)]
pub struct Overlay {
    /// The frame (resized to the output size) with the paths drawn on it.
    pub image: RgbImage,
    /// One entry per candidate, in candidate order.
    pub labels: Vec<Label>,
}

impl Overlay {
    /// The numbers that are visible in the image, in candidate order.
    pub fn visible_numbers(&self) -> Vec<usize> {
        self.labels.iter().filter(|l| l.center.is_some()).map(|l| l.number).collect()
    }
}

/// An overlay that shows only the candidates in view, numbered without gaps
/// ([`OverlayRenderer::render_in_view`]).
#[derive(Debug, Clone)]
pub struct InViewOverlay {
    /// The image and its labels; label `j` is the candidate `shown[j]`, printed as
    /// `first_number + j`.
    pub overlay: Overlay,
    /// For each number drawn (from the style's `first_number`, usually 0), the index of the
    /// candidate in the slice given. Candidates out of view are not drawn and not listed.
    pub shown: Vec<usize>,
}

impl InViewOverlay {
    /// The candidate index behind the drawn number `id` (the selector's answer: counted from 0,
    /// whatever the style's `first_number`), if it was drawn.
    pub fn candidate(&self, id: CandidateId) -> Option<usize> {
        self.shown.get(id.index()).copied()
    }
}

/// Draws `candidates` (ground paths in the robot frame, metres) on `img`, which must be the size
/// of the camera's image. The selected candidate (if any) is drawn on top in the selected colour.
pub fn draw_overlay(
    img: &mut RgbImage,
    camera: &CameraModel,
    candidates: &[Path2],
    selected: Option<usize>,
    style: &OverlayStyle,
    projection: &GroundProjection,
) -> Result<Vec<Label>, OverlayError> {
    let i = camera.intrinsics();
    if img.dimensions() != (i.width, i.height) {
        return Err(OverlayError::FrameSizeMismatch {
            width: i.width,
            height: i.height,
            got_width: img.width(),
            got_height: img.height(),
        });
    }
    if let Some(s) = selected
        && s >= candidates.len()
    {
        return Err(OverlayError::SelectedOutOfRange { selected: s, count: candidates.len() });
    }
    style.validate()?;
    projection.validate()?;
    let mut projected: Vec<ProjectedPath> = Vec::with_capacity(candidates.len());
    for path in candidates {
        projected.push(camera.project_ground_path(path, projection)?);
    }
    let color = |k: usize| if Some(k) == selected { style.selected_color } else { style.color_of(k) };
    let stroke = |k: usize| Stroke {
        color: color(k),
        width: if Some(k) == selected { style.selected_width } else { style.line_width },
        outline_color: style.outline_color,
        outline: style.outline_width,
    };
    // Lower numbers (closer to the goal) end up on top; the selection above everything.
    let mut order: Vec<usize> = (0..candidates.len()).rev().filter(|&k| Some(k) != selected).collect();
    order.extend(selected);
    for &k in &order {
        let s = stroke(k);
        for run in &projected[k].runs {
            polyline(img, run, &s);
        }
    }

    let texts: Vec<String> = (0..candidates.len()).map(|k| (style.first_number + k).to_string()).collect();
    // The selection claims its spot first, then candidates by number.
    let mut priority: Vec<usize> = selected.into_iter().collect();
    priority.extend((0..candidates.len()).filter(|&k| Some(k) != selected));
    let visible: Vec<usize> = priority.into_iter().filter(|&k| projected[k].label_anchor.is_some()).collect();
    let specs: Vec<LabelSpec<'_>> = visible
        .iter()
        .map(|&k| LabelSpec {
            anchor: projected[k].label_anchor.expect("filtered on is_some"),
            text: &texts[k],
            stroke: stroke(k),
        })
        .collect();
    let centers = draw_labels(img, style, &specs);

    let mut labels: Vec<Label> = (0..candidates.len())
        .map(|k| Label {
            candidate: k,
            number: style.first_number + k,
            selected: Some(k) == selected,
            center: None,
            anchor: projected[k].label_anchor,
            radius: label_radius(&texts[k], style),
        })
        .collect();
    for (&k, c) in visible.iter().zip(centers) {
        labels[k].center = Some(c);
    }
    Ok(labels)
}

/// One numbered label to place and draw: the point of its path it belongs to, its number and
/// the path's stroke (the disc's ring and the leader take its colour).
pub(crate) struct LabelSpec<'a> {
    pub(crate) anchor: Point2<f64>,
    pub(crate) text: &'a str,
    pub(crate) stroke: Stroke,
}

/// The radius of the disc that holds the number `text`, pixels.
pub(crate) fn label_radius(text: &str, style: &OverlayStyle) -> f64 {
    let (tw, th) = ink_size(text, style.font_size);
    f64::from(tw.max(th) * 0.5 + style.label_padding + style.label_ring)
}

/// Places `specs` (in priority order) inside `img` and off each other, and draws them: every
/// leader (from the anchor to a disc moved off it) first, so that no leader crosses a disc,
/// then the discs, the first on top. Gives each label's centre.
pub(crate) fn draw_labels(img: &mut RgbImage, style: &OverlayStyle, specs: &[LabelSpec<'_>]) -> Vec<Point2<f64>> {
    let wanted: Vec<(Point2<f64>, f64)> = specs.iter().map(|s| (s.anchor, label_radius(s.text, style))).collect();
    let centers = crate::labels::place(&wanted, img.width(), img.height(), f64::from(style.label_gap));
    for (spec, (c, &(anchor, r))) in specs.iter().zip(centers.iter().zip(&wanted)) {
        if (c - anchor).norm() > r {
            let leader = Stroke { width: (style.line_width * 0.5).max(1.0), ..spec.stroke };
            polyline(img, &[anchor, *c], &leader);
        }
    }
    for (spec, (c, &(_, r))) in specs.iter().zip(centers.iter().zip(&wanted)).rev() {
        disc(img, *c, r as f32 + style.outline_width, style.outline_color);
        ringed_disc(img, *c, r as f32, style.label_fill, style.label_ring, spec.stroke.color);
        text(img, spec.text, style.font_size, *c, Anchor::Centre, style.label_text);
    }
    centers
}

/// Writes `text` in a dark bar across the top of `img` (`height` pixels tall), in the overlay's
/// font: captions for contact sheets and figures, drawn by the same code as the labels
/// ([`vltgs_core::draw::caption`]).
pub fn draw_caption(img: &mut RgbImage, text: &str, height: u32) {
    vltgs_core::draw::caption(img, text, height);
}

/// Renders overlays at the size sent to the VLM: the frame is downscaled to at most
/// `max_width` pixels wide (keeping its aspect ratio) and the paths are drawn at that size, so
/// lines and digits stay sharp.
#[derive(Debug, Clone)]
pub struct OverlayRenderer {
    camera: CameraModel,
    style: OverlayStyle,
    projection: GroundProjection,
    max_width: u32,
}

impl OverlayRenderer {
    /// Default output width, pixels.
    pub const DEFAULT_MAX_WIDTH: u32 = 1024;

    /// A renderer in the paper's style for frames of `camera`, 1024 px wide at most.
    pub fn new(camera: CameraModel) -> Self {
        Self {
            camera,
            style: OverlayStyle::default(),
            projection: GroundProjection::default(),
            max_width: Self::DEFAULT_MAX_WIDTH,
        }
    }

    /// Another style (sizes in output pixels).
    pub fn with_style(mut self, style: OverlayStyle) -> Result<Self, OverlayError> {
        style.validate()?;
        self.style = style;
        Ok(self)
    }

    /// Other projection options (e.g. the ground height in the robot frame).
    pub fn with_projection(mut self, projection: GroundProjection) -> Result<Self, OverlayError> {
        projection.validate()?;
        self.projection = projection;
        Ok(self)
    }

    /// Another largest output width, pixels (> 0).
    pub fn with_max_width(mut self, max_width: u32) -> Result<Self, OverlayError> {
        if max_width == 0 {
            return Err(OverlayError::BadParameter { what: "max_width", expected: "> 0", value: 0.0 });
        }
        self.max_width = max_width;
        Ok(self)
    }

    /// The camera the frames come from.
    pub fn camera(&self) -> &CameraModel {
        &self.camera
    }

    /// The style.
    pub fn style(&self) -> &OverlayStyle {
        &self.style
    }

    /// Output size for the camera's frames, pixels.
    pub fn output_size(&self) -> (u32, u32) {
        let i = self.camera.intrinsics();
        if i.width <= self.max_width {
            return (i.width, i.height);
        }
        let h = (f64::from(i.height) * f64::from(self.max_width) / f64::from(i.width)).round().max(1.0);
        (self.max_width, h as u32)
    }

    /// Draws the candidates (robot frame, metres) on a copy of `frame`, resized to
    /// [`OverlayRenderer::output_size`]. `frame` must have the camera's size.
    pub fn render(
        &self,
        frame: &RgbImage,
        candidates: &[Path2],
        selected: Option<usize>,
    ) -> Result<Overlay, OverlayError> {
        let i = self.camera.intrinsics();
        if frame.dimensions() != (i.width, i.height) {
            return Err(OverlayError::FrameSizeMismatch {
                width: i.width,
                height: i.height,
                got_width: frame.width(),
                got_height: frame.height(),
            });
        }
        let (w, h) = self.output_size();
        let (mut image, camera) = if (w, h) == (i.width, i.height) {
            (frame.clone(), self.camera)
        } else {
            (resize_to_width(frame, w)?, self.camera.resized(w, h)?)
        };
        let labels = draw_overlay(&mut image, &camera, candidates, selected, &self.style, &self.projection)?;
        Ok(Overlay { image, labels })
    }

    /// Like [`OverlayRenderer::render`], but draws only the candidates with a part in view,
    /// numbered `0..m` without gaps in the order given (goal order, for a shortlist), so that a
    /// VLM sees a contiguous list: with candidates 1 and 4 out of view, 0, 2 and 3 are drawn as
    /// 0, 1 and 2, and [`InViewOverlay::shown`] maps the numbers back. When no candidate is in
    /// view, all are listed (and none is drawn).
    pub fn render_in_view(
        &self,
        frame: &RgbImage,
        candidates: &[Path2],
        selected: Option<usize>,
    ) -> Result<InViewOverlay, OverlayError> {
        let all = self.render(frame, candidates, selected)?;
        let shown: Vec<usize> = all.labels.iter().filter(|l| l.center.is_some()).map(|l| l.candidate).collect();
        if shown.is_empty() || shown.len() == candidates.len() {
            return Ok(InViewOverlay { overlay: all, shown: (0..candidates.len()).collect() });
        }
        let subset: Vec<Path2> = shown.iter().map(|&k| candidates[k].clone()).collect();
        let selected = selected.and_then(|s| shown.iter().position(|&k| k == s));
        let overlay = self.render(frame, &subset, selected)?;
        Ok(InViewOverlay { overlay, shown })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fan() -> Vec<Path2> {
        (0..5)
            .map(|k| {
                let curvature = (k as f64 - 2.0) * 0.08;
                let pts: Vec<(f64, f64)> = (1..=20)
                    .map(|j| {
                        let s = j as f64 * 0.5;
                        if curvature.abs() < 1e-9 {
                            (s, 0.0)
                        } else {
                            ((s * curvature).sin() / curvature, (1.0 - (s * curvature).cos()) / curvature)
                        }
                    })
                    .collect();
                Path2::from_xy(&pts).unwrap()
            })
            .collect()
    }

    #[test]
    fn selected_path_is_green_and_candidates_red() {
        let r = OverlayRenderer::new(CameraModel::d435i_on_husky());
        let frame = RgbImage::from_pixel(1280, 720, image::Rgb([90, 90, 90]));
        let o = r.render(&frame, &fan(), Some(2)).unwrap();
        assert_eq!(o.image.dimensions(), (1024, 576));
        assert_eq!(o.visible_numbers(), vec![0, 1, 2, 3, 4]);
        let cam = r.camera().resized(1024, 576).unwrap();
        // Halfway along the straight (selected) path the pixel is the selected colour.
        let mid = cam.project(&nalgebra::Point3::new(4.0, 0.0, 0.0)).unwrap();
        let px = o.image.get_pixel(mid.x.round() as u32, mid.y.round() as u32);
        assert_eq!(px.0, OverlayStyle::default().selected_color.0);
        let left = fan()[0].points()[6];
        let q = cam.project(&nalgebra::Point3::new(left.x, left.y, 0.0)).unwrap();
        assert_eq!(
            o.image.get_pixel(q.x.round() as u32, q.y.round() as u32).0,
            OverlayStyle::default().candidate_color.0
        );
        // Labels do not overlap and are inside the image.
        let placed: Vec<_> = o.labels.iter().map(|l| (l.center.unwrap(), l.radius)).collect();
        for (k, (a, ra)) in placed.iter().enumerate() {
            assert!(a.x - ra >= -0.5 && a.x + ra <= 1023.5 && a.y - ra >= -0.5 && a.y + ra <= 575.5);
            for (b, rb) in &placed[k + 1..] {
                assert!((a - b).norm() >= ra + rb, "{a} {b}");
            }
        }
    }

    #[test]
    fn invisible_candidates_are_reported_and_bad_input_is_an_error() {
        let r = OverlayRenderer::new(CameraModel::d435i_on_husky());
        let frame = RgbImage::from_pixel(1280, 720, image::Rgb([90, 90, 90]));
        let behind = Path2::from_xy(&[(-2.0, 0.0), (-6.0, 1.0)]).unwrap();
        let r = r.with_projection(GroundProjection { include_origin: false, ..Default::default() }).unwrap();
        let o = r.render(&frame, std::slice::from_ref(&behind), None).unwrap();
        assert!(o.visible_numbers().is_empty());
        assert!(o.image.pixels().all(|p| p.0 == [90, 90, 90]), "nothing drawn");
        assert!(matches!(r.render(&frame, &[behind], Some(1)), Err(OverlayError::SelectedOutOfRange { .. })));
        let small = RgbImage::new(10, 10);
        assert!(matches!(r.render(&small, &[], None), Err(OverlayError::FrameSizeMismatch { .. })));
        assert!(r.clone().with_max_width(0).is_err());
        let bad = OverlayStyle { line_width: f32::NAN, ..Default::default() };
        assert!(r.with_style(bad).is_err());
    }

    #[test]
    fn only_candidates_in_view_are_drawn_and_numbered_without_gaps() {
        let r = OverlayRenderer::new(CameraModel::d435i_on_husky())
            .with_projection(GroundProjection { include_origin: false, ..Default::default() })
            .unwrap();
        let frame = RgbImage::from_pixel(1280, 720, image::Rgb([90, 90, 90]));
        let behind = |y: f64| Path2::from_xy(&[(-2.0, y), (-6.0, y)]).unwrap();
        let mut candidates = fan();
        candidates.insert(1, behind(0.5));
        candidates.insert(4, behind(-0.5));
        // Candidates 1 and 4 are behind the robot: the image shows 0, 1, 2, 3, 4 for 0, 2, 3, 5, 6.
        let o = r.render_in_view(&frame, &candidates, Some(5)).unwrap();
        assert_eq!(o.shown, vec![0, 2, 3, 5, 6]);
        assert_eq!(o.overlay.visible_numbers(), vec![0, 1, 2, 3, 4]);
        assert_eq!(o.candidate(CandidateId::new(3)), Some(5));
        assert_eq!(o.candidate(CandidateId::new(5)), None);
        assert_eq!(o.overlay.labels.iter().position(|l| l.selected), Some(3), "the selection follows its path");
        // The same picture as drawing the visible ones alone.
        let subset: Vec<Path2> = o.shown.iter().map(|&k| candidates[k].clone()).collect();
        assert_eq!(o.overlay.image, r.render(&frame, &subset, Some(3)).unwrap().image);
        // Nothing in view: all listed, nothing drawn.
        let none = r.render_in_view(&frame, &[behind(0.0), behind(1.0)], None).unwrap();
        assert_eq!(none.shown, vec![0, 1]);
        assert!(none.overlay.visible_numbers().is_empty());
    }
}
