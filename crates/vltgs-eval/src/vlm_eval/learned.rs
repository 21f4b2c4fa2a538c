//! The learned selector on a set: the walkable-ground model reads each frame's *camera image*
//! (not the overlay, whose lines hide the ground under them), re-rendered from the frame's scene
//! seed and index exactly as the set was made, and picks the drawn candidate whose footprint
//! looks most walkable (ties within 0.1 by goal order). It sees what a robot has: the image,
//! the candidates' paths and their goal distances.

use std::collections::BTreeMap;

use rayon::prelude::*;
use vltgs_core::{Path2, Point2};
use vltgs_sim::{ScenarioKind, WorldConfig, generate};
use vltgs_vlm::OfferedCandidate;
use vltgs_walkable::{
    CandidateScore, DEFAULT_TOLERANCE, Footprint, WalkableModel, footprint_score, pick_in_goal_order,
};

use super::{AnswerOutcome, FrameAnswer, SetFrame, SetMeta};
use crate::{EvalError, OdometryModel, Protocol, scene_frames};

/// The learned selector's answer on every frame of `set` (made with `meta`'s spec), in set
/// order. A frame whose scene no longer renders as recorded is an error naming it.
pub fn learned_answers(set: &[SetFrame], meta: &SetMeta, model: &WalkableModel) -> Result<Vec<FrameAnswer>, EvalError> {
    let mut scenes: BTreeMap<(String, u64), Vec<usize>> = BTreeMap::new();
    for (i, f) in set.iter().enumerate() {
        scenes.entry((f.scenario.clone(), f.seed)).or_default().push(i);
    }
    let protocol =
        Protocol { frames: meta.spec.frames_per_scene, odometry: OdometryModel::Exact, ..Protocol::default() };
    let per_scene: Vec<Result<Vec<(usize, FrameAnswer)>, EvalError>> = scenes
        .par_iter()
        .map(|((scenario, seed), members)| {
            let kind: ScenarioKind = scenario.parse().map_err(|_| EvalError::Argument {
                what: "set frame scenario",
                value: scenario.clone(),
                expected: "a scenario name of vltgs-sim",
            })?;
            let world = generate(kind, *seed, &WorldConfig::default())?;
            let frames = scene_frames(&world, &protocol)?;
            members
                .iter()
                .map(|&i| {
                    let f = &set[i];
                    let frame = frames.iter().find(|e| e.index == f.frame).ok_or_else(|| EvalError::Argument {
                        what: "set frame",
                        value: f.id.clone(),
                        expected: "a frame index the set's protocol renders",
                    })?;
                    Ok((i, answer(f, &frame.frame.image, &frame.frame.camera.model, model)?))
                })
                .collect()
        })
        .collect();
    let mut answers: Vec<Option<FrameAnswer>> = vec![None; set.len()];
    for scene in per_scene {
        for (i, a) in scene? {
            answers[i] = Some(a);
        }
    }
    Ok(answers.into_iter().flatten().collect())
}

fn answer(
    f: &SetFrame,
    image: &image::RgbImage,
    camera: &vltgs_core::CameraModel,
    model: &WalkableModel,
) -> Result<FrameAnswer, EvalError> {
    let start = std::time::Instant::now();
    let mask = model.predict(image)?;
    let footprint = Footprint::default();
    let mut scores = Vec::with_capacity(f.candidates.len());
    for c in &f.candidates {
        let path = Path2::new(c.path.iter().map(|p| Point2::new(p[0], p[1])).collect())?;
        scores.push(CandidateScore { id: c.id, score: footprint_score(&mask, camera, &path, &footprint) });
    }
    let candidates: Vec<OfferedCandidate> =
        f.candidates.iter().map(|c| OfferedCandidate { id: c.id, goal_distance_m: c.goal_distance_m }).collect();
    let outcome = pick_in_goal_order(&scores, &candidates, DEFAULT_TOLERANCE)
        .map_or_else(|| AnswerOutcome::Error("no candidate".into()), AnswerOutcome::Chosen);
    Ok(FrameAnswer {
        frame: f.id.clone(),
        outcome,
        latency_ms: start.elapsed().as_secs_f64() * 1e3,
        raw_answer: None,
        usage: None,
    })
}
