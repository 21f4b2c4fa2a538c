//! PCD (Point Cloud Library) files, v0.7: `ascii`, `binary` and `binary_compressed` data.
//!
//! Reading never trusts the header's sizes: the payload must hold `POINTS` points before
//! anything is allocated for them, and bytes after the payload (padding some writers leave)
//! are ignored.

use std::path::Path;

use vltgs_core::{LidarPoint, PointCloud};

use crate::{IoError, Result};

mod lzf;
mod write;

use lzf::lzf_decompress;
pub use write::{PcdWriteFormat, write_pcd};

/// How a field's bytes are read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PcdType {
    /// Signed integer (`I`).
    Int,
    /// Unsigned integer (`U`).
    Uint,
    /// IEEE float (`F`).
    Float,
}

/// One field of a PCD file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PcdField {
    /// Name (`x`, `intensity`, ...).
    pub name: String,
    /// Bytes per element: 1, 2, 4 or 8 (floats 4 or 8).
    pub size: u8,
    /// Element type.
    pub kind: PcdType,
    /// Elements per point.
    pub count: u32,
}

/// The payload encoding.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PcdData {
    /// One text line per point.
    Ascii,
    /// Packed little-endian points.
    Binary,
    /// LZF-compressed, field by field.
    BinaryCompressed,
}

/// A parsed PCD file: its layout and every value as `f64` (point-major: the values of a point
/// are contiguous, in field order; 64-bit integers beyond 2⁵³ lose precision).
#[derive(Debug, Clone, PartialEq)]
pub struct Pcd {
    /// The fields, in file order.
    pub fields: Vec<PcdField>,
    /// Points per row.
    pub width: u32,
    /// Rows (1 for an unorganised cloud).
    pub height: u32,
    /// Sensor pose `tx ty tz qw qx qy qz`.
    pub viewpoint: [f64; 7],
    /// How the payload was stored.
    pub data: PcdData,
    values: Vec<f64>,
}

fn perr(line: usize, reason: impl Into<String>) -> IoError {
    IoError::Pcd { line, reason: reason.into() }
}

impl Pcd {
    /// Reads a PCD file.
    pub fn read(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let bytes = std::fs::read(path).map_err(|e| IoError::file(path, e))?;
        Self::parse(&bytes)
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.values.len().checked_div(self.stride()).unwrap_or(0)
    }

    /// True when there is no point.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn stride(&self) -> usize {
        self.fields.iter().map(|f| f.count as usize).sum()
    }

    /// The values of the first element of field `name`, one per point.
    pub fn field(&self, name: &str) -> Option<Vec<f64>> {
        let mut col = 0;
        for f in &self.fields {
            if f.name == name {
                let stride = self.stride();
                return Some(self.values.chunks_exact(stride).map(|p| p[col]).collect());
            }
            col += f.count as usize;
        }
        None
    }

    fn field_index(&self, names: &[&str]) -> Option<(usize, &PcdField)> {
        let mut col = 0;
        for f in &self.fields {
            if names.contains(&f.name.as_str()) {
                return Some((col, f));
            }
            col += f.count as usize;
        }
        None
    }

    /// The cloud: `x y z` required; `intensity`, `ring` (or `channel`), `time` (or `t`,
    /// `time_stamp`, `timestamp`: floats in seconds, integers in nanoseconds) when present.
    /// NaN points are dropped and counted.
    pub fn to_point_cloud(&self) -> Result<PointCloud> {
        let need = |n: &str| self.field_index(&[n]).map(|(c, _)| c).ok_or_else(|| perr(0, format!("no `{n}` field")));
        let (x, y, z) = (need("x")?, need("y")?, need("z")?);
        let intensity = self.field_index(&["intensity"]).map(|(c, _)| c);
        let ring = self.field_index(&["ring", "channel"]).map(|(c, _)| c);
        let time = self
            .field_index(&["time", "t", "time_stamp", "timestamp"])
            .map(|(c, f)| (c, if f.kind == PcdType::Float { 1.0 } else { 1e-9 }));
        let stride = self.stride();
        let mut points = Vec::with_capacity(self.len());
        for p in self.values.chunks_exact(stride) {
            let ring = match ring {
                Some(c) if (0.0..=65535.0).contains(&p[c]) => Some(p[c] as u16),
                Some(c) => return Err(perr(0, format!("ring {} out of 0..=65535", p[c]))),
                None => None,
            };
            points.push(LidarPoint {
                x: p[x] as f32,
                y: p[y] as f32,
                z: p[z] as f32,
                intensity: intensity.map_or(0.0, |c| p[c] as f32),
                ring,
                time: time.map_or(0.0, |(c, scale)| (p[c] * scale) as f32),
            });
        }
        Ok(PointCloud::new(points))
    }

    /// Parses the bytes of a PCD file.
    pub fn parse(bytes: &[u8]) -> Result<Self> {
        let mut pos = 0;
        let mut line_no = 0;
        let mut fields: Vec<String> = Vec::new();
        let (mut sizes, mut types, mut counts) = (Vec::new(), Vec::new(), None::<Vec<u32>>);
        let (mut width, mut height, mut points) = (None::<u32>, None::<u32>, None::<u64>);
        let mut viewpoint = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0];
        let data = loop {
            if pos >= bytes.len() {
                return Err(perr(line_no, "header ends without a DATA line"));
            }
            let end = bytes[pos..].iter().position(|&b| b == b'\n').map_or(bytes.len(), |i| pos + i);
            let line = std::str::from_utf8(&bytes[pos..end]).map_err(|_| perr(line_no + 1, "header is not text"))?;
            pos = (end + 1).min(bytes.len());
            line_no += 1;
            let line = line.split('#').next().unwrap_or("").trim();
            let mut words = line.split_whitespace();
            let Some(key) = words.next() else { continue };
            let rest: Vec<&str> = words.collect();
            let nums = |what: &str| -> Result<Vec<u32>> {
                rest.iter()
                    .map(|w| w.parse::<u32>().map_err(|_| perr(line_no, format!("{what}: bad number {w:?}"))))
                    .collect()
            };
            let one = |what: &str| -> Result<u64> {
                match rest.as_slice() {
                    [w] => w.parse::<u64>().map_err(|_| perr(line_no, format!("{what}: bad number {w:?}"))),
                    _ => Err(perr(line_no, format!("{what} takes one number"))),
                }
            };
            match key.to_ascii_uppercase().as_str() {
                "VERSION" => {}
                "FIELDS" | "COLUMNS" => fields = rest.iter().map(|s| s.to_string()).collect(),
                "SIZE" => sizes = nums("SIZE")?,
                "TYPE" => types = rest.iter().map(|s| s.to_ascii_uppercase()).collect(),
                "COUNT" => counts = Some(nums("COUNT")?),
                "WIDTH" => width = Some(u32::try_from(one("WIDTH")?).map_err(|_| perr(line_no, "WIDTH too large"))?),
                "HEIGHT" => {
                    height = Some(u32::try_from(one("HEIGHT")?).map_err(|_| perr(line_no, "HEIGHT too large"))?)
                }
                "POINTS" => points = Some(one("POINTS")?),
                "VIEWPOINT" => {
                    let v: Vec<f64> = rest.iter().filter_map(|w| w.parse().ok()).collect();
                    viewpoint = v.try_into().map_err(|_| perr(line_no, "VIEWPOINT takes 7 numbers"))?;
                }
                "DATA" => {
                    break match rest.first().map(|s| s.to_ascii_lowercase()).as_deref() {
                        Some("ascii") => PcdData::Ascii,
                        Some("binary") => PcdData::Binary,
                        Some("binary_compressed") => PcdData::BinaryCompressed,
                        other => return Err(perr(line_no, format!("unknown DATA {other:?}"))),
                    };
                }
                other => return Err(perr(line_no, format!("unknown header key {other:?}"))),
            }
        };
        if fields.is_empty() {
            return Err(perr(line_no, "no FIELDS"));
        }
        let counts = counts.unwrap_or_else(|| vec![1; fields.len()]);
        if sizes.len() != fields.len() || types.len() != fields.len() || counts.len() != fields.len() {
            return Err(perr(
                line_no,
                format!(
                    "{} FIELDS but {} SIZE, {} TYPE, {} COUNT",
                    fields.len(),
                    sizes.len(),
                    types.len(),
                    counts.len()
                ),
            ));
        }
        let mut layout = Vec::with_capacity(fields.len());
        for (((name, &size), ty), &count) in fields.iter().zip(&sizes).zip(&types).zip(&counts) {
            let kind = match ty.as_str() {
                "I" => PcdType::Int,
                "U" => PcdType::Uint,
                "F" => PcdType::Float,
                t => return Err(perr(line_no, format!("field {name}: unknown TYPE {t}"))),
            };
            let ok = match kind {
                PcdType::Float => matches!(size, 4 | 8),
                _ => matches!(size, 1 | 2 | 4 | 8),
            };
            if !ok || count == 0 {
                return Err(perr(line_no, format!("field {name}: TYPE {ty} SIZE {size} COUNT {count} is not valid")));
            }
            layout.push(PcdField { name: name.clone(), size: size as u8, kind, count });
        }
        let width = width.ok_or_else(|| perr(line_no, "no WIDTH"))?;
        let height = height.unwrap_or(1);
        let n = points.unwrap_or(u64::from(width) * u64::from(height));
        if n != u64::from(width) * u64::from(height) {
            return Err(perr(line_no, format!("POINTS {n} != WIDTH {width} x HEIGHT {height}")));
        }
        let mut pcd = Self { fields: layout, width, height, viewpoint, data, values: Vec::new() };
        let payload = &bytes[pos..];
        pcd.values = match data {
            PcdData::Ascii => pcd.parse_ascii(payload, n, line_no)?,
            PcdData::Binary => pcd.parse_packed(payload, n)?,
            PcdData::BinaryCompressed => pcd.parse_compressed(payload, n)?,
        };
        Ok(pcd)
    }

    fn point_size(&self) -> u64 {
        self.fields.iter().map(|f| u64::from(f.size) * u64::from(f.count)).sum()
    }

    fn parse_ascii(&self, payload: &[u8], n: u64, header_lines: usize) -> Result<Vec<f64>> {
        let text = std::str::from_utf8(payload).map_err(|_| perr(0, "ascii data is not text"))?;
        let stride = self.stride();
        // each value takes at least two bytes of text: never reserve more than that
        let mut values = Vec::with_capacity((n as usize).saturating_mul(stride).min(payload.len() / 2));
        let mut got = 0u64;
        for (i, line) in text.lines().enumerate() {
            if got == n {
                break;
            }
            let line = line.trim();
            if line.is_empty() {
                continue;
            }
            let before = values.len();
            for w in line.split_whitespace() {
                let v: f64 = w.parse().map_err(|_| perr(header_lines + i + 1, format!("bad value {w:?}")))?;
                values.push(v);
            }
            if values.len() - before != stride {
                return Err(perr(header_lines + i + 1, format!("{} values, expected {stride}", values.len() - before)));
            }
            got += 1;
        }
        if got != n {
            return Err(perr(0, format!("{got} points of ascii data, header says {n}")));
        }
        Ok(values)
    }

    fn check_len(&self, have: usize, n: u64) -> Result<usize> {
        let need = n.checked_mul(self.point_size()).filter(|&b| b <= have as u64).ok_or_else(|| {
            perr(0, format!("{have} data bytes, {n} points of {} bytes need more", self.point_size()))
        })?;
        Ok(need as usize)
    }

    fn parse_packed(&self, payload: &[u8], n: u64) -> Result<Vec<f64>> {
        let need = self.check_len(payload.len(), n)?;
        let mut values = Vec::with_capacity(n as usize * self.stride());
        let mut at = 0;
        for _ in 0..n {
            for f in &self.fields {
                for _ in 0..f.count {
                    values.push(read_value(&payload[at..], f));
                    at += f.size as usize;
                }
            }
        }
        debug_assert_eq!(at, need);
        Ok(values)
    }

    fn parse_compressed(&self, payload: &[u8], n: u64) -> Result<Vec<f64>> {
        let word = |i: usize| -> Result<usize> {
            let b = payload.get(i..i + 4).ok_or_else(|| perr(0, "binary_compressed data shorter than its sizes"))?;
            Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize)
        };
        let (compressed, uncompressed) = (word(0)?, word(4)?);
        let expect = n.saturating_mul(self.point_size());
        if uncompressed as u64 != expect {
            return Err(perr(0, format!("uncompressed size {uncompressed}, {n} points need {expect}")));
        }
        let src = payload
            .get(8..8 + compressed)
            .ok_or_else(|| perr(0, format!("{compressed} compressed bytes announced, fewer present")))?;
        let raw = lzf_decompress(src, uncompressed)?;
        // field-major: all points' first field, then the second, ...
        let stride = self.stride();
        let mut values = vec![0.0; n as usize * stride];
        let mut at = 0;
        let mut col = 0;
        for f in &self.fields {
            for i in 0..n as usize {
                for k in 0..f.count as usize {
                    values[i * stride + col + k] = read_value(&raw[at..], f);
                    at += f.size as usize;
                }
            }
            col += f.count as usize;
        }
        Ok(values)
    }
}

fn read_value(b: &[u8], f: &PcdField) -> f64 {
    macro_rules! le {
        ($t:ty, $n:literal) => {{
            let mut a = [0u8; $n];
            a.copy_from_slice(&b[..$n]);
            <$t>::from_le_bytes(a) as f64
        }};
    }
    match (f.kind, f.size) {
        (PcdType::Float, 4) => le!(f32, 4),
        (PcdType::Float, _) => le!(f64, 8),
        (PcdType::Int, 1) => f64::from(b[0] as i8),
        (PcdType::Int, 2) => le!(i16, 2),
        (PcdType::Int, 4) => le!(i32, 4),
        (PcdType::Int, _) => le!(i64, 8),
        (PcdType::Uint, 1) => f64::from(b[0]),
        (PcdType::Uint, 2) => le!(u16, 2),
        (PcdType::Uint, 4) => le!(u32, 4),
        (PcdType::Uint, _) => le!(u64, 8),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cloud() -> PointCloud {
        PointCloud::new(vec![
            LidarPoint { x: 1.5, y: -0.1, z: 1e-7, intensity: 3.0, ring: Some(0), time: 0.0 },
            LidarPoint { x: -12.25, y: 3.3333333, z: 0.7, intensity: 255.0, ring: Some(15), time: 0.099 },
        ])
    }

    #[test]
    fn ascii_and_binary_round_trip() {
        for f in [PcdWriteFormat::Ascii, PcdWriteFormat::Binary] {
            let bytes = write_pcd(&cloud(), f);
            let pcd = Pcd::parse(&bytes).unwrap();
            assert_eq!(pcd.to_point_cloud().unwrap(), cloud(), "{f:?}");
        }
    }

    #[test]
    fn trailing_padding_is_ignored_but_truncation_is_an_error() {
        let mut bytes = write_pcd(&cloud(), PcdWriteFormat::Binary);
        bytes.extend_from_slice(&[0u8; 13]);
        assert_eq!(Pcd::parse(&bytes).unwrap().len(), 2);
        bytes.truncate(bytes.len() - 13 - 1);
        assert!(matches!(Pcd::parse(&bytes), Err(IoError::Pcd { .. })));
    }

    #[test]
    fn hostile_point_count_is_rejected_without_allocating() {
        let h = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 4000000000\nHEIGHT 4000000000\nDATA binary\n";
        let err = Pcd::parse(h.as_bytes()).unwrap_err();
        assert!(err.to_string().contains("need more"), "{err}");
        let h = "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 4000000000\nDATA ascii\n1 2 3\n";
        assert!(Pcd::parse(h.as_bytes()).is_err());
    }

    #[test]
    fn organised_ascii_with_nan_and_counts() {
        let text = "VERSION .7\nFIELDS x y z rgb normal\nSIZE 4 4 4 4 4\nTYPE F F F U F\nCOUNT 1 1 1 1 3\n\
WIDTH 2\nHEIGHT 2\nPOINTS 4\nDATA ascii\n0 0 0 1 0 0 1\nnan nan nan 2 0 0 1\n1 2 3 3 0 1 0\n4 5 6 4 1 0 0\n";
        let pcd = Pcd::parse(text.as_bytes()).unwrap();
        assert_eq!((pcd.len(), pcd.width, pcd.height), (4, 2, 2));
        assert_eq!(pcd.field("rgb").unwrap(), vec![1.0, 2.0, 3.0, 4.0]);
        let c = pcd.to_point_cloud().unwrap();
        assert_eq!((c.len(), c.dropped_non_finite()), (3, 1));
    }

    /// A compressed file made by hand: liblzf's format with one literal run and one back
    /// reference, field-major.
    #[test]
    fn binary_compressed() {
        // two points, fields x (F4) and i (U1): raw = x0 x1 (8 bytes) then i0 i1
        let mut raw = Vec::new();
        raw.extend_from_slice(&1.0f32.to_le_bytes());
        raw.extend_from_slice(&1.0f32.to_le_bytes());
        raw.extend_from_slice(&[7, 9]);
        // literal of the first 4 bytes, back reference (offset 4, length 4), literal [7, 9]
        let mut lzf = vec![3];
        lzf.extend_from_slice(&raw[..4]);
        lzf.extend_from_slice(&[(2 << 5), 3]); // len 2+2 = 4, back = 3 + 1 = 4
        lzf.extend_from_slice(&[1, 7, 9]);
        assert_eq!(lzf_decompress(&lzf, raw.len()).unwrap(), raw);
        let mut file = b"FIELDS x i\nSIZE 4 1\nTYPE F U\nWIDTH 2\nDATA binary_compressed\n".to_vec();
        file.extend_from_slice(&(lzf.len() as u32).to_le_bytes());
        file.extend_from_slice(&(raw.len() as u32).to_le_bytes());
        file.extend_from_slice(&lzf);
        let pcd = Pcd::parse(&file).unwrap();
        assert_eq!(pcd.field("x").unwrap(), vec![1.0, 1.0]);
        assert_eq!(pcd.field("i").unwrap(), vec![7.0, 9.0]);
        assert!(lzf_decompress(&[0xe0, 5, 0], 10).is_err()); // reference before the start
    }
}
