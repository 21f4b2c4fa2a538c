//! Candidate generators: the first half of every method (the selector is the second).
//!
//! | generator | method | what it proposes |
//! |---|---|---|
//! | [`CvaeSingle`] | MTG | the CVAE's K = 5 paths of the current frame, in goal order |
//! | [`CvaePooled`] | VL-TGS | Algorithm 1: the CVAE paths of the last t = 2 generations moved into the current frame by odometry, de-duplicated (Hausdorff > d_t), ordered by end-to-goal distance, numbered 0..n |
//! | [`RandomStraight`] | PIVOT-style | 10 endpoints drawn uniformly 5-15 m ahead within the camera's field of view, joined to the robot by straight lines; optionally PIVOT's iterative refit |
//! | [`crate::ConvoiCells`] | CoNVOI-style | numbered cells ahead that the frame's LiDAR scans show free of obstacles ([`crate::lidar_obstacles`]); a candidate is one or two of them joined by straight lines in order of distance |
//! | [`ConstantFan`] | constant fan (generator ablation) | five straight lines over ±40°, the same on every frame |
//!
//! Every generator sees only the frame's [`Observation`] (sensors, odometry, goal), never the
//! simulator's ground truth.

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use vltgs_candidates::{BufferConfig, CandidateBuffer, ClearanceConfig, ShortlistConfig, keep_clear, order_by_goal};
use vltgs_core::{Path2, Point2};

use crate::{EvalError, Observation};

/// The CVAE's paths for a frame, computed once and shared by every CVAE-based method.
#[derive(Debug, Clone, Default)]
pub struct CvaeOutputs {
    /// The current generation (robot frame now).
    pub now: Vec<Path2>,
    /// The previous generation (robot frame then, [`crate::PastGeneration`]).
    pub previous: Vec<Path2>,
}

impl CvaeOutputs {
    /// Runs `cvae` on the frame's current and previous generation, each kept clear of its own
    /// newest scan's obstacles with `clearance` ([`vltgs_candidates::keep_clear`] on
    /// [`crate::lidar_obstacles_of`], as the live loop does) unless it is `None`.
    pub fn of(
        obs: &Observation<'_>,
        cvae: &vltgs_cvae::Generator,
        clearance: Option<&ClearanceConfig>,
    ) -> Result<Self, EvalError> {
        let now = cvae.generate(&obs.clouds()[..], obs.velocities)?;
        let previous = cvae.generate(&obs.previous.scans[..], &obs.previous.velocities)?;
        let Some(config) = clearance else {
            return Ok(CvaeOutputs { now, previous });
        };
        let clear = |paths: Vec<Path2>, cloud: Option<&vltgs_core::PointCloud>| -> Result<Vec<Path2>, EvalError> {
            let field = crate::lidar_obstacles_of(cloud, obs.lidar)?;
            Ok(keep_clear(&paths, |p| field.interpolated_distance_at(p.x, p.y), config)?.paths)
        };
        Ok(CvaeOutputs {
            now: clear(now, obs.scans.last().map(|s| &s.cloud))?,
            previous: clear(previous, obs.previous.scans.last())?,
        })
    }
}

/// What a generator proposes for one frame. Candidate `k` has id `k`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CandidateSet {
    /// The candidate paths, robot frame, metres, origin excluded.
    pub paths: Vec<Path2>,
    /// CoNVOI-style only: the numbered ground points a VLM is shown instead of lines (robot
    /// frame); `sequences[k]` lists the marks candidate `k` passes, nearest first.
    pub marks: Vec<Point2>,
    /// See `marks`; empty for line candidates.
    pub sequences: Vec<Vec<usize>>,
}

impl CandidateSet {
    /// Renumbers the candidates by the distance of their last waypoint to `goal` (stable: ties
    /// keep their order), and the marks likewise by their own distance to it, as VL-TGS numbers
    /// its candidates ("the lowest number indicates the shortest path to the goal", the paper's
    /// prompt); the selectors' ties to the lower id then favour the goal.
    pub fn order_by_goal(mut self, goal: &Point2) -> Self {
        let mut order: Vec<usize> = (0..self.paths.len()).collect();
        order.sort_by(|&a, &b| goal_distance(&self.paths[a], goal).total_cmp(&goal_distance(&self.paths[b], goal)));
        self.paths = order.iter().map(|&i| self.paths[i].clone()).collect();
        if !self.sequences.is_empty() {
            self.sequences = order.iter().map(|&i| self.sequences[i].clone()).collect();
            let mut marks: Vec<usize> = (0..self.marks.len()).collect();
            marks.sort_by(|&a, &b| (self.marks[a] - goal).norm().total_cmp(&(self.marks[b] - goal).norm()));
            let mut new_id = vec![0; marks.len()];
            for (new, &old) in marks.iter().enumerate() {
                new_id[old] = new;
            }
            self.marks = marks.iter().map(|&i| self.marks[i]).collect();
            for seq in &mut self.sequences {
                seq.iter_mut().for_each(|m| *m = new_id[*m]);
            }
        }
        self
    }

    /// How many candidates.
    pub fn len(&self) -> usize {
        self.paths.len()
    }

    /// Whether there is none.
    pub fn is_empty(&self) -> bool {
        self.paths.is_empty()
    }
}

/// The distance from a path's last waypoint to `goal`, metres (the heuristic's key).
pub fn goal_distance(path: &Path2, goal: &Point2) -> f64 {
    path.last().map_or(f64::INFINITY, |p| (p - goal).norm())
}

/// Proposes candidate trajectories for a frame.
pub trait CandidateGenerator: Send + Sync {
    /// A short name (`cvae`, `cvae-t2`, `random-straight`, `convoi-cells`).
    fn name(&self) -> String;

    /// The sensors it uses, as Table I's Input column: `L` (LiDAR), `I` (image), `I+L`.
    fn input(&self) -> &'static str;

    /// The candidates for the frame seen as `obs`. `cvae` holds the CVAE's paths when the harness ran it;
    /// `rng` is seeded from the frame and the generator's name, so two methods sharing a
    /// generator see the same candidates.
    fn propose(
        &self,
        obs: &Observation<'_>,
        cvae: &CvaeOutputs,
        rng: &mut ChaCha8Rng,
    ) -> Result<CandidateSet, EvalError>;

    /// Whether the harness must run the CVAE for this generator.
    fn needs_cvae(&self) -> bool {
        false
    }

    /// Iterative refinement (PIVOT): after the selector chose `chosen` in round `round` (0 =
    /// the first proposal), new candidates, or `None` when done (the default: one round).
    fn refine(
        &self,
        _obs: &Observation<'_>,
        _chosen: &Path2,
        _round: usize,
        _rng: &mut ChaCha8Rng,
    ) -> Option<Result<CandidateSet, EvalError>> {
        None
    }
}

/// MTG's generator: the current frame's CVAE paths, sorted by goal distance (no pooling, no
/// dedup).
#[derive(Debug, Clone, Copy, Default)]
pub struct CvaeSingle;

impl CandidateGenerator for CvaeSingle {
    fn name(&self) -> String {
        "cvae".into()
    }
    fn input(&self) -> &'static str {
        "L"
    }
    fn needs_cvae(&self) -> bool {
        true
    }
    fn propose(
        &self,
        obs: &Observation<'_>,
        cvae: &CvaeOutputs,
        _: &mut ChaCha8Rng,
    ) -> Result<CandidateSet, EvalError> {
        let ordered = order_by_goal(cvae.now.clone(), obs.goal, None)?;
        Ok(CandidateSet { paths: ordered.into_iter().map(|c| c.path).collect(), ..CandidateSet::default() })
    }
}

/// VL-TGS's generator, the paper's Algorithm 1 up to the image: pool t generations (default 2),
/// dedup, order, number, via `vltgs-candidates`.
#[derive(Debug, Clone, Copy, Default)]
pub struct CvaePooled {
    /// The pooling buffer (generations, age limit, trimming of passed waypoints).
    pub buffer: BufferConfig,
    /// Dedup threshold d_t and the cap on the count.
    pub shortlist: ShortlistConfig,
}

impl CandidateGenerator for CvaePooled {
    fn name(&self) -> String {
        format!("cvae-t{}", self.buffer.generations)
    }
    fn input(&self) -> &'static str {
        "I+L"
    }
    fn needs_cvae(&self) -> bool {
        true
    }
    fn propose(
        &self,
        obs: &Observation<'_>,
        cvae: &CvaeOutputs,
        _: &mut ChaCha8Rng,
    ) -> Result<CandidateSet, EvalError> {
        let mut buffer = CandidateBuffer::new(self.buffer)?;
        if self.buffer.generations > 1 {
            buffer.push(obs.previous.stamp, obs.previous.odom_from_robot, cvae.previous.clone())?;
        }
        buffer.push(obs.stamp, obs.odom_from_robot, cvae.now.clone())?;
        let pool = buffer.candidates(obs.stamp, &obs.odom_from_robot)?;
        let list = pool.shortlist(obs.goal, &self.shortlist)?;
        Ok(CandidateSet { paths: list.into_iter().map(|c| c.path).collect(), ..CandidateSet::default() })
    }
}

/// PIVOT-style random candidates: `count` endpoints uniform in distance `[min_m, max_m]` and in
/// bearing within the camera's horizontal field of view, each joined to the robot by a straight
/// line of `waypoints` evenly spaced waypoints. With `rounds` > 1, PIVOT's iterative refit:
/// after each selection, `count` new endpoints from a Gaussian centred on the chosen endpoint
/// whose spread halves each round (starting from the spread of the uniform draw). Candidates are
/// numbered in goal order ([`CandidateSet::order_by_goal`]).
#[derive(Debug, Clone, Copy)]
pub struct RandomStraight {
    /// Candidates per round (the paper: 10).
    pub count: usize,
    /// Nearest endpoint, metres (the paper: 5).
    pub min_m: f64,
    /// Farthest endpoint, metres (the paper: 15).
    pub max_m: f64,
    /// Waypoints per line (origin excluded).
    pub waypoints: usize,
    /// Selection rounds (1: the paper's ablation; PIVOT: 3).
    pub rounds: usize,
}

impl Default for RandomStraight {
    fn default() -> Self {
        RandomStraight { count: 10, min_m: 5.0, max_m: 15.0, waypoints: 16, rounds: 1 }
    }
}

impl RandomStraight {
    fn half_fov(obs: &Observation<'_>) -> f64 {
        // a little inside the image edge, so that every line is visible to a VLM
        0.5 * obs.camera.model.intrinsics().hfov() * 0.9
    }

    fn line(&self, range: f64, bearing: f64) -> Result<Path2, EvalError> {
        let n = self.waypoints.max(1);
        let end = Point2::new(range * bearing.cos(), range * bearing.sin());
        Ok(Path2::new((1..=n).map(|i| Point2::from(end.coords * (i as f64 / n as f64))).collect())?)
    }

    fn check(&self) -> Result<(), EvalError> {
        if self.count == 0 || !(self.min_m > 0.0 && self.max_m >= self.min_m && self.max_m.is_finite()) {
            return Err(EvalError::InvalidParameter {
                what: "random-straight generator",
                expected: "count >= 1 and 0 < min_m <= max_m",
                value: self.min_m,
            });
        }
        Ok(())
    }
}

impl CandidateGenerator for RandomStraight {
    fn name(&self) -> String {
        if self.rounds > 1 { format!("random-straight-x{}", self.rounds) } else { "random-straight".into() }
    }
    fn input(&self) -> &'static str {
        "I"
    }
    fn propose(&self, obs: &Observation<'_>, _: &CvaeOutputs, rng: &mut ChaCha8Rng) -> Result<CandidateSet, EvalError> {
        self.check()?;
        let half = Self::half_fov(obs);
        let paths = (0..self.count)
            .map(|_| self.line(rng.random_range(self.min_m..=self.max_m), rng.random_range(-half..=half)))
            .collect::<Result<_, _>>()?;
        Ok(CandidateSet { paths, ..CandidateSet::default() }.order_by_goal(&obs.goal))
    }
    fn refine(
        &self,
        obs: &Observation<'_>,
        chosen: &Path2,
        round: usize,
        rng: &mut ChaCha8Rng,
    ) -> Option<Result<CandidateSet, EvalError>> {
        if round + 1 >= self.rounds {
            return None;
        }
        let end = chosen.last()?;
        let half = Self::half_fov(obs);
        let shrink = 0.5f64.powi(round as i32 + 1);
        // standard deviations of the uniform draw, halved each round
        let sd_range = (self.max_m - self.min_m) / 12f64.sqrt() * shrink;
        let sd_bearing = 2.0 * half / 12f64.sqrt() * shrink;
        let (range0, bearing0) = (end.coords.norm(), end.y.atan2(end.x));
        let draw = |mean: f64, sd: f64, rng: &mut ChaCha8Rng| match Normal::new(mean, sd.max(1e-9)) {
            Ok(n) => n.sample(rng),
            Err(_) => mean,
        };
        let paths: Result<Vec<Path2>, EvalError> = (0..self.count)
            .map(|_| {
                let r = draw(range0, sd_range, rng).clamp(self.min_m, self.max_m);
                let b = draw(bearing0, sd_bearing, rng).clamp(-half, half);
                self.line(r, b)
            })
            .collect();
        Some(paths.map(|paths| CandidateSet { paths, ..CandidateSet::default() }.order_by_goal(&obs.goal)))
    }
}

/// The path through `marks` (robot frame) in order of distance from the robot.
pub fn join_marks(marks: &[Point2]) -> Result<Path2, EvalError> {
    let mut m = marks.to_vec();
    m.sort_by(|a, b| a.coords.norm().total_cmp(&b.coords.norm()));
    Ok(Path2::new(m)?)
}

/// The generator ablation's constant fan: `bearings_deg.len()` straight lines of `length_m` from
/// the robot, the same on every frame, in goal order. What the CVAE adds over it is the
/// ablation's answer. Default: five lines over ±40° (on the default camera the outer two are out of view, so image rows are offered three), 8 m long
/// (about the CVAE paths' own length), 16 waypoints each (as the CVAE's).
#[derive(Debug, Clone)]
pub struct ConstantFan {
    /// Bearings of the lines, degrees (positive: left).
    pub bearings_deg: Vec<f64>,
    /// Line length, metres.
    pub length_m: f64,
    /// Waypoints per line (origin excluded).
    pub waypoints: usize,
}

impl Default for ConstantFan {
    fn default() -> Self {
        ConstantFan { bearings_deg: vec![-40.0, -20.0, 0.0, 20.0, 40.0], length_m: 8.0, waypoints: 16 }
    }
}

impl CandidateGenerator for ConstantFan {
    fn name(&self) -> String {
        "constant-fan".into()
    }
    fn input(&self) -> &'static str {
        "I"
    }
    fn propose(&self, obs: &Observation<'_>, _: &CvaeOutputs, _: &mut ChaCha8Rng) -> Result<CandidateSet, EvalError> {
        if !(self.length_m > 0.0 && self.length_m.is_finite()) || self.waypoints == 0 {
            return Err(EvalError::InvalidParameter {
                what: "constant fan",
                expected: "length_m > 0 and waypoints >= 1",
                value: self.length_m,
            });
        }
        let n = self.waypoints;
        let paths = self
            .bearings_deg
            .iter()
            .map(|b| {
                let end = Point2::new(self.length_m * b.to_radians().cos(), self.length_m * b.to_radians().sin());
                Path2::new((1..=n).map(|i| Point2::from(end.coords * (i as f64 / n as f64))).collect())
            })
            .collect::<Result<_, _>>()?;
        Ok(CandidateSet { paths, ..CandidateSet::default() }.order_by_goal(&obs.goal))
    }
}
