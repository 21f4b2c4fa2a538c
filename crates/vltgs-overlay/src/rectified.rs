//! A rectified camera given as matrices: a 3x4 projection `P = K [I | t]` of a rectified frame
//! and the rigid transform from the robot frame into that rectified frame (KITTI's `P2` and
//! `R0_rect · Tr_velo_to_cam`, a stereo rig's `P_rect_0x`). Files are parsed elsewhere
//! (`vltgs_io::kitti` for KITTI); this crate only takes the numbers.

use nalgebra::{Isometry3, Matrix3, Matrix3x4, Matrix4, Rotation3, Translation3, UnitQuaternion, Vector3};

use crate::{CameraModel, Intrinsics, OverlayError, PlumbBob};

fn bad(what: &'static str, problem: impl Into<String>) -> OverlayError {
    OverlayError::Projection { what, problem: problem.into() }
}

/// A rotation matrix as a quaternion; `what` names the matrix in errors. Calibration files
/// print 7 significant digits, so their rotations are orthonormal only to ~1e-6.
fn rotation(what: &'static str, m: &Matrix3<f64>) -> Result<UnitQuaternion<f64>, OverlayError> {
    if m.iter().any(|v| !v.is_finite()) {
        return Err(bad(what, "has a non-finite value"));
    }
    let err = (m.transpose() * m - Matrix3::identity()).abs().max();
    if err > 1e-3 || m.determinant() <= 0.0 {
        return Err(bad(what, format!("is not a rotation (|RᵀR - I| = {err:.2e})")));
    }
    let r = Rotation3::from_matrix_eps(m, 1e-12, 100, Rotation3::identity());
    Ok(UnitQuaternion::from_rotation_matrix(&r))
}

/// The camera of a rectified image: `image_from_rect` is its 3x4 projection
/// `P = K [I | K⁻¹ p]` (pixels; `p` the stereo baseline term, e.g. KITTI's `P2`), and
/// `rect_from_robot` the 4x4 rigid transform from the robot frame into the rectified frame
/// (metres; KITTI: `R0_rect · Tr_velo_to_cam`, with the Velodyne frame as the robot frame).
/// Rectified images have no distortion. The matrices do not hold the image size, which
/// differs per drive (e.g. 1242 x 375 px for KITTI).
///
/// A point `X` of the robot frame lands where the homogeneous product
/// `image_from_rect · rect_from_robot · X` says.
pub(crate) fn from_projection(
    image_from_rect: &Matrix3x4<f64>,
    rect_from_robot: &Matrix4<f64>,
    width: u32,
    height: u32,
) -> Result<CameraModel, OverlayError> {
    if image_from_rect.iter().chain(rect_from_robot.iter()).any(|v| !v.is_finite()) {
        return Err(bad("projection", "has a non-finite value"));
    }
    let k: Matrix3<f64> = image_from_rect.fixed_view::<3, 3>(0, 0).into_owned();
    if k[(0, 1)] != 0.0 || k[(1, 0)] != 0.0 || k[(2, 0)] != 0.0 || k[(2, 1)] != 0.0 || k[(2, 2)] != 1.0 {
        return Err(bad("image_from_rect", "is not of the form K [I | t]"));
    }
    let k_inv = k.try_inverse().ok_or_else(|| bad("image_from_rect", "has a singular K"))?;
    let baseline = k_inv * image_from_rect.column(3);
    if rect_from_robot.fixed_view::<1, 4>(3, 0) != nalgebra::RowVector4::new(0.0, 0.0, 0.0, 1.0) {
        return Err(bad("rect_from_robot", "is not rigid (last row must be 0 0 0 1)"));
    }
    let r = rotation("rect_from_robot", &rect_from_robot.fixed_view::<3, 3>(0, 0).into_owned())?;
    let t: Vector3<f64> = rect_from_robot.fixed_view::<3, 1>(0, 3).into_owned();
    let camera_from_rect = Isometry3::from_parts(Translation3::from(baseline), UnitQuaternion::identity());
    let camera_from_robot = camera_from_rect * Isometry3::from_parts(Translation3::from(t), r);
    let intrinsics = Intrinsics { fx: k[(0, 0)], fy: k[(1, 1)], cx: k[(0, 2)], cy: k[(1, 2)], width, height };
    Ok(CameraModel::new(intrinsics, PlumbBob::NONE, camera_from_robot)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::OverlayCamera;
    use nalgebra::{Point3, Vector4};

    /// KITTI object training frame 000000's P2, and R0_rect · Tr_velo_to_cam, as published.
    fn kitti_000000() -> (Matrix3x4<f64>, Matrix4<f64>) {
        let p2 = Matrix3x4::new(
            7.070493e2,
            0.0,
            6.040814e2,
            4.575831e1,
            0.0,
            7.070493e2,
            1.805066e2,
            -3.454157e-1,
            0.0,
            0.0,
            1.0,
            4.981016e-3,
        );
        let r0 = Matrix3::new(
            9.999128e-1,
            1.009263e-2,
            -8.511932e-3,
            -1.012729e-2,
            9.999406e-1,
            -4.037671e-3,
            8.470675e-3,
            4.123522e-3,
            9.999556e-1,
        );
        let tr = Matrix3x4::new(
            6.927964e-3,
            -9.999722e-1,
            -2.757829e-3,
            -2.457729e-2,
            -1.162982e-3,
            2.749836e-3,
            -9.999955e-1,
            -6.127237e-2,
            9.999753e-1,
            6.931141e-3,
            -1.143899e-3,
            -3.321029e-1,
        );
        let mut rect = Matrix4::identity();
        rect.fixed_view_mut::<3, 3>(0, 0).copy_from(&r0);
        let mut camera_from_velo = Matrix4::identity();
        camera_from_velo.fixed_view_mut::<3, 4>(0, 0).copy_from(&tr);
        (p2, rect * camera_from_velo)
    }

    #[test]
    fn matches_the_homogeneous_matrix_product() {
        let (p2, rect_from_velo) = kitti_000000();
        let cam = CameraModel::from_projection(&p2, &rect_from_velo, 1242, 375).unwrap();
        assert_eq!((cam.intrinsics().width, cam.intrinsics().height), (1242, 375));
        // Second method: the KITTI devkit's product P2 · R0_rect · Tr_velo_to_cam.
        let full = p2 * rect_from_velo;
        for p in [Point3::new(10.0, 2.0, -1.5), Point3::new(25.0, -6.0, 0.5), Point3::new(6.0, 0.0, -1.7)] {
            let h = full * Vector4::new(p.x, p.y, p.z, 1.0);
            let (u, v) = (h.x / h.z, h.y / h.z);
            let uv = cam.project(&p).unwrap();
            assert!((uv.x - u).abs() < 1e-3 && (uv.y - v).abs() < 1e-3, "{uv} vs ({u}, {v})");
        }
    }

    #[test]
    fn rejects_matrices_that_are_no_rectified_camera() {
        let (p2, rect_from_velo) = kitti_000000();
        let mut skewed = p2;
        skewed[(0, 1)] = 0.5;
        let e = CameraModel::from_projection(&skewed, &rect_from_velo, 1242, 375).unwrap_err();
        assert!(matches!(e, OverlayError::Projection { what: "image_from_rect", .. }), "{e}");
        let mut scaled = rect_from_velo;
        scaled[(0, 0)] = 2.0;
        let e = CameraModel::from_projection(&p2, &scaled, 1242, 375).unwrap_err();
        assert!(e.to_string().contains("not a rotation"), "{e}");
        let mut projective = rect_from_velo;
        projective[(3, 0)] = 0.1;
        assert!(CameraModel::from_projection(&p2, &projective, 1242, 375).is_err());
        let mut nan = p2;
        nan[(1, 3)] = f64::NAN;
        assert!(CameraModel::from_projection(&nan, &rect_from_velo, 1242, 375).is_err());
        assert!(CameraModel::from_projection(&p2, &rect_from_velo, 0, 375).is_err());
    }
}
