use super::*;

#[test]
fn d435i_sees_the_ground_ahead_near_the_bottom_centre() {
    let cam = CameraModel::d435i_on_husky();
    let uv = cam.project(&Point3::new(5.0, 0.0, 0.0)).unwrap();
    assert!((uv.x - 639.5).abs() < 1e-9, "centred: {uv}");
    // Pitched 8° down, the horizon is at v = cy - fy tan(8°); 5 m ahead lies atan(0.65/4.65) down.
    let horizon = 359.5 - 920.0 * 8f64.to_radians().tan();
    let expected = 359.5 + 920.0 * ((0.65f64 / 4.65).atan() - 8f64.to_radians()).tan();
    assert!(uv.y > horizon && (uv.y - expected).abs() < 1e-9, "below the horizon: {uv}");
    // A point to the left (+y) appears left in the image (smaller u).
    let left = cam.project(&Point3::new(5.0, 1.0, 0.0)).unwrap();
    assert!(left.x < uv.x);
    // Behind the camera: nothing.
    assert!(cam.project(&Point3::new(-1.0, 0.0, 0.0)).is_none());
    // 69.6° x 42.7°, the D435i's nominal colour field of view.
    let i = cam.intrinsics();
    assert!((i.hfov().to_degrees() - 69.6).abs() < 0.1 && (i.vfov().to_degrees() - 42.7).abs() < 0.1);
}

#[test]
fn the_mount_is_where_the_lens_is_and_looks_down_by_the_pitch() {
    let cam = CameraModel::d435i_on_husky();
    let m = cam.robot_from_camera();
    assert!((m.translation.vector - Vector3::new(0.35, 0.0, 0.65)).norm() < 1e-12);
    let axis = m.rotation * Vector3::z();
    assert!((axis - Vector3::new(8f64.to_radians().cos(), 0.0, -8f64.to_radians().sin())).norm() < 1e-12);
    // optical x is the robot's right, optical y is down (and a little forward)
    assert!(((m.rotation * Vector3::x()) - Vector3::new(0.0, -1.0, 0.0)).norm() < 1e-12);
    assert!((m * cam.camera_from_robot()).to_homogeneous().is_identity(1e-12));
    let again = CameraModel::mounted(*cam.intrinsics(), PlumbBob::NONE, *m).unwrap();
    assert!((again.camera_from_robot().to_homogeneous() - cam.camera_from_robot().to_homogeneous()).norm() < 1e-12);
}

#[test]
fn integer_pixels_are_pixel_centres() {
    // A 2x2 image centred on the axis: the four pixel centres are symmetric about (0.5, 0.5),
    // and the ray through the principal point is the optical axis.
    let k = Intrinsics { fx: 100.0, fy: 100.0, cx: 0.5, cy: 0.5, width: 2, height: 2 };
    let cam = CameraModel::new(k, PlumbBob::NONE, Isometry3::identity()).unwrap();
    let a = cam.pixel_to_normalized(&Point2::new(0.0, 0.0)).unwrap();
    let b = cam.pixel_to_normalized(&Point2::new(1.0, 1.0)).unwrap();
    assert!((a.0 + b.0).abs() < 1e-15 && (a.1 + b.1).abs() < 1e-15);
    let p = CameraModel::d435i_on_husky();
    let axis = p.pixel_ray(&Point2::new(639.5, 359.5)).unwrap();
    assert!((axis - p.robot_from_camera().rotation * Vector3::z()).norm() < 1e-12);
    assert!(p.contains(&Point2::new(-0.5, -0.5)) && !p.contains(&Point2::new(1279.5, 0.0)));
}

#[test]
fn rays_and_projections_are_inverse() {
    let d = PlumbBob { k1: -0.2, k2: 0.03, p1: 1e-4, p2: -1e-4, k3: 0.0 };
    let cam = CameraModel::d435i_on_husky();
    let bent = CameraModel::new(*cam.intrinsics(), d, *cam.camera_from_robot()).unwrap();
    for c in [&cam, &bent] {
        for uv in [Point2::new(0.0, 719.0), Point2::new(640.0, 500.0), Point2::new(1279.0, 400.0)] {
            let g = c.unproject_to_ground(&uv, 0.0).unwrap();
            assert!(g.z.abs() < 1e-12);
            let back = c.project(&g).unwrap();
            assert!((back - uv).norm() < 1e-6, "{uv} -> {g} -> {back}");
        }
    }
}

#[test]
fn camera_info_rejects_unknown_models() {
    let info = CameraInfo {
        width: 640,
        height: 480,
        distortion_model: "equidistant".into(),
        d: vec![0.1, 0.0, 0.0, 0.0],
        k: [500.0, 0.0, 320.0, 0.0, 500.0, 240.0, 0.0, 0.0, 1.0],
    };
    let err = CameraModel::from_camera_info(&info, Isometry3::identity()).unwrap_err();
    assert!(matches!(err, CoreError::UnsupportedDistortion { coefficients: 4, .. }));
    let ok = CameraInfo { distortion_model: "plumb_bob".into(), d: vec![-0.1, 0.01, 0.0, 0.0, 0.0], ..info };
    let cam = CameraModel::from_camera_info(&ok, Isometry3::identity()).unwrap();
    assert_eq!(cam.distortion().k1, -0.1);
    let bad = CameraInfo { k: [f64::NAN, 0.0, 320.0, 0.0, 500.0, 240.0, 0.0, 0.0, 1.0], ..ok };
    let err = CameraModel::from_camera_info(&bad, Isometry3::identity()).unwrap_err();
    assert!(err.to_string().contains("fx"), "{err}");
}

#[test]
fn resizing_keeps_the_field_of_view() {
    let cam = CameraModel::d435i_on_husky();
    let small = cam.resized(640, 360).unwrap();
    let p = Point3::new(6.0, -1.5, 0.0);
    let (a, b) = (cam.project(&p).unwrap(), small.project(&p).unwrap());
    assert!(((a.x + 0.5) / 2.0 - 0.5 - b.x).abs() < 1e-9);
    assert!(((a.y + 0.5) / 2.0 - 0.5 - b.y).abs() < 1e-9);
    assert_eq!((small.intrinsics().cx, small.intrinsics().cy), (319.5, 179.5));
    assert!(cam.resized(0, 10).is_err());
}
