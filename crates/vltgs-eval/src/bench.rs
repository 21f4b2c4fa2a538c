//! The harness: every method on every frame of every scene, in parallel, and the summaries.

use std::collections::hash_map::DefaultHasher;
use std::hash::{Hash, Hasher};
use std::sync::Arc;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::Serialize;
use vltgs_core::Path2;
use vltgs_cvae::Generator;
use vltgs_sim::{ScenarioKind, WorldConfig, generate};

use crate::methods::{
    CandidateGenerator, CandidateSet, ConvoiCells, CvaeOutputs, CvaePooled, CvaeSingle, RandomStraight,
};
use crate::score::{Better, Score, Summary, improvement_percent, score_path};
use crate::select::{Chosen, SelectorKind, VlmSetup, choose};
use crate::{EvalError, EvalFrame, Protocol, scene_frames};

/// One method: a generator and a selector under a name.
#[derive(Clone)]
pub struct MethodSpec {
    /// The row name (`MTG`, `VL-TGS`, ...).
    pub name: String,
    /// The candidate generator.
    pub generator: Arc<dyn CandidateGenerator>,
    /// The selector.
    pub selector: SelectorKind,
}

impl std::fmt::Debug for MethodSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} ({} + {})", self.name, self.generator.name(), self.selector.as_str())
    }
}

impl MethodSpec {
    /// A method.
    pub fn new(name: impl Into<String>, generator: impl CandidateGenerator + 'static, selector: SelectorKind) -> Self {
        MethodSpec { name: name.into(), generator: Arc::new(generator), selector }
    }
}

/// Table I's rows (MTG, PIVOT, CoNVOI, VL-TGS, the last three with `selector`), then the
/// ablation rows that are not among them: the generator ablation's one-round random generator
/// with `selector` (when `pivot_rounds` > 1), and the selector ablation's VL-TGS generator with
/// each of heuristic, oracle and (when `with_vlm`) the VLM.
pub fn paper_methods(selector: SelectorKind, pivot_rounds: usize, with_vlm: bool) -> Vec<MethodSpec> {
    let mut m = vec![
        MethodSpec::new("MTG", CvaeSingle, SelectorKind::Heuristic),
        MethodSpec::new("PIVOT", RandomStraight { rounds: pivot_rounds.max(1), ..RandomStraight::default() }, selector),
        MethodSpec::new("CoNVOI", ConvoiCells::default(), selector),
        MethodSpec::new("VL-TGS", CvaePooled::default(), selector),
    ];
    if pivot_rounds > 1 {
        m.push(MethodSpec::new(ablation_random_name(selector), RandomStraight::default(), selector));
    }
    let mut selectors = vec![SelectorKind::Heuristic, SelectorKind::Oracle];
    if with_vlm {
        selectors.push(SelectorKind::Vlm);
    }
    for s in selectors.into_iter().filter(|&s| s != selector) {
        m.push(MethodSpec::new(format!("VL-TGS / {}", s.as_str()), CvaePooled::default(), s));
    }
    m
}

fn ablation_random_name(selector: SelectorKind) -> String {
    format!("random / {}", selector.as_str())
}

/// The outcome of one method on one frame.
#[derive(Debug, Clone, Serialize)]
pub struct FrameRecord {
    /// The method's name.
    pub method: String,
    /// The scenario.
    pub scenario: &'static str,
    /// The scene seed.
    pub seed: u64,
    /// The frame index.
    pub frame: usize,
    /// Candidates in the final round.
    pub candidates: usize,
    /// Its score, or `None` when the method failed on this frame.
    pub score: Option<Score>,
    /// The best semantic traversability among the final round's candidates (each scored as the
    /// chosen path is), or `None` when the method failed: what a perfect selector could reach.
    pub best_candidate_traversability: Option<f64>,
    /// Why it failed.
    pub error: Option<String>,
}

/// What a figure needs of one frame.
#[derive(Debug, Clone)]
pub struct FigureData {
    /// The frame (rep 0, frame [`BenchConfig::figure_frame`]).
    pub frame: EvalFrame,
    /// Each method's chosen path, in method order (`None` when it failed).
    pub chosen: Vec<(String, Option<Path2>)>,
    /// The VL-TGS row's candidates and choice (the paper's bottom row), when present.
    pub vltgs: Option<(CandidateSet, Option<usize>)>,
}

/// One table cell: a method on a scenario.
#[derive(Debug, Clone, Serialize)]
pub struct Cell {
    /// The method.
    pub method: String,
    /// The scenario.
    pub scenario: &'static str,
    /// Frames scored.
    pub n: usize,
    /// Frames on which the method failed (not in the statistics).
    pub failures: usize,
    /// Traversability, percent.
    pub traversability_pct: Summary,
    /// Fréchet distance to the reference, metres.
    pub frechet_m: Summary,
    /// The arc length both paths were compared over, metres ([`crate::score_path`]).
    pub compared_length_m: Summary,
    /// Mean number of candidates offered to the selector.
    pub candidates_mean: f64,
    /// Share of the frames (failed ones count as misses) whose candidate set holds a path of at
    /// least [`CANDIDATE_CEILING_TRAVERSABILITY`] semantic traversability.
    pub good_candidate_share: f64,
}

/// The traversability a candidate must reach for [`Cell::good_candidate_share`] (0.95).
pub const CANDIDATE_CEILING_TRAVERSABILITY: f64 = 0.95;

/// The paper's improvement of one method over another (see [`improvement_percent`]).
#[derive(Debug, Clone, Serialize)]
pub struct Improvement {
    /// The improved method.
    pub ours: String,
    /// The method compared against.
    pub baseline: String,
    /// Traversability improvement, percent.
    pub traversability_pct: f64,
    /// Fréchet-distance improvement, percent.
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
    /// Table I's Input column.
    pub input: &'static str,
}

/// Everything a run measured.
#[derive(Debug, Clone, Serialize)]
pub struct BenchReport {
    /// Scenario names, in order.
    pub scenarios: Vec<&'static str>,
    /// Frames per scene.
    pub frames: usize,
    /// Scenes per scenario and their seeds.
    pub seeds: Vec<u64>,
    /// The selector of the main rows.
    pub selector: SelectorKind,
    /// The methods, in row order.
    pub methods: Vec<MethodInfo>,
    /// One per method and scenario, method-major.
    pub cells: Vec<Cell>,
    /// VL-TGS over each other main row (the paper's comparison).
    pub improvements: Vec<Improvement>,
    /// Generator ablation: (random, CVAE) rows with the same selector.
    pub generator_ablation: Vec<String>,
    /// Selector ablation: the VL-TGS generator with each selector.
    pub selector_ablation: Vec<String>,
    /// Every method's outcome on every frame.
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

    /// Per-scenario means of a method, in scenario order; `None` if any is missing.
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

    /// The improvement of `ours` over `baseline`, when both have every scenario.
    pub fn improvement(&self, ours: &str, baseline: &str) -> Option<Improvement> {
        let t = improvement_percent(&self.means(ours, false)?, &self.means(baseline, false)?, Better::Higher).ok()?;
        let f = improvement_percent(&self.means(ours, true)?, &self.means(baseline, true)?, Better::Lower).ok()?;
        Some(Improvement { ours: ours.into(), baseline: baseline.into(), traversability_pct: t, frechet_pct: f })
    }
}

/// A benchmark run's settings.
#[derive(Debug, Clone)]
pub struct BenchConfig {
    /// Scenes and frames.
    pub protocol: Protocol,
    /// The methods (e.g. [`paper_methods`]).
    pub methods: Vec<MethodSpec>,
    /// The selector of the main rows (for the report and the ablations).
    pub selector: SelectorKind,
    /// The frame of repetition 0 drawn in each scenario's figure.
    pub figure_frame: usize,
    /// The simulator's settings.
    pub world: WorldConfig,
}

fn rng_for(kind: ScenarioKind, seed: u64, frame: usize, generator: &str) -> ChaCha8Rng {
    let mut h = DefaultHasher::new();
    (kind.name(), seed, frame, generator).hash(&mut h);
    ChaCha8Rng::seed_from_u64(h.finish())
}

fn run_method(
    method: &MethodSpec,
    frame: &EvalFrame,
    cvae: &CvaeOutputs,
    vlm: Option<&VlmSetup>,
) -> Result<(CandidateSet, Chosen), EvalError> {
    let f = &frame.frame;
    let mut rng = rng_for(f.scenario, f.seed, frame.index, &method.generator.name());
    let mut set = method.generator.propose(frame, cvae, &mut rng)?;
    let mut round = 0;
    loop {
        if set.is_empty() {
            return Err(EvalError::NoCandidates {
                method: method.name.clone(),
                scenario: f.scenario,
                seed: f.seed,
                frame: frame.index,
            });
        }
        let chosen = choose(method.selector, frame, &set, vlm)?;
        match method.generator.refine(frame, &chosen.path, round, &mut rng) {
            None => return Ok((set, chosen)),
            Some(next) => set = next?,
        }
        round += 1;
    }
}

/// Runs `config` with the CVAE `cvae` (and a VLM when any method selects with one).
/// `progress(done, total)` is called after each frame, from worker threads.
pub fn run_benchmark(
    config: &BenchConfig,
    cvae: &Generator,
    vlm: Option<&VlmSetup>,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<BenchReport, EvalError> {
    let protocol = &config.protocol;
    protocol.validate()?;
    if vlm.is_none() && config.methods.iter().any(|m| m.selector == SelectorKind::Vlm) {
        return Err(EvalError::NoVlm);
    }
    let scenes: Vec<(ScenarioKind, u64)> =
        protocol.scenarios.iter().flat_map(|&k| protocol.seeds().map(move |s| (k, s))).collect();
    let needs_cvae = config.methods.iter().any(|m| m.generator.needs_cvae());
    let total = scenes.len() * protocol.frames;
    let done = std::sync::atomic::AtomicUsize::new(0);
    type SceneOut = (Vec<FrameRecord>, Option<FigureData>);
    let per_scene: Vec<Result<SceneOut, EvalError>> = scenes
        .par_iter()
        .map(|&(kind, seed)| {
            let world = generate(kind, seed, &config.world)?;
            let frames = scene_frames(&world, protocol)?;
            let mut records = Vec::new();
            let mut figure = None;
            for frame in &frames {
                let outputs = if needs_cvae { CvaeOutputs::of(frame, cvae)? } else { CvaeOutputs::default() };
                let outcomes: Vec<Result<(CandidateSet, Chosen), EvalError>> =
                    config.methods.par_iter().map(|m| run_method(m, frame, &outputs, vlm)).collect();
                let want_figure =
                    seed == protocol.first_seed && frame.index == config.figure_frame.min(frames.len() - 1);
                let mut chosen = Vec::new();
                let mut vltgs = None;
                for (m, outcome) in config.methods.iter().zip(outcomes) {
                    let f = &frame.frame;
                    let mut rec = FrameRecord {
                        method: m.name.clone(),
                        scenario: kind.name(),
                        seed,
                        frame: frame.index,
                        candidates: 0,
                        score: None,
                        best_candidate_traversability: None,
                        error: None,
                    };
                    match outcome.and_then(|(set, c)| {
                        let s = score_path(&c.path, &f.reference_path, &f.semantic_map)?;
                        let mut best = 0.0f64;
                        for p in &set.paths {
                            best = best.max(score_path(p, &f.reference_path, &f.semantic_map)?.traversability);
                        }
                        Ok((set, c, s, best))
                    }) {
                        Ok((set, c, s, best)) => {
                            rec.candidates = set.len();
                            rec.score = Some(s);
                            rec.best_candidate_traversability = Some(best);
                            if want_figure {
                                if m.name == "VL-TGS" {
                                    vltgs = Some((set, c.index));
                                }
                                chosen.push((m.name.clone(), Some(c.path)));
                            }
                        }
                        Err(e) => {
                            rec.error = Some(e.to_string());
                            if want_figure {
                                chosen.push((m.name.clone(), None));
                            }
                        }
                    }
                    records.push(rec);
                }
                if want_figure {
                    figure = Some(FigureData { frame: frame.clone(), chosen, vltgs });
                }
                let d = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                progress(d, total);
            }
            Ok((records, figure))
        })
        .collect();
    let mut records = Vec::new();
    let mut figures = Vec::new();
    for r in per_scene {
        let (rec, fig) = r?;
        records.extend(rec);
        figures.extend(fig);
    }
    Ok(summarise(config, records, figures))
}

fn summarise(config: &BenchConfig, records: Vec<FrameRecord>, figures: Vec<FigureData>) -> BenchReport {
    let scenarios: Vec<&'static str> = config.protocol.scenarios.iter().map(|k| k.name()).collect();
    let mut cells = Vec::new();
    for m in &config.methods {
        for &s in &scenarios {
            let mine: Vec<&FrameRecord> = records.iter().filter(|r| r.method == m.name && r.scenario == s).collect();
            let scored: Vec<&Score> = mine.iter().filter_map(|r| r.score.as_ref()).collect();
            let t: Vec<f64> = scored.iter().map(|s| s.traversability * 100.0).collect();
            let f: Vec<f64> = scored.iter().map(|s| s.frechet_m).collect();
            let c: Vec<f64> = mine.iter().filter(|r| r.score.is_some()).map(|r| r.candidates as f64).collect();
            cells.push(Cell {
                method: m.name.clone(),
                scenario: s,
                n: scored.len(),
                failures: mine.len() - scored.len(),
                traversability_pct: Summary::of(&t),
                frechet_m: Summary::of(&f),
                compared_length_m: Summary::of(&scored.iter().map(|s| s.compared_length_m).collect::<Vec<_>>()),
                candidates_mean: Summary::of(&c).mean,
                good_candidate_share: if mine.is_empty() {
                    0.0
                } else {
                    mine.iter()
                        .filter(|r| {
                            r.best_candidate_traversability.is_some_and(|b| b >= CANDIDATE_CEILING_TRAVERSABILITY)
                        })
                        .count() as f64
                        / mine.len() as f64
                },
            });
        }
    }
    let methods = config
        .methods
        .iter()
        .map(|m| MethodInfo {
            name: m.name.clone(),
            generator: m.generator.name(),
            selector: m.selector,
            input: m.generator.input(),
        })
        .collect::<Vec<_>>();
    let has = |n: &str| methods.iter().any(|m| m.name == n);
    let random = if has(&ablation_random_name(config.selector)) {
        ablation_random_name(config.selector)
    } else {
        "PIVOT".into()
    };
    let generator_ablation = [random, "VL-TGS".to_string()].into_iter().filter(|n| has(n)).collect();
    let selector_ablation = methods
        .iter()
        .filter(|m| m.name == "VL-TGS" || m.name.starts_with("VL-TGS / "))
        .map(|m| m.name.clone())
        .collect();
    let mut report = BenchReport {
        scenarios,
        frames: config.protocol.frames,
        seeds: config.protocol.seeds().collect(),
        selector: config.selector,
        methods,
        cells,
        improvements: Vec::new(),
        generator_ablation,
        selector_ablation,
        records,
        figures,
    };
    report.improvements = ["MTG", "PIVOT", "CoNVOI"].iter().filter_map(|b| report.improvement("VL-TGS", b)).collect();
    report
}
