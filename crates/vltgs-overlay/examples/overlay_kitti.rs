//! A fan of candidate paths drawn on a KITTI frame, as the VLM would receive it.
//!
//! `cargo run -p vltgs-overlay --release --example overlay_kitti -- --out DIR [--frame 000000] [--synthetic]`
//!
//! Reads `../shared/realdata/kitti_object_vis` when present (the Velodyne frame is the robot
//! frame there, with the road 1.73 m below the sensor); otherwise draws on our procedural scene
//! seen by the RealSense D435i preset. Writes `overlay.png`, `overlay.jpg` (what is sent;
//! `overlay_sent.png` is that JPEG decoded again),
//! `overlay.datauri.txt` and, for KITTI, `depth.png` (the scan on the image, to check the
//! calibration).

#[path = "../tests/common/mod.rs"]
mod common;

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use nalgebra::Isometry3;
use vltgs_io::kitti::{ObjectCalib, read_velodyne_bin};
use vltgs_overlay::{
    CameraModel, GroundProjection, OverlayCamera, OverlayRenderer, draw_depth_points, encode_jpeg, encode_png,
    synthetic_frame,
};

fn main() -> Result<()> {
    let mut out: Option<PathBuf> = None;
    let mut frame_name = "000000".to_string();
    let mut synthetic = false;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--out" => out = args.next().map(PathBuf::from),
            "--synthetic" => synthetic = true,
            "--frame" => frame_name = args.next().context("--frame needs a name such as 000001")?,
            "-h" | "--help" => {
                println!("usage: overlay_kitti --out DIR [--frame 000000] [--synthetic]");
                return Ok(());
            }
            other => {
                bail!("unknown argument {other:?} (usage: overlay_kitti --out DIR [--frame 000000] [--synthetic])")
            }
        }
    }
    let out = out.context("--out DIR is required")?;
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;

    let (frame, camera, ground_z, scan) = match common::kitti_dir().filter(|_| !synthetic) {
        Some(dir) => {
            let image = image::open(dir.join(format!("image_2/{frame_name}.png")))
                .with_context(|| format!("KITTI image {frame_name}"))?
                .to_rgb8();
            // vltgs-io parses the files; the overlay takes the matrices
            let calib = ObjectCalib::read(dir.join(format!("calib/{frame_name}.txt")))?;
            let camera =
                CameraModel::from_projection(&calib.p2, &calib.rect_from_velo(), image.width(), image.height())?;
            let scan = read_velodyne_bin(dir.join(format!("velodyne/{frame_name}.bin")))?.points().to_vec();
            println!("KITTI frame {frame_name}: {}x{} px, {} LiDAR points", image.width(), image.height(), scan.len());
            (image, camera, -1.73, Some(scan))
        }
        None => {
            println!("drawing on the procedural scene (D435i preset; KITTI absent or --synthetic)");
            let camera = CameraModel::d435i_on_husky();
            (synthetic_frame(&camera, 0.0), camera, 0.0, None)
        }
    };

    let candidates = common::fan(10, 12.0, 0.12);
    let selected = Some(6);
    let renderer = OverlayRenderer::new(camera).with_projection(GroundProjection { ground_z, ..Default::default() })?;
    let overlay = renderer.render(&frame, &candidates, selected)?;
    for l in &overlay.labels {
        match l.center {
            Some(c) => println!(
                "  #{:<2} label at ({:6.1}, {:6.1}) px{}",
                l.number,
                c.x,
                c.y,
                if l.selected { "  (selected)" } else { "" }
            ),
            None => println!("  #{:<2} not visible", l.number),
        }
    }
    let png = encode_png(&overlay.image)?;
    let jpg = encode_jpeg(&overlay.image, 85)?;
    std::fs::write(out.join("overlay.png"), &png.bytes)?;
    std::fs::write(out.join("overlay.jpg"), &jpg.bytes)?;
    std::fs::write(out.join("overlay.datauri.txt"), jpg.data_url())?;
    // The JPEG decoded again, as PNG: exactly the pixels the VLM gets, viewable anywhere.
    let sent = image::load_from_memory(&jpg.bytes)?.to_rgb8();
    std::fs::write(out.join("overlay_sent.png"), encode_png(&sent)?.bytes)?;
    println!(
        "wrote overlay.png ({} B), overlay.jpg ({} B, {}x{} px) in {}",
        png.bytes.len(),
        jpg.bytes.len(),
        jpg.width,
        jpg.height,
        out.display()
    );

    if let Some(scan) = scan {
        let mut depth = frame.clone();
        let points = camera.project_points(&scan, &Isometry3::identity());
        draw_depth_points(&mut depth, &points, 2.0, 60.0, 2);
        std::fs::write(out.join("depth.png"), encode_png(&depth)?.bytes)?;
        println!("wrote depth.png ({} points on the image)", points.len());
    }
    Ok(())
}
