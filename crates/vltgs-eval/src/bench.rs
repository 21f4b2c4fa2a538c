//! The harness: every method on every frame of every scene, in parallel.

use std::collections::hash_map::DefaultHasher;
use std::hash::{Hash, Hasher};

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use vltgs_cvae::Generator;
use vltgs_metrics::{PathScore, score_path, stopped_score};
use vltgs_sim::{ScenarioKind, generate};

use crate::methods::{CandidateSet, CvaeOutputs};
use crate::select::{Chosen, GroundTruth, SelectorKind, Selectors, VlmSetup, choose, offered};
use crate::spec::{BenchConfig, FigureData, MethodSpec, row_name};
use crate::summary::{BenchReport, FrameFailure, FrameRecord, summarise};
use crate::{EvalError, EvalFrame, scene_frames};

/// How far along the reference a robot that stops is compared, metres ([`stopped_score`]):
/// about the reach of the candidates (the CVAE's 8 m, PIVOT's 5-15 m).
pub const STOP_HORIZON_M: f64 = 10.0;

fn rng_for(kind: ScenarioKind, seed: u64, frame: usize, rep: usize, generator: &str) -> ChaCha8Rng {
    let mut h = DefaultHasher::new();
    (kind.name(), seed, frame, rep, generator).hash(&mut h);
    ChaCha8Rng::seed_from_u64(h.finish())
}

/// One method on one frame: the final round's candidates, those offered, and the choice.
struct MethodRun {
    set: CandidateSet,
    offered: Vec<usize>,
    chosen: Result<Chosen, EvalError>,
}

fn run_method(
    method: &MethodSpec,
    frame: &EvalFrame,
    cvae: &CvaeOutputs,
    selectors: Selectors<'_>,
    rep: usize,
) -> Result<MethodRun, EvalError> {
    let f = &frame.frame;
    let obs = frame.observation();
    let truth = GroundTruth { semantic_map: &f.semantic_map, reference_path: &f.reference_path };
    let mut rng = rng_for(f.scenario, f.seed, frame.index, rep, &method.generator.name());
    let mut set = method.generator.propose(&obs, cvae, &mut rng)?;
    let mut round = 0;
    loop {
        if set.is_empty() {
            let chosen = Err(EvalError::NoCandidates {
                method: method.name.clone(),
                scenario: f.scenario,
                seed: f.seed,
                frame: frame.index,
            });
            return Ok(MethodRun { set, offered: Vec::new(), chosen });
        }
        let offered = offered(&obs, &set, method.in_view)?;
        let chosen = match choose(method.selector, &obs, &set, &offered, &truth, selectors) {
            Ok(c) => c,
            Err(e) => return Ok(MethodRun { set, offered, chosen: Err(e) }),
        };
        match method.generator.refine(&obs, &chosen.path, round, &mut rng) {
            None => return Ok(MethodRun { set, offered, chosen: Ok(chosen) }),
            Some(next) => set = next?,
        }
        round += 1;
    }
}

/// The record of one run, scored against the frame's ground truth; the chosen path for the
/// figure.
fn record(
    method: &MethodSpec,
    frame: &EvalFrame,
    rep: usize,
    run: Result<MethodRun, EvalError>,
) -> Result<(FrameRecord, Option<MethodRun>), EvalError> {
    let f = &frame.frame;
    let mut rec = FrameRecord {
        method: method.name.clone(),
        scenario: f.scenario.name(),
        seed: f.seed,
        frame: frame.index,
        rep,
        candidates: 0,
        offered: 0,
        score: None,
        best_candidate_traversability: None,
        best_generated_traversability: None,
        failure: None,
        fallback: false,
        stop_score: None,
        error: None,
    };
    let mut kept = None;
    let outcome: Result<PathScore, (FrameFailure, String, bool)> = match run {
        Err(e) => Err((FrameFailure::of(&e), e.to_string(), false)),
        Ok(run) => {
            rec.candidates = run.set.len();
            rec.offered = run.offered.len();
            // each candidate scored once, as the chosen path is; the offered ones are a subset
            let traversability: Vec<Option<f64>> = run
                .set
                .paths
                .iter()
                .map(|p| score_path(p, &f.reference_path, &f.semantic_map).ok().map(|s| s.traversability))
                .collect();
            rec.best_candidate_traversability = run.offered.iter().filter_map(|&k| traversability[k]).reduce(f64::max);
            rec.best_generated_traversability = traversability.iter().flatten().copied().reduce(f64::max);
            let result = match &run.chosen {
                Ok(c) => score_path(&c.path, &f.reference_path, &f.semantic_map).map_err(|e| {
                    let e = EvalError::from(e);
                    (FrameFailure::of(&e), e.to_string())
                }),
                Err(e) => Err((FrameFailure::of(e), e.to_string())),
            };
            let can_fall_back = !run.offered.is_empty();
            kept = Some(run);
            result.map_err(|(cause, message)| (cause, message, can_fall_back))
        }
    };
    match outcome {
        Ok(s) => rec.score = Some(s),
        Err((cause, message, can_fall_back)) => {
            // the live loop falls back to the shortest-to-goal candidate when the selector
            // fails and there are candidates; the means count the frame as a stop
            rec.fallback = can_fall_back && cause != FrameFailure::NoCandidates;
            rec.failure = Some(cause);
            rec.error = Some(message);
            rec.stop_score = Some(stopped_score(&f.reference_path, STOP_HORIZON_M)?);
        }
    }
    Ok((rec, kept))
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
    // the shipped walkable-ground model, loaded once for every learned row
    let learned = match &config.learned {
        Some(model) => Some(model.clone()),
        None if config.methods.iter().any(|m| m.selector == SelectorKind::Learned) => {
            Some(std::sync::Arc::new(vltgs_walkable::WalkableModel::embedded()?))
        }
        None => None,
    };
    let selectors = Selectors { vlm, learned: learned.as_deref() };
    let scenes: Vec<(ScenarioKind, u64)> =
        protocol.scenarios.iter().flat_map(|&k| protocol.seeds().map(move |s| (k, s))).collect();
    let needs_cvae = config.methods.iter().any(|m| m.generator.needs_cvae());
    let per_scene_frames = (0..protocol.frames).filter(|&i| protocol.runs_frame(i)).count();
    let total = scenes.len() * per_scene_frames;
    let done = std::sync::atomic::AtomicUsize::new(0);
    let main_vltgs = row_name("VL-TGS", &config.selector.label(config.vlm_model.as_deref()));
    type SceneOut = (Vec<FrameRecord>, Option<FigureData>);
    let per_scene: Vec<Result<SceneOut, EvalError>> = scenes
        .par_iter()
        .map(|&(kind, seed)| {
            let world = generate(kind, seed, &config.world)?;
            let frames = scene_frames(&world, protocol)?;
            let mut records = Vec::new();
            let mut figure = None;
            for frame in &frames {
                let outputs = if needs_cvae {
                    CvaeOutputs::of(&frame.observation(), cvae, config.clearance.as_ref())?
                } else {
                    CvaeOutputs::default()
                };
                for rep in 0..protocol.reps {
                    let runs: Vec<Result<(FrameRecord, Option<MethodRun>), EvalError>> = config
                        .methods
                        .par_iter()
                        .map(|m| record(m, frame, rep, run_method(m, frame, &outputs, selectors, rep)))
                        .collect();
                    let want_figure = rep == 0
                        && seed == protocol.first_seed
                        && frame.index == config.figure_frame.min(protocol.frames - 1);
                    let mut chosen = Vec::new();
                    let mut vltgs = None;
                    for (m, r) in config.methods.iter().zip(runs) {
                        let (rec, run) = r?;
                        if want_figure {
                            let path = run.as_ref().and_then(|r| r.chosen.as_ref().ok()).map(|c| c.path.clone());
                            if m.name == main_vltgs
                                && let Some(r) = run
                            {
                                let index = r.chosen.as_ref().ok().and_then(|c| c.index);
                                vltgs = Some((r.set, r.offered, index));
                            }
                            chosen.push((m.name.clone(), path));
                        }
                        records.push(rec);
                    }
                    if want_figure {
                        figure = Some(FigureData { frame: frame.clone(), chosen, vltgs });
                    }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Protocol, paper_methods};
    use vltgs_core::Path2;
    use vltgs_core::{ClassTable, GridMap, SemanticClass};
    use vltgs_sim::WorldConfig;

    /// The frame with its ground truth replaced: all-obstacle maps, a reference path elsewhere.
    fn without_truth(frame: &EvalFrame) -> EvalFrame {
        let mut f = frame.clone();
        let blank = |m: &GridMap, class: SemanticClass, classes: ClassTable| {
            GridMap::filled(m.resolution(), m.frame_from_grid(), m.width(), m.height(), class.id(), classes).unwrap()
        };
        f.frame.semantic_map = blank(&frame.frame.semantic_map, SemanticClass::Building, ClassTable::semantic());
        f.frame.geometric_map = blank(&frame.frame.geometric_map, SemanticClass::Building, ClassTable::semantic());
        f.frame.reference_path = Path2::from_xy(&[(-3.0, 7.0), (-6.0, 9.0)]).unwrap();
        f
    }

    #[test]
    fn no_method_reads_the_ground_truth_and_only_the_oracle_rows_say_so() {
        let world = generate(ScenarioKind::Curb, 4, &WorldConfig::default()).unwrap();
        let protocol = Protocol { frames: 20, only_frames: Some(vec![3]), ..Protocol::default() };
        let frame = scene_frames(&world, &protocol).unwrap().remove(0);
        let blind = without_truth(&frame);
        let cvae = Generator::embedded().unwrap();
        let outputs = CvaeOutputs::of(&frame.observation(), &cvae, None).unwrap();
        let methods = paper_methods(SelectorKind::Heuristic, 3, None);
        let mut compared = 0;
        for m in &methods {
            let a = run_method(m, &frame, &outputs, Selectors::default(), 0).unwrap();
            let b = run_method(m, &blind, &outputs, Selectors::default(), 0).unwrap();
            if m.selector.uses_ground_truth() {
                assert!(m.name.contains("oracle"), "{}", m.name);
                continue;
            }
            assert!(!m.name.contains("oracle"), "{}", m.name);
            // with the maps and the reference replaced, every other method does the same
            assert_eq!(a.set, b.set, "{}", m.name);
            assert_eq!(a.offered, b.offered, "{}", m.name);
            assert_eq!(a.chosen.unwrap(), b.chosen.unwrap(), "{}", m.name);
            compared += 1;
        }
        assert_eq!(compared, methods.len() - 1);
        // the oracle does read it: on the blind frame every candidate scores 0 and it takes the
        // one closest to the made-up reference
        let oracle = methods.iter().find(|m| m.selector == SelectorKind::Oracle).unwrap();
        let r = record(oracle, &blind, 0, run_method(oracle, &blind, &outputs, Selectors::default(), 0)).unwrap().0;
        assert_eq!(r.best_candidate_traversability, Some(0.0));
        assert_eq!(r.best_generated_traversability, Some(0.0));
    }
}
