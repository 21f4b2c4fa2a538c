//! Writing PCD v0.7 files.

use std::fmt::Write as _;

use vltgs_core::PointCloud;

/// The payload encoding to write.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PcdWriteFormat {
    /// Text (exact: floats are printed in their shortest round-trip form).
    Ascii,
    /// Packed little-endian.
    Binary,
}

/// A PCD v0.7 file of a cloud: `x y z intensity` (float32), `ring` (uint16) when every point
/// has one, `time` (float32 seconds) when any point has a non-zero time.
pub fn write_pcd(cloud: &PointCloud, format: PcdWriteFormat) -> Vec<u8> {
    let rings = cloud.has_rings();
    let times = cloud.points().iter().any(|p| p.time != 0.0);
    let mut names = vec!["x", "y", "z", "intensity"];
    let mut sizes = vec!["4"; 4];
    let mut types = vec!["F"; 4];
    if rings {
        names.push("ring");
        sizes.push("2");
        types.push("U");
    }
    if times {
        names.push("time");
        sizes.push("4");
        types.push("F");
    }
    let mut h = String::from("# .PCD v0.7 - Point Cloud Data file format (vltgs-io)\nVERSION 0.7\n");
    let _ = writeln!(h, "FIELDS {}", names.join(" "));
    let _ = writeln!(h, "SIZE {}", sizes.join(" "));
    let _ = writeln!(h, "TYPE {}", types.join(" "));
    let _ = writeln!(h, "COUNT {}", vec!["1"; names.len()].join(" "));
    let _ = writeln!(h, "WIDTH {}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {}", cloud.len(), cloud.len());
    let mut out;
    match format {
        PcdWriteFormat::Ascii => {
            h.push_str("DATA ascii\n");
            for p in cloud.points() {
                let _ = write!(h, "{} {} {} {}", p.x, p.y, p.z, p.intensity);
                if rings {
                    let _ = write!(h, " {}", p.ring.unwrap_or(0));
                }
                if times {
                    let _ = write!(h, " {}", p.time);
                }
                h.push('\n');
            }
            out = h.into_bytes();
        }
        PcdWriteFormat::Binary => {
            h.push_str("DATA binary\n");
            out = h.into_bytes();
            for p in cloud.points() {
                for v in [p.x, p.y, p.z, p.intensity] {
                    out.extend_from_slice(&v.to_le_bytes());
                }
                if rings {
                    out.extend_from_slice(&p.ring.unwrap_or(0).to_le_bytes());
                }
                if times {
                    out.extend_from_slice(&p.time.to_le_bytes());
                }
            }
        }
    }
    out
}
