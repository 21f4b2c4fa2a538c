//! [`LearnedSelector`]: the workspace's [`Selector`] that picks the candidate whose footprint the
//! walkable-ground model finds most walkable, ties by goal order.

use std::sync::{Arc, Mutex, PoisonError};
use std::time::Instant;

use image::RgbImage;
use vltgs_core::{CameraModel, CandidateId, Path2};
use vltgs_vlm::{OfferedCandidate, Selection, SelectionQuery, Selector, VlmError};

use crate::WalkableError;
use crate::error::in_range;
use crate::footprint::{Footprint, FootprintScore, footprint_score};
use crate::mask::WalkableMask;
use crate::model::WalkableModel;

/// One frame's mask with what scoring a path on it needs (camera, footprint): what the fast
/// planner scores every generation with between the selector's answers.
#[derive(Debug, Clone)]
pub struct WalkableView {
    mask: Arc<WalkableMask>,
    camera: CameraModel,
    footprint: Footprint,
}

impl WalkableView {
    /// The walkable score of `path` (robot frame of the image, origin excluded).
    pub fn score(&self, path: &Path2) -> FootprintScore {
        footprint_score(&self.mask, &self.camera, path, &self.footprint)
    }

    /// The walkable score of `path` starting at `start` (both in the image's robot frame): a
    /// later frame's path moved into this one.
    pub fn score_from(&self, start: vltgs_core::Point2, path: &Path2) -> FootprintScore {
        crate::footprint::footprint_score_from(&self.mask, &self.camera, start, path, &self.footprint)
    }

    /// The mask.
    pub fn mask(&self) -> &WalkableMask {
        &self.mask
    }
}

/// One offered candidate's score on the current frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CandidateScore {
    /// The candidate's number (as drawn and offered).
    pub id: CandidateId,
    /// Its footprint's walkable score.
    pub score: FootprintScore,
}

/// How close to the best walkable score a candidate must be to count as a tie, which the goal
/// order then breaks (the learned selector's default, [`LearnedSelector::tolerance`]).
pub const DEFAULT_TOLERANCE: f64 = 0.1;

/// [`pick`] with the goal order of `candidates` (the selector's candidates: nearest the goal
/// first, ties to the lower id).
pub fn pick_in_goal_order(
    scores: &[CandidateScore],
    candidates: &[OfferedCandidate],
    tolerance: f64,
) -> Option<CandidateId> {
    let mut order = candidates.to_vec();
    order.sort_by(|a, b| a.goal_distance_m.total_cmp(&b.goal_distance_m).then(a.id.cmp(&b.id)));
    let order: Vec<CandidateId> = order.iter().map(|c| c.id).collect();
    pick(scores, &order, tolerance)
}

/// The pick among `scores`: the highest walkable score, and among those within `tolerance` of
/// it the one listed first in `goal_order` (ids, nearest the goal first). Candidates without a
/// score (not enough of the footprint in view) count as 0. `None` when `scores` is empty.
pub fn pick(scores: &[CandidateScore], goal_order: &[CandidateId], tolerance: f64) -> Option<CandidateId> {
    let value = |s: &CandidateScore| s.score.walkable.unwrap_or(0.0);
    let best = scores.iter().map(value).fold(f64::NEG_INFINITY, f64::max);
    if !best.is_finite() {
        return None;
    }
    let near: Vec<CandidateId> = scores.iter().filter(|s| value(s) >= best - tolerance).map(|s| s.id).collect();
    goal_order.iter().copied().find(|id| near.contains(id)).or_else(|| near.iter().copied().min())
}

/// A selector that looks at the camera image without a VLM: the walkable-ground model's mask,
/// each offered candidate's footprint read from it ([`footprint_score`], with the one camera
/// model), the most walkable one chosen (ties within [`LearnedSelector::tolerance`] by goal order).
///
/// The query's image carries the numbered lines, which would hide the ground under them, so the
/// caller hands over the frame itself first: [`LearnedSelector::score_frame`] (the raw camera
/// image and the offered candidates' paths, numbered as offered). `select` then answers from
/// those scores; the handle is shared, so clones see the same frame.
#[derive(Debug, Clone)]
pub struct LearnedSelector {
    model: Arc<WalkableModel>,
    camera: CameraModel,
    footprint: Footprint,
    tolerance: f64,
    frames: Arc<Mutex<Frames>>,
}

/// The scores of recent frames, each under the query it was prepared for (the hash of the
/// query's image bytes and instruction), so that a selector answering on another thread reads the
/// scores of the frame it was asked about even when the next frame is already prepared.
#[derive(Debug, Default)]
struct Frames {
    keyed: std::collections::VecDeque<(u64, Vec<CandidateScore>)>,
    latest: Vec<CandidateScore>,
}

/// Frames kept for queries still in flight.
const KEPT_FRAMES: usize = 8;

fn query_key(query: &SelectionQuery) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    query.image().bytes().hash(&mut h);
    query.instruction().hash(&mut h);
    h.finish()
}

impl LearnedSelector {
    /// The selector for images taken by `camera`, with the default footprint and a tie
    /// tolerance of 0.1.
    pub fn new(model: Arc<WalkableModel>, camera: CameraModel) -> Self {
        LearnedSelector {
            model,
            camera,
            footprint: Footprint::default(),
            tolerance: DEFAULT_TOLERANCE,
            frames: Arc::default(),
        }
    }

    /// With the shipped model ([`WalkableModel::embedded`]).
    pub fn embedded(camera: CameraModel) -> Result<Self, WalkableError> {
        Ok(Self::new(Arc::new(WalkableModel::embedded()?), camera))
    }

    /// Projects footprints with `camera` (e.g. the mount a recording's TF gives); the scores
    /// stay shared with the clones.
    pub fn with_camera(mut self, camera: CameraModel) -> Self {
        self.camera = camera;
        self
    }

    /// Samples footprints with `footprint`.
    pub fn with_footprint(mut self, footprint: Footprint) -> Result<Self, WalkableError> {
        footprint.validate()?;
        self.footprint = footprint;
        Ok(self)
    }

    /// Candidates within `tolerance` of the best score go by goal order (in [0, 1]).
    pub fn with_tolerance(mut self, tolerance: f64) -> Result<Self, WalkableError> {
        in_range("learned selector tie tolerance", "in [0, 1]", tolerance, 0.0, 1.0)?;
        self.tolerance = tolerance;
        Ok(self)
    }

    /// The tie tolerance.
    pub fn tolerance(&self) -> f64 {
        self.tolerance
    }

    /// The camera the footprints are projected with.
    pub fn camera(&self) -> &CameraModel {
        &self.camera
    }

    /// The model.
    pub fn model(&self) -> &WalkableModel {
        &self.model
    }

    /// Scores `offered` (number, robot-frame path) on `image`, keeps the scores for the next
    /// [`Selector::select`] of a query it was not told about (see
    /// [`LearnedSelector::score_query`]), and returns them with the mask.
    pub fn score_frame(
        &self,
        image: &RgbImage,
        offered: &[(CandidateId, &Path2)],
    ) -> Result<(WalkableMask, Vec<CandidateScore>), WalkableError> {
        let mask = self.model.predict(image)?;
        let scores = self.score_mask(&mask, offered);
        self.frames.lock().unwrap_or_else(PoisonError::into_inner).latest = scores.clone();
        Ok((mask, scores))
    }

    /// The model's mask of `image`, ready to score paths on.
    pub fn view(&self, image: &RgbImage) -> Result<WalkableView, WalkableError> {
        Ok(WalkableView { mask: Arc::new(self.model.predict(image)?), camera: self.camera, footprint: self.footprint })
    }

    /// Scores `offered` (numbers as in `query`) on `view`, the mask of the frame behind `query`,
    /// and keeps the scores: `select(query)` answers from them however many frames are scored
    /// in between (up to 8 kept).
    pub fn score_query(
        &self,
        query: &SelectionQuery,
        view: &WalkableView,
        offered: &[(CandidateId, &Path2)],
    ) -> Vec<CandidateScore> {
        let scores: Vec<CandidateScore> =
            offered.iter().map(|(id, path)| CandidateScore { id: *id, score: view.score(path) }).collect();
        let mut frames = self.frames.lock().unwrap_or_else(PoisonError::into_inner);
        if frames.keyed.len() == KEPT_FRAMES {
            frames.keyed.pop_front();
        }
        frames.keyed.push_back((query_key(query), scores.clone()));
        frames.latest = scores.clone();
        scores
    }

    /// Scores `offered` on a mask already predicted (nothing is kept).
    pub fn score_mask(&self, mask: &WalkableMask, offered: &[(CandidateId, &Path2)]) -> Vec<CandidateScore> {
        offered
            .iter()
            .map(|(id, path)| CandidateScore {
                id: *id,
                score: footprint_score(mask, &self.camera, path, &self.footprint),
            })
            .collect()
    }

    /// The scores of the last frame scored.
    pub fn scores(&self) -> Vec<CandidateScore> {
        self.frames.lock().unwrap_or_else(PoisonError::into_inner).latest.clone()
    }

    /// The pick among `scores` with this selector's tolerance, ties by `goal_order`.
    pub fn pick(&self, scores: &[CandidateScore], goal_order: &[CandidateId]) -> Option<CandidateId> {
        pick(scores, goal_order, self.tolerance)
    }
}

impl Selector for LearnedSelector {
    fn name(&self) -> String {
        "learned".into()
    }

    fn select(&self, query: &SelectionQuery, _deadline: Instant) -> Result<Selection, VlmError> {
        let start = Instant::now();
        let frame = {
            let frames = self.frames.lock().unwrap_or_else(PoisonError::into_inner);
            let key = query_key(query);
            match frames.keyed.iter().rev().find(|(k, _)| *k == key) {
                Some((_, scores)) => scores.clone(),
                None => frames.latest.clone(),
            }
        };
        let mut offered = Vec::with_capacity(query.candidates().len());
        for c in query.candidates() {
            match frame.iter().find(|s| s.id == c.id) {
                Some(s) => offered.push(*s),
                None => {
                    return Err(VlmError::InvalidQuery {
                        reason: format!(
                            "the learned selector has no score for candidate {} (score_frame was not given this frame)",
                            c.id
                        ),
                    });
                }
            }
        }
        let id = pick_in_goal_order(&offered, query.candidates(), self.tolerance)
            .ok_or_else(|| VlmError::InvalidQuery { reason: "no candidate trajectories".into() })?;
        let score = offered.iter().find(|s| s.id == id).and_then(|s| s.score.walkable);
        Ok(Selection {
            id,
            raw_answer: String::new(),
            latency: start.elapsed(),
            provider: self.name(),
            usage: None,
            reasoning: Some(match score {
                Some(s) => format!("most walkable footprint, {:.0} % walkable", 100.0 * s),
                None => "no footprint in view; the nearest to the goal".into(),
            }),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(id: usize, w: Option<f64>) -> CandidateScore {
        CandidateScore {
            id: CandidateId::new(id),
            score: FootprintScore { walkable: w, samples_in_view: 9, samples: 9 },
        }
    }

    #[test]
    fn pick_prefers_walkable_then_goal_order() {
        let order: Vec<CandidateId> = (0..3).map(CandidateId::new).collect();
        assert_eq!(pick(&[s(0, Some(0.47)), s(1, Some(1.0)), s(2, None)], &order, 0.1), Some(CandidateId::new(1)));
        // within the tolerance the one nearer the goal wins
        assert_eq!(pick(&[s(0, Some(0.93)), s(1, Some(1.0))], &order, 0.1), Some(CandidateId::new(0)));
        assert_eq!(pick(&[s(0, None), s(2, None)], &order, 0.1), Some(CandidateId::new(0)));
        assert_eq!(pick(&[], &order, 0.1), None);
    }
}
