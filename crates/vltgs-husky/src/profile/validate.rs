//! The range of every profile value: out of range is an error naming the key.

use super::{LidarModel, Profile};
use crate::HuskyError;

fn check(key: &'static str, value: f64, ok: bool, expected: &'static str) -> Result<(), HuskyError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(HuskyError::ProfileValue { key, value: value.to_string(), expected })
    }
}

impl Profile {
    /// Checks every value, naming the first bad key.
    pub fn validate(&self) -> Result<(), HuskyError> {
        let d = &self.dwa;
        check("dwa.rate_hz", d.rate_hz, d.rate_hz >= 1.0 && d.rate_hz <= 200.0, "1..=200 Hz")?;
        check("dwa.v_max", d.v_max, d.v_max > 0.0 && d.v_max <= 10.0, "0 < v_max <= 10 m/s")?;
        check("dwa.omega_max", d.omega_max, d.omega_max > 0.0 && d.omega_max <= 20.0, "0 < omega_max <= 20 rad/s")?;
        check("dwa.accel", d.accel, d.accel > 0.0 && d.accel <= 50.0, "0 < accel <= 50 m/s²")?;
        check("dwa.alpha", d.alpha, d.alpha > 0.0 && d.alpha <= 100.0, "0 < alpha <= 100 rad/s²")?;
        for v in d.footprint {
            check("dwa.footprint", v, v > 0.0 && v < 10.0, "[length, width], each in (0, 10) m")?;
        }
        check("dwa.safety_margin", d.safety_margin, (0.0..=5.0).contains(&d.safety_margin), "0..=5 m")?;
        check("dwa.step_m", d.step_m, (0.0..=1.0).contains(&d.step_m), "0..=1 m (0: no step detection)")?;
        let r = d.raised_ground_m;
        check("dwa.raised_ground_m", r, (0.0..=1.0).contains(&r), "0..=1 m (0: no raised ground)")?;
        check("dwa.horizon_s", d.horizon_s, d.horizon_s > 0.0 && d.horizon_s <= 20.0, "0 < horizon <= 20 s")?;
        let c = &self.camera;
        check("camera.width", c.width as f64, c.width > 0 && c.width <= 8192, "1..=8192 px")?;
        check("camera.height", c.height as f64, c.height > 0 && c.height <= 8192, "1..=8192 px")?;
        let [fx, fy, cx, cy] = c.fx_fy_cx_cy;
        check("camera.fx_fy_cx_cy", fx, fx > 0.0 && fy > 0.0 && cx.is_finite() && cy.is_finite(), "fx, fy > 0")?;
        for v in c.distortion.iter().chain(&c.xyz).chain(&self.lidar.xyz) {
            check("camera.distortion / camera.xyz / lidar.xyz", *v, v.abs() < 100.0, "finite")?;
        }
        check("camera.pitch_down_deg", c.pitch_down_deg, c.pitch_down_deg.abs() < 90.0, "in (-90, 90) degrees")?;
        check("camera.yaw_deg", c.yaw_deg, c.yaw_deg.abs() <= 180.0, "in [-180, 180] degrees")?;
        self.validate_lidar()?;
        self.validate_planner()?;
        check(
            "camera.overlay_max_width",
            c.overlay_max_width as f64,
            (64..=8192).contains(&c.overlay_max_width),
            "64..=8192 px",
        )?;
        check("camera.jpeg_quality", c.jpeg_quality as f64, (1..=100).contains(&c.jpeg_quality), "1..=100")?;
        let s = &self.selector;
        check("selector.deadline_s", s.deadline_s, s.deadline_s > 0.0 && s.deadline_s <= 600.0, "0 < s <= 600")?;
        check(
            "selector.max_answer_age_s",
            s.max_answer_age_s,
            s.max_answer_age_s > 0.0 && s.max_answer_age_s <= 600.0,
            "0 < s <= 600",
        )?;
        let k = &self.candidates;
        check("candidates.generations", k.generations as f64, (1..=16).contains(&k.generations), "1..=16")?;
        check("candidates.max_age_s", k.max_age_s, k.max_age_s > 0.0 && k.max_age_s <= 600.0, "0 < s <= 600")?;
        check(
            "candidates.dedup_threshold_m",
            k.dedup_threshold_m,
            (0.0..=20.0).contains(&k.dedup_threshold_m),
            "0..=20 m",
        )?;
        check("candidates.max_count", k.max_count as f64, k.max_count <= 99, "0..=99 (0: no cap)")?;
        check(
            "candidates.pool_period_s",
            k.pool_period_s,
            (0.0..=60.0).contains(&k.pool_period_s),
            "0..=60 s (0: once per selection cycle)",
        )?;
        check(
            "candidates.clearance_contact_m",
            k.clearance_contact_m,
            (0.0..=5.0).contains(&k.clearance_contact_m),
            "0..=5 m",
        )?;
        check(
            "candidates.clearance_target_m",
            k.clearance_target_m,
            k.clearance_target_m >= k.clearance_contact_m && k.clearance_target_m <= 5.0,
            "at least candidates.clearance_contact_m, at most 5 m",
        )?;
        check(
            "candidates.clearance_max_detour",
            k.clearance_max_detour,
            (0.0..=10.0).contains(&k.clearance_max_detour),
            "0..=10 (0: cut, never replan)",
        )?;
        let w = &self.watchdog;
        let period = 1.0 / d.rate_hz;
        check(
            "watchdog.odometry_max_age_s",
            w.odometry_max_age_s,
            w.odometry_max_age_s >= period && w.odometry_max_age_s <= 10.0,
            "one control period ..= 10 s",
        )?;
        check(
            "watchdog.lidar_max_age_s",
            w.lidar_max_age_s,
            (0.05..=10.0).contains(&w.lidar_max_age_s),
            "0.05..=10 s",
        )?;
        check(
            "watchdog.camera_max_age_s",
            w.camera_max_age_s,
            (0.05..=60.0).contains(&w.camera_max_age_s),
            "0.05..=60 s",
        )?;
        check("watchdog.gps_max_age_s", w.gps_max_age_s, (0.1..=600.0).contains(&w.gps_max_age_s), "0.1..=600 s")?;
        check(
            "watchdog.fault_timeout_s",
            w.fault_timeout_s,
            (0.5..=3600.0).contains(&w.fault_timeout_s),
            "0.5..=3600 s",
        )?;
        check(
            "watchdog.perception_max_wait_s",
            w.perception_max_wait_s,
            (0.1..=600.0).contains(&w.perception_max_wait_s),
            "0.1..=600 s",
        )?;
        check("watchdog.stop_repeat_s", w.stop_repeat_s, (0.0..=10.0).contains(&w.stop_repeat_s), "0..=10 s")?;
        for (key, topic) in [
            ("topics.lidar", &self.topics.lidar),
            ("topics.camera", &self.topics.camera),
            ("topics.odometry", &self.topics.odometry),
            ("topics.command", &self.topics.command),
        ] {
            if !topic.starts_with('/') || topic.len() < 2 {
                return Err(HuskyError::ProfileValue {
                    key,
                    value: format!("{topic:?}"),
                    expected: "an absolute topic name",
                });
            }
        }
        Ok(())
    }

    fn validate_lidar(&self) -> Result<(), HuskyError> {
        let l = &self.lidar;
        check("lidar.yaw_deg", l.yaw_deg, l.yaw_deg.abs() <= 180.0, "in [-180, 180] degrees")?;
        check("lidar.roll_deg", l.roll_deg, l.roll_deg.abs() < 90.0, "in (-90, 90) degrees")?;
        check("lidar.pitch_deg", l.pitch_deg, l.pitch_deg.abs() < 90.0, "in (-90, 90) degrees")?;
        let [min, max] = l.range_m;
        check("lidar.range_m", min, min >= 0.0 && min < max, "[min, max] with 0 <= min < max")?;
        check("lidar.range_m", max, max > min && max <= 1000.0, "[min, max] with max <= 1000 m")?;
        check(
            "lidar.row_window_deg",
            l.row_window_deg,
            l.row_window_deg > 0.0 && l.row_window_deg <= 1.0,
            "in (0, 1] degrees",
        )?;
        let rings = &l.ring_elevations_deg;
        match l.model {
            LidarModel::Custom => {
                check(
                    "lidar.ring_elevations_deg",
                    rings.len() as f64,
                    (1..=512).contains(&rings.len()),
                    "1..=512 rings with model = \"custom\"",
                )?;
                for e in rings {
                    check("lidar.ring_elevations_deg", *e, e.abs() < 90.0, "each in (-90, 90) degrees")?;
                }
                let network = vltgs_cvae::RangeImageConfig::vlp16();
                if l.rings_per_row(&network).is_some_and(|per_row| per_row.iter().all(|c| *c == 0)) {
                    return Err(HuskyError::ProfileValue {
                        key: "lidar.ring_elevations_deg",
                        value: format!("{rings:?}"),
                        expected: "at least one ring within lidar.row_window_deg of a VLP-16 row (-15, -13, ..., 15 degrees)",
                    });
                }
            }
            _ if !rings.is_empty() => {
                return Err(HuskyError::ProfileValue {
                    key: "lidar.ring_elevations_deg",
                    value: format!("{rings:?}"),
                    expected: "empty unless model = \"custom\" (a preset has its own rings)",
                });
            }
            _ => {}
        }
        Ok(())
    }
}
