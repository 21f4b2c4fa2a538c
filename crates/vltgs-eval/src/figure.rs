//! The per-scenario figure: every method's chosen path on the top-down semantic map and on the
//! camera image, and what the VLM is shown for VL-TGS (candidates numbered, the choice green).

use image::{Rgb, RgbImage};
use vltgs_core::draw::{Stroke, polyline};
use vltgs_core::{GridMap, Path2, Point2, Pose2};
use vltgs_overlay::{GroundProjection, OverlayCamera};
use vltgs_sim::{MapLayer, render_map_layers};

use crate::EvalError;
use crate::select::annotated_image;
use crate::spec::FigureData;

/// The colour of a method in figures (the paper's: MTG green, PIVOT cyan, CoNVOI purple, VL-TGS
/// red; the human path yellow).
///
/// A row's colour goes by its method, whatever its selector (`VL-TGS (oracle)` is red too).
pub fn method_colour(name: &str, index: usize) -> [u8; 3] {
    match name.split(" (").next().unwrap_or(name) {
        "MTG" => [40, 200, 60],
        "PIVOT" => [0, 200, 230],
        "CoNVOI" => [160, 60, 210],
        "VL-TGS" => [235, 30, 30],
        _ => [[255, 140, 0], [30, 90, 255], [255, 105, 180], [120, 120, 120]][index % 4],
    }
}

/// The reference path's colour.
pub const REFERENCE_COLOUR: [u8; 3] = [255, 220, 0];

/// The part of a robot-frame map from 3 m behind to 27 m ahead and 15 m to either side (where
/// the paths are), for an axis-aligned map; other maps are returned whole.
fn crop_ahead(map: &GridMap) -> GridMap {
    let o = map.frame_from_grid();
    let res = map.resolution();
    if o.theta != 0.0 {
        return map.clone();
    }
    let cell = |v: f64, o: f64, n: usize| (((v - o) / res).round().max(0.0) as usize).min(n);
    let (x0, x1) = (cell(-3.0, o.x, map.width()), cell(27.0, o.x, map.width()));
    let (y0, y1) = (cell(-15.0, o.y, map.height()), cell(15.0, o.y, map.height()));
    if x1 <= x0 || y1 <= y0 {
        return map.clone();
    }
    let mut cells = Vec::with_capacity((x1 - x0) * (y1 - y0));
    for iy in y0..y1 {
        cells.extend_from_slice(&map.cells()[iy * map.width() + x0..iy * map.width() + x1]);
    }
    let origin = Pose2::new(o.x + x0 as f64 * res, o.y + y0 as f64 * res, 0.0);
    GridMap::from_cells(res, origin, x1 - x0, y1 - y0, cells, map.classes().clone()).unwrap_or_else(|_| map.clone())
}

/// The figure for one scenario: top-down map (reference yellow, each method in its colour,
/// legend), the camera image with the same paths, and VL-TGS's annotated image.
pub fn render_figure(data: &FigureData) -> Result<RgbImage, EvalError> {
    let f = &data.frame.frame;
    let mut layers = vec![MapLayer::new(
        f.reference_path.with_start(Point2::origin()).into_points(),
        REFERENCE_COLOUR,
        5.0,
        "reference",
    )];
    let chosen: Vec<(usize, &String, &Path2)> =
        data.chosen.iter().enumerate().filter_map(|(i, (n, p))| p.as_ref().map(|p| (i, n, p))).collect();
    for &(i, name, path) in &chosen {
        layers.push(MapLayer::new(
            path.with_start(Point2::origin()).into_points(),
            method_colour(name, i),
            3.0,
            name.clone(),
        ));
    }
    let top = render_map_layers(&crop_ahead(&f.semantic_map), &layers, Some(f.goal), 2);

    let camera = f.camera.model;
    let mut cam = f.image.clone();
    let projection = GroundProjection::default();
    for &(i, name, path) in &chosen {
        let projected = camera.project_ground_path(path, &projection)?;
        let stroke = Stroke::solid(Rgb(method_colour(name, i)), 6.0).outlined(Rgb([20, 20, 20]), 1.5);
        for run in &projected.runs {
            polyline(&mut cam, run, &stroke);
        }
    }
    let mut panels = vec![top, cam];
    if let Some((set, offered, selected)) = &data.vltgs {
        panels.push(annotated_image(&data.frame.observation(), set, offered, *selected)?);
    }
    let width = panels.iter().map(|p| p.width() + 8).sum::<u32>();
    let height = panels.iter().map(|p| p.height()).max().unwrap_or(1);
    let mut canvas = RgbImage::from_pixel(width, height, Rgb([255, 255, 255]));
    let mut x = 0;
    for p in &panels {
        image::imageops::replace(&mut canvas, p, i64::from(x), 0);
        x += p.width() + 8;
    }
    Ok(canvas)
}
