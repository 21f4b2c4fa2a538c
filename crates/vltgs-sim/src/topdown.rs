//! Pictures for people: a top-down view of a frame and a LiDAR range image, drawn with
//! `vltgs_core::draw` (the workspace's one drawing module).

use crate::frame::SimFrame;
use crate::lidar::LidarScan;
use image::{Rgb, RgbImage};
use vltgs_core::draw::{LegendStyle, Stroke, fill_polygon, legend, polyline, ringed_disc};
use vltgs_core::{GridMap, Point2, SemanticClass};

/// The display colour of a class (sRGB).
pub fn class_colour(class: SemanticClass) -> [u8; 3] {
    match class {
        SemanticClass::Unknown => [40, 40, 40],
        SemanticClass::Sidewalk => [200, 200, 195],
        SemanticClass::Crosswalk => [250, 250, 120],
        SemanticClass::Road => [90, 90, 100],
        SemanticClass::Grass => [90, 160, 70],
        SemanticClass::FlowerBed => [200, 90, 170],
        SemanticClass::Curb => [240, 140, 40],
        SemanticClass::Building => [140, 70, 60],
        SemanticClass::Obstacle => [20, 20, 160],
    }
}

/// A pixel position (pixel centres at integers, `vltgs_core::draw`'s convention).
type Px = Point2;

/// Outline of paths, the robot and markers: keeps them visible on any class.
const DARK: Rgb<u8> = Rgb([20, 20, 20]);
const WHITE: Rgb<u8> = Rgb([255, 255, 255]);

/// Draws the map's cells (x forward pointing up the image, y left to the left), at 80 %
/// brightness where the class table says not traversable, and returns the image and the
/// robot-frame → pixel mapping.
fn draw_cells(map: &GridMap, scale: u32) -> (RgbImage, impl Fn(&Point2) -> Px) {
    let (w, h) = (map.width() as u32, map.height() as u32);
    // image column ← -y (left is left), image row ← -x (forward is up)
    let mut img = RgbImage::new(h * scale, w * scale);
    for iy in 0..h {
        for ix in 0..w {
            let id = map.get(ix as usize, iy as usize).unwrap_or(0);
            let mut c = class_colour(SemanticClass::from_id(id).unwrap_or(SemanticClass::Unknown));
            if !map.is_cell_traversable(ix as usize, iy as usize) {
                c = [(c[0] as f32 * 0.8) as u8, (c[1] as f32 * 0.8) as u8, (c[2] as f32 * 0.8) as u8];
            }
            for sy in 0..scale {
                for sx in 0..scale {
                    img.put_pixel((h - 1 - iy) * scale + sx, (w - 1 - ix) * scale + sy, Rgb(c));
                }
            }
        }
    }
    let grid_from_frame = map.frame_from_grid().inverse();
    let res = map.resolution();
    // Cell edges fall on pixel edges, half a pixel off the pixel centres.
    let to_px = move |p: &Point2| {
        let g = grid_from_frame.transform_point(p);
        let (gx, gy) = (g.x / res, g.y / res);
        Px::new((h as f64 - gy) * scale as f64 - 0.5, (w as f64 - gx) * scale as f64 - 0.5)
    };
    (img, to_px)
}

/// The goal as a red disc with a white rim, clamped to the border when outside the picture.
fn draw_goal(img: &mut RgbImage, g: Px) {
    let gx = g.x.clamp(6.0, img.width() as f64 - 7.0);
    let gy = g.y.clamp(6.0, img.height() as f64 - 7.0);
    ringed_disc(img, Px::new(gx, gy), 6.0, Rgb([230, 20, 20]), 1.5, WHITE);
}

/// The robot as a white triangle pointing up (forward), outlined.
fn draw_robot(img: &mut RgbImage, r: Px) {
    let tri = [Px::new(r.x - 5.0, r.y + 5.0), Px::new(r.x, r.y - 7.0), Px::new(r.x + 5.0, r.y + 5.0)];
    polyline(img, &[tri[0], tri[1], tri[2], tri[0]], &Stroke::solid(DARK, 2.0));
    fill_polygon(img, &tri, WHITE);
}

/// A top-down picture of a robot-frame map with the robot (white triangle at the origin, x
/// forward pointing up the image), the camera's field of view, the goal (red disc, clamped to
/// the border when outside) and the reference path (red line). Cells are drawn in
/// [`class_colour`], at 80 % brightness where the map's class table says not traversable.
/// `scale` is pixels per cell.
pub fn render_map(map: &GridMap, path: &[Point2], goal: &Point2, hfov: Option<f64>, scale: u32) -> RgbImage {
    let scale = scale.max(1);
    let (mut img, to_px) = draw_cells(map, scale);
    if let Some(fov) = hfov {
        let edge = |s: f64| {
            let a = s * 0.5 * fov;
            to_px(&Point2::new(30.0 * a.cos(), 30.0 * a.sin()))
        };
        polyline(&mut img, &[edge(1.0), to_px(&Point2::origin()), edge(-1.0)], &Stroke::solid(WHITE, 1.2));
    }
    let line: Vec<Px> = std::iter::once(Point2::origin()).chain(path.iter().copied()).map(|p| to_px(&p)).collect();
    polyline(&mut img, &line, &Stroke::solid(Rgb([220, 20, 30]), 2.4 * scale as f32));
    draw_goal(&mut img, to_px(goal));
    draw_robot(&mut img, to_px(&Point2::origin()));
    img
}

/// One polyline of [`render_map_layers`]: robot-frame points (metres, on the map's frame), drawn
/// as a line `width_px` pixels wide in `colour`; `label` names it in the legend.
#[derive(Debug, Clone, PartialEq)]
pub struct MapLayer {
    /// The polyline's vertices in the map's (robot) frame; one point is drawn as a disc.
    pub points: Vec<Point2>,
    /// sRGB colour.
    pub colour: [u8; 3],
    /// Line width in output pixels (independent of `scale`).
    pub width_px: f32,
    /// The legend entry; `None` leaves the layer out of the legend.
    pub label: Option<String>,
}

impl MapLayer {
    /// A labelled layer.
    pub fn new(points: Vec<Point2>, colour: [u8; 3], width_px: f32, label: impl Into<String>) -> Self {
        MapLayer { points, colour, width_px, label: Some(label.into()) }
    }
}

/// A top-down picture of a robot-frame map with several paths: the cells as in [`render_map`],
/// then each layer in order (later layers on top, each with a thin dark outline so that paths
/// stay visible on any class), the goal when given (clamped to the border when outside), the
/// robot at the origin, and a legend (top-left: colour swatch and label, in the workspace's font)
/// for the layers that have a label. Points are robot-frame metres on the map's frame; `scale` is pixels per cell.
/// The layers do not start at the robot: a layer that should, must include the origin.
pub fn render_map_layers(map: &GridMap, layers: &[MapLayer], goal: Option<Point2>, scale: u32) -> RgbImage {
    let scale = scale.max(1);
    let (mut img, to_px) = draw_cells(map, scale);
    for layer in layers {
        let px: Vec<Px> = layer.points.iter().map(&to_px).collect();
        let finite = px.iter().filter(|p| p.x.is_finite() && p.y.is_finite()).count();
        // A lone point is a dot a little wider than the line, so that it shows.
        let width = layer.width_px.max(1.0) + if finite == 1 { 2.0 } else { 0.0 };
        let mut stroke = Stroke::solid(Rgb(layer.colour), width);
        // A hairline gets no outline: the outline would swallow it.
        if layer.width_px >= 2.0 {
            stroke = stroke.outlined(DARK, 1.0);
        }
        polyline(&mut img, &px, &stroke);
    }
    // the legend under the goal and robot: those matter more than a label
    draw_legend(&mut img, layers);
    if let Some(g) = goal {
        draw_goal(&mut img, to_px(&g));
    }
    draw_robot(&mut img, to_px(&Point2::origin()));
    img
}

fn draw_legend(img: &mut RgbImage, layers: &[MapLayer]) {
    let entries: Vec<(&str, Rgb<u8>)> =
        layers.iter().filter_map(|l| l.label.as_deref().map(|s| (s, Rgb(l.colour)))).collect();
    legend(img, &entries, (3, 3), &LegendStyle::default());
}

/// The top-down picture of a frame's semantic map, goal and reference path (2 px per cell).
pub fn render_frame(frame: &SimFrame) -> RgbImage {
    render_map(
        &frame.semantic_map,
        frame.reference_path.points(),
        &frame.goal,
        Some(frame.camera.model.intrinsics().hfov()),
        2,
    )
}

/// A LiDAR range image: one row per ring (highest ring on top, each `row_px` pixels tall), one
/// column per firing (azimuth 0 = forward in the middle, left on the left), colour = range on a
/// blue (near) → red (30 m and beyond) ramp, black = no return.
pub fn render_range_image(scan: &LidarScan, row_px: u32) -> RgbImage {
    let row_px = row_px.max(1);
    let (w, h) = (scan.columns as u32, scan.rings as u32);
    let mut img = RgbImage::new(w, h * row_px);
    for ring in 0..scan.rings {
        for col in 0..scan.columns {
            let c = match scan.range(ring, col) {
                None => [0, 0, 0],
                Some(r) => {
                    let t = (r / 30.0).clamp(0.0, 1.0);
                    let t = t.sqrt();
                    [(255.0 * t) as u8, (255.0 * (1.0 - (2.0 * t - 1.0).abs())) as u8, (255.0 * (1.0 - t)) as u8]
                }
            };
            // columns run clockwise from forward: put forward in the middle, left on the left
            let x = (col as u32 + w / 2) % w;
            for k in 0..row_px {
                img.put_pixel(x, (h - 1 - ring as u32) * row_px + k, Rgb(c));
            }
        }
    }
    img
}

#[cfg(test)]
mod tests {
    use super::*;
    use vltgs_core::{ClassTable, Pose2};

    fn grass_map() -> GridMap {
        // 20 m x 10 m of grass, 0.25 m cells, x from 0 to 20 and y from -5 to 5
        GridMap::filled(0.25, Pose2::new(0.0, -5.0, 0.0), 80, 40, SemanticClass::Grass.id(), ClassTable::semantic())
            .unwrap()
    }

    fn count(img: &RgbImage, c: [u8; 3]) -> usize {
        img.pixels().filter(|p| p.0 == c).count()
    }

    #[test]
    fn layers_are_drawn_where_their_points_are_and_later_layers_on_top() {
        let map = grass_map();
        let (a, b) = ([250, 0, 250], [0, 250, 250]);
        let left = MapLayer::new(vec![Point2::new(0.0, 0.0), Point2::new(15.0, 3.0)], a, 4.0, "mtg");
        let right = MapLayer {
            points: vec![Point2::new(0.0, 0.0), Point2::new(15.0, -3.0)],
            colour: b,
            width_px: 4.0,
            label: None,
        };
        let img = render_map_layers(&map, &[left.clone(), right.clone()], Some(Point2::new(18.0, 0.0)), 2);
        assert_eq!((img.width(), img.height()), (80, 160));
        // robot frame (10, 2) → column (h - y/res)*scale - 0.5 = (40 - 28)*2 - 0.5 = 23.5, row
        // (80 - 40)*2 - 0.5 = 79.5 (pixel centres at integers)
        assert_eq!(img.get_pixel(24, 80).0, a);
        assert_eq!(img.get_pixel(80 - 24, 80).0, b);
        assert!(count(&img, a) > 50 && count(&img, b) > 50);
        // the goal (18, 0): row (80 - 72)*2 - 0.5 = 15.5, centre column 39.5
        assert_eq!(img.get_pixel(40, 16).0, [230, 20, 20]);
        // Near the shared start (39.5, 159.5; the robot covers it) the lines are 4 px apart: pixel
        // 39 is in a's core and b's outline, pixel 40 in b's core and a's outline. The later
        // layer wins both.
        let (p, q) = ((39, 150), (40, 150));
        let ab = render_map_layers(&map, &[left.clone(), right.clone()], None, 2);
        let ba = render_map_layers(&map, &[right, left], None, 2);
        assert_eq!(ab.get_pixel(q.0, q.1).0, b);
        assert_ne!(ab.get_pixel(p.0, p.1).0, a, "b's outline over a");
        assert_eq!(ba.get_pixel(p.0, p.1).0, a);
        assert_ne!(ba.get_pixel(q.0, q.1).0, b, "a's outline over b");
        // only the labelled layer has a legend: black glyph pixels on the white box
        assert!(count(&ab, [0, 0, 0]) > 10);
        assert!(count(&ab, [255, 255, 255]) > 100);
    }

    #[test]
    fn layers_off_the_map_or_empty_do_not_panic() {
        let map = grass_map();
        let far = MapLayer::new(vec![Point2::new(-50.0, 80.0), Point2::new(100.0, -3.0)], [1, 2, 3], 3.0, "far");
        let empty = MapLayer::new(vec![], [4, 5, 6], 3.0, "");
        let dot = MapLayer::new(vec![Point2::new(5.0, 0.0), Point2::new(f64::NAN, 1.0)], [7, 8, 9], 1.0, "x");
        let img = render_map_layers(&map, &[far, empty, dot], Some(Point2::new(-100.0, 0.0)), 1);
        assert_eq!((img.width(), img.height()), (40, 80));
        assert!(count(&img, [7, 8, 9]) > 0);
        assert!(count(&img, [4, 5, 6]) > 0, "the empty layer still has its legend swatch");
    }
}
