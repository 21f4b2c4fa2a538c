//! The candidates of a generator in six held-out scenes, side by side: for each, the top-down
//! geometric map (what LiDAR geometry can tell: obstacles, walls, kerbs) with the five
//! candidates and the scene's ground-truth label paths (reachable targets on the *true* map,
//! drawn thin grey, so the picture says who knew the truth), and the camera overlay the selector
//! would see. If the candidates look alike in every scene, the generator learned nothing.
//!
//! `cargo run --release --example generator_gallery -- --out docs/generator-gallery.png [--weights W.bpk]`
//! (without `--weights`: the embedded weights). Scenes: validation seeds (never trained on),
//! the first pose of each.

use anyhow::{Context, Result};
use image::{RgbImage, imageops};
use vltgs::core::{Point2, Twist2};
use vltgs::cvae::Generator;
use vltgs::cvae::train::dataset::{DatasetSpec, Split, label_paths, scene_kind, scene_world};
use vltgs::overlay::OverlayRenderer;
use vltgs::sim::{FrameOptions, MapLayer, render_map_layers};

/// Candidate colours, as the overlay numbers them (0..4).
const COLOURS: [[u8; 3]; 5] = [[230, 40, 40], [40, 90, 230], [250, 150, 0], [170, 40, 200], [0, 170, 170]];

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let arg = |name: &str| args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).cloned();
    let out = arg("--out").unwrap_or_else(|| "generator-gallery.png".into());
    let generator = match arg("--weights") {
        Some(w) => Generator::load(&w).with_context(|| format!("loading {w}"))?,
        None => Generator::embedded()?,
    };
    let spec = DatasetSpec::default();
    // six validation scenes, at least one of each layout (scene_kind cycles every 8 seeds)
    let base = Split::Validation.first_seed() + 2000;
    let seeds: Vec<u64> = [0u64, 4, 5, 6, 7, 9].iter().map(|d| base + d).collect();
    let mut tiles = Vec::new();
    for seed in seeds {
        let (world, poses) = scene_world(seed, &spec)?;
        let Some(&pose) = poses.first() else { continue };
        let velocities = vec![Twist2::new(0.8, 0.0); 10];
        let opts = FrameOptions { map: spec.map, image: true, reference_path: false };
        let frame = world.frame(pose, &velocities, 0.0, &opts)?;
        let clouds: Vec<_> = frame.scans.iter().map(|s| s.cloud.clone()).collect();
        let candidates = generator.generate(&clouds, &velocities)?;
        let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(seed);
        let truth = label_paths(&frame.geometric_map, &spec, &mut rng)?;
        let with_origin = |p: &vltgs::core::Path2| {
            let mut v = vec![Point2::origin()];
            v.extend(p.points().iter().copied());
            v
        };
        let mut layers: Vec<MapLayer> = truth
            .iter()
            .enumerate()
            .map(|(i, p)| MapLayer {
                points: with_origin(p),
                colour: [235, 235, 235],
                width_px: 1.5,
                label: (i == 0).then(|| "ground truth (true map)".to_string()),
            })
            .collect();
        // The camera shows only the candidates in view, numbered 0.. without gaps (as the
        // selector sees them); the map names each candidate with the number it got there.
        let renderer = OverlayRenderer::new(frame.camera.model);
        let drawn = renderer.render_in_view(&frame.image, &candidates, None)?;
        layers.extend(candidates.iter().enumerate().map(|(i, p)| {
            let label = match drawn.shown.iter().position(|&k| k == i) {
                Some(j) if !drawn.overlay.visible_numbers().is_empty() => format!("#{j}"),
                _ => "out of view".to_string(),
            };
            MapLayer::new(with_origin(p), COLOURS[i % 5], 3.0, label)
        }));
        let top = render_map_layers(&frame.geometric_map, &layers, None, 2);
        let overlay = drawn.overlay.image;
        let h = top.height();
        let w = (overlay.width() as f64 * h as f64 / overlay.height() as f64).round() as u32;
        let overlay = imageops::resize(&overlay, w, h, imageops::FilterType::Triangle);
        let mut tile = RgbImage::from_pixel(top.width() + w + 6, h + 6, image::Rgb([255, 255, 255]));
        imageops::overlay(&mut tile, &top, 3, 3);
        imageops::overlay(&mut tile, &overlay, i64::from(top.width()) + 3, 3);
        println!(
            "seed {seed} ({}): {} candidates, {} label paths",
            scene_kind(seed).name(),
            candidates.len(),
            truth.len()
        );
        tiles.push(tile);
    }
    anyhow::ensure!(!tiles.is_empty(), "no scene had a pose");
    let (tw, th) = (tiles[0].width(), tiles[0].height());
    let cols = 2u32;
    let rows = (tiles.len() as u32).div_ceil(cols);
    let mut sheet = RgbImage::from_pixel(tw * cols, th * rows, image::Rgb([255, 255, 255]));
    for (i, t) in tiles.iter().enumerate() {
        imageops::overlay(&mut sheet, t, i64::from(i as u32 % cols * tw), i64::from(i as u32 / cols * th));
    }
    sheet.save(&out).with_context(|| format!("writing {out}"))?;
    println!("wrote {out}");
    Ok(())
}
