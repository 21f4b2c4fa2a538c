//! Configuration, with Clearpath Husky A200 defaults and the PythonRobotics DWA scenario.

use vltgs_core::Pose2;

use crate::{DwaError, StepFilter};

/// Velocity and acceleration limits of a unicycle (differential/skid-steer) base.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VelocityLimits {
    /// Lowest forward speed, m/s (≤ 0; 0 forbids reversing).
    pub v_min: f64,
    /// Highest forward speed, m/s (≥ 0).
    pub v_max: f64,
    /// Highest yaw rate magnitude, rad/s (> 0).
    pub omega_max: f64,
    /// Highest change of forward speed, m/s² (> 0), both speeding up and braking.
    pub accel: f64,
    /// Highest change of yaw rate, rad/s² (> 0).
    pub alpha: f64,
}

/// The robot's outline in the robot frame (REP-103, origin at `base_link`), used for collision
/// checks. Obstacles are checked against this shape, not a bounding circle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Footprint {
    /// An axis-aligned rectangle: `front` metres ahead of the origin, `rear` metres behind it,
    /// `half_width` metres to each side.
    Rectangle {
        /// Distance from the origin to the front edge, metres (> -rear).
        front: f64,
        /// Distance from the origin to the rear edge, metres.
        rear: f64,
        /// Half of the width, metres (> 0).
        half_width: f64,
    },
    /// A disc of this radius (metres) centred on the origin.
    Circle {
        /// Radius, metres (> 0).
        radius: f64,
    },
}

impl Footprint {
    /// A rectangle of `length` x `width` metres centred on the origin.
    pub fn rectangle(length: f64, width: f64) -> Self {
        Footprint::Rectangle { front: length / 2.0, rear: length / 2.0, half_width: width / 2.0 }
    }

    /// Whether the point `(x, y)` (robot frame, metres) lies within the footprint grown by
    /// `margin` metres on every side.
    pub fn contains(&self, x: f64, y: f64, margin: f64) -> bool {
        match *self {
            Footprint::Rectangle { front, rear, half_width } => {
                x <= front + margin && x >= -rear - margin && y.abs() <= half_width + margin
            }
            Footprint::Circle { radius } => x.hypot(y) <= radius + margin,
        }
    }

    /// Radius of the smallest origin-centred disc that holds the footprint, metres.
    pub fn circumradius(&self) -> f64 {
        match *self {
            Footprint::Rectangle { front, rear, half_width } => front.abs().max(rear.abs()).hypot(half_width),
            Footprint::Circle { radius } => radius,
        }
    }

    fn validate(&self) -> Result<(), DwaError> {
        match *self {
            Footprint::Rectangle { front, rear, half_width } => {
                finite("footprint.front", front)?;
                finite("footprint.rear", rear)?;
                positive("footprint.half_width", half_width)?;
                if front + rear <= 0.0 {
                    return Err(DwaError::InvalidConfig {
                        field: "footprint.front + footprint.rear",
                        expected: "> 0 (a rectangle of positive length)",
                        value: front + rear,
                    });
                }
                Ok(())
            }
            Footprint::Circle { radius } => positive("footprint.radius", radius),
        }
    }
}

/// How LiDAR points become obstacles. A tilted mount is levelled with
/// [`LidarFilter::mount_roll_pitch`] before the height band is applied.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LidarFilter {
    /// Pose of the sensor in the robot frame (x, y in metres, yaw in radians).
    pub robot_from_lidar: Pose2,
    /// Height of the sensor origin above the ground under the robot, metres.
    pub lidar_height: f64,
    /// Points lower than this above the ground are ground returns and ignored, metres.
    pub min_height: f64,
    /// Points higher than this above the ground pass over the robot and are ignored, metres.
    pub max_height: f64,
    /// Drop points that fall inside the footprint at the robot's current pose (returns from the
    /// robot's own body, mast or payload).
    pub drop_self_returns: bool,
    /// Roll (about x) and pitch (about y) of the sensor on the robot, radians, applied before
    /// the yaw of `robot_from_lidar` (rotation `Rz(yaw) Ry(pitch) Rx(roll)`, fixed axes as in
    /// ROS and as the simulator mounts it). `[0, 0]`: level, the points are used as given.
    /// A 3° pitch puts ground returns 10 m away half a metre off the ground, so a tilted
    /// sensor left unlevelled fills the field with false obstacles.
    pub mount_roll_pitch: [f64; 2],
    /// Steps among the ground returns (curbs seen from the top or lower than `min_height`):
    /// their higher edge is kept as an obstacle ([`StepFilter`]; [`StepFilter::OFF`]: none).
    pub steps: StepFilter,
}

impl LidarFilter {
    /// This filter for a sensor at `robot_from_lidar` in the plane, `height_m` above the
    /// ground, tilted by `roll_pitch` (see [`LidarFilter::mount_roll_pitch`]).
    pub fn mounted(self, robot_from_lidar: Pose2, height_m: f64, roll_pitch: [f64; 2]) -> Self {
        LidarFilter { robot_from_lidar, lidar_height: height_m, mount_roll_pitch: roll_pitch, ..self }
    }
}

/// Weights of the built-in critics (dimensionless; each critic's cost is about 0..1, see
/// [`crate::critics`]). A weight of 0 keeps the critic's breakdown but not its influence.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CriticWeights {
    /// [`crate::critics::Clearance`]: keeps away from obstacles (collisions are rejected whatever
    /// the weight).
    pub clearance: f64,
    /// [`crate::critics::PathDistance`]: distance of the rollout's end to the path.
    pub path_distance: f64,
    /// [`crate::critics::PathAlign`]: heading of the rollout's end against the path tangent.
    pub path_align: f64,
    /// [`crate::critics::Progress`]: distance of the rollout's end to the look-ahead point.
    pub progress: f64,
    /// [`crate::critics::Speed`]: preference for driving at the top speed.
    pub speed: f64,
    /// [`crate::critics::Smoothness`]: change of command from the current velocity.
    pub smoothness: f64,
}

/// Everything the controller needs. [`Default`] is the Clearpath Husky A200 ([`DwaConfig::husky`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DwaConfig {
    /// Velocity and acceleration limits.
    pub limits: VelocityLimits,
    /// The robot outline.
    pub footprint: Footprint,
    /// An obstacle closer than this to the footprint counts as a collision, metres (≥ 0).
    pub safety_margin: f64,
    /// Time between two commands, seconds: the dynamic window is what the limits allow in it.
    pub control_period: f64,
    /// Time step of the rollouts, seconds.
    pub sim_dt: f64,
    /// How far ahead rollouts are simulated, seconds.
    pub horizon: f64,
    /// Forward-speed samples across the dynamic window (≥ 1).
    pub v_samples: usize,
    /// Yaw-rate samples across the dynamic window (≥ 1).
    pub omega_samples: usize,
    /// Cell size of the obstacle grid and distance field, metres.
    pub grid_resolution: f64,
    /// Clearance at and beyond which obstacles no longer cost anything, metres.
    pub clearance_influence: f64,
    /// Distance of the look-ahead point along the path, metres.
    pub lookahead: f64,
    /// How much of each rollout the path-distance critic measures, seconds (see
    /// [`crate::critics::PathDistance`]).
    pub path_span: f64,
    /// Distance to the path's end at which the path counts as done, metres.
    pub goal_tolerance: f64,
    /// Deceleration planned for the approach to the path's end, m/s² (≤ `limits.accel`).
    pub approach_decel: f64,
    /// Weights of the built-in critics.
    pub weights: CriticWeights,
    /// LiDAR mounting and filtering.
    pub lidar: LidarFilter,
}

impl Default for DwaConfig {
    fn default() -> Self {
        Self::husky()
    }
}

impl DwaConfig {
    /// Clearpath Husky A200 with a level LiDAR on top.
    ///
    /// Sources:
    /// - top speed 1.0 m/s, 990 mm x 670 mm outline, 130 mm ground clearance: Clearpath's
    ///   *Husky A200 User Manual*, "System Specifications"
    ///   (<https://docs.clearpathrobotics.com/docs_robots/outdoor_robots/husky/a200/user_manual_husky>);
    ///   Clearpath's own costmap footprint is the same box, ±0.5 m x ±0.33 m around `base_link`
    ///   (`husky/husky`, `husky_navigation/config/costmap_common.yaml`).
    /// - 2.5 m/s², 3.2 rad/s², 1.0 rad/s, no reversing, 0.2 m goal tolerance: the `DWAPlannerROS`
    ///   block Clearpath ships for the Husky (`husky/husky`, `husky_navigation/config/planner.yaml`:
    ///   `acc_lim_x`, `acc_lim_th`, `max_rot_vel`, `min_vel_x`, `xy_goal_tolerance`). The drive
    ///   controller itself allows more (3.0 m/s², 2.0 rad/s, 6.0 rad/s²:
    ///   `husky_control/config/control.yaml`).
    /// - 3 s horizon at 0.1 s, 10 Hz control: the figures, as in the PythonRobotics
    ///   example.
    /// - Our choices, not from a datasheet: 21 x 31 = 651 samples, 5 cm grid, 5 cm safety margin,
    ///   0.5 m clearance influence, 1 m look-ahead, path distance over the first 1 s (tuned on
    ///   the S-bend test: a 3 m look-ahead cuts its corners by 0.4 m), 1.0 m/s² approach deceleration, the LiDAR
    ///   0.6 m above the ground on `base_link`, a 0.15 m..1.2 m obstacle height band (just above
    ///   the 130 mm ground clearance, up to above the robot with its mast), and the weights.
    pub fn husky() -> Self {
        Self {
            limits: VelocityLimits { v_min: 0.0, v_max: 1.0, omega_max: 1.0, accel: 2.5, alpha: 3.2 },
            footprint: Footprint::rectangle(0.990, 0.670),
            safety_margin: 0.05,
            control_period: 0.1,
            sim_dt: 0.1,
            horizon: 3.0,
            v_samples: 21,
            omega_samples: 31,
            grid_resolution: 0.05,
            clearance_influence: 0.5,
            lookahead: 1.0,
            path_span: 1.0,
            goal_tolerance: 0.2,
            approach_decel: 1.0,
            weights: CriticWeights {
                clearance: 0.3,
                path_distance: 2.0,
                path_align: 0.4,
                progress: 1.0,
                speed: 0.4,
                smoothness: 0.05,
            },
            lidar: LidarFilter {
                robot_from_lidar: Pose2::IDENTITY,
                lidar_height: 0.6,
                min_height: 0.15,
                max_height: 1.2,
                drop_self_returns: true,
                mount_roll_pitch: [0.0, 0.0],
                steps: StepFilter::default(),
            },
        }
    }

    /// The scenario of PythonRobotics' `PathPlanning/DynamicWindowApproach/dynamic_window_approach.py`
    /// (Atsushi Sakai et al., <https://github.com/AtsushiSakai/PythonRobotics>): a disc robot of
    /// radius 1.0 m, -0.5..1.0 m/s, 40°/s, 0.2 m/s², 40°/s², 0.1 s steps, 3 s horizon, a goal
    /// reached within 1.0 m. Obstacles are points, so there is no safety margin and no height
    /// band (the LiDAR filter keeps everything from 0 m to 10 m). The sample counts (15 x 41)
    /// replace their 0.01 m/s and 0.1° resolutions.
    pub fn python_robotics() -> Self {
        let deg = std::f64::consts::PI / 180.0;
        Self {
            limits: VelocityLimits { v_min: -0.5, v_max: 1.0, omega_max: 40.0 * deg, accel: 0.2, alpha: 40.0 * deg },
            footprint: Footprint::Circle { radius: 1.0 },
            safety_margin: 0.0,
            control_period: 0.1,
            sim_dt: 0.1,
            horizon: 3.0,
            v_samples: 15,
            omega_samples: 41,
            grid_resolution: 0.05,
            clearance_influence: 1.0,
            lookahead: 3.0,
            path_span: 3.0,
            goal_tolerance: 1.0,
            approach_decel: 0.2,
            weights: CriticWeights {
                clearance: 0.5,
                path_distance: 0.2,
                path_align: 0.2,
                progress: 1.0,
                speed: 0.4,
                smoothness: 0.05,
            },
            lidar: LidarFilter {
                robot_from_lidar: Pose2::IDENTITY,
                lidar_height: 0.0,
                min_height: -10.0,
                max_height: 10.0,
                drop_self_returns: false,
                mount_roll_pitch: [0.0, 0.0],
                steps: StepFilter::OFF,
            },
        }
    }

    /// Number of rollout steps: `horizon / sim_dt`, rounded up.
    pub fn steps(&self) -> usize {
        ((self.horizon / self.sim_dt) - 1e-9).ceil().max(1.0) as usize
    }

    /// Farthest a rollout's origin can get from the start, metres.
    pub fn reach(&self) -> f64 {
        self.limits.v_max.max(-self.limits.v_min) * self.steps() as f64 * self.sim_dt
    }

    /// Checks every field; the planner and tracker call this when built.
    pub fn validate(&self) -> Result<(), DwaError> {
        let l = &self.limits;
        finite("limits.v_min", l.v_min)?;
        if l.v_min > 0.0 {
            return Err(bad("limits.v_min", "<= 0 (the robot must be able to stop)", l.v_min));
        }
        finite("limits.v_max", l.v_max)?;
        if l.v_max < 0.0 {
            return Err(bad("limits.v_max", ">= 0", l.v_max));
        }
        positive("limits.omega_max", l.omega_max)?;
        positive("limits.accel", l.accel)?;
        positive("limits.alpha", l.alpha)?;
        self.footprint.validate()?;
        non_negative("safety_margin", self.safety_margin)?;
        positive("control_period", self.control_period)?;
        positive("sim_dt", self.sim_dt)?;
        positive("horizon", self.horizon)?;
        if self.horizon / self.sim_dt > 1000.0 {
            return Err(bad("horizon / sim_dt", "<= 1000 steps", self.horizon / self.sim_dt));
        }
        if self.v_samples == 0 || self.v_samples > 1000 {
            return Err(bad("v_samples", "in 1..=1000", self.v_samples as f64));
        }
        if self.omega_samples == 0 || self.omega_samples > 1000 {
            return Err(bad("omega_samples", "in 1..=1000", self.omega_samples as f64));
        }
        positive("grid_resolution", self.grid_resolution)?;
        positive("clearance_influence", self.clearance_influence)?;
        let cells = 2.0 * self.grid_half_extent() / self.grid_resolution;
        if cells > 4096.0 {
            return Err(bad("grid_resolution", "coarse enough for at most 4096 x 4096 cells", self.grid_resolution));
        }
        positive("lookahead", self.lookahead)?;
        positive("path_span", self.path_span)?;
        positive("goal_tolerance", self.goal_tolerance)?;
        positive("approach_decel", self.approach_decel)?;
        let w = &self.weights;
        for (field, v) in [
            ("weights.clearance", w.clearance),
            ("weights.path_distance", w.path_distance),
            ("weights.path_align", w.path_align),
            ("weights.progress", w.progress),
            ("weights.speed", w.speed),
            ("weights.smoothness", w.smoothness),
        ] {
            non_negative(field, v)?;
        }
        let f = &self.lidar;
        if !f.robot_from_lidar.is_finite() {
            return Err(bad("lidar.robot_from_lidar", "finite", f64::NAN));
        }
        finite("lidar.lidar_height", f.lidar_height)?;
        finite("lidar.min_height", f.min_height)?;
        finite("lidar.max_height", f.max_height)?;
        if f.max_height <= f.min_height {
            return Err(bad("lidar.max_height", "> lidar.min_height", f.max_height));
        }
        f.steps.validate()
    }

    /// Half the side of the square obstacle grid around the robot, metres: anything farther
    /// cannot come within `clearance_influence` of the footprint during a rollout.
    pub(crate) fn grid_half_extent(&self) -> f64 {
        self.reach()
            + self.footprint.circumradius()
            + self.clearance_influence.max(self.safety_margin)
            + 2.0 * self.grid_resolution
    }
}

fn bad(field: &'static str, expected: &'static str, value: f64) -> DwaError {
    DwaError::InvalidConfig { field, expected, value }
}

fn finite(field: &'static str, v: f64) -> Result<(), DwaError> {
    if v.is_finite() { Ok(()) } else { Err(bad(field, "finite", v)) }
}

fn positive(field: &'static str, v: f64) -> Result<(), DwaError> {
    if v.is_finite() && v > 0.0 { Ok(()) } else { Err(bad(field, "finite and > 0", v)) }
}

fn non_negative(field: &'static str, v: f64) -> Result<(), DwaError> {
    if v.is_finite() && v >= 0.0 { Ok(()) } else { Err(bad(field, "finite and >= 0", v)) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_are_valid() {
        DwaConfig::husky().validate().unwrap();
        DwaConfig::python_robotics().validate().unwrap();
        assert_eq!(DwaConfig::husky().steps(), 30);
        assert!(DwaConfig::husky().v_samples * DwaConfig::husky().omega_samples >= 600);
    }

    #[test]
    fn husky_footprint_matches_datasheet() {
        let c = DwaConfig::husky();
        let Footprint::Rectangle { front, rear, half_width } = c.footprint else { panic!("rectangle") };
        assert!((front + rear - 0.990).abs() < 1e-12 && (2.0 * half_width - 0.670).abs() < 1e-12);
        assert!((c.footprint.circumradius() - 0.495f64.hypot(0.335)).abs() < 1e-12);
    }

    #[test]
    fn rejects_bad_fields_by_name() {
        let mut c = DwaConfig::husky();
        c.limits.accel = -1.0;
        assert!(matches!(c.validate(), Err(DwaError::InvalidConfig { field: "limits.accel", .. })));
        let mut c = DwaConfig::husky();
        c.limits.v_min = 0.2;
        assert!(matches!(c.validate(), Err(DwaError::InvalidConfig { field: "limits.v_min", .. })));
        let mut c = DwaConfig::husky();
        c.sim_dt = f64::NAN;
        assert!(matches!(c.validate(), Err(DwaError::InvalidConfig { field: "sim_dt", .. })));
        let mut c = DwaConfig::husky();
        c.v_samples = 0;
        assert!(c.validate().is_err());
        let mut c = DwaConfig::husky();
        c.lidar.max_height = 0.0;
        assert!(matches!(c.validate(), Err(DwaError::InvalidConfig { field: "lidar.max_height", .. })));
        let mut c = DwaConfig::husky();
        c.footprint = Footprint::Rectangle { front: 0.1, rear: -0.2, half_width: 0.3 };
        assert!(c.validate().is_err());
        let mut c = DwaConfig::husky();
        c.grid_resolution = 1e-4;
        assert!(matches!(c.validate(), Err(DwaError::InvalidConfig { field: "grid_resolution", .. })));
    }
}
