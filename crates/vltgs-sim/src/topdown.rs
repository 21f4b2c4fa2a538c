//! Pictures for people: a top-down view of a frame and a LiDAR range image.

use crate::frame::Frame;
use crate::lidar::LidarScan;
use image::{Rgb, RgbImage};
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

fn put(img: &mut RgbImage, x: i64, y: i64, c: [u8; 3]) {
    if x >= 0 && y >= 0 && (x as u32) < img.width() && (y as u32) < img.height() {
        img.put_pixel(x as u32, y as u32, Rgb(c));
    }
}

fn disc(img: &mut RgbImage, cx: f64, cy: f64, r: f64, c: [u8; 3]) {
    let n = r.ceil() as i64;
    for dy in -n..=n {
        for dx in -n..=n {
            if ((dx * dx + dy * dy) as f64) <= r * r {
                put(img, cx.round() as i64 + dx, cy.round() as i64 + dy, c);
            }
        }
    }
}

fn line(img: &mut RgbImage, a: (f64, f64), b: (f64, f64), r: f64, c: [u8; 3]) {
    let n = ((b.0 - a.0).hypot(b.1 - a.1) / 0.5).ceil().max(1.0) as usize;
    for i in 0..=n {
        let t = i as f64 / n as f64;
        disc(img, a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t, r, c);
    }
}

/// Draws the map's cells (x forward pointing up the image, y left to the left), at 80 %
/// brightness where the class table says not traversable, and returns the image and the
/// robot-frame → pixel mapping.
fn draw_cells(map: &GridMap, scale: u32) -> (RgbImage, impl Fn(&Point2) -> (f64, f64)) {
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
    let to_px = move |p: &Point2| {
        let g = grid_from_frame.transform_point(p);
        let (gx, gy) = (g.x / res, g.y / res);
        ((h as f64 - gy) * scale as f64, (w as f64 - gx) * scale as f64)
    };
    (img, to_px)
}

/// The goal as a red disc with a white rim, clamped to the border when outside the picture.
fn draw_goal(img: &mut RgbImage, g: (f64, f64)) {
    let gx = g.0.clamp(6.0, img.width() as f64 - 7.0);
    let gy = g.1.clamp(6.0, img.height() as f64 - 7.0);
    disc(img, gx, gy, 6.0, [255, 255, 255]);
    disc(img, gx, gy, 4.5, [230, 20, 20]);
}

/// The robot as a white triangle pointing up (forward).
fn draw_robot(img: &mut RgbImage, r: (f64, f64)) {
    for k in 0..8 {
        let t = k as f64;
        line(img, (r.0 - 5.0 + t * 0.6, r.1 + 5.0), (r.0, r.1 - 7.0), 0.6, [255, 255, 255]);
        line(img, (r.0 + 5.0 - t * 0.6, r.1 + 5.0), (r.0, r.1 - 7.0), 0.6, [255, 255, 255]);
    }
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
        for s in [-1.0, 1.0] {
            let a = s * 0.5 * fov;
            let far = Point2::new(30.0 * a.cos(), 30.0 * a.sin());
            line(&mut img, to_px(&Point2::origin()), to_px(&far), 0.6, [255, 255, 255]);
        }
    }
    let mut prev = to_px(&Point2::origin());
    for p in path {
        let q = to_px(p);
        line(&mut img, prev, q, 1.2 * scale as f64, [220, 20, 30]);
        prev = q;
    }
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
/// robot at the origin, and a legend (top-left: colour swatch and label, upper-case
/// letters/digits/`-+._:()%/#` in a 3x5 pixel font, other characters as blanks) for the layers that
/// have a label. Points are robot-frame metres on the map's frame; `scale` is pixels per cell.
/// The layers do not start at the robot: a layer that should, must include the origin.
pub fn render_map_layers(map: &GridMap, layers: &[MapLayer], goal: Option<Point2>, scale: u32) -> RgbImage {
    let scale = scale.max(1);
    let (mut img, to_px) = draw_cells(map, scale);
    for layer in layers {
        let r = (layer.width_px.max(1.0) as f64) * 0.5;
        let px: Vec<(f64, f64)> =
            layer.points.iter().filter(|p| p.x.is_finite() && p.y.is_finite()).map(&to_px).collect();
        for (pass, (radius, colour)) in [(r + 1.0, [20u8, 20, 20]), (r, layer.colour)].into_iter().enumerate() {
            if pass == 0 && layer.width_px < 2.0 {
                continue; // an outline would swallow a hairline
            }
            match px.as_slice() {
                [] => {}
                [p] => disc(&mut img, p.0, p.1, radius + 1.0, colour),
                _ => px.windows(2).for_each(|s| line(&mut img, s[0], s[1], radius, colour)),
            }
        }
    }
    // the legend under the goal and robot: those matter more than a label
    draw_legend(&mut img, layers);
    if let Some(g) = goal {
        draw_goal(&mut img, to_px(&g));
    }
    draw_robot(&mut img, to_px(&Point2::origin()));
    img
}

/// 3x5 glyphs, rows top to bottom, 3 bits each (bit 2 = left column).
fn glyph(c: char) -> [u8; 5] {
    match c.to_ascii_uppercase() {
        'A' => [2, 5, 7, 5, 5],
        'B' => [6, 5, 6, 5, 6],
        'C' => [3, 4, 4, 4, 3],
        'D' => [6, 5, 5, 5, 6],
        'E' => [7, 4, 6, 4, 7],
        'F' => [7, 4, 6, 4, 4],
        'G' => [3, 4, 5, 5, 3],
        'H' => [5, 5, 7, 5, 5],
        'I' => [7, 2, 2, 2, 7],
        'J' => [1, 1, 1, 5, 2],
        'K' => [5, 5, 6, 5, 5],
        'L' => [4, 4, 4, 4, 7],
        'M' => [5, 7, 7, 5, 5],
        'N' => [6, 5, 5, 5, 5],
        'O' => [2, 5, 5, 5, 2],
        'P' => [6, 5, 6, 4, 4],
        'Q' => [2, 5, 5, 6, 3],
        'R' => [6, 5, 6, 5, 5],
        'S' => [3, 4, 2, 1, 6],
        'T' => [7, 2, 2, 2, 2],
        'U' => [5, 5, 5, 5, 7],
        'V' => [5, 5, 5, 5, 2],
        'W' => [5, 5, 7, 7, 5],
        'X' => [5, 5, 2, 5, 5],
        'Y' => [5, 5, 2, 2, 2],
        'Z' => [7, 1, 2, 4, 7],
        '0' => [7, 5, 5, 5, 7],
        '1' => [2, 6, 2, 2, 7],
        '2' => [6, 1, 2, 4, 7],
        '3' => [6, 1, 2, 1, 6],
        '4' => [5, 5, 7, 1, 1],
        '5' => [7, 4, 6, 1, 6],
        '6' => [3, 4, 7, 5, 7],
        '7' => [7, 1, 1, 2, 2],
        '8' => [7, 5, 7, 5, 7],
        '9' => [7, 5, 7, 1, 6],
        '-' => [0, 0, 7, 0, 0],
        '+' => [0, 2, 7, 2, 0],
        '.' => [0, 0, 0, 0, 2],
        '_' => [0, 0, 0, 0, 7],
        ':' => [0, 2, 0, 2, 0],
        '(' => [1, 2, 2, 2, 1],
        ')' => [4, 2, 2, 2, 4],
        '%' => [5, 1, 2, 4, 5],
        '/' => [1, 1, 2, 4, 4],
        '#' => [5, 7, 5, 7, 5],
        _ => [0; 5],
    }
}

fn fill(img: &mut RgbImage, x0: i64, y0: i64, w: i64, h: i64, c: [u8; 3]) {
    for y in y0..y0 + h {
        for x in x0..x0 + w {
            put(img, x, y, c);
        }
    }
}

fn draw_legend(img: &mut RgbImage, layers: &[MapLayer]) {
    const PX: i64 = 2; // font pixel size
    const ROW: i64 = 7 * PX;
    let entries: Vec<(&str, [u8; 3])> =
        layers.iter().filter_map(|l| l.label.as_deref().map(|s| (s, l.colour))).collect();
    if entries.is_empty() {
        return;
    }
    let longest = entries.iter().map(|(s, _)| s.chars().count() as i64).max().unwrap_or(0);
    let (w, h) = (4 * PX + 6 * PX + longest * 4 * PX, entries.len() as i64 * ROW + 2 * PX);
    fill(img, 2, 2, w, h, [255, 255, 255]);
    for (i, (text, colour)) in entries.iter().enumerate() {
        let y = 2 + PX + i as i64 * ROW;
        fill(img, 2 + PX, y + PX, 6 * PX, 4 * PX, *colour);
        for (k, ch) in text.chars().enumerate() {
            let x = 2 + 9 * PX + k as i64 * 4 * PX;
            for (row, bits) in glyph(ch).iter().enumerate() {
                for col in 0..3 {
                    if bits & (4 >> col) != 0 {
                        fill(img, x + col * PX, y + row as i64 * PX, PX, PX, [0, 0, 0]);
                    }
                }
            }
        }
    }
}

/// The top-down picture of a frame's semantic map, goal and reference path (2 px per cell).
pub fn render_frame(frame: &Frame) -> RgbImage {
    render_map(&frame.semantic_map, frame.reference_path.points(), &frame.goal, Some(frame.camera.intrinsics.hfov()), 2)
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
        // robot frame (10, 2) → column (h - y/res)*scale = (40 - 28)*2 = 24, row (80 - 40)*2 = 80
        assert_eq!(img.get_pixel(24, 80).0, a);
        assert_eq!(img.get_pixel(80 - 24, 80).0, b);
        assert!(count(&img, a) > 50 && count(&img, b) > 50);
        // the goal (18, 0): row (80 - 72)*2 = 16, centre column 40
        assert_eq!(img.get_pixel(40, 16).0, [230, 20, 20]);
        // swapping the order puts the other colour on the shared start
        let near_start = |img: &RgbImage| img.get_pixel(40, 150).0;
        let ab = render_map_layers(&map, &[left.clone(), right.clone()], None, 2);
        let ba = render_map_layers(&map, &[right, left], None, 2);
        assert_eq!(near_start(&ab), b);
        assert_eq!(near_start(&ba), a);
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
