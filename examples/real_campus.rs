//! The generator on a real outdoor VLP-16 scan (`../shared/realdata/vlp16_outdoor_campus/`: a
//! wide campus sidewalk, grass and gravel left behind a low edge, bushes and a building right),
//! with no map: the scan is used as all three scans, the robot standing still. Prints the share
//! of candidate waypoints within the Husky's half width of LiDAR obstacle returns (0.15-1.0 m
//! above the ground) for the generator and for straight fans, and writes a picture: the
//! candidates over the returns seen from above, and on the camera image taken with the scan,
//! through its LiDAR-camera calibration.
//!
//! `cargo run --release --example real_campus -- [--weights W.bpk] [--out docs/real-campus.png]`

use anyhow::{Context, Result};
use image::{RgbImage, imageops};
use vltgs::core::{Point2, SemanticClass, Twist2};
use vltgs::cvae::Generator;
use vltgs::cvae::train::dataset::DatasetSpec;
use vltgs::cvae::train::{lidar_obstacles, point_contact, straight_fan};
use vltgs::overlay::{CameraModel, GroundProjection, Intrinsics, OverlayRenderer, PlumbBob};
use vltgs::sim::{MapLayer, render_map_layers};

const COLOURS: [[u8; 3]; 5] = [[230, 40, 40], [40, 90, 230], [250, 150, 0], [170, 40, 200], [0, 170, 170]];

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let arg = |name: &str| args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).cloned();
    let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/realdata/vlp16_outdoor_campus");
    let pcd = dir.join("1621940222454757.pcd");
    anyhow::ensure!(pcd.exists(), "{} not found (the real data live beside the checkout)", pcd.display());
    let cloud = vltgs::io::pcd::Pcd::read(&pcd)?.to_point_cloud()?;
    let generator = match arg("--weights") {
        Some(w) => Generator::load(&w).with_context(|| format!("loading {w}"))?,
        None => Generator::embedded()?,
    };
    let clouds = vec![cloud.clone(), cloud.clone(), cloud.clone()];
    let still = vec![Twist2::new(0.0, 0.0); 10];
    let candidates = generator.generate(&clouds, &still)?;
    let (ground, obstacles) = lidar_obstacles(&cloud, (0.15, 1.0), 15.0).context("no returns within 5 m")?;
    let (half, step) = (0.34, 0.25);
    println!("ground at z = {ground:.2} m in the sensor frame; {} obstacle returns within 15 m", obstacles.len());
    println!("| paths | waypoints within {half} m of an obstacle return |");
    println!("|---|---|");
    println!("| generator | {:.1} % |", 100.0 * point_contact(&candidates, &obstacles, half, step));
    for deg in [20.0f64, 40.0, 60.0] {
        let fan = straight_fan(5, 16, 10.0, deg.to_radians());
        println!(
            "| straight fan 5 x 10 m, ±{deg:.0}° | {:.1} % |",
            100.0 * point_contact(&fan, &obstacles, half, step)
        );
    }
    for (i, p) in candidates.iter().enumerate() {
        let e = p.points().last().copied().unwrap_or_else(Point2::origin);
        println!("candidate {i}: ends at ({:.1}, {:.1}) m, {:.1} m long", e.x, e.y, p.length());
    }

    // top-down: obstacle returns dark on a light ground, 20 x 20 m ahead
    let mut map = DatasetSpec::default().blank_map()?;
    for o in &obstacles {
        if let Some((ix, iy)) = map.cell_of(o) {
            map.set(ix, iy, SemanticClass::Obstacle.id());
        }
    }
    let with_origin = |p: &vltgs::core::Path2| {
        let mut v = vec![Point2::origin()];
        v.extend(p.points().iter().copied());
        v
    };
    let layers: Vec<MapLayer> = candidates
        .iter()
        .enumerate()
        .map(|(i, p)| MapLayer::new(with_origin(p), COLOURS[i % 5], 3.0, format!("candidate {i}")))
        .collect();
    let top = render_map_layers(&map, &layers, None, 2);

    // the camera: p_cam = R (-y, -z, x) + T for a LiDAR point (x, y, z) (the dataset's calibration)
    let r = nalgebra::Matrix3::new(
        0.999478, 0.0301283, 0.0116781, -0.0240397, 0.934823, -0.354298, -0.0215914, 0.353832, 0.93506,
    );
    let m = nalgebra::Matrix3::new(0.0, -1.0, 0.0, 0.0, 0.0, -1.0, 1.0, 0.0, 0.0);
    let rot = nalgebra::Rotation3::from_matrix(&(r * m));
    let camera_from_lidar = nalgebra::Isometry3::from_parts(
        nalgebra::Translation3::new(0.0103788, -0.00362065, -0.0790913),
        nalgebra::UnitQuaternion::from_rotation_matrix(&rot),
    );
    let k = Intrinsics { fx: 893.509583, fy: 910.772888, cx: 632.748104, cy: 393.341688, width: 1280, height: 720 };
    let camera = CameraModel::new(k, PlumbBob::NONE, camera_from_lidar)?;
    let photo = image::open(dir.join("frame0.jpg"))?.to_rgb8();
    let renderer = OverlayRenderer::new(camera)
        .with_projection(GroundProjection { ground_z: ground, ..GroundProjection::default() })?;
    // Only the candidates in view, numbered 0.. without gaps, as the selector would see them.
    let drawn = renderer.render_in_view(&photo, &candidates, None)?;
    println!("candidates in the camera's view (generator order): {:?}", drawn.shown);
    let overlay = drawn.overlay;
    let h = top.height();
    let w = (overlay.image.width() as f64 * h as f64 / overlay.image.height() as f64).round() as u32;
    let shown = imageops::resize(&overlay.image, w, h, imageops::FilterType::Triangle);
    let mut sheet = RgbImage::from_pixel(top.width() + w + 6, h + 6, image::Rgb([255, 255, 255]));
    imageops::overlay(&mut sheet, &top, 3, 3);
    imageops::overlay(&mut sheet, &shown, i64::from(top.width()) + 3, 3);
    let out = arg("--out").unwrap_or_else(|| "real-campus.png".into());
    sheet.save(&out).with_context(|| format!("writing {out}"))?;
    println!("wrote {out}");
    Ok(())
}
