//! LiDAR range images: the network's view of a scan.
//!
//! Clouds of other LiDARs than a VLP-16 are resampled by elevation: see [`RowSource`].

use std::f64::consts::PI;

use vltgs_core::{LidarPoint, PointCloud};

use crate::CvaeError;

/// Which image row a point goes to.
///
/// The network was trained on a Velodyne VLP-16 mounted level: 16 rings at -15° ... +15° in 2°
/// steps, one image row each. A VLP-16 cloud ([`RowSource::Ring`], the default) goes row = ring
/// number, exactly as the shipped weights saw it. A cloud from another sensor
/// ([`RowSource::Elevation`]) is *resampled* by elevation: its ring numbers are ignored (ring 40
/// of an HDL-64E is no row of this image), each point's elevation and azimuth are taken in the
/// LiDAR frame after undoing the mount's rotation ([`RangeImageConfig::mount_rpy`]), the point
/// goes to the row whose beam elevation is nearest, and it is dropped when that beam is farther
/// than [`RangeImageConfig::elevation_window`] from it (default: half the 2° spacing, so the
/// windows meet and only points beyond -16° ... +16° are dropped; a narrower window leaves gaps
/// between the rows whose points are dropped). Columns come from azimuth as for a VLP-16.
///
/// This is an approximation, not a VLP-16 scan:
/// - a denser LiDAR's beams near a VLP-16 elevation all fill that row, and the nearest return
///   in a cell wins (on flat ground the lowest beam of the window, so ground looks a little
///   nearer than a VLP-16 would see it, up to the window's width in elevation);
/// - rows no beam of the sensor reaches stay empty (no return), like open sky; a window
///   narrower than 1° leaves the elevations between rows unused;
/// - elevations beyond the outer rows' windows are discarded;
/// - the mount height is not corrected: KITTI's HDL-64E at 1.73 m sees the ground at other
///   ranges, row by row, than a VLP-16 at 0.7-1.0 m on a Husky does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RowSource {
    /// The point's ring number (a VLP-16: its 16 rings are the 16 rows). Points without a ring
    /// go by elevation, the nearest of `rows` beams evenly spread over
    /// `[min_elevation, max_elevation]`; the mount rotation is not undone for the row.
    #[default]
    Ring,
    /// Elevation only, for any other LiDAR: ring numbers are ignored, the elevation is taken
    /// after undoing the mount rotation, and points farther than
    /// [`RangeImageConfig::elevation_window`] from the nearest row's beam are dropped.
    Elevation,
}

/// How a scan is projected into a range image. The defaults are the authors' VLP-16 setting:
/// 16 rows (one per ring), 1824 columns over the front 200°, ranges beyond 100 m dropped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RangeImageConfig {
    /// Image rows; row `r` holds ring `r` (ring 0 = the lowest beam on Velodyne drivers).
    pub rows: usize,
    /// Image columns over the horizontal field of view.
    pub columns: usize,
    /// Horizontal field of view centred on the x axis (forward), radians.
    pub horizontal_fov: f64,
    /// Returns farther than this are dropped (their cell stays 0), metres.
    pub max_range: f64,
    /// Returns nearer than this are dropped, metres (0: only range 0, no return, is dropped).
    pub min_range: f64,
    /// Lowest beam elevation, radians: row 0's beam for points placed by elevation.
    pub min_elevation: f64,
    /// Highest beam elevation, radians: the last row's beam for points placed by elevation.
    pub max_elevation: f64,
    /// How rows are chosen: ring number (VLP-16) or elevation (another LiDAR).
    pub rows_from: RowSource,
    /// [`RowSource::Elevation`]: a point farther than this from its nearest row's beam
    /// elevation is dropped, radians (default: half the beam spacing, 1°).
    pub elevation_window: f64,
    /// Roll, pitch and yaw of the LiDAR on the robot (the rotation of `robot_from_lidar`,
    /// fixed axes x, y, z as in ROS), radians. Undone before a point's azimuth (column) and,
    /// with [`RowSource::Elevation`], its elevation are taken, so that column 912 looks along
    /// the robot's x axis and rows stay level on a tilted mount. All zero (the default): the
    /// point is used as the sensor gave it.
    pub mount_rpy: [f64; 3],
}

impl Default for RangeImageConfig {
    fn default() -> Self {
        Self::vlp16()
    }
}

impl RangeImageConfig {
    /// The released MTG setting for a Velodyne VLP-16: 16 x 1824 over 200°, 100 m, beams at
    /// -15° ... +15°, rows from the ring numbers, mounted level and facing forward.
    pub fn vlp16() -> Self {
        Self {
            rows: 16,
            columns: 1824,
            horizontal_fov: 200.0_f64.to_radians(),
            max_range: 100.0,
            min_range: 0.0,
            min_elevation: (-15.0_f64).to_radians(),
            max_elevation: 15.0_f64.to_radians(),
            rows_from: RowSource::Ring,
            elevation_window: 1.0_f64.to_radians(),
            mount_rpy: [0.0; 3],
        }
    }

    /// The elevation of row `row`'s beam, radians (rows evenly spread over
    /// `[min_elevation, max_elevation]`).
    pub fn row_elevation(&self, row: usize) -> f64 {
        if self.rows < 2 {
            return 0.5 * (self.min_elevation + self.max_elevation);
        }
        self.min_elevation + (self.max_elevation - self.min_elevation) * row as f64 / (self.rows - 1) as f64
    }

    /// The row a beam at `elevation` (radians, level LiDAR frame) fills under
    /// [`RowSource::Elevation`], or `None` when it is outside every row's window.
    pub fn row_of_elevation(&self, elevation: f64) -> Option<usize> {
        let row = self.nearest_row(elevation);
        ((elevation - self.row_elevation(row)).abs() <= self.elevation_window).then_some(row)
    }

    fn nearest_row(&self, elevation: f64) -> usize {
        if self.rows == 1 {
            return 0;
        }
        let span = self.max_elevation - self.min_elevation;
        let r = ((elevation - self.min_elevation) / span * (self.rows - 1) as f64).round();
        r.clamp(0.0, (self.rows - 1) as f64) as usize
    }

    /// Checks every parameter.
    pub fn validate(&self) -> Result<(), CvaeError> {
        let bad = |what, expected, value: f64| Err(CvaeError::Parameter { what, expected, value });
        if self.rows == 0 {
            return bad("range image rows", "at least 1", 0.0);
        }
        if self.columns == 0 {
            return bad("range image columns", "at least 1", 0.0);
        }
        if !(self.horizontal_fov > 0.0 && self.horizontal_fov <= 2.0 * PI) {
            return bad("horizontal field of view", "in (0, 2π] rad", self.horizontal_fov);
        }
        if !(self.max_range > 0.0 && self.max_range.is_finite()) {
            return bad("maximum range", "finite and > 0 m", self.max_range);
        }
        if !(self.min_range >= 0.0 && self.min_range < self.max_range) {
            return bad("minimum range", "in [0, maximum range) m", self.min_range);
        }
        if !(self.min_elevation.is_finite() && self.max_elevation.is_finite())
            || self.max_elevation <= self.min_elevation
        {
            return bad("maximum elevation", "finite and above the minimum elevation", self.max_elevation);
        }
        if !(self.elevation_window > 0.0 && self.elevation_window < PI / 2.0) {
            return bad("elevation window", "in (0, π/2) rad", self.elevation_window);
        }
        if let Some(a) = self.mount_rpy.iter().find(|a| !(a.is_finite() && a.abs() <= PI)) {
            return bad("LiDAR mount roll, pitch or yaw", "in [-π, π] rad", *a);
        }
        Ok(())
    }

    /// The point with the mount rotation undone (`robot_from_lidar`'s rotation applied), or as
    /// given when the mount is not rotated (so a level VLP-16 stays bit for bit what it was).
    fn unrotated(&self, p: &LidarPoint) -> (f64, f64, f64) {
        let (x, y, z) = (f64::from(p.x), f64::from(p.y), f64::from(p.z));
        if self.mount_rpy == [0.0; 3] {
            return (x, y, z);
        }
        let [roll, pitch, yaw] = self.mount_rpy;
        let (sr, cr) = roll.sin_cos();
        let (sp, cp) = pitch.sin_cos();
        let (sy, cy) = yaw.sin_cos();
        // R = Rz(yaw) Ry(pitch) Rx(roll), applied in that order from the right.
        let (y1, z1) = (cr * y - sr * z, sr * y + cr * z);
        let (x2, z2) = (cp * x + sp * z1, -sp * x + cp * z1);
        (cy * x2 - sy * y1, sy * x2 + cy * y1, z2)
    }

    /// The image cell `(row, column)` a point falls in, or `None` when it is outside the field of
    /// view, outside the range limits, has no return (range 0) or (by elevation) is outside every
    /// row's window.
    ///
    /// Column = ⌊(atan2(y, x) + FOV/2) · columns / FOV⌋ of the point with the mount rotation
    /// undone, so column 0 looks to the right edge of the field of view (REP-103: y is left).
    /// Row: see [`RowSource`].
    pub fn cell(&self, p: &LidarPoint) -> Result<Option<(usize, usize, f32)>, CvaeError> {
        let range = p.range();
        if range <= 0.0 || f64::from(range) > self.max_range || f64::from(range) < self.min_range {
            return Ok(None);
        }
        let (x, y, z) = self.unrotated(p);
        let azimuth = y.atan2(x);
        let u = (azimuth + self.horizontal_fov / 2.0) * self.columns as f64 / self.horizontal_fov;
        if u < 0.0 || u >= self.columns as f64 {
            return Ok(None);
        }
        let column = u.floor() as usize;
        let row = match (self.rows_from, p.ring) {
            (RowSource::Ring, Some(ring)) => {
                if usize::from(ring) >= self.rows {
                    return Err(CvaeError::RingOutOfRange { ring, rows: self.rows });
                }
                usize::from(ring)
            }
            (RowSource::Ring, None) => {
                // The released behaviour for ring-less VLP-16 points: kept as it was, bit for bit.
                let elevation = z.atan2(x.hypot(y));
                let span = self.max_elevation - self.min_elevation;
                let half_beam = span / (2.0 * (self.rows.max(2) - 1) as f64);
                if elevation < self.min_elevation - half_beam || elevation > self.max_elevation + half_beam {
                    return Ok(None);
                }
                self.nearest_row(elevation)
            }
            (RowSource::Elevation, _) => match self.row_of_elevation(z.atan2(x.hypot(y))) {
                Some(row) => row,
                None => return Ok(None),
            },
        };
        Ok(Some((row, column, range)))
    }
}

/// A stack of LiDAR range images, `channels x rows x columns`, values in metres (0 = no return).
/// Channel `c` is the `c`-th scan given, oldest first as the caller orders them.
#[derive(Debug, Clone, PartialEq)]
pub struct RangeImage {
    channels: usize,
    rows: usize,
    columns: usize,
    data: Vec<f32>,
}

impl RangeImage {
    /// An image from raw values in channel-major, then row-major order. Values must be finite and
    /// non-negative (metres; 0 = no return).
    pub fn new(channels: usize, rows: usize, columns: usize, data: Vec<f32>) -> Result<Self, CvaeError> {
        let expected = channels * rows * columns;
        if channels == 0 || rows == 0 || columns == 0 || data.len() != expected {
            return Err(CvaeError::RangeImageShape { what: "value count", expected, got: data.len() });
        }
        if let Some(i) = data.iter().position(|v| !(v.is_finite() && *v >= 0.0)) {
            let (c, rest) = (i / (rows * columns), i % (rows * columns));
            return Err(CvaeError::InvalidRange {
                channel: c,
                row: rest / columns,
                column: rest % columns,
                value: data[i],
            });
        }
        Ok(Self { channels, rows, columns, data })
    }

    /// One channel from one scan. Several points in a cell keep the nearest; an empty cloud is an
    /// error (a dropped message must not look like open space).
    pub fn from_cloud(cloud: &PointCloud, config: &RangeImageConfig) -> Result<Self, CvaeError> {
        Self::from_scans(std::slice::from_ref(cloud), config)
    }

    /// One channel per scan, in the order given.
    pub fn from_scans(scans: &[PointCloud], config: &RangeImageConfig) -> Result<Self, CvaeError> {
        config.validate()?;
        if scans.is_empty() {
            return Err(CvaeError::ScanCount { expected: 1, got: 0 });
        }
        let plane = config.rows * config.columns;
        let mut data = vec![0.0f32; scans.len() * plane];
        for (index, cloud) in scans.iter().enumerate() {
            if cloud.is_empty() {
                return Err(CvaeError::EmptyCloud { index });
            }
            let channel = &mut data[index * plane..(index + 1) * plane];
            for p in cloud.points() {
                if let Some((row, column, range)) = config.cell(p)? {
                    let cell = &mut channel[row * config.columns + column];
                    if *cell == 0.0 || range < *cell {
                        *cell = range;
                    }
                }
            }
        }
        Ok(Self { channels: scans.len(), rows: config.rows, columns: config.columns, data })
    }

    /// Number of stacked scans.
    pub fn channels(&self) -> usize {
        self.channels
    }

    /// Rows (rings).
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Columns (azimuth bins).
    pub fn columns(&self) -> usize {
        self.columns
    }

    /// The range at a cell, metres (0 = no return), or `None` outside the image.
    pub fn get(&self, channel: usize, row: usize, column: usize) -> Option<f32> {
        if channel >= self.channels || row >= self.rows || column >= self.columns {
            return None;
        }
        Some(self.data[(channel * self.rows + row) * self.columns + column])
    }

    /// All values, channel-major then row-major, metres.
    pub fn data(&self) -> &[f32] {
        &self.data
    }

    /// One row of one channel, metres.
    pub fn row(&self, channel: usize, row: usize) -> Option<&[f32]> {
        if channel >= self.channels || row >= self.rows {
            return None;
        }
        let start = (channel * self.rows + row) * self.columns;
        Some(&self.data[start..start + self.columns])
    }

    /// Cells holding a return in one row of one channel.
    pub fn filled_in_row(&self, channel: usize, row: usize) -> usize {
        self.row(channel, row).map_or(0, |r| r.iter().filter(|v| **v > 0.0).count())
    }

    /// A single-channel image repeated `times` times: e.g. one scan fed to a 3-scan network
    /// while the history fills up at start-up.
    pub fn repeated(&self, times: usize) -> Self {
        let mut data = Vec::with_capacity(self.data.len() * times);
        for _ in 0..times {
            data.extend_from_slice(&self.data);
        }
        Self { channels: self.channels * times, rows: self.rows, columns: self.columns, data }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use std::f64::consts::FRAC_PI_2;

    fn ring_point(x: f32, y: f32, z: f32, ring: u16) -> LidarPoint {
        LidarPoint { ring: Some(ring), ..LidarPoint::xyz(x, y, z) }
    }

    #[test]
    fn column_convention_matches_the_formula() {
        let cfg = RangeImageConfig::vlp16();
        // Straight ahead: atan2 = 0 -> (0 + 100°) * 1824 / 200° = 912.
        let (row, col, r) = cfg.cell(&ring_point(5.0, 0.0, 0.0, 7)).unwrap().unwrap();
        assert_eq!((row, col), (7, 912));
        assert!((r - 5.0).abs() < 1e-6);
        // 90° left: (90 + 100) * 1824 / 200 = 1732.8 -> 1732.
        assert_eq!(cfg.cell(&ring_point(0.0, 3.0, 0.0, 0)).unwrap().unwrap().1, 1732);
        // 99° right: (-99 + 100) * 9.12 = 9.12 -> 9.
        let a = (-99.0f32).to_radians();
        assert_eq!(cfg.cell(&ring_point(a.cos(), a.sin(), 0.0, 0)).unwrap().unwrap().1, 9);
        // Behind the robot and beyond the range: dropped.
        assert_eq!(cfg.cell(&ring_point(-4.0, 0.1, 0.0, 0)).unwrap(), None);
        assert_eq!(cfg.cell(&ring_point(120.0, 0.0, 0.0, 0)).unwrap(), None);
        assert_eq!(cfg.cell(&ring_point(0.0, 0.0, 0.0, 0)).unwrap(), None);
    }

    #[test]
    fn nearest_point_wins_and_empty_cells_are_zero() {
        let cfg = RangeImageConfig::vlp16();
        let cloud = PointCloud::new(vec![
            ring_point(8.0, 0.0, 0.0, 3),
            ring_point(2.0, 0.0, 0.0, 3),
            ring_point(4.0, 0.0, 0.0, 3),
        ]);
        let img = RangeImage::from_cloud(&cloud, &cfg).unwrap();
        assert_eq!(img.get(0, 3, 912), Some(2.0));
        assert_eq!(img.data().iter().filter(|v| **v > 0.0).count(), 1);
        assert_eq!(img.filled_in_row(0, 3), 1);
    }

    #[test]
    fn elevation_rows_without_ring() {
        let cfg = RangeImageConfig::vlp16();
        // VLP-16 beams every 2°: -15° -> row 0, +1° -> row 8, +15° -> row 15.
        for (deg, row) in [(-15.0f32, 0), (1.0, 8), (15.0, 15), (-13.2, 1)] {
            let e = deg.to_radians();
            let p = LidarPoint::xyz(10.0 * e.cos(), 0.0, 10.0 * e.sin());
            assert_eq!(cfg.cell(&p).unwrap().unwrap().0, row, "{deg}°");
        }
        let steep = LidarPoint::xyz(1.0, 0.0, 1.0); // 45° up: no beam there
        assert_eq!(cfg.cell(&steep).unwrap(), None);
    }

    #[test]
    fn typed_errors() {
        let cfg = RangeImageConfig::vlp16();
        let empty = PointCloud::new(vec![]);
        assert!(matches!(RangeImage::from_cloud(&empty, &cfg), Err(CvaeError::EmptyCloud { index: 0 })));
        let ring = PointCloud::new(vec![ring_point(1.0, 0.0, 0.0, 31)]);
        assert!(matches!(RangeImage::from_cloud(&ring, &cfg), Err(CvaeError::RingOutOfRange { ring: 31, rows: 16 })));
        let bad = RangeImageConfig { columns: 0, ..cfg };
        assert!(matches!(bad.validate(), Err(CvaeError::Parameter { .. })));
        assert!(matches!(
            RangeImage::new(1, 1, 2, vec![1.0, f32::NAN]),
            Err(CvaeError::InvalidRange { column: 1, .. })
        ));
        assert!(RangeImage::new(1, 1, 2, vec![1.0]).is_err());
    }

    /// A deterministic cloud over every case the VLP-16 projection handles: points with and without
    /// a ring, in and out of the field of view, the range limit and the elevation span.
    fn pin_cloud() -> PointCloud {
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let points = (0..20_000)
            .map(|i| {
                let azimuth = (next() * 360.0 - 180.0).to_radians();
                let elevation = (next() * 40.0 - 20.0).to_radians();
                let range = 0.3 + next() * 120.0;
                let ring = (i % 4 != 0).then_some((next() * 16.0) as u16);
                let (x, y, z) = (
                    range * elevation.cos() * azimuth.cos(),
                    range * elevation.cos() * azimuth.sin(),
                    range * elevation.sin(),
                );
                LidarPoint { ring, ..LidarPoint::xyz(x as f32, y as f32, z as f32) }
            })
            .collect();
        PointCloud::new(points)
    }

    /// FNV-1a over the bits of the image's values.
    fn fnv(data: &[f32]) -> u64 {
        data.iter()
            .flat_map(|v| v.to_bits().to_le_bytes())
            .fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3))
    }

    #[test]
    fn the_vlp16_projection_is_pinned_bit_for_bit() {
        // The hash and count were computed with the projection as it was before other LiDARs
        // (rows from ring numbers only): a VLP-16 cloud, and so the shipped weights' input,
        // must not change.
        let cloud = pin_cloud();
        let img = RangeImage::from_cloud(&cloud, &RangeImageConfig::vlp16()).unwrap();
        assert_eq!(img.data().iter().filter(|v| **v > 0.0).count(), 7603);
        assert_eq!(fnv(img.data()), 0x403d_f909_d33e_8540);
    }

    #[test]
    fn elevation_rows_ignore_ring_ids() {
        let ring = RangeImageConfig::vlp16();
        let elev = RangeImageConfig { rows_from: RowSource::Elevation, ..ring };
        // Ring 40 at +1°: no VLP-16 ring, but the +1° row by elevation.
        let e = 1.0f32.to_radians();
        let p = ring_point(10.0 * e.cos(), 0.0, 10.0 * e.sin(), 40);
        assert!(matches!(ring.cell(&p), Err(CvaeError::RingOutOfRange { ring: 40, rows: 16 })));
        assert_eq!(elev.cell(&p).unwrap().unwrap().0, 8);
        // A ring-3 point at -1° goes to row 7 by elevation, to row 3 by ring.
        let e = (-1.0f32).to_radians();
        let p = ring_point(10.0 * e.cos(), 0.0, 10.0 * e.sin(), 3);
        assert_eq!(elev.cell(&p).unwrap().unwrap().0, 7);
        assert_eq!(ring.cell(&p).unwrap().unwrap().0, 3);
    }

    #[test]
    fn a_tilted_mount_is_levelled_before_the_row_and_column() {
        let pitched = RangeImageConfig {
            rows_from: RowSource::Elevation,
            mount_rpy: [0.0, 5.0_f64.to_radians(), 0.0],
            ..RangeImageConfig::vlp16()
        };
        // Pitched 5° down, a beam at +4° in the sensor frame looks 1° down ahead of the robot.
        let e = 4.0f32.to_radians();
        let p = LidarPoint::xyz(10.0 * e.cos(), 0.0, 10.0 * e.sin());
        assert_eq!(pitched.cell(&p).unwrap().unwrap().0, 7);
        // Yawed 90° left, the sensor's x axis is the robot's y axis: 90° left of forward.
        let yawed = RangeImageConfig { mount_rpy: [0.0, 0.0, FRAC_PI_2], ..RangeImageConfig::vlp16() };
        assert_eq!(yawed.cell(&ring_point(3.0, 0.0, 0.0, 0)).unwrap().unwrap().1, 1732);
        let bad = RangeImageConfig { mount_rpy: [f64::NAN, 0.0, 0.0], ..yawed };
        assert!(bad.validate().is_err());
    }

    /// 64 rings evenly over -24.8° ... +1.9° (about KITTI's HDL-64E), ring id = rank, each ring
    /// at its own range (10 m + 0.1 m per ring) on 400 azimuths over the front 180°.
    fn sixty_four_rings() -> (Vec<f64>, PointCloud) {
        let elevations: Vec<f64> = (0..64).map(|k| -24.8 + 26.7 * k as f64 / 63.0).collect();
        let points = elevations
            .iter()
            .enumerate()
            .flat_map(|(k, &e)| {
                (0..400).map(move |i| {
                    let a = (-90.0 + 180.0 * (i as f64 + 0.5) / 400.0).to_radians();
                    let (r, e) = (10.0 + 0.1 * k as f64, e.to_radians());
                    let (x, y, z) = (r * e.cos() * a.cos(), r * e.cos() * a.sin(), r * e.sin());
                    ring_point(x as f32, y as f32, z as f32, k as u16)
                })
            })
            .collect();
        (elevations, PointCloud::new(points))
    }

    #[test]
    fn a_64_ring_cloud_fills_the_rows_near_its_beams() {
        let (elevations, cloud) = sixty_four_rings();
        let cfg = RangeImageConfig { rows_from: RowSource::Elevation, ..RangeImageConfig::vlp16() };
        let img = RangeImage::from_cloud(&cloud, &cfg).unwrap();
        // Rows -15° ... +1° (0..=8) are filled on every azimuth; +3° and up (9..) no beam reaches.
        for row in 0..=8 {
            assert_eq!(img.filled_in_row(0, row), 400, "row {row}");
        }
        for row in 9..16 {
            assert_eq!(img.filled_in_row(0, row), 0, "row {row}");
        }
        // Each filled row holds its nearest beam's range: the lowest ring within ±1° of the row
        // (rows at odd degrees -15 + 2 r; the rings are 0.42° apart, none on a window's edge).
        for row in 0..=8 {
            let centre = -15.0 + 2.0 * row as f64;
            let lowest = elevations.iter().position(|e| (e - centre).abs() <= 1.0).unwrap();
            assert!(elevations.iter().all(|e| ((e - centre).abs() - 1.0).abs() > 1e-3));
            let want = 10.0 + 0.1 * lowest as f32;
            assert!(
                img.row(0, row).unwrap().iter().filter(|v| **v > 0.0).all(|v| (v - want).abs() < 1e-4),
                "row {row}"
            );
        }
        // Beams below -16° (outside row 0's window) are dropped: 21 of the 64 rings.
        let dropped = elevations.iter().filter(|e| **e < -16.0).count();
        assert_eq!(dropped, 21);
        let kept = cloud.points().iter().filter(|p| cfg.cell(p).unwrap().is_some()).count();
        assert_eq!(kept, (64 - dropped) * 400);
    }

    #[test]
    fn a_narrow_window_drops_the_beams_between_rows() {
        let (elevations, cloud) = sixty_four_rings();
        let cfg = RangeImageConfig {
            rows_from: RowSource::Elevation,
            elevation_window: 0.2_f64.to_radians(),
            ..RangeImageConfig::vlp16()
        };
        let img = RangeImage::from_cloud(&cloud, &cfg).unwrap();
        let kept = cloud.points().iter().filter(|p| cfg.cell(p).unwrap().is_some()).count();
        // Only beams within 0.2° of an odd degree -15 ... +1 are kept, one row each.
        let near: Vec<usize> = (0..64)
            .filter(|&k| {
                let r = ((elevations[k] + 15.0) / 2.0).round();
                (0.0..=15.0).contains(&r) && (elevations[k] - (-15.0 + 2.0 * r)).abs() <= 0.2
            })
            .collect();
        // One beam per row survives, 55 of the 64 rings are dropped between the rows.
        assert_eq!(near.len(), 9, "{near:?}");
        assert_eq!(kept, near.len() * 400);
        for (row, k) in near.iter().enumerate() {
            let want = 10.0 + 0.1 * *k as f32;
            assert!(
                img.row(0, row).unwrap().iter().filter(|v| **v > 0.0).all(|v| (v - want).abs() < 1e-4),
                "row {row}"
            );
        }
    }

    proptest! {
        #[test]
        fn every_in_view_point_lands_in_the_image(
            az in -99.9f64..99.9, r in 0.5f64..99.0, ring in 0u16..16,
        ) {
            let cfg = RangeImageConfig::vlp16();
            let a = az.to_radians();
            let p = ring_point((r * a.cos()) as f32, (r * a.sin()) as f32, 0.0, ring);
            let (row, col, range) = cfg.cell(&p).unwrap().unwrap();
            prop_assert_eq!(row, usize::from(ring));
            prop_assert!(col < cfg.columns);
            // The column's azimuth span contains the point's azimuth.
            let width = cfg.horizontal_fov / cfg.columns as f64;
            let lo = col as f64 * width - cfg.horizontal_fov / 2.0;
            prop_assert!(a >= lo - 1e-6 && a < lo + width + 1e-6);
            prop_assert!((f64::from(range) - r).abs() < 1e-3);
        }
    }
}
