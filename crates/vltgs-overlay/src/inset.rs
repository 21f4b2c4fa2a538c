//! Candidates the camera cannot see, drawn top-down in a panel beside the camera image.
//!
//! A pooled candidate that turns away within a few metres (round a building's corner, back
//! along a sidewalk) has no part in the camera's view, so [`OverlayRenderer::render_in_view`]
//! leaves it out and an image-based selector can never pick it. The panel shows those
//! candidates from above, numbered after the ones in view, so that every offered number is
//! drawn somewhere a VLM can see it.

use image::{Rgb, RgbImage};
use nalgebra::{Point2, Vector3};
use vltgs_core::Path2;
use vltgs_core::draw::{Anchor, Stroke, fill_polygon, polyline, text};

use crate::overlay::{InViewOverlay, Label, LabelSpec, draw_labels, label_radius};
use crate::{CameraModel, Overlay, OverlayError, OverlayRenderer};

/// How the top-down panel looks and what it covers.
#[derive(Debug, Clone, PartialEq)]
pub struct InsetStyle {
    /// Distance from the robot (the panel's centre) to the panel's edge, metres: a generated
    /// path reaches about 10-12 m.
    pub range_m: f64,
    /// The panel's background.
    pub background: Rgb<u8>,
    /// The range rings (every `ring_step_m`) and the camera's field of view.
    pub guide_color: Rgb<u8>,
    /// Distance between range rings, metres.
    pub ring_step_m: f64,
    /// The panel's caption (top left, in the label font at half size); empty: none.
    pub caption: String,
}

impl Default for InsetStyle {
    fn default() -> Self {
        InsetStyle {
            range_m: 12.0,
            background: Rgb([36, 36, 36]),
            guide_color: Rgb([110, 110, 110]),
            ring_step_m: 5.0,
            caption: "top view: paths out of camera view".into(),
        }
    }
}

impl InsetStyle {
    /// Checks the range and ring step.
    pub fn validate(&self) -> Result<(), OverlayError> {
        crate::error::positive("inset range_m", self.range_m)?;
        crate::error::positive("inset ring_step_m", self.ring_step_m)?;
        Ok(())
    }
}

/// Robot-frame metres to panel pixels: the robot at the centre, forward up, left to the left.
#[derive(Debug, Clone, Copy)]
struct PanelFrame {
    centre: Point2<f64>,
    scale: f64,
}

impl PanelFrame {
    fn pixel(&self, x: f64, y: f64) -> Point2<f64> {
        Point2::new(self.centre.x - y * self.scale, self.centre.y - x * self.scale)
    }
}

/// The robot-frame bearing of the ray through pixel `(u, v)` of `camera`, radians.
fn bearing(camera: &CameraModel, u: f64, v: f64) -> Option<f64> {
    let (x, y) = camera.pixel_to_normalized(&Point2::new(u, v))?;
    let d = camera.robot_from_camera() * Vector3::new(x, y, 1.0);
    Some(d.y.atan2(d.x))
}

impl OverlayRenderer {
    /// Like [`OverlayRenderer::render_in_view`], and the candidates with no part in view are
    /// drawn in a square top-down panel of the image's height to the right of the image,
    /// numbered after those in view: with candidates 1 and 4 out of view, 0, 2 and 3 are drawn
    /// on the camera image as 0, 1 and 2, and 1 and 4 in the panel as 3 and 4;
    /// [`InViewOverlay::shown`] maps every number back (`[0, 2, 3, 1, 4]`). The panel is always
    /// drawn (empty when every candidate is in view), so the image's size does not change from
    /// frame to frame; it shows the robot, range rings and the camera's field of view.
    pub fn render_with_inset(
        &self,
        frame: &RgbImage,
        candidates: &[Path2],
        selected: Option<usize>,
        inset: &InsetStyle,
    ) -> Result<InViewOverlay, OverlayError> {
        inset.validate()?;
        let all = self.render(frame, candidates, selected)?;
        let in_view: Vec<usize> = all.labels.iter().filter(|l| l.center.is_some()).map(|l| l.candidate).collect();
        let out: Vec<usize> = (0..candidates.len()).filter(|k| !in_view.contains(k)).collect();
        let view = if out.is_empty() {
            all
        } else {
            let subset: Vec<Path2> = in_view.iter().map(|&k| candidates[k].clone()).collect();
            let sel = selected.and_then(|s| in_view.iter().position(|&k| k == s));
            self.render(frame, &subset, sel)?
        };
        let (w, h) = view.image.dimensions();
        // The panel is drawn on its own image, so that nothing of it reaches the camera's part.
        let mut panel_img = RgbImage::from_pixel(h, h, inset.background);
        let panel = PanelFrame {
            centre: Point2::new(f64::from(h) / 2.0, f64::from(h) / 2.0),
            scale: f64::from(h) / 2.0 / inset.range_m,
        };
        // Bearings do not depend on the image's size: the camera at its own size will do.
        self.draw_guides(&mut panel_img, &panel, self.camera(), inset);
        let out_paths: Vec<&Path2> = out.iter().map(|&k| &candidates[k]).collect();
        let out_selected = selected.and_then(|s| out.iter().position(|&k| k == s));
        let first = in_view.len();
        let panel_labels = self.draw_panel_paths(&mut panel_img, &panel, &out_paths, out_selected, first);
        let mut image = RgbImage::new(w + h, h);
        image::imageops::replace(&mut image, &view.image, 0, 0);
        image::imageops::replace(&mut image, &panel_img, i64::from(w), 0);
        let shift = |p: Point2<f64>| Point2::new(p.x + f64::from(w), p.y);
        let mut labels = view.labels;
        labels.extend(panel_labels.into_iter().map(|l| Label {
            center: l.center.map(shift),
            anchor: l.anchor.map(shift),
            ..l
        }));
        let mut shown = in_view;
        shown.extend(out);
        Ok(InViewOverlay { overlay: Overlay { image, labels }, shown })
    }

    /// Range rings, the camera's field of view, the robot and the caption.
    fn draw_guides(&self, img: &mut RgbImage, panel: &PanelFrame, camera: &CameraModel, inset: &InsetStyle) {
        let style = self.style();
        let thin = Stroke::solid(inset.guide_color, (style.line_width * 0.25).max(1.0));
        let mut r = inset.ring_step_m;
        // Rings past the panel's edge are cut off there (the corners reach 1.41x the range).
        while r <= inset.range_m * std::f64::consts::SQRT_2 {
            let ring: Vec<Point2<f64>> = (0..=96)
                .map(|i| {
                    let a = f64::from(i) / 96.0 * std::f64::consts::TAU;
                    panel.pixel(r * a.cos(), r * a.sin())
                })
                .collect();
            polyline(img, &ring, &thin);
            r += inset.ring_step_m;
        }
        let i = camera.intrinsics();
        let mid = f64::from(i.height) / 2.0;
        for u in [0.0, f64::from(i.width)] {
            if let Some(a) = bearing(camera, u, mid) {
                let far = inset.range_m * 1.5;
                polyline(img, &[panel.pixel(0.0, 0.0), panel.pixel(far * a.cos(), far * a.sin())], &thin);
            }
        }
        // The robot: a triangle pointing forward, in the label colours.
        let body = [(0.6, 0.0), (-0.4, 0.4), (-0.4, -0.4), (0.6, 0.0)].map(|(x, y)| panel.pixel(x, y));
        fill_polygon(img, &body, style.label_fill);
        polyline(img, &body, &Stroke::solid(style.label_text, (style.line_width * 0.3).max(1.0)));
        if !inset.caption.is_empty() {
            let at = Point2::new(6.0, 4.0);
            text(img, &inset.caption, style.font_size * 0.55, at, Anchor::TopLeft, brighter(inset.guide_color));
        }
    }

    /// Draws `paths` (robot frame) on the panel's image, numbered from `first`; gives their
    /// labels in the panel's pixels (`candidate` counts on from `first`, as the numbers do).
    fn draw_panel_paths(
        &self,
        img: &mut RgbImage,
        panel: &PanelFrame,
        paths: &[&Path2],
        selected: Option<usize>,
        first: usize,
    ) -> Vec<Label> {
        let style = self.style();
        // Thinner than on the camera image: the panel is small and paths cross near the robot.
        let color = |j: usize| if Some(j) == selected { style.selected_color } else { style.color_of(first + j) };
        let stroke = |j: usize| Stroke {
            color: color(j),
            width: if Some(j) == selected { style.selected_width } else { style.line_width } * 0.6,
            outline_color: style.outline_color,
            outline: style.outline_width,
        };
        let pixels: Vec<Vec<Point2<f64>>> = paths
            .iter()
            .map(|p| {
                std::iter::once(Point2::origin())
                    .chain(p.points().iter().copied())
                    .map(|q| panel.pixel(q.x, q.y))
                    .collect()
            })
            .collect();
        let mut order: Vec<usize> = (0..paths.len()).rev().filter(|&j| Some(j) != selected).collect();
        order.extend(selected);
        for &j in &order {
            polyline(img, &pixels[j], &stroke(j));
        }
        let texts: Vec<String> = (0..paths.len()).map(|j| (style.first_number + first + j).to_string()).collect();
        // Labels at the paths' ends, placed in the panel's own pixels.
        let specs: Vec<LabelSpec<'_>> = (0..paths.len())
            .map(|j| LabelSpec {
                anchor: pixels[j].last().copied().unwrap_or(panel.centre),
                text: &texts[j],
                stroke: stroke(j),
            })
            .collect();
        let centres = draw_labels(img, style, &specs);
        specs
            .iter()
            .zip(centres)
            .enumerate()
            .map(|(j, (spec, c))| Label {
                candidate: first + j,
                number: style.first_number + first + j,
                selected: Some(j) == selected,
                center: Some(c),
                anchor: Some(spec.anchor),
                radius: label_radius(spec.text, style),
            })
            .collect()
    }
}

/// A lighter shade, for the caption on the panel's dark background.
fn brighter(c: Rgb<u8>) -> Rgb<u8> {
    Rgb(c.0.map(|v| v.saturating_add(80)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{GroundProjection, OverlayStyle};
    use vltgs_core::CandidateId;

    fn straight(y: f64) -> Path2 {
        Path2::from_xy(&(1..=10).map(|i| (f64::from(i), y)).collect::<Vec<_>>()).unwrap()
    }

    fn behind(y: f64) -> Path2 {
        Path2::from_xy(&(1..=8).map(|i| (-f64::from(i), y)).collect::<Vec<_>>()).unwrap()
    }

    fn renderer() -> OverlayRenderer {
        OverlayRenderer::new(CameraModel::d435i_on_husky())
            .with_projection(GroundProjection { include_origin: false, ..Default::default() })
            .unwrap()
    }

    #[test]
    fn out_of_view_candidates_are_numbered_after_those_in_view_and_drawn_in_the_panel() {
        let r = renderer();
        let frame = RgbImage::from_pixel(1280, 720, Rgb([90, 90, 90]));
        let candidates = [straight(0.0), behind(2.0), straight(1.0), straight(-1.0), behind(-2.0)];
        let o = r.render_with_inset(&frame, &candidates, None, &InsetStyle::default()).unwrap();
        assert_eq!(o.shown, vec![0, 2, 3, 1, 4]);
        assert_eq!(o.overlay.visible_numbers(), vec![0, 1, 2, 3, 4]);
        assert_eq!(o.candidate(CandidateId::new(3)), Some(1));
        assert_eq!(o.overlay.image.dimensions(), (1024 + 576, 576));
        // The camera part is what render_in_view draws of the same candidates.
        let in_view = r.render_in_view(&frame, &candidates, None).unwrap();
        let left = image::imageops::crop_imm(&o.overlay.image, 0, 0, 1024, 576).to_image();
        assert_eq!(left, in_view.overlay.image);
        // Candidate 1 (drawn as 3) runs 2 m left of the robot, backwards: in the panel that is
        // left of the centre and below it; its labels sit in the panel.
        let scale: f64 = 576.0 / 2.0 / 12.0;
        let (u, v) = (1024.0 + 288.0 - 2.0 * scale, 288.0 + 4.0 * scale);
        let px = o.overlay.image.get_pixel(u.round() as u32, v.round() as u32);
        assert_eq!(px.0, OverlayStyle::default().candidate_color.0);
        for l in &o.overlay.labels[3..] {
            assert!(l.center.unwrap().x > 1024.0, "{l:?}");
        }
    }

    #[test]
    fn every_candidate_in_view_leaves_the_panel_empty_and_a_selection_out_of_view_is_green() {
        let r = renderer();
        let frame = RgbImage::from_pixel(1280, 720, Rgb([90, 90, 90]));
        let inset = InsetStyle { caption: String::new(), ..Default::default() };
        let o = r.render_with_inset(&frame, &[straight(0.0), straight(1.0)], Some(1), &inset).unwrap();
        assert_eq!(o.shown, vec![0, 1]);
        assert_eq!(o.overlay.labels.len(), 2);
        assert_eq!(o.overlay.image.dimensions(), (1600, 576));
        let o = r.render_with_inset(&frame, &[straight(0.0), behind(1.5)], Some(1), &inset).unwrap();
        assert_eq!(o.shown, vec![0, 1]);
        assert!(o.overlay.labels[1].selected);
        let scale: f64 = 576.0 / 2.0 / 12.0;
        let (u, v) = (1024.0 + 288.0 - 1.5 * scale, 288.0 + 5.0 * scale);
        assert_eq!(o.overlay.image.get_pixel(u as u32, v as u32).0, OverlayStyle::default().selected_color.0);
        // Nothing in view: all in the panel, numbered in goal order.
        let o = r.render_with_inset(&frame, &[behind(0.5), behind(-0.5)], None, &inset).unwrap();
        assert_eq!(o.shown, vec![0, 1]);
        assert!(o.overlay.labels.iter().all(|l| l.center.unwrap().x > 1024.0));
        let bad = InsetStyle { range_m: 0.0, ..Default::default() };
        assert!(r.render_with_inset(&frame, &[straight(0.0)], None, &bad).is_err());
    }
}
