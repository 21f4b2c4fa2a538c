//! [`WorldConfig`]: the settings a world is built with, and the sensors it is sensed with.

use crate::camera::Camera;
use crate::error::{SimError, in_range};
use crate::lidar::Vlp16;
use vltgs_core::GeoFix;

/// Settings shared by every world.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldConfig {
    /// Cell size of the ground raster (classes, heights, colours), metres; ≤ 0.1 m.
    pub resolution: f64,
    /// Cell size of the reference-path planner's grid, metres.
    pub plan_resolution: f64,
    /// Where the world frame's origin is on Earth; the world frame is ENU (x east, y north).
    pub geo_origin: GeoFix,
    /// The sensors on the robot.
    pub lidar: Vlp16,
    /// The colour camera on the robot.
    pub camera: Camera,
}

impl Default for WorldConfig {
    fn default() -> Self {
        WorldConfig {
            resolution: 0.05,
            plan_resolution: 0.2,
            // a campus lawn in College Park, MD (the authors' university), sea level
            geo_origin: GeoFix { latitude_deg: 38.9869, longitude_deg: -76.9426, altitude_m: 0.0 },
            lidar: Vlp16::default(),
            camera: Camera::default(),
        }
    }
}

impl WorldConfig {
    /// Checks every number.
    pub fn validate(&self) -> Result<(), SimError> {
        in_range("ground raster resolution (m)", "in (0, 0.1] m", self.resolution, 1e-3, 0.1)?;
        in_range("planner resolution (m)", "in [resolution, 1] m", self.plan_resolution, self.resolution, 1.0)?;
        self.lidar.validate()?;
        self.camera.validate()?;
        Ok(())
    }
}
