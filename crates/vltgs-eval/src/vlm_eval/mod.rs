//! A fixed set of numbered overlays with known best answers, to score any selector before it
//! drives a robot (`vltgs vlm-eval`).
//!
//! ```
//! use vltgs_eval::vlm_eval::{OfflineSelector, SetSpec, make_set, offline_answers, score_answers};
//! use vltgs_sim::ScenarioKind;
//!
//! // One crosswalk scene, one frame, a tiny random network as the generator.
//! let spec = SetSpec { scenarios: vec![ScenarioKind::Crosswalk], scenes: 1, frames_per_scene: 1, ..SetSpec::small() };
//! let cvae = vltgs_cvae::Generator::random(vltgs_cvae::MtgConfig::tiny(), 0)?;
//! let set = make_set(&spec, &cvae)?;
//! let records: Vec<_> = set.iter().map(|f| f.record.clone()).collect();
//! let oracle = score_answers("oracle", &records, &offline_answers(&records, OfflineSelector::Oracle));
//! // The oracle always picks a best answer (a random network may leave no candidate in view).
//! assert!(oracle.accuracy_all.is_none_or(|a| a == 1.0));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # The set
//! Each frame is a simulator scene (seeds from [`SET_FIRST_SEED`]: outside the CVAE's training
//! seeds and the benchmark's 1..=5) at a pose on its human-like reference path. Its candidates
//! are VL-TGS's (the shipped CVAE, pooled over t = 2, de-duplicated, in goal order), drawn as
//! the selector sees them: only those in the camera's view, numbered 0..m without gaps. For
//! every drawn candidate the set records its goal distance, its semantic traversability and
//! its Fréchet distance to the reference over the same arc length ([`crate::score_path`]). The
//! **best answers** are the candidates within [`BEST_TRAVERSABILITY_MARGIN`] of the best
//! traversability and, among those, within [`BEST_FRECHET_MARGIN_M`] of the best Fréchet
//! distance. A frame **matters** unless every candidate is good (traversability ≥
//! [`crate::CANDIDATE_CEILING_TRAVERSABILITY`]), every one is bad, or every one is a best answer.
//! Frames with no candidate in view are left out (there is nothing to ask).
//!
//! # Files (written by `vltgs vlm-eval make`)
//! `set.json` ([`SetMeta`]), `frames.jsonl` (one [`SetFrame`] per line, in set order) and
//! `images/<id>.jpg` (exactly what a selector is sent). The set regenerates byte for byte from
//! its spec and the weights.

mod ask;
mod files;
mod learned;
mod report;

pub use ask::{AnswerOutcome, FrameAnswer, OfflineSelector, ask_all, offline_answers};
pub use files::{frames_jsonl, meta_json, read_answers, read_set, split_by_cache};
pub use learned::learned_answers;
pub use report::{SelectorReport, contact_sheet, report_markdown, score_answers};

use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use vltgs_core::CandidateId;
use vltgs_overlay::{GroundProjection, LabelAt, OverlayRenderer, encode_jpeg};
use vltgs_sim::{ScenarioKind, WorldConfig, generate};

use crate::methods::{CandidateGenerator, CvaeOutputs, CvaePooled, goal_distance};
use crate::protocol::{Protocol, TRAINING_SEED_START, scene_frames};
use crate::{CANDIDATE_CEILING_TRAVERSABILITY, EvalError, OdometryModel};
use vltgs_metrics::score_path;

/// The first scene seed of the set: below the training split, far from the benchmark's seeds.
pub const SET_FIRST_SEED: u64 = 500_000;
/// Candidates within this much traversability (a fraction: 2 points) of the best count as best.
pub const BEST_TRAVERSABILITY_MARGIN: f64 = 0.02;
/// Among those, candidates within this Fréchet distance of the best count as best, metres.
pub const BEST_FRECHET_MARGIN_M: f64 = 0.5;
/// The version of the files' layout.
pub const SCHEMA_VERSION: u32 = 1;

/// What a set holds and how its images look.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SetSpec {
    /// Scenarios (`flower_bed`, `curb`, `crosswalk`, `corner`, `campus`).
    #[serde(with = "scenario_names")]
    pub scenarios: Vec<ScenarioKind>,
    /// Scenes (seeds) per scenario.
    pub scenes: usize,
    /// Frames per scene, spread along its reference path as in the benchmark.
    pub frames_per_scene: usize,
    /// Seed of each scenario's first scene.
    pub first_seed: u64,
    /// Width of the images sent, pixels (the overlay is drawn at that size).
    pub max_width: u32,
    /// JPEG quality of the images sent, 1..=100.
    pub jpeg_quality: u8,
    /// Where the numbers are drawn: `end` (the last point of each path on the image, as the
    /// robot draws them) or `middle` (halfway along the visible line).
    #[serde(with = "label_names", default)]
    pub labels: LabelAt,
}

mod label_names {
    use serde::{Deserialize, Deserializer, Serializer};
    use vltgs_overlay::LabelAt;

    pub fn serialize<S: Serializer>(v: &LabelAt, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(match v {
            LabelAt::End => "end",
            LabelAt::Middle => "middle",
        })
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<LabelAt, D::Error> {
        match String::deserialize(d)?.as_str() {
            "end" => Ok(LabelAt::End),
            "middle" => Ok(LabelAt::Middle),
            other => Err(serde::de::Error::custom(format!("unknown label placement {other:?} (end or middle)"))),
        }
    }
}

impl SetSpec {
    /// The full set: the four benchmark scenarios and the campus, 10 scenes x 5 frames each
    /// (50 per scenario, up to 250 frames), 1024-pixel JPEGs at quality 85 (as the robot sends).
    pub fn full() -> Self {
        let mut scenarios = ScenarioKind::BENCHMARK.to_vec();
        scenarios.push(ScenarioKind::Campus);
        SetSpec {
            scenarios,
            scenes: 10,
            frames_per_scene: 5,
            first_seed: SET_FIRST_SEED,
            max_width: 1024,
            jpeg_quality: 85,
            labels: LabelAt::End,
        }
    }

    /// The small set that ships in `fixtures/vlm-eval`: 2 scenes x 2 frames per scenario,
    /// 640-pixel JPEGs at quality 80.
    pub fn small() -> Self {
        SetSpec { scenes: 2, frames_per_scene: 2, max_width: 640, jpeg_quality: 80, ..SetSpec::full() }
    }

    /// Checks the numbers and the seed split.
    pub fn validate(&self) -> Result<(), EvalError> {
        let bad = |what: &'static str, expected: &'static str, value: f64| {
            Err(EvalError::InvalidParameter { what, expected, value })
        };
        if self.scenarios.is_empty() || self.scenarios.contains(&ScenarioKind::Custom) {
            return bad("scenario list", "one or more of the five named scenarios", self.scenarios.len() as f64);
        }
        if !(1..=1000).contains(&self.scenes) {
            return bad("scenes per scenario", "1..=1000", self.scenes as f64);
        }
        if !(1..=100).contains(&self.frames_per_scene) {
            return bad("frames per scene", "1..=100", self.frames_per_scene as f64);
        }
        if !(64..=4096).contains(&self.max_width) {
            return bad("image width (pixels)", "64..=4096", f64::from(self.max_width));
        }
        if !(1..=100).contains(&self.jpeg_quality) {
            return bad("JPEG quality", "1..=100", f64::from(self.jpeg_quality));
        }
        let last = self.first_seed.saturating_add(self.scenes as u64 - 1);
        if last >= TRAINING_SEED_START {
            return Err(EvalError::TrainingSeed { seed: last, start: TRAINING_SEED_START });
        }
        Ok(())
    }
}

mod scenario_names {
    use serde::{Deserialize, Deserializer, Serializer};
    use vltgs_sim::ScenarioKind;

    pub fn serialize<S: Serializer>(v: &[ScenarioKind], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(v.iter().map(|k| k.name()))
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<ScenarioKind>, D::Error> {
        let names = Vec::<String>::deserialize(d)?;
        names.iter().map(|n| n.parse::<ScenarioKind>().map_err(serde::de::Error::custom)).collect()
    }
}

/// `set.json`: how the set was made.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SetMeta {
    /// [`SCHEMA_VERSION`].
    pub schema: u32,
    /// The spec it was made from.
    pub spec: SetSpec,
    /// The generator's network configuration name and parameter count.
    pub generator: String,
    /// Frames in `frames.jsonl`.
    pub frames: usize,
    /// The margins that define the best answers: traversability (fraction), Fréchet (m).
    pub best_margins: [f64; 2],
}

/// One drawn candidate of a frame, with its ground truth (never shown to a selector).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SetCandidate {
    /// The number drawn on the image, 0..m.
    pub id: CandidateId,
    /// Distance of its last waypoint to the goal, metres (what the prompt's order is by).
    pub goal_distance_m: f64,
    /// Semantic traversability over the arc length compared with the reference, 0..1.
    pub traversability: f64,
    /// Fréchet distance to the reference path over the same arc length, metres.
    pub frechet_m: f64,
    /// Its waypoints, robot frame, metres, origin excluded.
    pub path: Vec<[f64; 2]>,
}

/// One line of `frames.jsonl`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SetFrame {
    /// `<scenario>-<seed>-<frame>`, also the image's file stem.
    pub id: String,
    /// Scenario name.
    pub scenario: String,
    /// Scene seed.
    pub seed: u64,
    /// Frame index within the scene.
    pub frame: usize,
    /// The image file, relative to the set folder.
    pub image: String,
    /// The goal, robot frame, metres.
    pub goal: [f64; 2],
    /// The drawn candidates, in number order.
    pub candidates: Vec<SetCandidate>,
    /// The best answers (see the module docs), ascending.
    pub best: Vec<CandidateId>,
    /// Every candidate is good.
    pub all_good: bool,
    /// Every candidate is bad.
    pub all_bad: bool,
    /// The choice matters (see the module docs).
    pub matters: bool,
}

impl SetFrame {
    /// The candidate with number `id`.
    pub fn candidate(&self, id: CandidateId) -> Option<&SetCandidate> {
        self.candidates.iter().find(|c| c.id == id)
    }
}

/// A frame as made: its record and the JPEG a selector is sent.
#[derive(Debug, Clone)]
pub struct MadeFrame {
    /// The line of `frames.jsonl`.
    pub record: SetFrame,
    /// The image bytes (JPEG).
    pub jpeg: Vec<u8>,
}

/// The best answers of `candidates`: within the margins of the best traversability, then of the
/// best Fréchet distance among those.
pub fn best_answers(candidates: &[SetCandidate]) -> Vec<CandidateId> {
    let top = candidates.iter().map(|c| c.traversability).fold(f64::NEG_INFINITY, f64::max);
    let pool: Vec<&SetCandidate> =
        candidates.iter().filter(|c| c.traversability >= top - BEST_TRAVERSABILITY_MARGIN - 1e-12).collect();
    let closest = pool.iter().map(|c| c.frechet_m).fold(f64::INFINITY, f64::min);
    let mut best: Vec<CandidateId> =
        pool.iter().filter(|c| c.frechet_m <= closest + BEST_FRECHET_MARGIN_M + 1e-12).map(|c| c.id).collect();
    best.sort_unstable();
    best
}

fn frame_record(
    kind: ScenarioKind,
    seed: u64,
    frame: &crate::EvalFrame,
    cvae: &vltgs_cvae::Generator,
    spec: &SetSpec,
) -> Result<Option<MadeFrame>, EvalError> {
    let obs = frame.observation();
    let outputs = CvaeOutputs::of(&obs, cvae, None)?;
    // VL-TGS's pooling uses no randomness; the rng only satisfies the trait.
    let mut rng = <ChaCha8Rng as rand::SeedableRng>::seed_from_u64(seed);
    let set = CvaePooled::default().propose(&obs, &outputs, &mut rng)?;
    let renderer = OverlayRenderer::new(frame.frame.camera.model)
        .with_max_width(spec.max_width)?
        .with_projection(GroundProjection { label_at: spec.labels, ..GroundProjection::default() })?;
    let drawn = renderer.render_in_view(&frame.frame.image, &set.paths, None)?;
    if drawn.overlay.visible_numbers().is_empty() {
        return Ok(None);
    }
    let goal = frame.frame.goal;
    let candidates = drawn
        .shown
        .iter()
        .enumerate()
        .map(|(j, &k)| {
            let path = &set.paths[k];
            let s = score_path(path, &frame.frame.reference_path, &frame.frame.semantic_map)?;
            Ok(SetCandidate {
                id: CandidateId::new(j),
                goal_distance_m: goal_distance(path, &goal),
                traversability: s.traversability,
                frechet_m: s.frechet_m,
                path: path.points().iter().map(|p| [p.x, p.y]).collect(),
            })
        })
        .collect::<Result<Vec<_>, EvalError>>()?;
    let best = best_answers(&candidates);
    let good = |c: &SetCandidate| c.traversability >= CANDIDATE_CEILING_TRAVERSABILITY;
    let all_good = candidates.iter().all(good);
    let all_bad = !candidates.iter().any(good);
    let matters = !all_good && !all_bad && best.len() < candidates.len();
    let id = format!("{}-{seed}-{}", kind.name(), frame.index);
    let jpeg = encode_jpeg(&drawn.overlay.image, spec.jpeg_quality)?.bytes;
    let record = SetFrame {
        image: format!("images/{id}.jpg"),
        id,
        scenario: kind.name().to_owned(),
        seed,
        frame: frame.index,
        goal: [goal.x, goal.y],
        candidates,
        best,
        all_good,
        all_bad,
        matters,
    };
    Ok(Some(MadeFrame { record, jpeg }))
}

/// Makes the set of `spec` with `cvae` (scenes in parallel; the result is in set order and the
/// same on every run).
///
/// # Errors
/// [`EvalError::InvalidParameter`] / [`EvalError::TrainingSeed`] for a bad spec; simulator,
/// generator and drawing errors.
pub fn make_set(spec: &SetSpec, cvae: &vltgs_cvae::Generator) -> Result<Vec<MadeFrame>, EvalError> {
    spec.validate()?;
    let scenes: Vec<(ScenarioKind, u64)> =
        spec.scenarios.iter().flat_map(|&k| (0..spec.scenes as u64).map(move |r| (k, spec.first_seed + r))).collect();
    // exact odometry: the set's images and answers stay what they were before the benchmark's
    // odometry got noisy
    let protocol = Protocol { frames: spec.frames_per_scene, odometry: OdometryModel::Exact, ..Protocol::default() };
    let per_scene: Vec<Result<Vec<MadeFrame>, EvalError>> = scenes
        .par_iter()
        .map(|&(kind, seed)| {
            let world = generate(kind, seed, &WorldConfig::default())?;
            let mut out = Vec::new();
            for frame in scene_frames(&world, &protocol)? {
                out.extend(frame_record(kind, seed, &frame, cvae, spec)?);
            }
            Ok(out)
        })
        .collect();
    let mut frames = Vec::new();
    for scene in per_scene {
        frames.extend(scene?);
    }
    Ok(frames)
}

/// The `set.json` of a made set.
pub fn set_meta(spec: &SetSpec, cvae: &vltgs_cvae::Generator, frames: usize) -> SetMeta {
    SetMeta {
        schema: SCHEMA_VERSION,
        spec: spec.clone(),
        generator: format!("{} parameters, K = {}", cvae.parameter_count(), cvae.config().paths),
        frames,
        best_margins: [BEST_TRAVERSABILITY_MARGIN, BEST_FRECHET_MARGIN_M],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn c(id: usize, t: f64, f: f64) -> SetCandidate {
        SetCandidate {
            id: CandidateId::new(id),
            goal_distance_m: 1.0,
            traversability: t,
            frechet_m: f,
            path: vec![[1.0, 0.0]],
        }
    }

    #[test]
    fn best_answers_are_near_the_best_traversability_then_the_best_frechet() {
        let cands = [c(0, 0.60, 0.2), c(1, 1.00, 1.4), c(2, 0.99, 0.8), c(3, 0.97, 0.1), c(4, 1.0, 1.31)];
        // 0.97 is 3 points below the best: out. Among 1, 2, 4: best Fréchet 0.8, +0.5 -> 1.3.
        assert_eq!(best_answers(&cands), vec![CandidateId::new(2)]);
        assert_eq!(best_answers(&[c(0, 0.5, 1.0), c(1, 0.5, 1.2)]), vec![CandidateId::new(0), CandidateId::new(1)]);
    }

    #[test]
    fn a_bad_spec_is_refused() {
        assert!(SetSpec::full().validate().is_ok());
        assert!(SetSpec { scenes: 0, ..SetSpec::small() }.validate().is_err());
        assert!(SetSpec { jpeg_quality: 0, ..SetSpec::small() }.validate().is_err());
        assert!(SetSpec { max_width: 10, ..SetSpec::small() }.validate().is_err());
        assert!(matches!(
            SetSpec { first_seed: TRAINING_SEED_START - 1, scenes: 2, ..SetSpec::small() }.validate(),
            Err(EvalError::TrainingSeed { .. })
        ));
        let json = serde_json::to_string(&SetSpec::small()).unwrap();
        assert!(json.contains("\"flower_bed\""), "{json}");
        assert_eq!(serde_json::from_str::<SetSpec>(&json).unwrap(), SetSpec::small());
    }
}
