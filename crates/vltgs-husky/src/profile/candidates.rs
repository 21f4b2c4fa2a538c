//! Algorithm 1's pooling, de-duplication and numbering settings, and the optional LiDAR
//! clearance step of each generation.

use serde::{Deserialize, Serialize};
use vltgs_candidates::{BufferConfig, ClearanceConfig, DedupConfig, ShortlistConfig};

use super::Profile;

/// Algorithm 1's pooling and de-duplication.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CandidateProfile {
    /// Generations pooled (the paper's t).
    pub generations: usize,
    /// Generations older than this are dropped, seconds.
    pub max_age_s: f64,
    /// Hausdorff de-duplication threshold (the paper's d_t), metres.
    pub dedup_threshold_m: f64,
    /// At most this many numbered candidates are drawn (0: no cap).
    pub max_count: usize,
    /// A generation enters the pool when a selection cycle starts (Algorithm 1: `0`), and also
    /// whenever this long has passed since the last one, seconds (for a slow selector whose
    /// cycles are far apart).
    pub pool_period_s: f64,
    /// Keep each generation off the obstacles of the newest LiDAR scan
    /// ([`vltgs_candidates::keep_clear`] on the DWA's obstacle rule) before it is pooled. Off
    /// by default: it halves the obstacle contact of single frames but gained no arrival in
    /// closed loop (docs/TRAINING.md, "The LiDAR clearance step").
    pub lidar_clearance: bool,
    /// The clearance step pushes waypoints nearer than this to an obstacle away, metres.
    pub clearance_target_m: f64,
    /// A path that still comes nearer than this to an obstacle after the pushes is replanned
    /// round it or cut there, metres (the Husky's half width).
    pub clearance_contact_m: f64,
    /// The clearance step replans a path that still touches an obstacle round it when the way
    /// round is at most this many times as long as the stretch it replaces, else cuts it
    /// (0: always cut).
    pub clearance_max_detour: f64,
}

impl Default for CandidateProfile {
    fn default() -> Self {
        let b = BufferConfig::default();
        CandidateProfile {
            generations: b.generations,
            max_age_s: b.max_age_s,
            dedup_threshold_m: vltgs_candidates::DEFAULT_DEDUP_THRESHOLD_M,
            max_count: ShortlistConfig::default().max_count.unwrap_or(0),
            pool_period_s: 0.0,
            lidar_clearance: false,
            clearance_target_m: ClearanceConfig::default().target_m,
            clearance_contact_m: ClearanceConfig::default().contact_m,
            clearance_max_detour: ClearanceConfig::default().max_detour,
        }
    }
}

impl Profile {
    /// The LiDAR clearance step of each generation, `None` when `candidates.lidar_clearance`
    /// is off.
    pub fn clearance_config(&self) -> Option<ClearanceConfig> {
        let k = &self.candidates;
        k.lidar_clearance.then(|| ClearanceConfig {
            target_m: k.clearance_target_m,
            contact_m: k.clearance_contact_m,
            max_detour: k.clearance_max_detour,
            ..ClearanceConfig::default()
        })
    }

    /// Pooling configuration.
    pub fn buffer_config(&self) -> BufferConfig {
        BufferConfig {
            generations: self.candidates.generations,
            max_age_s: self.candidates.max_age_s,
            ..BufferConfig::default()
        }
    }

    /// Dedup / order / numbering configuration.
    pub fn shortlist_config(&self) -> ShortlistConfig {
        ShortlistConfig {
            dedup: DedupConfig::with_threshold(self.candidates.dedup_threshold_m),
            max_count: (self.candidates.max_count > 0).then_some(self.candidates.max_count),
        }
    }
}
