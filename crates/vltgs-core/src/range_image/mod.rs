//! LiDAR range images: the MTG network's view of a scan (`vltgs-cvae` feeds them to it). Pure
//! geometry, here rather than in the model crate so that a user of the image needs no burn.
//!
//! Clouds of other LiDARs than a VLP-16 are resampled by elevation: see [`RowSource`].

use std::f64::consts::PI;

use crate::{CoreError, LidarPoint, PointCloud};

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
    pub fn validate(&self) -> Result<(), CoreError> {
        let bad = |what, expected, value: f64| Err(CoreError::OutOfRange { what, expected, value });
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
    pub fn cell(&self, p: &LidarPoint) -> Result<Option<(usize, usize, f32)>, CoreError> {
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
                    return Err(CoreError::RingOutOfRange { ring, rows: self.rows });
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
    pub fn new(channels: usize, rows: usize, columns: usize, data: Vec<f32>) -> Result<Self, CoreError> {
        let expected = channels * rows * columns;
        if channels == 0 || rows == 0 || columns == 0 || data.len() != expected {
            return Err(CoreError::RangeImageShape { what: "value count", expected, got: data.len() });
        }
        if let Some(i) = data.iter().position(|v| !(v.is_finite() && *v >= 0.0)) {
            let (c, rest) = (i / (rows * columns), i % (rows * columns));
            return Err(CoreError::InvalidRange {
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
    pub fn from_cloud(cloud: &PointCloud, config: &RangeImageConfig) -> Result<Self, CoreError> {
        Self::from_scans(std::slice::from_ref(cloud), config)
    }

    /// One channel per scan, in the order given.
    pub fn from_scans(scans: &[PointCloud], config: &RangeImageConfig) -> Result<Self, CoreError> {
        config.validate()?;
        if scans.is_empty() {
            return Err(CoreError::NoScans);
        }
        let plane = config.rows * config.columns;
        let mut data = vec![0.0f32; scans.len() * plane];
        for (index, cloud) in scans.iter().enumerate() {
            if cloud.is_empty() {
                return Err(CoreError::EmptyScan { index });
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
mod tests;
