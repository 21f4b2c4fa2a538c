use thiserror::Error;

/// Everything that can go wrong while building or sensing a simulated world.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum SimError {
    /// A parameter was NaN, infinite or outside its allowed range.
    #[error("{what} must be {expected} (got {value})")]
    InvalidParameter {
        /// Which parameter was bad (with its unit).
        what: &'static str,
        /// The allowed range, in words.
        expected: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A point that must lie on traversable ground (the goal, the start) does not.
    #[error("{what} at ({x:.2}, {y:.2}) m lies on {class}, which is not traversable")]
    NotTraversable {
        /// Which point ("goal", "start").
        what: &'static str,
        /// World x, metres.
        x: f64,
        /// World y, metres.
        y: f64,
        /// The class name under the point.
        class: &'static str,
    },
    /// The human-like planner found no route between the two points.
    #[error("no traversable route from ({from_x:.2}, {from_y:.2}) to ({to_x:.2}, {to_y:.2}) m")]
    NoRoute {
        /// Start x in the world frame, metres.
        from_x: f64,
        /// Start y in the world frame, metres.
        from_y: f64,
        /// Goal x in the world frame, metres.
        to_x: f64,
        /// Goal y in the world frame, metres.
        to_y: f64,
    },
    /// A scenario generator could not place its elements after many seeded attempts.
    #[error("scenario {scenario} could not be generated: {reason}")]
    Generation {
        /// The scenario's name.
        scenario: &'static str,
        /// Why, in words.
        reason: &'static str,
    },
    /// A scenario name that is not one of [`crate::ScenarioKind::NAMED`].
    #[error("unknown scenario {name:?} (flower_bed, curb, crosswalk, corner, campus or paper_route)")]
    UnknownScenario {
        /// The name given.
        name: String,
    },
    /// A value from vltgs-core was rejected.
    #[error(transparent)]
    Core(#[from] vltgs_core::CoreError),
}

/// Checks that `value` is finite and `> 0`.
pub(crate) fn positive(what: &'static str, value: f64) -> Result<f64, SimError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(SimError::InvalidParameter { what, expected: "finite and > 0", value })
    }
}

/// Checks that `value` is finite and `>= 0`.
pub(crate) fn non_negative(what: &'static str, value: f64) -> Result<f64, SimError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(SimError::InvalidParameter { what, expected: "finite and >= 0", value })
    }
}

/// Checks that `value` is finite and within `[lo, hi]`.
pub(crate) fn in_range(
    what: &'static str,
    expected: &'static str,
    value: f64,
    lo: f64,
    hi: f64,
) -> Result<f64, SimError> {
    if value.is_finite() && (lo..=hi).contains(&value) {
        Ok(value)
    } else {
        Err(SimError::InvalidParameter { what, expected, value })
    }
}
