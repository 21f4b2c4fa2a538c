//! One training frame and its byte encoding (the dataset files `vltgs dataset` writes).

use vltgs_core::{ClassTable, GridMap, Path2, Point2, Pose2, Twist2};

use crate::{CvaeError, RangeImage};

/// Magic at the start of a dataset shard.
pub const SHARD_MAGIC: &[u8; 8] = b"VLTGSDS1";

/// Where a sample came from (for tracing a bad sample back to its scene).
#[derive(Debug, Clone, PartialEq)]
pub struct SampleSource {
    /// Scenario name (e.g. `"campus"`).
    pub scenario: String,
    /// Scene seed.
    pub seed: u64,
    /// The robot's pose in the scene, `world_from_robot`.
    pub world_from_robot: Pose2,
}

/// One training frame: what the network sees and what it is scored against.
#[derive(Debug, Clone)]
pub struct TrainingSample {
    /// `scans x 16 x columns` range image, metres (stored with 1 cm resolution).
    pub image: RangeImage,
    /// The last velocity samples, oldest first.
    pub velocities: Vec<Twist2>,
    /// The **geometric** traversability label around the robot, robot frame, axis-aligned
    /// ([`ClassTable::geometric`]): what LiDAR geometry can tell, as in MTG.
    pub map: GridMap,
    /// Ground-truth paths (to reachable targets 8-12 m away on `map`, see [`super::dataset`]),
    /// robot frame, origin excluded, each resampled to the network's waypoint count.
    pub paths: Vec<Path2>,
    /// Provenance.
    pub source: SampleSource,
}

struct Writer(Vec<u8>);

impl Writer {
    fn u16(&mut self, v: u16) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn u32(&mut self, v: u32) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn f32(&mut self, v: f32) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
}

struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], CvaeError> {
        if self.bytes.len() - self.at < n {
            return Err(CvaeError::Dataset(format!(
                "record truncated while reading {what} at byte {} ({} bytes left, {n} needed)",
                self.at,
                self.bytes.len() - self.at
            )));
        }
        let out = &self.bytes[self.at..self.at + n];
        self.at += n;
        Ok(out)
    }
    fn u16(&mut self, what: &str) -> Result<u16, CvaeError> {
        Ok(u16::from_le_bytes(self.take(2, what)?.try_into().unwrap_or_default()))
    }
    fn u32(&mut self, what: &str) -> Result<u32, CvaeError> {
        Ok(u32::from_le_bytes(self.take(4, what)?.try_into().unwrap_or_default()))
    }
    fn u64(&mut self, what: &str) -> Result<u64, CvaeError> {
        Ok(u64::from_le_bytes(self.take(8, what)?.try_into().unwrap_or_default()))
    }
    fn f32(&mut self, what: &str) -> Result<f32, CvaeError> {
        Ok(f32::from_le_bytes(self.take(4, what)?.try_into().unwrap_or_default()))
    }
    fn f64(&mut self, what: &str) -> Result<f64, CvaeError> {
        Ok(f64::from_le_bytes(self.take(8, what)?.try_into().unwrap_or_default()))
    }
}

impl TrainingSample {
    /// Encodes the sample: little-endian, ranges as `u16` centimetres (1 cm steps, ≤ 655 m),
    /// velocities and waypoints as `f32`, map cells as class ids.
    pub fn to_bytes(&self) -> Result<Vec<u8>, CvaeError> {
        let img = &self.image;
        let map = &self.map;
        if map.frame_from_grid().theta != 0.0 {
            return Err(CvaeError::Dataset("the label map must be axis-aligned (theta = 0)".into()));
        }
        let small = |what: &str, v: usize| {
            u16::try_from(v).map_err(|_| CvaeError::Dataset(format!("{what} = {v} does not fit the format")))
        };
        let mut w = Writer(Vec::with_capacity(img.data().len() * 2 + map.cells().len() + 4096));
        w.u16(small("scenario name length", self.source.scenario.len())?);
        w.0.extend_from_slice(self.source.scenario.as_bytes());
        w.u64(self.source.seed);
        let p = self.source.world_from_robot;
        for v in [p.x, p.y, p.theta] {
            w.f64(v);
        }
        for (what, v) in [("channels", img.channels()), ("rows", img.rows()), ("columns", img.columns())] {
            w.u16(small(what, v)?);
        }
        for r in img.data() {
            w.u16((r * 100.0).round().clamp(0.0, 65535.0) as u16);
        }
        w.u16(small("velocity count", self.velocities.len())?);
        for t in &self.velocities {
            w.f32(t.v as f32);
            w.f32(t.omega as f32);
        }
        let o = map.frame_from_grid();
        w.f64(map.resolution());
        w.f64(o.x);
        w.f64(o.y);
        w.u32(map.width() as u32);
        w.u32(map.height() as u32);
        w.0.extend_from_slice(map.cells());
        w.u16(small("path count", self.paths.len())?);
        for path in &self.paths {
            w.u16(small("waypoint count", path.len())?);
            for q in path.points() {
                w.f32(q.x as f32);
                w.f32(q.y as f32);
            }
        }
        Ok(w.0)
    }

    /// Decodes [`TrainingSample::to_bytes`]; a truncated or inconsistent record is an error.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, CvaeError> {
        let mut r = Reader { bytes, at: 0 };
        let n = usize::from(r.u16("scenario name length")?);
        let scenario = String::from_utf8(r.take(n, "scenario name")?.to_vec())
            .map_err(|_| CvaeError::Dataset("scenario name is not UTF-8".into()))?;
        let seed = r.u64("seed")?;
        let world_from_robot = Pose2::new(r.f64("pose x")?, r.f64("pose y")?, r.f64("pose theta")?);
        let (c, rows, cols) =
            (usize::from(r.u16("channels")?), usize::from(r.u16("rows")?), usize::from(r.u16("columns")?));
        let raw = r.take(c * rows * cols * 2, "range image")?;
        let data: Vec<f32> = raw.chunks_exact(2).map(|b| f32::from(u16::from_le_bytes([b[0], b[1]])) / 100.0).collect();
        let image = RangeImage::new(c, rows, cols, data)?;
        let nv = usize::from(r.u16("velocity count")?);
        let mut velocities = Vec::with_capacity(nv);
        for _ in 0..nv {
            let t = Twist2::new(f64::from(r.f32("velocity")?), f64::from(r.f32("yaw rate")?));
            if !t.is_finite() {
                return Err(CvaeError::Dataset("a velocity sample is not finite".into()));
            }
            velocities.push(t);
        }
        let (res, ox, oy) = (r.f64("map resolution")?, r.f64("map origin x")?, r.f64("map origin y")?);
        let (mw, mh) = (r.u32("map width")? as usize, r.u32("map height")? as usize);
        if mw.saturating_mul(mh) > 16_000_000 {
            return Err(CvaeError::Dataset(format!("map of {mw} x {mh} cells is implausible")));
        }
        let cells = r.take(mw * mh, "map cells")?.to_vec();
        let map = GridMap::from_cells(res, Pose2::new(ox, oy, 0.0), mw, mh, cells, ClassTable::geometric())
            .map_err(|e| CvaeError::Dataset(format!("label map: {e}")))?;
        let np = usize::from(r.u16("path count")?);
        let mut paths = Vec::with_capacity(np);
        for _ in 0..np {
            let k = usize::from(r.u16("waypoint count")?);
            let mut pts = Vec::with_capacity(k);
            for _ in 0..k {
                pts.push(Point2::new(f64::from(r.f32("waypoint x")?), f64::from(r.f32("waypoint y")?)));
            }
            paths.push(Path2::new(pts).map_err(|e| CvaeError::Dataset(format!("ground-truth path: {e}")))?);
        }
        if r.at != bytes.len() {
            return Err(CvaeError::Dataset(format!("{} trailing bytes after the record", bytes.len() - r.at)));
        }
        Ok(Self { image, velocities, map, paths, source: SampleSource { scenario, seed, world_from_robot } })
    }
}

/// Encodes samples into one shard: the magic, then per sample a `u32` length and the record.
pub fn encode_shard(samples: &[TrainingSample]) -> Result<Vec<u8>, CvaeError> {
    let mut out = SHARD_MAGIC.to_vec();
    for s in samples {
        let rec = s.to_bytes()?;
        out.extend_from_slice(&(rec.len() as u32).to_le_bytes());
        out.extend_from_slice(&rec);
    }
    Ok(out)
}

/// Decodes a shard written by [`encode_shard`].
pub fn decode_shard(bytes: &[u8]) -> Result<Vec<TrainingSample>, CvaeError> {
    if bytes.len() < SHARD_MAGIC.len() || &bytes[..SHARD_MAGIC.len()] != SHARD_MAGIC {
        return Err(CvaeError::Dataset("not a vltgs dataset shard (bad magic)".into()));
    }
    let mut at = SHARD_MAGIC.len();
    let mut out = Vec::new();
    while at < bytes.len() {
        if bytes.len() - at < 4 {
            return Err(CvaeError::Dataset(format!("shard truncated at byte {at}")));
        }
        let n = u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap_or_default()) as usize;
        at += 4;
        if bytes.len() - at < n {
            return Err(CvaeError::Dataset(format!("record {} truncated at byte {at}", out.len())));
        }
        out.push(
            TrainingSample::from_bytes(&bytes[at..at + n])
                .map_err(|e| CvaeError::Dataset(format!("record {}: {e}", out.len())))?,
        );
        at += n;
    }
    Ok(out)
}

/// Every sample of a dataset directory (`vltgs dataset`'s `shard-*.bin` files), in shard order;
/// the shards are decoded in parallel.
///
/// # Errors
/// [`CvaeError::TrainingFile`] naming the directory when it cannot be listed or holds no shard,
/// or the shard that cannot be read or decoded.
pub fn read_dataset_dir(dir: impl AsRef<std::path::Path>) -> Result<Vec<TrainingSample>, CvaeError> {
    use rayon::prelude::*;
    let dir = dir.as_ref();
    let error = |path: &std::path::Path, reason: String| CvaeError::TrainingFile { path: path.to_path_buf(), reason };
    let mut files: Vec<std::path::PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| error(dir, format!("cannot read the dataset directory: {e}")))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "bin"))
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(error(dir, "holds no dataset shards (shard-*.bin); run `vltgs dataset` first".into()));
    }
    let shards: Vec<Result<Vec<TrainingSample>, CvaeError>> = files
        .par_iter()
        .map(|f| {
            let bytes = std::fs::read(f).map_err(|e| error(f, format!("cannot read: {e}")))?;
            decode_shard(&bytes).map_err(|e| error(f, format!("cannot decode: {e}")))
        })
        .collect();
    let mut out = Vec::new();
    for s in shards {
        out.extend(s?);
    }
    Ok(out)
}
