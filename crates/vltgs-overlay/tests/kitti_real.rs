//! Real data: KITTI object frames 000000-000002 (skipped with a message when absent).

mod common;

use nalgebra::{Isometry3, Point3, Vector3, Vector4};
use vltgs_io::kitti::{ObjectCalib, read_velodyne_bin};
use vltgs_overlay::{CameraModel, OverlayCamera, draw_depth_points, encode_png};

struct Frame {
    name: &'static str,
    image: image::RgbImage,
    calib: ObjectCalib,
    points: Vec<vltgs_core::LidarPoint>,
    labels: String,
}

impl Frame {
    /// The left colour camera from the frame's calibration matrices.
    fn camera(&self) -> CameraModel {
        let (w, h) = self.image.dimensions();
        CameraModel::from_projection(&self.calib.p2, &self.calib.rect_from_velo(), w, h).unwrap()
    }
}

fn frames() -> Option<Vec<Frame>> {
    let Some(dir) = common::kitti_dir() else {
        println!("skipping: ../shared/realdata/kitti_object_vis is absent");
        return None;
    };
    let frames = ["000000", "000001", "000002"]
        .into_iter()
        .map(|name| Frame {
            name,
            image: image::open(dir.join(format!("image_2/{name}.png"))).expect("KITTI image").to_rgb8(),
            calib: ObjectCalib::read(dir.join(format!("calib/{name}.txt"))).expect("calib"),
            points: read_velodyne_bin(dir.join(format!("velodyne/{name}.bin"))).expect("scan").points().to_vec(),
            labels: std::fs::read_to_string(dir.join(format!("label_2/{name}.txt"))).expect("labels"),
        })
        .collect();
    Some(frames)
}

/// The KITTI devkit's way, as a second method: x = P2 * R0_rect * Tr_velo_to_cam * X, depth > 0.
fn devkit_count(f: &Frame) -> usize {
    let m = f.calib.image_from_velo();
    let (w, h) = (f64::from(f.image.width()), f64::from(f.image.height()));
    f.points
        .iter()
        .filter(|p| {
            let x = m * Vector4::new(f64::from(p.x), f64::from(p.y), f64::from(p.z), 1.0);
            if x.z <= 0.0 {
                return false;
            }
            let (u, v) = (x.x / x.z, x.y / x.z);
            u >= -0.5 && u < w - 0.5 && v >= -0.5 && v < h - 0.5
        })
        .count()
}

#[test]
fn velodyne_points_in_the_image_match_the_kitti_convention() {
    let Some(frames) = frames() else { return };
    for f in &frames {
        let cam = f.camera();
        let projected = cam.project_points(&f.points, &Isometry3::identity());
        let n = projected.len();
        let devkit = devkit_count(f);
        println!(
            "{}: {} of {} points in the {}x{} image (devkit: {devkit})",
            f.name,
            n,
            f.points.len(),
            f.image.width(),
            f.image.height()
        );
        assert!((18_600..=20_300).contains(&n), "{}: {n} points in the image", f.name);
        // Our near plane (5 cm) and the devkit's depth > 0 differ only for points at the lens.
        assert!(n.abs_diff(devkit) <= 5, "{}: {n} vs devkit {devkit}", f.name);

        // A person checks this picture: points should sit on the cars and on the road.
        let mut img = f.image.clone();
        draw_depth_points(&mut img, &projected, 2.0, 60.0, 2);
        let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("kitti_depth_{}.png", f.name));
        std::fs::write(&out, encode_png(&img).unwrap().bytes).unwrap();
        println!("wrote {}", out.display());
    }
}

/// LiDAR points inside each labelled 3-D box (a geometric test through the extrinsics) must
/// project inside the box's 2-D rectangle (annotated on the image): the whole chain lines up.
#[test]
fn points_inside_labelled_boxes_project_into_their_2d_boxes() {
    let Some(frames) = frames() else { return };
    let mut checked = 0;
    for f in &frames {
        let cam = f.camera();
        let calib = &f.calib;
        // Rectified camera-0 coordinates = camera-2 frame minus P2's baseline.
        let k = calib.p2.fixed_view::<3, 3>(0, 0).into_owned();
        let baseline: Vector3<f64> = k.try_inverse().unwrap() * calib.p2.column(3);
        for line in f.labels.lines() {
            let t: Vec<&str> = line.split_whitespace().collect();
            if t.len() < 15 || !matches!(t[0], "Car" | "Pedestrian" | "Cyclist" | "Truck") {
                continue;
            }
            let v: Vec<f64> = t[4..15].iter().map(|s| s.parse().unwrap()).collect();
            let (x1, y1, x2, y2) = (v[0], v[1], v[2], v[3]);
            let (hgt, wid, len) = (v[4], v[5], v[6]);
            let loc = Vector3::new(v[7], v[8], v[9]);
            let ry = v[10];
            let mut inside = 0usize;
            let mut in_rect = 0usize;
            for p in &f.points {
                let c = cam.camera_from_robot() * Point3::new(f64::from(p.x), f64::from(p.y), f64::from(p.z));
                let rect = c.coords - baseline - loc;
                // Object frame: rotate by -ry about the camera's y axis; the box's origin is its bottom centre.
                let (s, co) = ry.sin_cos();
                let ox = co * rect.x - s * rect.z;
                let oz = s * rect.x + co * rect.z;
                if ox.abs() <= len / 2.0 && oz.abs() <= wid / 2.0 && rect.y <= 0.0 && rect.y >= -hgt {
                    inside += 1;
                    if let Some(uv) = cam.project_camera_point(&c)
                        && uv.x >= x1 - 4.0
                        && uv.x <= x2 + 4.0
                        && uv.y >= y1 - 4.0
                        && uv.y <= y2 + 4.0
                    {
                        in_rect += 1;
                    }
                }
            }
            println!("{} {}: {inside} points in the 3-D box, {in_rect} inside the 2-D box", f.name, t[0]);
            if inside >= 10 {
                assert!(in_rect as f64 >= 0.95 * inside as f64, "{} {}: {in_rect}/{inside}", f.name, t[0]);
                checked += 1;
            }
        }
    }
    assert!(checked >= 3, "only {checked} boxes had enough points");
}
