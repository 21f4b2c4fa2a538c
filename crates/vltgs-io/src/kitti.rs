//! KITTI files: velodyne scans (`.bin`, float32 x y z reflectance per point) and calibration
//! text files (`key: numbers` lines, both the object-benchmark and the raw-data layouts).

use std::collections::BTreeMap;
use std::path::Path;

use nalgebra::{Matrix3, Matrix3x4, Matrix4, Vector3, Vector4};
use vltgs_core::{LidarPoint, PointCloud};

use crate::{IoError, Result};

fn kerr(what: impl Into<String>, reason: impl Into<String>) -> IoError {
    IoError::Kitti { what: what.into(), reason: reason.into() }
}

/// A velodyne scan from the bytes of a KITTI `.bin` (little-endian float32 x, y, z, reflectance
/// in [0, 1]; metres, sensor frame, REP-103). The byte count must be a multiple of 16.
pub fn parse_velodyne_bin(bytes: &[u8]) -> Result<PointCloud> {
    if !bytes.len().is_multiple_of(16) {
        return Err(kerr("velodyne .bin", format!("{} bytes is not a whole number of 16-byte points", bytes.len())));
    }
    let f = |b: &[u8]| f32::from_le_bytes([b[0], b[1], b[2], b[3]]);
    Ok(bytes
        .chunks_exact(16)
        .map(|p| LidarPoint { intensity: f(&p[12..]), ..LidarPoint::xyz(f(p), f(&p[4..]), f(&p[8..])) })
        .collect())
}

/// Reads a KITTI velodyne `.bin` file.
pub fn read_velodyne_bin(path: impl AsRef<Path>) -> Result<PointCloud> {
    let path = path.as_ref();
    parse_velodyne_bin(&std::fs::read(path).map_err(|e| IoError::file(path, e))?)
}

/// The bytes of a KITTI `.bin` of a cloud (ring and time are not stored).
pub fn write_velodyne_bin(cloud: &PointCloud) -> Vec<u8> {
    let mut out = Vec::with_capacity(cloud.len() * 16);
    for p in cloud.points() {
        for v in [p.x, p.y, p.z, p.intensity] {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }
    out
}

/// A KITTI calibration file: every `key: numbers` line (lines whose values are not numbers,
/// like `calib_time`, are skipped).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct KittiCalib {
    entries: BTreeMap<String, Vec<f64>>,
}

impl KittiCalib {
    /// Parses the text of a calibration file.
    pub fn parse(text: &str) -> Result<Self> {
        let mut entries = BTreeMap::new();
        for line in text.lines() {
            let Some((key, values)) = line.split_once(':') else { continue };
            let parsed: std::result::Result<Vec<f64>, _> = values.split_whitespace().map(str::parse::<f64>).collect();
            if let Ok(v) = parsed {
                entries.insert(key.trim().to_string(), v);
            }
        }
        if entries.is_empty() {
            return Err(kerr("calibration", "no `key: numbers` line"));
        }
        Ok(Self { entries })
    }

    /// Reads a calibration file.
    pub fn read(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        Self::parse(&std::fs::read_to_string(path).map_err(|e| IoError::file(path, e))?)
    }

    /// The numbers of a key.
    pub fn get(&self, key: &str) -> Option<&[f64]> {
        self.entries.get(key).map(Vec::as_slice)
    }

    fn numbers<const N: usize>(&self, key: &str) -> Result<[f64; N]> {
        let v = self.get(key).ok_or_else(|| kerr(key, "missing"))?;
        if let Some(bad) = v.iter().find(|x| !x.is_finite()) {
            return Err(kerr(key, format!("has a non-finite value {bad}")));
        }
        v.try_into().map_err(|_| kerr(key, format!("has {} numbers, expected {N}", v.len())))
    }

    /// A row-major 3x3 matrix (e.g. `R0_rect`, `R_rect_00`, `K_02`).
    pub fn matrix3(&self, key: &str) -> Result<Matrix3<f64>> {
        Ok(Matrix3::from_row_slice(&self.numbers::<9>(key)?))
    }

    /// A row-major 3x4 matrix (e.g. `P2`, `P_rect_02`, `Tr_velo_to_cam`).
    pub fn matrix3x4(&self, key: &str) -> Result<Matrix3x4<f64>> {
        Ok(Matrix3x4::from_row_slice(&self.numbers::<12>(key)?))
    }

    /// A 3x4 rigid transform padded to 4x4 (`Tr_velo_to_cam` gives `camera_from_velo`).
    pub fn rigid(&self, key: &str) -> Result<Matrix4<f64>> {
        Ok(pad(&self.matrix3x4(key)?))
    }

    /// The rigid transform of a raw-data file's `R` (row-major 3x3) and `T` (metres) lines, as
    /// 4x4 (`calib_velo_to_cam.txt` gives `camera_from_velo`).
    pub fn rigid_from_r_t(&self) -> Result<Matrix4<f64>> {
        let r = self.matrix3("R")?;
        let t = Vector3::from(self.numbers::<3>("T")?);
        let mut m = Matrix4::identity();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
        m.fixed_view_mut::<3, 1>(0, 3).copy_from(&t);
        Ok(m)
    }
}

fn pad(m: &Matrix3x4<f64>) -> Matrix4<f64> {
    let mut out = Matrix4::identity();
    out.fixed_view_mut::<3, 4>(0, 0).copy_from(m);
    out
}

/// The object-benchmark calibration of one frame, for projecting velodyne points into the left
/// colour camera (`image_2`).
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectCalib {
    /// `P2`: the rectified colour camera's projection, pixels.
    pub p2: Matrix3x4<f64>,
    /// `R0_rect` padded to 4x4: `rect_from_camera`.
    pub rect_from_camera: Matrix4<f64>,
    /// `Tr_velo_to_cam` padded to 4x4: `camera_from_velo`, metres.
    pub camera_from_velo: Matrix4<f64>,
}

impl ObjectCalib {
    /// From a parsed object calibration file (`P2`, `R0_rect`, `Tr_velo_to_cam`).
    pub fn from_calib(c: &KittiCalib) -> Result<Self> {
        let mut rect = Matrix4::identity();
        rect.fixed_view_mut::<3, 3>(0, 0).copy_from(&c.matrix3("R0_rect")?);
        Ok(Self { p2: c.matrix3x4("P2")?, rect_from_camera: rect, camera_from_velo: c.rigid("Tr_velo_to_cam")? })
    }

    /// Reads `calib/NNNNNN.txt`.
    pub fn read(path: impl AsRef<Path>) -> Result<Self> {
        Self::from_calib(&KittiCalib::read(path)?)
    }

    /// `rect_from_velo`: `R0_rect · Tr_velo_to_cam`, the rigid transform from the Velodyne frame
    /// into the rectified camera frame (with [`ObjectCalib::p2`], what
    /// `vltgs_overlay::CameraModel::from_projection` takes).
    pub fn rect_from_velo(&self) -> Matrix4<f64> {
        self.rect_from_camera * self.camera_from_velo
    }

    /// The same projection from a raw-data date folder's files: `P_rect_02` and `R_rect_00` of
    /// `calib_cam_to_cam.txt`, `R`/`T` of `calib_velo_to_cam.txt`.
    pub fn from_raw(cam_to_cam: &KittiCalib, velo_to_cam: &KittiCalib) -> Result<Self> {
        let mut rect = Matrix4::identity();
        rect.fixed_view_mut::<3, 3>(0, 0).copy_from(&cam_to_cam.matrix3("R_rect_00")?);
        Ok(Self {
            p2: cam_to_cam.matrix3x4("P_rect_02")?,
            rect_from_camera: rect,
            camera_from_velo: velo_to_cam.rigid_from_r_t()?,
        })
    }

    /// `K` of the rectified colour camera (`P2`'s left 3x3), pixels.
    pub fn camera2_k(&self) -> Matrix3<f64> {
        self.p2.fixed_view::<3, 3>(0, 0).into_owned()
    }

    /// `camera2_from_velo`: the rectified colour camera's own optical frame (x right, y down,
    /// z forward; `P2 = K · [I | t]`, so its frame sits `t` from the rectified reference camera),
    /// as a 4x4 rigid transform, metres. Projecting with `K` alone in this frame is
    /// [`Self::project`].
    pub fn camera2_from_velo(&self) -> Result<Matrix4<f64>> {
        let k_inv = self.camera2_k().try_inverse().ok_or_else(|| kerr("P2", "singular K"))?;
        let t = k_inv * self.p2.column(3);
        let mut shift = Matrix4::identity();
        shift.fixed_view_mut::<3, 1>(0, 3).copy_from(&t);
        Ok(shift * self.rect_from_camera * self.camera_from_velo)
    }

    /// `image_from_velo`: `P2 · R0_rect · Tr_velo_to_cam`, homogeneous 3x4.
    pub fn image_from_velo(&self) -> Matrix3x4<f64> {
        self.p2 * self.rect_from_camera * self.camera_from_velo
    }

    /// The pixel `(u, v)` of a velodyne point (metres) and its depth in the rectified camera,
    /// metres; `None` behind the camera (depth ≤ 0).
    pub fn project(&self, p: &LidarPoint) -> Option<(f64, f64, f64)> {
        let x = Vector4::new(f64::from(p.x), f64::from(p.y), f64::from(p.z), 1.0);
        let depth = (self.rect_from_camera * self.camera_from_velo * x).z;
        if depth <= 0.0 {
            return None;
        }
        let h = self.p2 * self.rect_from_camera * self.camera_from_velo * x;
        Some((h.x / h.z, h.y / h.z, depth))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bin_round_trip_and_bad_length() {
        let c = PointCloud::new(vec![
            LidarPoint { intensity: 0.25, ..LidarPoint::xyz(1.0, 2.0, 3.0) },
            LidarPoint::xyz(-4.0, 0.5, 0.0),
        ]);
        let bytes = write_velodyne_bin(&c);
        assert_eq!(bytes.len(), 32);
        assert_eq!(parse_velodyne_bin(&bytes).unwrap(), c);
        assert!(parse_velodyne_bin(&bytes[..31]).is_err());
    }

    #[test]
    fn camera2_frame_projects_with_k_alone() {
        let text = "P2: 700 0 600 45 0 700 180 0.2 0 0 1 0.003\nR0_rect: 1 0 0 0 1 0 0 0 1\n\
Tr_velo_to_cam: 0 -1 0 0 0 0 -1 -0.08 1 0 0 -0.27\n";
        let oc = ObjectCalib::from_calib(&KittiCalib::parse(text).unwrap()).unwrap();
        let c2 = oc.camera2_from_velo().unwrap();
        let p = LidarPoint::xyz(12.0, 2.0, -0.5);
        let x = c2 * Vector4::new(12.0, 2.0, -0.5, 1.0);
        let k = oc.camera2_k();
        let h = k * x.fixed_rows::<3>(0);
        let (u, v, _) = oc.project(&p).unwrap();
        assert!((h.x / h.z - u).abs() < 1e-9 && (h.y / h.z - v).abs() < 1e-9);
    }

    #[test]
    fn calib_parsing_and_projection() {
        let text = "P2: 700 0 600 0 0 700 180 0 0 0 1 0\nR0_rect: 1 0 0 0 1 0 0 0 1\n\
Tr_velo_to_cam: 0 -1 0 0 0 0 -1 0 1 0 0 0\ncalib_time: 15-Mar-2012 11:37:16\n";
        let c = KittiCalib::parse(text).unwrap();
        assert!(c.get("calib_time").is_none());
        let oc = ObjectCalib::from_calib(&c).unwrap();
        // 10 m ahead of the LiDAR, 1 m left: camera x = -1 (right is +x), depth 10
        let (u, v, d) = oc.project(&LidarPoint::xyz(10.0, 1.0, 0.0)).unwrap();
        assert!((d - 10.0).abs() < 1e-12 && (u - 530.0).abs() < 1e-9 && (v - 180.0).abs() < 1e-9);
        assert!(oc.project(&LidarPoint::xyz(-10.0, 0.0, 0.0)).is_none());
        assert!(KittiCalib::parse("R: 1 2 3\n").unwrap().matrix3("R").is_err());
        assert!(KittiCalib::parse("nothing here").is_err());
        assert_eq!(oc.rect_from_velo(), oc.camera_from_velo);
    }

    #[test]
    fn calib_errors_name_the_matrix() {
        let full = "P2: 700 0 600 0 0 700 180 0 0 0 1 0\nR0_rect: 1 0 0 0 1 0 0 0 1\n\
Tr_velo_to_cam: 0 -1 0 0 0 0 -1 0 1 0 0 0\n";
        let error = |text: &str| ObjectCalib::from_calib(&KittiCalib::parse(text).unwrap()).unwrap_err().to_string();
        // a missing matrix, a short one, a non-number (the line is skipped: missing) and a
        // non-finite value each name their key
        let no_tr: String = full.lines().take(2).map(|l| format!("{l}\n")).collect();
        assert!(error(&no_tr).contains("Tr_velo_to_cam"), "{}", error(&no_tr));
        let e = error(&full.replace("P2: 700 0 600 0", "P2: 700 0 600"));
        assert!(e.contains("P2") && e.contains("11 numbers"), "{e}");
        let e = error(&full.replace("R0_rect: 1 0", "R0_rect: x 0"));
        assert!(e.contains("R0_rect") && e.contains("missing"), "{e}");
        let e = error(&full.replace("R0_rect: 1 0", "R0_rect: inf 0"));
        assert!(e.contains("R0_rect") && e.contains("non-finite"), "{e}");
    }
}
