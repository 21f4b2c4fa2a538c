//! Property tests: projection and unprojection invert each other; clipping keeps lines on the image.

use nalgebra::{Point2, Point3};
use proptest::prelude::*;
use vltgs_core::Path2;
use vltgs_overlay::{CameraModel, GroundProjection, Intrinsics, OverlayCamera, PlumbBob, camera_from_mount};

fn camera() -> impl Strategy<Value = CameraModel> {
    (
        (400.0..1200.0f64, 0.9..1.1f64),
        (0.3..2.0f64, 0.0..0.5f64, -0.2..0.2f64),
        (-0.3..0.1f64, -0.05..0.1f64, -1e-3..1e-3f64, -1e-3..1e-3f64),
    )
        .prop_map(|((f, aspect), (height, pitch, yaw), (k1, k2, p1, p2))| {
            let intrinsics = Intrinsics { fx: f, fy: f * aspect, cx: 640.0, cy: 360.0, width: 1280, height: 720 };
            let distortion = PlumbBob { k1, k2, p1, p2, k3: 0.0 };
            CameraModel::new(intrinsics, distortion, camera_from_mount(0.3, 0.05, height, 0.0, pitch, yaw)).unwrap()
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn ground_pixel_round_trip(cam in camera(), u in 0.0..1279.0f64, v in 0.0..719.0f64, gz in -0.2..0.2f64) {
        let uv = Point2::new(u, v);
        if let Some(g) = cam.unproject_to_ground(&uv, gz) {
            prop_assert!((g.z - gz).abs() < 1e-9);
            let back = cam.project(&g).expect("a ground point seen through a pixel projects back");
            prop_assert!((back - uv).norm() < 1e-6, "{} -> {} -> {}", uv, g, back);
        }
    }

    #[test]
    fn ground_point_round_trip(cam in camera(), x in 1.0..40.0f64, y in -15.0..15.0f64) {
        let p = Point3::new(x, y, 0.0);
        if let Some(uv) = cam.project(&p)
            && cam.contains(&uv)
        {
            let g = cam.unproject_to_ground(&uv, 0.0).expect("visible ground point unprojects");
            prop_assert!((g - p).norm() < 1e-6 * (1.0 + x), "{} -> {} -> {}", p, uv, g);
        }
    }

    #[test]
    fn projected_paths_stay_on_the_image_and_never_panic(
        cam in camera(),
        pts in proptest::collection::vec((-1e4..1e4f64, -1e4..1e4f64), 0..12),
        include_origin in any::<bool>(),
    ) {
        let path = Path2::from_xy(&pts).unwrap();
        let opts = GroundProjection { include_origin, ..Default::default() };
        let projected = cam.project_ground_path(&path, &opts).unwrap();
        let m = opts.margin + 1e-6;
        for run in &projected.runs {
            for q in run {
                prop_assert!(q.x >= -0.5 - m && q.x <= 1279.5 + m && q.y >= -0.5 - m && q.y <= 719.5 + m, "{}", q);
            }
        }
        if let Some(a) = projected.label_anchor {
            prop_assert!(a.x >= -0.5 - 1e-6 && a.x <= 1279.5 + 1e-6 && a.y >= -0.5 - 1e-6 && a.y <= 719.5 + 1e-6);
        }
        if projected.label_anchor.is_some() {
            prop_assert!(!projected.runs.is_empty());
        }
    }
}
