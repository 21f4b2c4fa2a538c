//! Steps in the ground that the height band cannot see: a curb seen from its top (the road
//! lies *below* the robot's ground, so every return there reads as ground) or from below when
//! it is lower than the band's floor (a 0.12 m curb under a 0.15 m floor). Both are ground
//! returns whose neighbours, along a ring or across rings, sit a step higher or lower; the
//! higher return of such a pair is the edge the robot must not cross, so it becomes an obstacle.
//!
//! The same view tells **raised ground** from obstacles: a sidewalk 0.18 m above the road, or the
//! upper half of a curb ramp, lies inside the height band when the robot stands on the road, so
//! the band alone walls the robot off the sidewalk it must reach. A return in the band no
//! higher than [`StepFilter::max_rise`] that lies on a walkable surface across rings (the ring
//! above or below, in the same azimuth bin, at least 0.1 m farther or nearer, no steeper than
//! [`StepFilter::max_slope`] from it and less than two steps higher or lower) is ground; a
//! post or a wall, whose rings stack at one range, is not.
//! Raised ground then takes part in the step test like the rest: the sidewalk's first return
//! past the curb is the higher side of a step and stays an obstacle.
//!
//! Neighbours come from an organised view of the scan (ring x azimuth bin, the nearest return
//! per cell), so the order of the points in the cloud does not matter; rings are ordered by
//! their mean elevation, so neither does the driver's ring numbering. A cloud without ring
//! numbers (`LidarPoint::ring == None`) is not tested.
//!
//! ```
//! use vltgs_dwa::StepFilter;
//! let steps = StepFilter::default();
//! assert!(steps.is_on() && steps.validate().is_ok());
//! assert!(!StepFilter::OFF.is_on());
//! ```

use crate::DwaError;

/// Azimuth bins of the organised view: 0.4°, twice a VLP-16's 0.2° firing step at 10 Hz, so
/// every bin of a ring holds a return and neighbouring bins are a few centimetres apart near
/// the robot.
const AZIMUTH_BINS: usize = 900;
/// Rings beyond this are not organised (no spinning LiDAR has more than 128).
const MAX_RINGS: usize = 128;
/// Raised ground's ring neighbour lies at least this far from it in the plane, metres: rings
/// that stack at one range hit something upright.
const RAISED_MIN_RUN_M: f64 = 0.1;

/// How ground returns become step edges (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepFilter {
    /// Smallest height difference between neighbouring ground returns that counts as a step,
    /// metres; 0 turns the detector off. 0.07 m: a Husky climbs less, curbs are 0.10-0.20 m,
    /// and a VLP-16's 2-3 cm range noise moves a ground return's height by under 1 cm.
    pub min_step: f64,
    /// Steepest rise over run between neighbouring rings that is still walkable ground (a
    /// ramp); a larger difference over a longer run is a slope, not a step. 0.25 (wheelchair
    /// ramps are at most 1:8 = 0.125). Along a ring neighbours are centimetres apart on any
    /// walkable ground, so there a jump of `min_step` is a step whatever the run.
    pub max_slope: f64,
    /// Farthest apart two returns may lie in the plane to count as neighbours, metres. Across
    /// rings the gap grows with range (about 0.5 m at 3 m on a VLP-16 0.7 m up, 1.3 m at 5 m);
    /// along a ring a drop's lower return lands up to a metre beyond the edge.
    pub max_gap: f64,
    /// Returns farther than this from the sensor in the plane are not tested, metres (beyond,
    /// the rings are too far apart to tell a step from a slope).
    pub max_range: f64,
    /// Highest a return in the height band may lie above the robot's ground and still be
    /// raised ground when it is level across rings (see the module docs), metres; 0: every
    /// return in the band is an obstacle. 0.3: above the highest curb (0.20 m) and a ramp's
    /// top, below a bench's seat.
    pub max_rise: f64,
}

impl Default for StepFilter {
    fn default() -> Self {
        StepFilter { min_step: 0.07, max_slope: 0.15, max_gap: 1.5, max_range: 10.0, max_rise: 0.3 }
    }
}

impl StepFilter {
    /// No step detection: only the height band decides.
    pub const OFF: StepFilter =
        StepFilter { min_step: 0.0, max_slope: 0.25, max_gap: 1.5, max_range: 10.0, max_rise: 0.0 };

    /// Whether the detector runs.
    pub fn is_on(&self) -> bool {
        self.min_step > 0.0
    }

    /// Checks every number (names as in [`crate::DwaConfig`]'s `lidar.steps`).
    pub fn validate(&self) -> Result<(), DwaError> {
        let bad = |field: &'static str, expected: &'static str, value: f64| DwaError::InvalidConfig {
            field,
            expected,
            value,
        };
        if !(self.min_step.is_finite() && (0.0..=1.0).contains(&self.min_step)) {
            return Err(bad("lidar.steps.min_step", "in [0, 1] m (0: off)", self.min_step));
        }
        if !(self.max_slope.is_finite() && self.max_slope > 0.0 && self.max_slope <= 10.0) {
            return Err(bad("lidar.steps.max_slope", "in (0, 10]", self.max_slope));
        }
        if !(self.max_gap.is_finite() && self.max_gap > 0.0 && self.max_gap <= 10.0) {
            return Err(bad("lidar.steps.max_gap", "in (0, 10] m", self.max_gap));
        }
        if !(self.max_range.is_finite() && self.max_range > 0.0 && self.max_range <= 100.0) {
            return Err(bad("lidar.steps.max_range", "in (0, 100] m", self.max_range));
        }
        if !(self.max_rise.is_finite() && (0.0..=1.0).contains(&self.max_rise)) {
            return Err(bad("lidar.steps.max_rise", "in [0, 1] m (0: no raised ground)", self.max_rise));
        }
        Ok(())
    }
}

/// One return as the detector needs it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Sample {
    /// Position in the robot frame, metres.
    pub x: f64,
    /// Position in the robot frame, metres.
    pub y: f64,
    /// Height above the ground under the robot (levelled), metres.
    pub z: f64,
    /// Distance from the sensor in the plane, metres.
    pub range_xy: f64,
    /// Azimuth in the sensor frame, radians.
    pub azimuth: f64,
    /// Elevation in the sensor frame, radians.
    pub elevation: f64,
    /// Ring number as the driver gave it.
    pub ring: u16,
    /// What the height band made of it.
    pub kind: SampleKind,
}

/// A return's place against the height band, before the step test.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum SampleKind {
    /// Below the band's floor: ground, tested for steps.
    Ground,
    /// In the band, no higher than [`StepFilter::max_rise`]: raised ground when level across
    /// rings, else an obstacle.
    Low,
}

/// The organised view's azimuth bin of `azimuth` (radians).
fn bin_of(azimuth: f64) -> usize {
    let turn = (azimuth / std::f64::consts::TAU).rem_euclid(1.0);
    ((turn * AZIMUTH_BINS as f64) as usize).min(AZIMUTH_BINS - 1)
}

/// How many of a scan's samples [`mark_steps`] made what.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct Marked {
    /// Ground or raised-ground samples marked as the higher side of a step.
    pub steps: usize,
    /// [`SampleKind::Low`] samples read as raised ground (and not a step's edge).
    pub raised: usize,
}

/// Sets `obstacle[i]` for every ground sample that is the higher side of a step and every
/// [`SampleKind::Low`] sample that is not raised ground or is a step's edge.
pub(crate) fn mark_steps(samples: &[Sample], filter: &StepFilter, obstacle: &mut Vec<bool>) -> Marked {
    obstacle.clear();
    obstacle.resize(samples.len(), false);
    if !filter.is_on() || samples.is_empty() {
        for (o, s) in obstacle.iter_mut().zip(samples) {
            *o = s.kind == SampleKind::Low;
        }
        return Marked::default();
    }
    // Rings ordered by mean elevation: drivers number them differently (a VLP-16's laser ids
    // interleave -15°, +1°, -13°, ...).
    let mut elevation_sum = vec![(0.0f64, 0usize); MAX_RINGS];
    for s in samples {
        if let Some(e) = elevation_sum.get_mut(s.ring as usize) {
            e.0 += s.elevation;
            e.1 += 1;
        }
    }
    let mut order: Vec<usize> = (0..MAX_RINGS).filter(|&r| elevation_sum[r].1 > 0).collect();
    order.sort_by(|&a, &b| {
        let mean = |r: usize| elevation_sum[r].0 / elevation_sum[r].1 as f64;
        mean(a).total_cmp(&mean(b))
    });
    let mut row_of = vec![usize::MAX; MAX_RINGS];
    for (row, &ring) in order.iter().enumerate() {
        row_of[ring] = row;
    }
    // The organised view: the nearest tested return per (row, azimuth bin); u32::MAX = none.
    let rows = order.len();
    let mut cell = vec![u32::MAX; rows * AZIMUTH_BINS];
    for (i, s) in samples.iter().enumerate() {
        if s.range_xy > filter.max_range || (s.ring as usize) >= MAX_RINGS {
            continue;
        }
        let c = &mut cell[row_of[s.ring as usize] * AZIMUTH_BINS + bin_of(s.azimuth)];
        if *c == u32::MAX || samples[*c as usize].range_xy > s.range_xy {
            *c = i as u32;
        }
    }
    // Raised ground: a low return level with the ring above or below it in its bin. Decided
    // before the step test so that the test sees the raised surface as ground. A low return
    // beyond the range keeps the band's verdict: an obstacle.
    let mut ground: Vec<bool> = samples.iter().map(|s| s.kind == SampleKind::Ground).collect();
    for row in 0..rows {
        for bin in 0..AZIMUTH_BINS {
            let a = cell[row * AZIMUTH_BINS + bin];
            if a == u32::MAX || samples[a as usize].kind != SampleKind::Low {
                continue;
            }
            let p = &samples[a as usize];
            let level = [row.wrapping_sub(1), row + 1].into_iter().filter(|&r| r < rows).any(|r| {
                let b = cell[r * AZIMUTH_BINS + bin];
                b != u32::MAX && {
                    let q = &samples[b as usize];
                    let gap = (q.x - p.x).hypot(q.y - p.y);
                    // No steeper than a ramp and less than two steps apart in height, not
                    // stacked at one range (a post, a wall), and near enough that little can
                    // hide between.
                    let dz = (q.z - p.z).abs();
                    dz < filter.max_slope * gap
                        && dz < 2.0 * filter.min_step
                        && gap >= RAISED_MIN_RUN_M
                        && gap <= 2.0 * filter.max_gap
                }
            });
            ground[a as usize] = level && p.z <= filter.max_rise;
        }
    }
    // The other returns of a cell (two firings per bin) share its holder's verdict when level
    // with it.
    for (i, s) in samples.iter().enumerate() {
        if s.kind != SampleKind::Low || ground[i] || s.range_xy > filter.max_range || (s.ring as usize) >= MAX_RINGS {
            continue;
        }
        let holder = cell[row_of[s.ring as usize] * AZIMUTH_BINS + bin_of(s.azimuth)];
        if holder != u32::MAX && holder as usize != i && ground[holder as usize] {
            let h = &samples[holder as usize];
            ground[i] = (h.z - s.z).abs() < 0.5 * filter.min_step && s.z <= filter.max_rise;
        }
    }
    for (o, (s, g)) in obstacle.iter_mut().zip(samples.iter().zip(&ground)) {
        *o = s.kind == SampleKind::Low && !g;
    }
    // `slope`: across rings a slope's returns are far apart anyway, so a step must also be
    // steeper than a ramp; along a ring neighbours are centimetres apart on any walkable
    // ground, and a step shows as a jump (a drop's lower return lands far beyond the edge, so
    // no slope test there).
    let mut marked = Marked::default();
    let mut test = |a: u32, b: u32, slope: bool, obstacle: &mut Vec<bool>| {
        if !(ground[a as usize] && ground[b as usize]) {
            return;
        }
        let (p, q) = (&samples[a as usize], &samples[b as usize]);
        let dz = q.z - p.z;
        let gap = (q.x - p.x).hypot(q.y - p.y);
        if dz.abs() >= filter.min_step && gap <= filter.max_gap && (!slope || dz.abs() >= filter.max_slope * gap) {
            let higher = if dz > 0.0 { b } else { a } as usize;
            if !obstacle[higher] {
                obstacle[higher] = true;
                marked.steps += 1;
            }
        }
    };
    for row in 0..rows {
        for bin in 0..AZIMUTH_BINS {
            let a = cell[row * AZIMUTH_BINS + bin];
            if a == u32::MAX {
                continue;
            }
            // Along the ring: the next occupied bin within two (a dropout or a noisy return
            // may leave one empty).
            for skip in 1..=2 {
                let b = cell[row * AZIMUTH_BINS + (bin + skip) % AZIMUTH_BINS];
                if b != u32::MAX {
                    test(a, b, false, obstacle);
                    break;
                }
            }
            // Across rings: the ring above in the same bin.
            if row + 1 < rows {
                let b = cell[(row + 1) * AZIMUTH_BINS + bin];
                if b != u32::MAX {
                    test(a, b, true, obstacle);
                }
            }
        }
    }
    // Raised ground that no step claimed as its edge.
    marked.raised = samples
        .iter()
        .zip(&ground)
        .zip(obstacle.iter())
        .filter(|((s, g), o)| s.kind == SampleKind::Low && **g && !**o)
        .count();
    marked
}
