//! The profile's LiDAR: which sensor (its rings), range limits and mount, and how its clouds
//! become the network's 16-row VLP-16 range image ([`vltgs_cvae::RowSource`]).

use serde::{Deserialize, Serialize};
use vltgs_cvae::{Generator, RangeImageConfig, RowSource};
use vltgs_io::velodyne;

use crate::HuskyError;

/// A LiDAR model: a preset's nominal ring elevations, explicit rings, or no ring structure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum LidarModel {
    /// Velodyne VLP-16 (Puck): 16 rings, -15° ... +15° in 2° steps. Its clouds keep row = ring
    /// number, as the network was trained.
    #[default]
    #[serde(rename = "VLP-16")]
    Vlp16,
    /// Velodyne VLP-32C: 32 rings, -25° ... +15°, dense around the horizon.
    #[serde(rename = "VLP-32C")]
    Vlp32c,
    /// Velodyne HDL-32E (nuScenes): 32 rings, -30.67° ... +10.67° in 4/3° steps.
    #[serde(rename = "HDL-32E")]
    Hdl32e,
    /// Velodyne HDL-64E (KITTI): 32 upper rings +2° ... -8.33° in 1/3° steps, 32 lower rings
    /// -8.83° ... -24.33° in 1/2° steps (nominal; each unit's calibration differs by tenths of a
    /// degree).
    #[serde(rename = "HDL-64E")]
    Hdl64e,
    /// Ouster OS1-64 (rev 7): 64 rings evenly over ±22.5°.
    #[serde(rename = "OS1-64")]
    Os1_64,
    /// Ouster OS1-128 (rev 7): 128 rings evenly over ±22.5°.
    #[serde(rename = "OS1-128")]
    Os1_128,
    /// Rings given in the profile's `lidar.ring_elevations_deg`.
    #[serde(rename = "custom")]
    Custom,
    /// No ring structure (a solid-state sensor, a merged cloud): rows by elevation only.
    #[serde(rename = "none")]
    None,
}

/// `n` rings evenly from `low` to `high`, degrees.
fn uniform(n: usize, low: f64, high: f64) -> Vec<f64> {
    (0..n).map(|k| low + (high - low) * k as f64 / (n - 1) as f64).collect()
}

impl LidarModel {
    /// The name as the profile writes it.
    pub fn name(self) -> &'static str {
        match self {
            Self::Vlp16 => "VLP-16",
            Self::Vlp32c => "VLP-32C",
            Self::Hdl32e => "HDL-32E",
            Self::Hdl64e => "HDL-64E",
            Self::Os1_64 => "OS1-64",
            Self::Os1_128 => "OS1-128",
            Self::Custom => "custom",
            Self::None => "none",
        }
    }

    /// A preset's nominal ring elevations, lowest first, degrees (`None` for `custom` and
    /// `none`). The Velodyne VLP tables are the packet decoder's ([`velodyne::Model::lasers`]).
    pub fn preset_elevations_deg(self) -> Option<Vec<f64>> {
        let by_ring = |m: velodyne::Model| {
            let mut e: Vec<f64> = m.lasers().iter().map(|l| l.elevation_deg).collect();
            e.sort_by(f64::total_cmp);
            e
        };
        Some(match self {
            Self::Vlp16 => by_ring(velodyne::Model::Vlp16),
            Self::Vlp32c => by_ring(velodyne::Model::Vlp32c),
            Self::Hdl32e => (0..32).map(|k| (k as f64 - 23.0) * 4.0 / 3.0).collect(),
            Self::Hdl64e => {
                let lower = (0..32).rev().map(|k| -(8.0 + 5.0 / 6.0) - 0.5 * k as f64);
                lower.chain((0..32).rev().map(|k| 2.0 - k as f64 / 3.0)).collect()
            }
            Self::Os1_64 => uniform(64, -22.5, 22.5),
            Self::Os1_128 => uniform(128, -22.5, 22.5),
            Self::Custom | Self::None => return None,
        })
    }
}

/// Which LiDAR, its range limits and where it sits on `base_link` (REP-103, metres, degrees).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LidarProfile {
    /// `VLP-16` (default), `VLP-32C`, `HDL-32E`, `HDL-64E`, `OS1-64`, `OS1-128`, `custom`
    /// (rings in `ring_elevations_deg`) or `none` (no ring structure). Only a VLP-16's ring
    /// numbers are the network's rows; any other model's cloud is resampled by elevation.
    pub model: LidarModel,
    /// With `model = "custom"`: each ring's elevation, degrees (otherwise empty).
    pub ring_elevations_deg: Vec<f64>,
    /// Returns outside `[min, max]` are left out of the range image, metres (the network was
    /// trained with 0 and 100).
    pub range_m: [f64; 2],
    /// Non-VLP-16 models: a point farther than this from the nearest VLP-16 beam elevation is
    /// dropped, degrees (1: half the 2° ring spacing, the windows meet; smaller leaves gaps).
    pub row_window_deg: f64,
    /// `[x, y, z]` of the sensor origin in `base_link`, metres.
    pub xyz: [f64; 3],
    /// Roll of the sensor in `base_link`, degrees (undone before a point's row and column).
    pub roll_deg: f64,
    /// Pitch of the sensor in `base_link`, degrees (positive tilts its x axis down).
    pub pitch_deg: f64,
    /// Yaw of the sensor in `base_link`, degrees.
    pub yaw_deg: f64,
}

impl Default for LidarProfile {
    fn default() -> Self {
        // vltgs-sim's VLP-16 mount: on the top plate above base_link.
        LidarProfile {
            model: LidarModel::Vlp16,
            ring_elevations_deg: Vec::new(),
            range_m: [0.0, 100.0],
            row_window_deg: 1.0,
            xyz: [0.0, 0.0, 0.70],
            roll_deg: 0.0,
            pitch_deg: 0.0,
            yaw_deg: 0.0,
        }
    }
}

impl LidarProfile {
    /// The rings' elevations, degrees: the preset's, the profile's for `custom`, `None` for
    /// `none`.
    pub fn ring_elevations_deg(&self) -> Option<Vec<f64>> {
        match self.model {
            LidarModel::Custom => Some(self.ring_elevations_deg.clone()),
            m => m.preset_elevations_deg(),
        }
    }

    /// How this LiDAR's clouds are projected into a network's range image of `network`'s
    /// size and elevations: a VLP-16 keeps row = ring number; every other model goes by
    /// elevation with the mount's rotation undone and this profile's window.
    pub fn range_image_config(&self, network: &RangeImageConfig) -> RangeImageConfig {
        let rows_from = if self.model == LidarModel::Vlp16 { RowSource::Ring } else { RowSource::Elevation };
        RangeImageConfig {
            min_range: self.range_m[0],
            max_range: self.range_m[1],
            rows_from,
            elevation_window: self.row_window_deg.to_radians(),
            mount_rpy: [self.roll_deg.to_radians(), self.pitch_deg.to_radians(), self.yaw_deg.to_radians()],
            ..*network
        }
    }

    /// For each row of `network`, how many of this LiDAR's rings (nominal elevations, level
    /// mount) fall into it; `None` without a ring structure. A VLP-16 fills each row once.
    pub fn rings_per_row(&self, network: &RangeImageConfig) -> Option<Vec<usize>> {
        let elevations = self.ring_elevations_deg()?;
        let cfg = self.range_image_config(network);
        let mut count = vec![0; cfg.rows];
        for e in elevations {
            // a VLP-16's rings sit on the rows' beams, so this is row = ring for it too
            if let Some(row) = cfg.row_of_elevation(e.to_radians()) {
                count[row] += 1;
            }
        }
        Some(count)
    }

    /// One line for a run's log: the model, its rings and the rows they reach.
    pub fn describe(&self, network: &RangeImageConfig) -> String {
        let how = if self.model == LidarModel::Vlp16 {
            "rows = ring numbers".to_string()
        } else {
            format!("resampled by elevation (±{}° around the VLP-16 rows)", self.row_window_deg)
        };
        match (self.ring_elevations_deg(), self.rings_per_row(network)) {
            (Some(e), Some(per_row)) => format!(
                "LiDAR {} ({} rings), {how}: rings reach {} of the {} rows",
                self.model.name(),
                e.len(),
                per_row.iter().filter(|c| **c > 0).count(),
                per_row.len()
            ),
            _ => format!("LiDAR {} (no ring structure), {how}", self.model.name()),
        }
    }
}

impl super::Profile {
    /// `generator` with this profile's LiDAR projection ([`LidarProfile::range_image_config`]).
    pub fn apply_lidar(&self, generator: Generator) -> Result<Generator, HuskyError> {
        let projection = self.lidar.range_image_config(generator.range_image_config());
        Ok(generator.with_range_image_config(projection)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_have_their_datasheet_ring_counts_and_spans() {
        for (model, rings, low, high) in [
            (LidarModel::Vlp16, 16, -15.0, 15.0),
            (LidarModel::Vlp32c, 32, -25.0, 15.0),
            (LidarModel::Hdl32e, 32, -30.67, 10.67),
            (LidarModel::Hdl64e, 64, -24.33, 2.0),
            (LidarModel::Os1_64, 64, -22.5, 22.5),
            (LidarModel::Os1_128, 128, -22.5, 22.5),
        ] {
            let e = model.preset_elevations_deg().unwrap();
            assert_eq!(e.len(), rings, "{}", model.name());
            assert!((e[0] - low).abs() < 0.01 && (e[rings - 1] - high).abs() < 0.01, "{}: {e:?}", model.name());
            assert!(e.windows(2).all(|w| w[0] < w[1]), "{}: rings sorted and distinct", model.name());
        }
        // HDL-64E: 1/3° steps above -8.33°, 1/2° below.
        let e = LidarModel::Hdl64e.preset_elevations_deg().unwrap();
        assert!((e[63] - e[62] - 1.0 / 3.0).abs() < 1e-9 && (e[1] - e[0] - 0.5).abs() < 1e-9);
        assert!((e[32] - (-8.0 - 1.0 / 3.0)).abs() < 1e-9 && (e[31] - (-8.0 - 5.0 / 6.0)).abs() < 1e-9);
        assert_eq!(LidarModel::None.preset_elevations_deg(), None);
    }

    #[test]
    fn the_vlp16_projection_is_the_networks() {
        // The Husky's VLP-16: the generator's projection is left exactly as the weights expect.
        let network = RangeImageConfig::vlp16();
        assert_eq!(LidarProfile::default().range_image_config(&network), network);
        assert_eq!(LidarProfile::default().rings_per_row(&network), Some(vec![1; 16]));
    }

    #[test]
    fn other_models_go_by_elevation_with_their_mount() {
        let network = RangeImageConfig::vlp16();
        let kitti =
            LidarProfile { model: LidarModel::Hdl64e, pitch_deg: 2.0, range_m: [2.5, 80.0], ..Default::default() };
        let cfg = kitti.range_image_config(&network);
        assert_eq!(cfg.rows_from, RowSource::Elevation);
        assert_eq!((cfg.min_range, cfg.max_range), (2.5, 80.0));
        assert!((cfg.mount_rpy[1] - 2.0f64.to_radians()).abs() < 1e-15);
        assert_eq!((cfg.rows, cfg.columns), (network.rows, network.columns));
        // The HDL-64E's nominal rings reach rows -15° ... +1° (0..=8) and +3° (row 9, its top
        // ring at +2° sits on the edge between rows 8 and 9), none above.
        let per_row = kitti.rings_per_row(&network).unwrap();
        assert!(per_row[..9].iter().all(|c| *c >= 3), "{per_row:?}");
        assert!(per_row[10..].iter().all(|c| *c == 0), "{per_row:?}");
        // The HDL-32E spans -30.67° ... +10.67°: rows 0 ..= 13 (+11°) within ±1°.
        let hdl32 = LidarProfile { model: LidarModel::Hdl32e, ..Default::default() };
        let per_row = hdl32.rings_per_row(&network).unwrap();
        assert_eq!(per_row.iter().filter(|c| **c > 0).count(), 14, "{per_row:?}");
        assert!(hdl32.describe(&network).contains("HDL-32E (32 rings)"), "{}", hdl32.describe(&network));
    }
}
