//! The robot profile: everything about one robot the loop needs, as TOML with Husky defaults.
//!
//! Every section and key is optional: a file overrides only what it names, the rest keeps the
//! Husky default ([`Profile::husky`]). Unknown keys are errors (a typo must not silently keep a
//! default), and so are values out of range; both name the key.

use std::path::Path;
use std::time::Duration;

use serde::{Deserialize, Serialize};
use vltgs_core::Pose2;
use vltgs_core::camera::{D435I_ON_HUSKY_PITCH_DOWN_DEG, D435I_ON_HUSKY_XYZ};
use vltgs_dwa::{DwaConfig, Footprint};
use vltgs_io::TopicMap;
use vltgs_overlay::{CameraModel, Intrinsics, PlumbBob, camera_from_mount};

use crate::HuskyError;

/// Image size of the default camera profile: the D435i preset's field of view at 640x360, the
/// colour stream's size the fixtures, the shipped learned selector and the simulator use.
const DEFAULT_IMAGE_SIZE: (u32, u32) = (640, 360);

mod candidates;
mod lidar;
mod planner;
mod provider;
mod selector;
mod validate;

pub use candidates::CandidateProfile;
pub use lidar::{LidarModel, LidarProfile};
pub use planner::PlannerProfile;
pub use provider::SelectorProvider;
pub use selector::{SelectorFallback, SelectorProfile};

/// A robot profile. [`Default`] is [`Profile::husky`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Profile {
    /// Free text naming the robot.
    pub name: String,
    /// The LiDAR: model (rings), range limits, mount.
    pub lidar: LidarProfile,
    /// The camera's intrinsics and mount.
    pub camera: CameraProfile,
    /// Controller limits and rate.
    pub dwa: DwaProfile,
    /// ROS 2 topic names.
    pub topics: TopicProfile,
    /// The selector (VLM or offline).
    pub selector: SelectorProfile,
    /// Pooling and de-duplication of candidates (Algorithm 1's t and d_t).
    pub candidates: CandidateProfile,
    /// How old each input may be before the loop stops trusting it.
    pub watchdog: WatchdogProfile,
    /// The fast planner between the selector and the DWA, the approach and the recovery.
    pub planner: PlannerProfile,
}

/// A pinhole camera (plumb_bob distortion) and its mount on `base_link`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CameraProfile {
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// Focal lengths and principal point `[fx, fy, cx, cy]`, pixels.
    pub fx_fy_cx_cy: [f64; 4],
    /// plumb_bob `[k1, k2, p1, p2, k3]`.
    pub distortion: [f64; 5],
    /// `[x, y, z]` of the lens in `base_link`, metres.
    pub xyz: [f64; 3],
    /// Downward pitch of the optical axis, degrees (positive looks down).
    pub pitch_down_deg: f64,
    /// Yaw of the optical axis, degrees (positive looks left).
    pub yaw_deg: f64,
    /// The overlay sent to the VLM is at most this wide, pixels.
    pub overlay_max_width: u32,
    /// JPEG quality of the overlay sent to the VLM, 1..=100.
    pub jpeg_quality: u8,
}

/// DWA limits and rate; the remaining DWA numbers are [`DwaConfig::husky`]'s.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DwaProfile {
    /// Control rate, Hz (the paper's 20 Hz).
    pub rate_hz: f64,
    /// Top forward speed, m/s.
    pub v_max: f64,
    /// Top yaw rate, rad/s.
    pub omega_max: f64,
    /// Linear acceleration limit, m/s².
    pub accel: f64,
    /// Angular acceleration limit, rad/s².
    pub alpha: f64,
    /// Footprint `[length, width]` centred on `base_link`, metres.
    pub footprint: [f64; 2],
    /// Obstacle clearance counted as collision, metres.
    pub safety_margin: f64,
    /// Rollout horizon, seconds.
    pub horizon_s: f64,
    /// Smallest jump between neighbouring ground returns that is a step (a curb seen from its
    /// top, or one lower than the height band's floor), metres; its higher edge becomes an
    /// obstacle (`vltgs_dwa::StepFilter`). 0 turns step detection off.
    pub step_m: f64,
    /// Highest that returns in the height band may lie and still be read as raised ground
    /// when level across rings (a sidewalk or a ramp's top seen from the road), metres
    /// (`vltgs_dwa::StepFilter::max_rise`); 0: every return in the band is an obstacle, as
    /// without step detection.
    pub raised_ground_m: f64,
}

/// ROS 2 topics, and how `cmd_vel` is typed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TopicProfile {
    /// `sensor_msgs/PointCloud2` of the LiDAR.
    pub lidar: String,
    /// Camera image (`sensor_msgs/CompressedImage` or `Image`).
    pub camera: String,
    /// `nav_msgs/Odometry`.
    pub odometry: String,
    /// `sensor_msgs/NavSatFix` of the robot.
    pub gps: String,
    /// Velocity command.
    pub command: String,
    /// Publish `cmd_vel` as `geometry_msgs/TwistStamped` (Clearpath Jazzy) instead of `Twist`.
    pub command_stamped: bool,
}

/// The loop's watchdogs: the age each input may reach before the robot brakes (odometry,
/// LiDAR, GPS) or the selector is no longer asked (camera), and how long a fault may last
/// before the run ends. Ages are measured from the arrival of the newest *valid* message.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WatchdogProfile {
    /// Odometry older than this brakes the robot, seconds (default: 3 control periods).
    pub odometry_max_age_s: f64,
    /// A LiDAR scan older than this brakes the robot (its obstacles are stale), seconds.
    pub lidar_max_age_s: f64,
    /// A camera image older than this is not shown to the selector; the shortest-to-goal
    /// heuristic decides instead, seconds.
    pub camera_max_age_s: f64,
    /// With a GPS goal, a fix older than this brakes the robot (the goal's direction is
    /// unknown), seconds.
    pub gps_max_age_s: f64,
    /// A braking fault that lasts this long ends the run (with a zero twist), seconds.
    pub fault_timeout_s: f64,
    /// The perception thread holding a frame this long without an answer (wedged in the
    /// generator, the clearance search or the overlay) brakes the robot until it answers,
    /// seconds.
    pub perception_max_wait_s: f64,
    /// How long the stop (zero twist) is repeated when the run ends, seconds (ROS 2 only:
    /// a best-effort subscriber may miss one message).
    pub stop_repeat_s: f64,
}

impl Default for WatchdogProfile {
    fn default() -> Self {
        WatchdogProfile {
            odometry_max_age_s: 0.15,
            lidar_max_age_s: 0.3,
            camera_max_age_s: 1.0,
            gps_max_age_s: 3.0,
            fault_timeout_s: 10.0,
            perception_max_wait_s: 2.0,
            stop_repeat_s: 0.5,
        }
    }
}

impl Default for Profile {
    fn default() -> Self {
        Self::husky()
    }
}

impl Default for CameraProfile {
    fn default() -> Self {
        // The workspace's one preset (`CameraModel::d435i_on_husky`, a RealSense D435i on the
        // front of a Husky) at `DEFAULT_IMAGE_SIZE`; a real unit's CameraInfo and TF replace it at
        // run time when a recording has them. (The simulator renders the same model: a test
        // checks that the two agree.)
        let preset = CameraModel::d435i_on_husky();
        let (width, height) = DEFAULT_IMAGE_SIZE;
        // A positive size cannot be refused; the full-size preset all the same if it were.
        let model = preset.resized(width, height).unwrap_or(preset);
        let k = model.intrinsics();
        let d = model.distortion();
        CameraProfile {
            width: k.width,
            height: k.height,
            fx_fy_cx_cy: [k.fx, k.fy, k.cx, k.cy],
            distortion: [d.k1, d.k2, d.p1, d.p2, d.k3],
            xyz: D435I_ON_HUSKY_XYZ,
            pitch_down_deg: D435I_ON_HUSKY_PITCH_DOWN_DEG,
            yaw_deg: 0.0,
            overlay_max_width: 1024,
            jpeg_quality: 85,
        }
    }
}

impl Default for DwaProfile {
    fn default() -> Self {
        let d = DwaConfig::husky();
        let (length, width) = match d.footprint {
            Footprint::Rectangle { front, rear, half_width } => (front + rear, 2.0 * half_width),
            Footprint::Circle { radius } => (2.0 * radius, 2.0 * radius),
        };
        DwaProfile {
            rate_hz: 20.0,
            v_max: d.limits.v_max,
            omega_max: d.limits.omega_max,
            accel: d.limits.accel,
            alpha: d.limits.alpha,
            footprint: [length, width],
            safety_margin: d.safety_margin,
            horizon_s: d.horizon,
            step_m: d.lidar.steps.min_step,
            raised_ground_m: d.lidar.steps.max_rise,
        }
    }
}

impl Default for TopicProfile {
    fn default() -> Self {
        let t = TopicMap::husky();
        TopicProfile {
            lidar: t.lidar,
            camera: t.camera,
            odometry: t.odometry,
            gps: t.gps,
            command: t.command,
            command_stamped: false,
        }
    }
}

impl Profile {
    /// A Clearpath Husky A200 with a Velodyne VLP-16 on top and a RealSense D435i at the front,
    /// as vltgs-sim models it; DWA limits of [`DwaConfig::husky`] at 20 Hz; the Husky topics of
    /// [`TopicMap::husky`]; the offline heuristic selector; t = 2, d_t = 1 m.
    pub fn husky() -> Self {
        Profile {
            name: "Clearpath Husky A200 (VLP-16, D435i)".into(),
            lidar: LidarProfile::default(),
            camera: CameraProfile::default(),
            dwa: DwaProfile::default(),
            topics: TopicProfile::default(),
            selector: SelectorProfile::default(),
            candidates: CandidateProfile::default(),
            watchdog: WatchdogProfile::default(),
            planner: PlannerProfile::default(),
        }
    }

    /// Parses a profile; keys not given keep the Husky default.
    pub fn from_toml_str(text: &str) -> Result<Self, HuskyError> {
        let profile: Profile =
            toml::from_str(text).map_err(|e| HuskyError::ProfileSyntax { path: None, message: e.to_string() })?;
        profile.validate()?;
        Ok(profile)
    }

    /// Reads a profile file.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, HuskyError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| HuskyError::file(path, e))?;
        Self::from_toml_str(&text).map_err(|e| match e {
            HuskyError::ProfileSyntax { message, .. } => {
                HuskyError::ProfileSyntax { path: Some(path.to_path_buf()), message }
            }
            other => other,
        })
    }

    /// The profile as TOML (every key, for a user to edit).
    pub fn to_toml_string(&self) -> String {
        // Every field is a plain number, string, bool or fixed array: serialising cannot fail.
        toml::to_string_pretty(self).unwrap_or_default()
    }

    /// Control period, seconds.
    pub fn control_period(&self) -> Duration {
        Duration::from_secs_f64(1.0 / self.dwa.rate_hz)
    }

    /// The DWA configuration: [`DwaConfig::husky`] with this profile's limits, rate and LiDAR mount.
    pub fn dwa_config(&self) -> DwaConfig {
        let mut c = DwaConfig::husky();
        let d = &self.dwa;
        c.limits.v_max = d.v_max;
        c.limits.omega_max = d.omega_max;
        c.limits.accel = d.accel;
        c.limits.alpha = d.alpha;
        c.footprint = Footprint::rectangle(d.footprint[0], d.footprint[1]);
        c.safety_margin = d.safety_margin;
        c.horizon = d.horizon_s;
        c.control_period = 1.0 / d.rate_hz;
        let roll_pitch = [self.lidar.roll_deg.to_radians(), self.lidar.pitch_deg.to_radians()];
        c.lidar = c.lidar.mounted(self.robot_from_lidar(), self.lidar.xyz[2], roll_pitch);
        c.lidar.steps.min_step = d.step_m;
        c.lidar.steps.max_rise = d.raised_ground_m;
        c
    }

    /// `robot_from_lidar` in the plane.
    pub fn robot_from_lidar(&self) -> Pose2 {
        Pose2::new(self.lidar.xyz[0], self.lidar.xyz[1], self.lidar.yaw_deg.to_radians())
    }

    /// The camera model for overlays (the workspace's one model, `vltgs_core::camera`, built
    /// from this section's numbers).
    pub fn camera_model(&self) -> Result<CameraModel, HuskyError> {
        let c = &self.camera;
        let [fx, fy, cx, cy] = c.fx_fy_cx_cy;
        let [k1, k2, p1, p2, k3] = c.distortion;
        let camera_from_robot =
            camera_from_mount(c.xyz[0], c.xyz[1], c.xyz[2], 0.0, c.pitch_down_deg.to_radians(), c.yaw_deg.to_radians());
        Ok(CameraModel::new(
            Intrinsics { fx, fy, cx, cy, width: c.width, height: c.height },
            PlumbBob { k1, k2, p1, p2, k3 },
            camera_from_robot,
        )?)
    }

    /// The topic map for recordings and the live robot.
    pub fn topic_map(&self) -> TopicMap {
        let t = &self.topics;
        TopicMap {
            lidar: t.lidar.clone(),
            camera: t.camera.clone(),
            odometry: t.odometry.clone(),
            gps: t.gps.clone(),
            command: t.command.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn husky_round_trips_through_toml() {
        let p = Profile::husky();
        let text = p.to_toml_string();
        assert_eq!(Profile::from_toml_str(&text).unwrap(), p);
        assert!((p.dwa_config().control_period - 0.05).abs() < 1e-12);
    }

    #[test]
    fn the_shipped_husky_toml_is_the_default() {
        // crates/vltgs-husky/husky.toml, written by `--example print_profile`.
        assert_eq!(Profile::from_toml_str(include_str!("../../husky.toml")).unwrap(), Profile::husky());
    }

    #[test]
    fn a_partial_file_overrides_only_its_keys() {
        let p = Profile::from_toml_str("[dwa]\nv_max = 0.5\n[topics]\ncommand_stamped = true\n").unwrap();
        assert_eq!(p.dwa.v_max, 0.5);
        assert!(p.topics.command_stamped);
        assert_eq!(p.dwa.rate_hz, 20.0);
        assert_eq!(p.camera, CameraProfile::default());
    }

    #[test]
    fn errors_name_the_key() {
        let e = Profile::from_toml_str("[dwa]\nv_maxx = 0.5\n").unwrap_err().to_string();
        assert!(e.contains("v_maxx"), "{e}");
        let e = Profile::from_toml_str("[dwa]\nv_max = -1.0\n").unwrap_err().to_string();
        assert!(e.contains("dwa.v_max"), "{e}");
        let e = Profile::from_toml_str("[camera]\nwidth = \"wide\"\n").unwrap_err().to_string();
        assert!(e.contains("width"), "{e}");
        let e = Profile::from_toml_str("[selector]\nprovider = \"magic\"\n").unwrap_err().to_string();
        assert!(e.contains("selector.provider"), "{e}");
    }

    #[test]
    fn lidar_keys_are_checked() {
        let p = Profile::from_toml_str("[lidar]\nmodel = \"HDL-64E\"\n").unwrap();
        assert_eq!(p.lidar.model, LidarModel::Hdl64e);
        let e = Profile::from_toml_str("[lidar]\nmodel = \"HDL-65E\"\n").unwrap_err().to_string();
        assert!(e.contains("HDL-65E") && e.contains("HDL-64E"), "{e}");
        let custom = Profile::from_toml_str("[lidar]\nmodel = \"custom\"\nring_elevations_deg = [-15.0, -5.0, 5.0]\n");
        assert_eq!(custom.unwrap().lidar.ring_elevations_deg(), Some(vec![-15.0, -5.0, 5.0]));
        for (text, key) in [
            ("model = \"custom\"\n", "lidar.ring_elevations_deg"),
            ("model = \"custom\"\nring_elevations_deg = [40.0, 45.0]\n", "lidar.ring_elevations_deg"),
            ("ring_elevations_deg = [1.0]\n", "lidar.ring_elevations_deg"),
            ("range_m = [5.0, 2.0]\n", "lidar.range_m"),
            ("row_window_deg = 3.0\n", "lidar.row_window_deg"),
            ("pitch_deg = 95.0\n", "lidar.pitch_deg"),
        ] {
            let e = Profile::from_toml_str(&format!("[lidar]\n{text}")).unwrap_err().to_string();
            assert!(e.contains(key), "{text}: {e}");
        }
        // The shipped rigs' profiles load.
        for file in ["kitti_hdl64e.toml", "nuscenes_hdl32e.toml"] {
            let p = Profile::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles").join(file)).unwrap();
            assert_ne!(p.lidar.model, LidarModel::Vlp16, "{file}");
        }
    }

    #[test]
    fn every_duration_rate_and_limit_is_bounded() {
        // Each of these once passed validation and could overflow a Duration or an Instant.
        for (section, key, value) in [
            ("dwa", "rate_hz", "1e20"),
            ("dwa", "omega_max", "1e20"),
            ("dwa", "accel", "1e20"),
            ("dwa", "alpha", "1e20"),
            ("dwa", "safety_margin", "1e20"),
            ("dwa", "horizon_s", "1e20"),
            ("dwa", "step_m", "2.0"),
            ("dwa", "step_m", "-0.1"),
            ("dwa", "raised_ground_m", "1.5"),
            ("dwa", "raised_ground_m", "-0.1"),
            ("selector", "deadline_s", "1e20"),
            ("selector", "max_answer_age_s", "1e20"),
            ("candidates", "max_age_s", "1e20"),
            ("candidates", "dedup_threshold_m", "1e20"),
            ("candidates", "max_count", "100000"),
            ("candidates", "pool_period_s", "1e20"),
            ("camera", "overlay_max_width", "100000"),
        ] {
            let e = Profile::from_toml_str(&format!("[{section}]\n{key} = {value}\n")).unwrap_err().to_string();
            assert!(e.contains(&format!("{section}.{key}")), "{section}.{key}: {e}");
        }
        // The largest accepted values build a loop configuration without overflowing.
        let p = Profile::from_toml_str(
            "[dwa]\nrate_hz = 200.0\nhorizon_s = 20.0\n[selector]\ndeadline_s = 600.0\nmax_answer_age_s = 600.0\n\
             [candidates]\nmax_age_s = 600.0\n",
        )
        .unwrap();
        let c = crate::LoopConfig::from_profile(&p, std::time::Duration::MAX);
        assert_eq!(c.max_answer_age, std::time::Duration::from_secs(600));
    }

    #[test]
    fn camera_matches_the_simulator() {
        // The default profile is the simulator's camera: the one preset, resized to 640x360.
        let sim = vltgs_sim::Camera::default().model;
        let model = Profile::husky().camera_model().unwrap();
        assert_eq!(model.intrinsics(), sim.intrinsics());
        assert_eq!(model.distortion(), sim.distortion());
        let mount = (model.robot_from_camera().to_homogeneous() - sim.robot_from_camera().to_homogeneous()).abs().max();
        assert!(mount < 1e-12, "mounts differ by {mount}");
        // Ground points land on the same pixel in both.
        for p in [[2.0, 0.0, 0.0], [5.0, 0.5, 0.0], [12.0, -3.0, 0.0]] {
            let p = nalgebra::Point3::new(p[0], p[1], p[2]);
            let (a, b) = (model.project(&p).unwrap(), sim.project(&p).unwrap());
            assert!((a - b).norm() < 1e-9, "{a:?} {b:?}");
        }
    }
}
