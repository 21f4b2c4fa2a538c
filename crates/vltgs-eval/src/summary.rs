//! What a run measured: per-frame records, per method and scenario cells (failures counted),
//! and the improvements between rows with the same selector.

use std::collections::BTreeMap;

use serde::Serialize;
use vltgs_metrics::PathScore;
use vltgs_vlm::VlmError;

use crate::score::{Better, Summary, improvement_percent};
use crate::spec::{BenchConfig, FigureData, row_name};
use crate::{EvalError, SelectorKind};

/// Why a method gave no path on a frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FrameFailure {
    /// The generator proposed nothing.
    NoCandidates,
    /// The selector did not answer in time.
    Timeout,
    /// Its answer named no candidate (or was cut off).
    Unparseable,
    /// Its answer named a number that was not offered.
    InvalidId,
    /// Anything else (HTTP, transport, an unscorable path).
    Error,
}

impl FrameFailure {
    /// The cause of `e`.
    pub fn of(e: &EvalError) -> FrameFailure {
        match e {
            EvalError::NoCandidates { .. } => FrameFailure::NoCandidates,
            EvalError::Vlm(VlmError::DeadlineExceeded { .. }) => FrameFailure::Timeout,
            EvalError::Vlm(VlmError::Unparseable { .. } | VlmError::Truncated { .. }) => FrameFailure::Unparseable,
            EvalError::Vlm(VlmError::InvalidId { .. }) => FrameFailure::InvalidId,
            _ => FrameFailure::Error,
        }
    }

    /// `no_candidates`, `timeout`, `unparseable`, `invalid_id` or `error`.
    pub fn as_str(self) -> &'static str {
        match self {
            FrameFailure::NoCandidates => "no_candidates",
            FrameFailure::Timeout => "timeout",
            FrameFailure::Unparseable => "unparseable",
            FrameFailure::InvalidId => "invalid_id",
            FrameFailure::Error => "error",
        }
    }
}

/// The outcome of one method on one frame and repetition.
#[derive(Debug, Clone, Serialize)]
pub struct FrameRecord {
    /// The method's row name.
    pub method: String,
    /// The scenario.
    pub scenario: &'static str,
    /// The scene seed.
    pub seed: u64,
    /// The frame index.
    pub frame: usize,
    /// The repetition.
    pub rep: usize,
    /// Candidates in the final round.
    pub candidates: usize,
    /// How many of them were offered to the selector (in the camera's view, for image rows).
    pub offered: usize,
    /// The chosen path's score, or `None` when the method failed on this frame.
    pub score: Option<PathScore>,
    /// The best semantic traversability among the offered candidates (each scored as the
    /// chosen path is): what a perfect selector could reach.
    pub best_candidate_traversability: Option<f64>,
    /// The same over every candidate generated, offered or not (for image rows, those outside
    /// the camera's view too): the generator's ceiling before the camera's field of view.
    pub best_generated_traversability: Option<f64>,
    /// Why it failed.
    pub failure: Option<FrameFailure>,
    /// Whether the live loop would have driven a fallback (the shortest-to-goal candidate)
    /// after this failure.
    pub fallback: bool,
    /// On a failure: the score of stopping ([`vltgs_metrics::stopped_score`]), which the
    /// all-frames means count.
    pub stop_score: Option<PathScore>,
    /// The failure's message.
    pub error: Option<String>,
}

impl FrameRecord {
    /// The score that the all-frames means count: the path's, or stopping's on a failure.
    pub fn counted(&self) -> Option<PathScore> {
        self.score.or(self.stop_score)
    }
}

/// One table cell: a method on a scenario.
#[derive(Debug, Clone, Serialize)]
pub struct Cell {
    /// The method's row name.
    pub method: String,
    /// The scenario.
    pub scenario: &'static str,
    /// Frames x repetitions run.
    pub frames: usize,
    /// Of them, answered (a path was chosen and scored).
    pub answered: usize,
    /// Of them, failed.
    pub failures: usize,
    /// Failures by cause.
    pub failures_by_cause: BTreeMap<&'static str, usize>,
    /// Failures after which the live loop would drive a fallback candidate.
    pub fallbacks: usize,
    /// Traversability over all frames, a failure counted as stopping (0 %), percent.
    pub traversability_pct: Summary,
    /// Fréchet distance over all frames, a failure counted as stopping, metres.
    pub frechet_m: Summary,
    /// Traversability over the answered frames, percent.
    pub answered_traversability_pct: Summary,
    /// Fréchet distance over the answered frames, metres.
    pub answered_frechet_m: Summary,
    /// The arc length both paths were compared over (answered frames), metres.
    pub compared_length_m: Summary,
    /// Mean number of candidates generated (frames with a candidate set).
    pub candidates_mean: f64,
    /// Mean number of candidates offered to the selector (in view, for image rows).
    pub offered_mean: f64,
    /// Share of the frames (failed ones without candidates count as misses) whose offered
    /// candidates hold a path of at least [`CANDIDATE_CEILING_TRAVERSABILITY`].
    pub good_candidate_share: f64,
    /// The same share over every candidate generated, offered or not.
    pub good_generated_share: f64,
}

/// The traversability a candidate must reach for [`Cell::good_candidate_share`] (0.95).
pub const CANDIDATE_CEILING_TRAVERSABILITY: f64 = 0.95;

/// The paper's improvement of one row over another with the same selector.
#[derive(Debug, Clone, Serialize)]
pub struct Improvement {
    /// The improved row.
    pub ours: String,
    /// The row compared against.
    pub baseline: String,
    /// The selector both rows use.
    pub selector: SelectorKind,
    /// Traversability improvement, percent (all-frames means).
    pub traversability_pct: f64,
    /// Fréchet-distance improvement, percent (all-frames means).
    pub frechet_pct: f64,
}

/// A method as run.
#[derive(Debug, Clone, Serialize)]
pub struct MethodInfo {
    /// Row name.
    pub name: String,
    /// Generator name.
    pub generator: String,
    /// Selector.
    pub selector: SelectorKind,
    /// Whether the row reads the ground truth (the oracle: a ceiling, not a method).
    pub uses_ground_truth: bool,
    /// Whether the selector was offered only the candidates in view.
    pub in_view: bool,
    /// Table I's Input column.
    pub input: &'static str,
}

/// Everything a run measured.
#[derive(Debug, Clone, Serialize)]
pub struct BenchReport {
    /// Scenario names, in order.
    pub scenarios: Vec<&'static str>,
    /// Frames per scene (all of them, even when only some ran).
    pub frames: usize,
    /// The frame indices run, when not all.
    pub only_frames: Option<Vec<usize>>,
    /// Scenes per scenario: their seeds.
    pub seeds: Vec<u64>,
    /// Repetitions per frame.
    pub reps: usize,
    /// The odometry pooling used (`exact`, or the noise figures).
    pub odometry: String,
    /// The selector of the main image rows.
    pub selector: SelectorKind,
    /// How the main rows name it (`heuristic`, `oracle`, `vlm: MODEL`).
    pub selector_label: String,
    /// The methods, in row order.
    pub methods: Vec<MethodInfo>,
    /// Table I's rows.
    pub main_rows: Vec<String>,
    /// One per method and scenario, method-major.
    pub cells: Vec<Cell>,
    /// The main VL-TGS row over each main row with the same selector.
    pub improvements: Vec<Improvement>,
    /// Generator ablation: the main VL-TGS row, the constant fan and random lines, all with the
    /// main selector.
    pub generator_ablation: Vec<String>,
    /// Selector ablation: the VL-TGS generator with each selector.
    pub selector_ablation: Vec<String>,
    /// Every method's outcome on every frame and repetition.
    pub records: Vec<FrameRecord>,
    /// One figure frame per scenario (not serialised).
    #[serde(skip)]
    pub figures: Vec<FigureData>,
}

impl BenchReport {
    /// The cell of `method` on `scenario`.
    pub fn cell(&self, method: &str, scenario: &str) -> Option<&Cell> {
        self.cells.iter().find(|c| c.method == method && c.scenario == scenario)
    }

    /// Per-scenario all-frames means of a method, in scenario order; `None` if any is missing.
    pub fn means(&self, method: &str, frechet: bool) -> Option<Vec<f64>> {
        self.scenarios
            .iter()
            .map(|s| {
                let c = self.cell(method, s)?;
                let m = if frechet { c.frechet_m.mean } else { c.traversability_pct.mean };
                m.is_finite().then_some(m)
            })
            .collect()
    }

    /// The improvement of `ours` over `baseline`, when both have every scenario and the same
    /// selector (an improvement across selectors would credit the selector to the method).
    pub fn improvement(&self, ours: &str, baseline: &str) -> Option<Improvement> {
        let selector = |n: &str| self.methods.iter().find(|m| m.name == n).map(|m| m.selector);
        let s = selector(ours)?;
        if selector(baseline)? != s {
            return None;
        }
        let t = improvement_percent(&self.means(ours, false)?, &self.means(baseline, false)?, Better::Higher).ok()?;
        let f = improvement_percent(&self.means(ours, true)?, &self.means(baseline, true)?, Better::Lower).ok()?;
        Some(Improvement {
            ours: ours.into(),
            baseline: baseline.into(),
            selector: s,
            traversability_pct: t,
            frechet_pct: f,
        })
    }
}

fn cell(method: &str, scenario: &'static str, mine: &[&FrameRecord]) -> Cell {
    let answered: Vec<&PathScore> = mine.iter().filter_map(|r| r.score.as_ref()).collect();
    let counted: Vec<PathScore> = mine.iter().filter_map(|r| r.counted()).collect();
    let mut failures_by_cause = BTreeMap::new();
    for f in mine.iter().filter_map(|r| r.failure) {
        *failures_by_cause.entry(f.as_str()).or_insert(0) += 1;
    }
    let with_set: Vec<&&FrameRecord> = mine.iter().filter(|r| r.candidates > 0).collect();
    let mean = |v: Vec<f64>| Summary::of(&v).mean;
    let share = |best: fn(&FrameRecord) -> Option<f64>| {
        let good = mine.iter().filter(|r| best(r).is_some_and(|b| b >= CANDIDATE_CEILING_TRAVERSABILITY)).count();
        if mine.is_empty() { 0.0 } else { good as f64 / mine.len() as f64 }
    };
    Cell {
        method: method.to_string(),
        scenario,
        frames: mine.len(),
        answered: answered.len(),
        failures: mine.len() - answered.len(),
        failures_by_cause,
        fallbacks: mine.iter().filter(|r| r.fallback).count(),
        traversability_pct: Summary::of(&counted.iter().map(|s| 100.0 * s.traversability).collect::<Vec<_>>()),
        frechet_m: Summary::of(&counted.iter().map(|s| s.frechet_m).collect::<Vec<_>>()),
        answered_traversability_pct: Summary::of(
            &answered.iter().map(|s| 100.0 * s.traversability).collect::<Vec<_>>(),
        ),
        answered_frechet_m: Summary::of(&answered.iter().map(|s| s.frechet_m).collect::<Vec<_>>()),
        compared_length_m: Summary::of(&answered.iter().map(|s| s.compared_length_m).collect::<Vec<_>>()),
        candidates_mean: mean(with_set.iter().map(|r| r.candidates as f64).collect()),
        offered_mean: mean(with_set.iter().map(|r| r.offered as f64).collect()),
        good_candidate_share: share(|r| r.best_candidate_traversability),
        good_generated_share: share(|r| r.best_generated_traversability),
    }
}

fn odometry_label(model: &crate::OdometryModel) -> String {
    match model {
        crate::OdometryModel::Exact => "exact".into(),
        crate::OdometryModel::Noisy(n) => format!(
            "noisy: scale {:.1} %, lateral {:.1} % of distance, yaw drift {:.2} deg/s (1 sigma)",
            100.0 * n.scale_sd,
            100.0 * n.lateral_sd,
            n.yaw_drift_sd_rad_s.to_degrees()
        ),
    }
}

pub(crate) fn summarise(config: &BenchConfig, records: Vec<FrameRecord>, figures: Vec<FigureData>) -> BenchReport {
    let p = &config.protocol;
    let scenarios: Vec<&'static str> = p.scenarios.iter().map(|k| k.name()).collect();
    let mut cells = Vec::new();
    for m in &config.methods {
        for &s in &scenarios {
            let mine: Vec<&FrameRecord> = records.iter().filter(|r| r.method == m.name && r.scenario == s).collect();
            cells.push(cell(&m.name, s, &mine));
        }
    }
    let methods: Vec<MethodInfo> = config
        .methods
        .iter()
        .map(|m| MethodInfo {
            name: m.name.clone(),
            generator: m.generator.name(),
            selector: m.selector,
            uses_ground_truth: m.selector.uses_ground_truth(),
            in_view: m.in_view,
            input: m.generator.input(),
        })
        .collect();
    let label = config.selector.label(config.vlm_model.as_deref());
    let has = |n: &String| methods.iter().any(|m| &m.name == n);
    let main_rows: Vec<String> = [row_name("MTG", "heuristic"), row_name("PIVOT", &label), row_name("CoNVOI", &label)]
        .into_iter()
        .chain([row_name("VL-TGS", &label)])
        .filter(has)
        .collect();
    let vltgs = row_name("VL-TGS", &label);
    let random = if has(&row_name("random lines", &label)) { "random lines" } else { "PIVOT" };
    let generator_ablation: Vec<String> =
        [vltgs.clone(), row_name("constant fan", &label), row_name(random, &label)].into_iter().filter(has).collect();
    let selector_ablation: Vec<String> = methods
        .iter()
        .filter(|m| m.generator == "cvae-t2" && m.name.starts_with("VL-TGS ("))
        .map(|m| m.name.clone())
        .collect();
    let mut report = BenchReport {
        scenarios,
        frames: p.frames,
        only_frames: p.only_frames.clone(),
        seeds: p.seeds().collect(),
        reps: p.reps,
        odometry: odometry_label(&p.odometry),
        selector: config.selector,
        selector_label: label,
        methods,
        main_rows,
        cells,
        improvements: Vec::new(),
        generator_ablation,
        selector_ablation,
        records,
        figures,
    };
    report.improvements = report
        .main_rows
        .iter()
        .chain(report.generator_ablation.iter())
        .filter(|b| **b != vltgs)
        .filter_map(|b| report.improvement(&vltgs, b))
        .collect();
    report
}
