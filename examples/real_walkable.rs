//! The walkable-ground model on real camera frames it never saw in training: the outdoor campus
//! sidewalk of `../shared/realdata/vlp16_outdoor_campus/` (with the generator's candidates from
//! the real VLP-16 scan taken with it) and the six KITTI object frames (streets; a straight fan of
//! candidates, since KITTI has no pavement routes to generate along). For each frame it prints
//! the walkable share and every candidate's footprint score, and writes a picture: the photo
//! tinted green where the model says walkable, with the candidates numbered.
//!
//! `cargo run --release --example real_walkable -- [--out docs/walkable]`

use anyhow::{Context, Result};
use image::{RgbImage, imageops};
use vltgs::core::{Path2, Twist2};
use vltgs::cvae::Generator;
use vltgs::cvae::train::{lidar_obstacles, straight_fan};
use vltgs::io::kitti::ObjectCalib;
use vltgs::overlay::{CameraModel, GroundProjection, Intrinsics, OverlayCamera, OverlayRenderer, PlumbBob};
use vltgs::walkable::{Footprint, WalkableMask, WalkableModel, footprint_score};

/// The photo with the mask blended in: green in proportion to the walkable probability.
fn tinted(photo: &RgbImage, mask: &WalkableMask) -> RgbImage {
    let mut out = photo.clone();
    for (u, v, px) in out.enumerate_pixels_mut() {
        let p = mask.at(f64::from(u), f64::from(v)).unwrap_or(0.0) as f32;
        let a = 0.55 * p;
        px.0 = [
            (f32::from(px[0]) * (1.0 - a)) as u8,
            (f32::from(px[1]) * (1.0 - a) + 255.0 * a) as u8,
            (f32::from(px[2]) * (1.0 - a)) as u8,
        ];
    }
    out
}

/// Scores and draws `paths` on `photo`; prints one line per candidate in view.
fn frame_picture(
    name: &str,
    model: &WalkableModel,
    photo: &RgbImage,
    camera: CameraModel,
    paths: &[Path2],
    ground_z: f64,
) -> Result<RgbImage> {
    let mask = model.predict(photo)?;
    let footprint = Footprint { ground_z_m: ground_z, ..Footprint::default() };
    let renderer =
        OverlayRenderer::new(camera).with_projection(GroundProjection { ground_z, ..GroundProjection::default() })?;
    let drawn = renderer.render_in_view(&tinted(photo, &mask), paths, None)?;
    let scores: Vec<String> = drawn
        .shown
        .iter()
        .enumerate()
        .map(|(j, &k)| {
            let s = footprint_score(&mask, &camera, &paths[k], &footprint);
            format!("#{j} {}", s.walkable.map_or("-".into(), |w| format!("{:.0} %", 100.0 * w)))
        })
        .collect();
    println!("| {name} | {:.0} % | {} |", 100.0 * mask.walkable_share(), scores.join(", "));
    Ok(drawn.overlay.image)
}

/// Writes `picture` as a JPEG (photos; a PNG of them is several times larger).
fn save_jpeg(picture: &RgbImage, path: &std::path::Path) -> Result<()> {
    let file = std::fs::File::create(path).with_context(|| format!("cannot create {}", path.display()))?;
    let mut encoder = image::codecs::jpeg::JpegEncoder::new_with_quality(std::io::BufWriter::new(file), 82);
    encoder.encode_image(picture).with_context(|| format!("writing {}", path.display()))
}

/// Stacks pictures into one sheet, each scaled to `width`.
fn sheet(pictures: &[RgbImage], width: u32) -> RgbImage {
    let scaled: Vec<RgbImage> = pictures
        .iter()
        .map(|p| {
            let h = (f64::from(p.height()) * f64::from(width) / f64::from(p.width())).round() as u32;
            imageops::resize(p, width, h, imageops::FilterType::Triangle)
        })
        .collect();
    let total: u32 = scaled.iter().map(|p| p.height() + 4).sum();
    let mut out = RgbImage::from_pixel(width, total, image::Rgb([255, 255, 255]));
    let mut y = 0;
    for p in &scaled {
        imageops::overlay(&mut out, p, 0, i64::from(y));
        y += p.height() + 4;
    }
    out
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let out = args
        .iter()
        .position(|a| a == "--out")
        .and_then(|i| args.get(i + 1))
        .map_or_else(|| std::path::PathBuf::from("."), std::path::PathBuf::from);
    std::fs::create_dir_all(&out).with_context(|| format!("cannot create {}", out.display()))?;
    let model = WalkableModel::embedded()?;
    let shared = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/realdata");
    anyhow::ensure!(shared.exists(), "{} not found (the real data live beside the checkout)", shared.display());
    println!("| frame | walkable share | candidates in view: footprint walkable score |");
    println!("|---|---|---|");

    // the campus sidewalk: the generator's candidates from the real scan, the dataset's calibration
    let dir = shared.join("vlp16_outdoor_campus");
    let cloud = vltgs::io::pcd::Pcd::read(dir.join("1621940222454757.pcd"))?.to_point_cloud()?;
    let candidates = Generator::embedded()?.generate(&vec![cloud.clone(); 3], &[Twist2::new(0.0, 0.0); 10])?;
    let (ground, _) = lidar_obstacles(&cloud, (0.15, 1.0), 15.0).context("no returns within 5 m")?;
    let r = nalgebra::Matrix3::new(
        0.999478, 0.0301283, 0.0116781, -0.0240397, 0.934823, -0.354298, -0.0215914, 0.353832, 0.93506,
    );
    let m = nalgebra::Matrix3::new(0.0, -1.0, 0.0, 0.0, 0.0, -1.0, 1.0, 0.0, 0.0);
    let camera_from_lidar = nalgebra::Isometry3::from_parts(
        nalgebra::Translation3::new(0.0103788, -0.00362065, -0.0790913),
        nalgebra::UnitQuaternion::from_rotation_matrix(&nalgebra::Rotation3::from_matrix(&(r * m))),
    );
    let k = Intrinsics { fx: 893.509583, fy: 910.772888, cx: 632.748104, cy: 393.341688, width: 1280, height: 720 };
    let camera = CameraModel::new(k, PlumbBob::NONE, camera_from_lidar)?;
    let photo = image::open(dir.join("frame0.jpg"))?.to_rgb8();
    let campus = frame_picture("campus sidewalk (VLP-16 + camera)", &model, &photo, camera, &candidates, ground)?;
    save_jpeg(&sheet(&[campus], 960), &out.join("real-campus.jpg"))?;

    // KITTI object frames: a straight fan, the LiDAR 1.73 m above the road
    let fan = straight_fan(7, 16, 12.0, 35f64.to_radians());
    let mut pictures = Vec::new();
    for (folder, names) in
        [("kitti_object_vis", ["000000", "000001", "000002"]), ("kitti_object_more", ["000003", "000004", "000005"])]
    {
        for name in names {
            let d = shared.join(folder);
            let photo = image::open(d.join(format!("image_2/{name}.png")))?.to_rgb8();
            let calib = ObjectCalib::read(d.join(format!("calib/{name}.txt")))?;
            let (w, h) = photo.dimensions();
            let camera = CameraModel::from_projection(&calib.p2, &calib.rect_from_velo(), w, h)?;
            pictures.push(frame_picture(&format!("KITTI {name}"), &model, &photo, camera, &fan, -1.73)?);
        }
    }
    save_jpeg(&sheet(&pictures, 960), &out.join("real-kitti.jpg"))?;
    println!("wrote {} and {}", out.join("real-campus.jpg").display(), out.join("real-kitti.jpg").display());
    Ok(())
}
