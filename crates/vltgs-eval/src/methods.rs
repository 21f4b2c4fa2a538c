//! Candidate generators: the first half of every method (the selector is the second).
//!
//! | generator | method | what it proposes |
//! |---|---|---|
//! | [`CvaeSingle`] | MTG | the CVAE's K = 5 paths of the current frame, in goal order |
//! | [`CvaePooled`] | VL-TGS | Algorithm 1: the CVAE paths of the last t = 2 generations moved into the current frame by odometry, de-duplicated (Hausdorff > d_t), ordered by end-to-goal distance, numbered 0..n |
//! | [`RandomStraight`] | PIVOT-style | 10 endpoints drawn uniformly 5-15 m ahead within the camera's field of view, joined to the robot by straight lines; optionally PIVOT's iterative refit |
//! | [`ConvoiCells`] | CoNVOI-style | numbered obstacle-free cells of the geometric map ahead; a candidate is one or two of them joined by straight lines in order of distance |

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use vltgs_candidates::{BufferConfig, CandidateBuffer, ShortlistConfig, order_by_goal};
use vltgs_core::{Path2, Point2};

use crate::{EvalError, EvalFrame};

/// The CVAE's paths for a frame, computed once and shared by every CVAE-based method.
#[derive(Debug, Clone, Default)]
pub struct CvaeOutputs {
    /// The current generation (robot frame now).
    pub now: Vec<Path2>,
    /// The previous generation (robot frame then, [`crate::PastGeneration`]).
    pub previous: Vec<Path2>,
}

impl CvaeOutputs {
    /// Runs `cvae` on the frame's current and previous generation.
    pub fn of(frame: &EvalFrame, cvae: &vltgs_cvae::Generator) -> Result<Self, EvalError> {
        Ok(CvaeOutputs {
            now: cvae.generate(&frame.scans()[..], &frame.frame.odometry.velocities)?,
            previous: cvae.generate(&frame.previous.scans[..], &frame.previous.velocities)?,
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

    /// The candidates for `frame`. `cvae` holds the CVAE's paths when the harness ran it;
    /// `rng` is seeded from the frame and the generator's name, so two methods sharing a
    /// generator see the same candidates.
    fn propose(&self, frame: &EvalFrame, cvae: &CvaeOutputs, rng: &mut ChaCha8Rng) -> Result<CandidateSet, EvalError>;

    /// Whether the harness must run the CVAE for this generator.
    fn needs_cvae(&self) -> bool {
        false
    }

    /// Iterative refinement (PIVOT): after the selector chose `chosen` in round `round` (0 =
    /// the first proposal), new candidates, or `None` when done (the default: one round).
    fn refine(
        &self,
        _frame: &EvalFrame,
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
    fn propose(&self, frame: &EvalFrame, cvae: &CvaeOutputs, _: &mut ChaCha8Rng) -> Result<CandidateSet, EvalError> {
        let ordered = order_by_goal(cvae.now.clone(), frame.frame.goal, None)?;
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
    fn propose(&self, frame: &EvalFrame, cvae: &CvaeOutputs, _: &mut ChaCha8Rng) -> Result<CandidateSet, EvalError> {
        let mut buffer = CandidateBuffer::new(self.buffer)?;
        if self.buffer.generations > 1 {
            buffer.push(frame.previous.stamp, frame.previous.world_from_base, cvae.previous.clone())?;
        }
        let now = &frame.frame;
        buffer.push(now.stamp, now.world_from_base, cvae.now.clone())?;
        let pool = buffer.candidates(now.stamp, &now.world_from_base)?;
        let list = pool.shortlist(now.goal, &self.shortlist)?;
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
    fn half_fov(frame: &EvalFrame) -> f64 {
        // a little inside the image edge, so that every line is visible to a VLM
        0.5 * frame.frame.camera.intrinsics.hfov() * 0.9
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
    fn propose(&self, frame: &EvalFrame, _: &CvaeOutputs, rng: &mut ChaCha8Rng) -> Result<CandidateSet, EvalError> {
        self.check()?;
        let half = Self::half_fov(frame);
        let paths = (0..self.count)
            .map(|_| self.line(rng.random_range(self.min_m..=self.max_m), rng.random_range(-half..=half)))
            .collect::<Result<_, _>>()?;
        Ok(CandidateSet { paths, ..CandidateSet::default() }.order_by_goal(&frame.frame.goal))
    }
    fn refine(
        &self,
        frame: &EvalFrame,
        chosen: &Path2,
        round: usize,
        rng: &mut ChaCha8Rng,
    ) -> Option<Result<CandidateSet, EvalError>> {
        if round + 1 >= self.rounds {
            return None;
        }
        let end = chosen.last()?;
        let half = Self::half_fov(frame);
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
        Some(paths.map(|paths| CandidateSet { paths, ..CandidateSet::default() }.order_by_goal(&frame.frame.goal)))
    }
}

/// CoNVOI-style candidates: points on rings `ring_m` ahead of the robot, `per_ring` bearings
/// spread over the camera's field of view (each jittered by up to a quarter of the spacing),
/// kept where the geometric ground-truth map is obstacle-free within `clearance_m`. These are the
/// numbered marks; a candidate is one mark, or two marks at least 1 m apart in range, joined to
/// the robot by straight lines nearest first. Candidates and marks are numbered in goal order
/// ([`CandidateSet::order_by_goal`]). Nothing checks the ground between marks: that is
/// the weakness the paper points out.
#[derive(Debug, Clone)]
pub struct ConvoiCells {
    /// Ring distances, metres.
    pub ring_m: Vec<f64>,
    /// Bearings per ring.
    pub per_ring: usize,
    /// Free radius a mark needs, metres.
    pub clearance_m: f64,
}

impl Default for ConvoiCells {
    fn default() -> Self {
        ConvoiCells { ring_m: vec![4.0, 7.0, 10.0, 13.0], per_ring: 5, clearance_m: 0.3 }
    }
}

impl ConvoiCells {
    fn free(&self, map: &vltgs_core::GridMap, p: &Point2) -> bool {
        let r = self.clearance_m;
        let steps = (r / map.resolution()).ceil().max(1.0) as i32;
        (-steps..=steps).all(|i| {
            (-steps..=steps).all(|j| {
                let d = vltgs_core::Vector2::new(i as f64, j as f64) * (r / steps as f64);
                d.norm() > r + 1e-9 || map.is_traversable(&(p + d))
            })
        })
    }

    /// The obstacle-free marks for a frame, nearest ring first.
    pub fn marks(&self, frame: &EvalFrame, rng: &mut ChaCha8Rng) -> Vec<Point2> {
        let half = 0.5 * frame.frame.camera.intrinsics.hfov() * 0.85;
        let n = self.per_ring.max(1);
        let spacing = if n > 1 { 2.0 * half / (n - 1) as f64 } else { 0.0 };
        let mut marks = Vec::new();
        for &ring in &self.ring_m {
            for k in 0..n {
                let base = if n > 1 { -half + spacing * k as f64 } else { 0.0 };
                let jitter = if spacing > 0.0 { rng.random_range(-0.25..=0.25) * spacing } else { 0.0 };
                let b = (base + jitter).clamp(-half, half);
                let range = ring + rng.random_range(-0.5..=0.5);
                let p = Point2::new(range * b.cos(), range * b.sin());
                if self.free(&frame.frame.geometric_map, &p) {
                    marks.push(p);
                }
            }
        }
        marks
    }
}

impl CandidateGenerator for ConvoiCells {
    fn name(&self) -> String {
        "convoi-cells".into()
    }
    fn input(&self) -> &'static str {
        "I+L"
    }
    fn propose(&self, frame: &EvalFrame, _: &CvaeOutputs, rng: &mut ChaCha8Rng) -> Result<CandidateSet, EvalError> {
        let marks = self.marks(frame, rng);
        let mut sequences: Vec<Vec<usize>> = (0..marks.len()).map(|a| vec![a]).collect();
        for a in 0..marks.len() {
            for b in 0..marks.len() {
                if marks[b].coords.norm() >= marks[a].coords.norm() + 1.0 {
                    sequences.push(vec![a, b]);
                }
            }
        }
        let paths =
            sequences.iter().map(|s| Path2::new(s.iter().map(|&i| marks[i]).collect())).collect::<Result<_, _>>()?;
        Ok(CandidateSet { paths, marks, sequences }.order_by_goal(&frame.frame.goal))
    }
}

/// The path through `marks` (robot frame) in order of distance from the robot.
pub fn join_marks(marks: &[Point2]) -> Result<Path2, EvalError> {
    let mut m = marks.to_vec();
    m.sort_by(|a, b| a.coords.norm().total_cmp(&b.coords.norm()));
    Ok(Path2::new(m)?)
}
