//! The fast planner between the selector and the DWA (`[planner]`), the approach to the goal
//! and the recovery behaviour.

use serde::{Deserialize, Serialize};
use vltgs_candidates::planner::PlannerConfig;

use super::Profile;
use crate::HuskyError;

/// How the loop picks the path it tracks.
///
/// With `enabled` (the default), every LiDAR frame's generation is scored by the fast planner
/// ([`vltgs_candidates::planner`]: progress to the goal, clearance in the newest scan,
/// consistency with the tracked path, similarity to the selector's latest pick decaying with its
/// age) and the best path is tracked; the selector's answer steers. Without it, as in the paper,
/// the selector's pick is tracked until the next answer.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlannerProfile {
    /// Score every generation at the LiDAR rate (off: track each pick until the next answer).
    pub enabled: bool,
    /// Reward per metre a path brings the robot closer to the goal.
    pub progress_weight: f64,
    /// Clearance below this costs, metres.
    pub clearance_target_m: f64,
    /// Cost per metre of path per metre under the clearance target.
    pub clearance_weight: f64,
    /// Paths nearer an obstacle than this within `contact_horizon_m` are not taken, metres.
    pub contact_m: f64,
    /// See `contact_m`, metres along the path.
    pub contact_horizon_m: f64,
    /// Cost per metre of mean distance to the tracked path.
    pub consistency_weight: f64,
    /// The tracked path is kept unless another scores this much better (or it is no longer
    /// safe), in the score's units (metres of progress): commitment against switching
    /// greedily every frame.
    pub switch_margin: f64,
    /// Cost per metre of mean distance to the selector's pick when it is fresh.
    pub advice_weight: f64,
    /// The pick's weight falls as exp(-age / advice_decay_s), seconds.
    pub advice_decay_s: f64,
    /// Within this distance of the goal the robot heads straight for it when the newest scan
    /// shows the straight line clear, else round what the scan shows when it can (0: never),
    /// metres.
    pub approach_m: f64,
    /// Recovery starts after this long with less than `stall_m` of motion, seconds (0: never).
    pub stall_s: f64,
    /// See `stall_s`, metres.
    pub stall_m: f64,
    /// Recovery backs up this far first (when the scan shows the way back clear), metres.
    pub backup_m: f64,
    /// Then turns in place towards the goal for at most this long, seconds.
    pub spin_s: f64,
    /// Obstacles of recent scans within `memory_radius_m` of the robot are remembered this
    /// long (odometry frame) and added to the newest scan's, for the DWA and the planner: a low
    /// obstacle (a curb) leaves a roof LiDAR's view about 2 m before the robot reaches it
    /// (0: the newest scan only), seconds.
    pub memory_s: f64,
    /// See `memory_s`, metres.
    pub memory_radius_m: f64,
    /// When the goal lies outside the camera's view (and farther than `approach_m`) and the
    /// robot has come no nearer to it for `look_after_s`, turn in place towards it for at most
    /// this long, at most once every 15 s, so that the selector is shown the way to it
    /// (0: never), seconds.
    pub look_s: f64,
    /// See `look_s`: seconds without coming 1 m nearer to the goal before a look (0: look as
    /// soon as the goal leaves the view). Waiting keeps the robot from turning to look on
    /// every swerve round a flower bed, where the drive still closes on the goal.
    pub look_after_s: f64,
    /// The semantic term between the selector's answers: a generated path costs this many
    /// metres of progress times the share of its ground footprint the walkable-ground model
    /// finds off the pavement (`vltgs_walkable`; only when the perception has the model, i.e.
    /// `selector.provider = "learned"` or a VLM with the learned fallback; 0: no term).
    pub walkable_weight: f64,
    /// Drops the selector's pick, as advice and as the tracked path, once what remains of it
    /// ends behind the robot: a sharp turn the robot drove past during the answer's latency,
    /// which it could follow only by turning round (found on campus seed 13, where the DWA
    /// turned the other way round and left the walk). Off by default until measured in both
    /// protocols (docs/BENCHMARK.md, "What is left").
    pub drop_passed_picks: bool,
    /// While the robot tracks the selector's pick, the pick is not scored a second time beside
    /// its tracked copy: the two are cut at different waypoints as the robot drives on, and
    /// where one was rejected and the other not they took turns winning, a new track every
    /// LiDAR frame (seen in the decision log's `/vltgs/planner`, campus seed 13). On by
    /// default since 25 December: fewer failures and interventions for every method in both
    /// protocols (docs/BENCHMARK.md, "Scoring the tracked pick once").
    pub score_pick_once: bool,
}

impl Default for PlannerProfile {
    fn default() -> Self {
        let c = PlannerConfig::default();
        PlannerProfile {
            enabled: true,
            progress_weight: c.progress_weight,
            clearance_target_m: c.clearance_target_m,
            clearance_weight: c.clearance_weight,
            contact_m: c.contact_m,
            contact_horizon_m: c.contact_horizon_m,
            consistency_weight: c.consistency_weight,
            switch_margin: 1.5,
            advice_weight: c.advice_weight,
            advice_decay_s: c.advice_decay_s,
            approach_m: 5.0,
            stall_s: 6.0,
            stall_m: 0.3,
            backup_m: 0.6,
            spin_s: 3.0,
            memory_s: 3.0,
            memory_radius_m: 3.0,
            look_s: 4.0,
            look_after_s: 5.0,
            walkable_weight: 0.0,
            drop_passed_picks: false,
            score_pick_once: true,
        }
    }
}

impl PlannerProfile {
    /// The planner's scoring.
    pub fn config(&self) -> PlannerConfig {
        PlannerConfig {
            progress_weight: self.progress_weight,
            clearance_target_m: self.clearance_target_m,
            clearance_weight: self.clearance_weight,
            contact_m: self.contact_m,
            contact_horizon_m: self.contact_horizon_m,
            consistency_weight: self.consistency_weight,
            advice_weight: self.advice_weight,
            advice_decay_s: self.advice_decay_s,
            ..PlannerConfig::default()
        }
    }
}

fn check(key: &'static str, value: f64, lo: f64, hi: f64, expected: &'static str) -> Result<(), HuskyError> {
    if value.is_finite() && value >= lo && value <= hi {
        Ok(())
    } else {
        Err(HuskyError::ProfileValue { key, value: value.to_string(), expected })
    }
}

impl Profile {
    /// Checks `[planner]`, naming the first bad key.
    pub(super) fn validate_planner(&self) -> Result<(), HuskyError> {
        let p = &self.planner;
        check("planner.progress_weight", p.progress_weight, 0.0, 100.0, "0..=100")?;
        check("planner.clearance_target_m", p.clearance_target_m, 0.0, 5.0, "0..=5 m")?;
        check("planner.clearance_weight", p.clearance_weight, 0.0, 1000.0, "0..=1000")?;
        check("planner.contact_m", p.contact_m, 0.0, 5.0, "0..=5 m")?;
        check("planner.contact_horizon_m", p.contact_horizon_m, 0.0, 50.0, "0..=50 m")?;
        check("planner.consistency_weight", p.consistency_weight, 0.0, 100.0, "0..=100")?;
        check("planner.switch_margin", p.switch_margin, 0.0, 100.0, "0..=100")?;
        check("planner.advice_weight", p.advice_weight, 0.0, 1000.0, "0..=1000")?;
        check("planner.advice_decay_s", p.advice_decay_s, 0.01, 600.0, "0.01..=600 s")?;
        check("planner.approach_m", p.approach_m, 0.0, 50.0, "0..=50 m")?;
        check("planner.stall_s", p.stall_s, 0.0, 600.0, "0..=600 s (0: no recovery)")?;
        check("planner.stall_m", p.stall_m, 0.0, 10.0, "0..=10 m")?;
        check("planner.backup_m", p.backup_m, 0.0, 5.0, "0..=5 m")?;
        check("planner.spin_s", p.spin_s, 0.0, 60.0, "0..=60 s")?;
        check("planner.memory_s", p.memory_s, 0.0, 60.0, "0..=60 s (0: the newest scan only)")?;
        check("planner.memory_radius_m", p.memory_radius_m, 0.1, 16.0, "0.1..=16 m")?;
        check("planner.look_s", p.look_s, 0.0, 60.0, "0..=60 s (0: never)")?;
        check("planner.look_after_s", p.look_after_s, 0.0, 600.0, "0..=600 s (0: at once)")?;
        check("planner.walkable_weight", p.walkable_weight, 0.0, 100.0, "0..=100 (0: no semantic term)")?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn planner_keys_are_checked_by_name() {
        let p = Profile::from_toml_str("[planner]\nadvice_decay_s = 2.5\nenabled = false\n").unwrap();
        assert_eq!((p.planner.advice_decay_s, p.planner.enabled), (2.5, false));
        assert_eq!(p.planner.config().advice_decay_s, 2.5);
        for (key, bad) in [
            ("advice_decay_s", "0.0"),
            ("advice_weight", "-1.0"),
            ("stall_s", "nan"),
            ("approach_m", "1e9"),
            ("walkable_weight", "-2"),
        ] {
            let e = Profile::from_toml_str(&format!("[planner]\n{key} = {bad}\n")).unwrap_err();
            assert!(e.to_string().contains(&format!("planner.{key}")), "{key}: {e}");
        }
        assert!(Profile::from_toml_str("[planner]\nadvise_weight = 1.0\n").is_err(), "a typo is an error");
    }
}
