//! Selectors: the second half of every method, and the images a VLM is shown.

use std::sync::Arc;
use std::time::Duration;

use image::RgbImage;
use serde::{Deserialize, Serialize};
use vltgs_core::{GridMap, Path2, Point2};
use vltgs_overlay::{GroundProjection, OverlayRenderer, encode_jpeg};
use vltgs_vlm::{CandidateId, Heuristic, ImageData, OfferedCandidate, PromptTemplate, SelectionQuery, Selector};

use vltgs_walkable::{
    CandidateScore, DEFAULT_TOLERANCE, Footprint, WalkableModel, footprint_score, pick_in_goal_order,
};

use crate::methods::{CandidateSet, goal_distance, join_marks};
use crate::{EvalError, Observation};

/// How a method picks one candidate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SelectorKind {
    /// The candidate ending closest to the goal (MTG's rule), ties to the lower id.
    Heuristic,
    /// The ground-truth oracle ([`vltgs_metrics::oracle_pick`]: the highest semantic
    /// traversability as the benchmark scores it, then the lowest Fréchet distance, then the
    /// lower id): the ceiling of what selection can do with these candidates, not a method.
    Oracle,
    /// A vision-language model over HTTP, shown the annotated camera image.
    Vlm,
    /// The walkable-ground model ([`vltgs_walkable::LearnedSelector`]'s rule): the offered
    /// candidate whose ground footprint looks most walkable on the raw camera image, ties
    /// within 0.1 by goal order. No ground truth.
    Learned,
}

impl SelectorKind {
    /// `heuristic`, `oracle`, `vlm` or `learned`.
    pub fn as_str(self) -> &'static str {
        match self {
            SelectorKind::Heuristic => "heuristic",
            SelectorKind::Oracle => "oracle",
            SelectorKind::Vlm => "vlm",
            SelectorKind::Learned => "learned",
        }
    }

    /// How a row names its selector: `heuristic`, `oracle`, or `vlm: MODEL` (`vlm` when the
    /// model is not known).
    pub fn label(self, vlm_model: Option<&str>) -> String {
        match (self, vlm_model) {
            (SelectorKind::Vlm, Some(m)) => format!("vlm: {m}"),
            _ => self.as_str().to_string(),
        }
    }

    /// Whether it reads the ground truth (only the oracle).
    pub fn uses_ground_truth(self) -> bool {
        self == SelectorKind::Oracle
    }
}

/// The ground truth of a frame, which only the oracle reads (and the harness, to score).
#[derive(Debug, Clone, Copy)]
pub struct GroundTruth<'a> {
    /// The semantic traversability map, robot frame.
    pub semantic_map: &'a GridMap,
    /// The human-like reference path, robot frame, origin excluded.
    pub reference_path: &'a Path2,
}

impl std::str::FromStr for SelectorKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "heuristic" => Ok(SelectorKind::Heuristic),
            "oracle" => Ok(SelectorKind::Oracle),
            "vlm" => Ok(SelectorKind::Vlm),
            "learned" => Ok(SelectorKind::Learned),
            _ => Err(format!("unknown selector '{s}' (heuristic, learned, oracle or vlm)")),
        }
    }
}

/// The CoNVOI-style instruction: the image shows numbered points, the answer is a sequence.
pub const CONVOI_PROMPT: &str = "I am a wheeled robot that cannot go over high bumps. This is the image I am seeing right now. The numbered points mark obstacle-free spots on the ground. Pick the points I should drive through, in order, to navigate safely towards the goal, like what humans do. Remember that I must walk on pavements, avoid rough, bumpy terrains, and follow the rules. I cannot go over/under the curbs. Provide the answer in this form: {'trajectory': [first, second]}";

/// A VLM and how to ask it.
#[derive(Clone)]
pub struct VlmSetup {
    /// The model (e.g. a `vltgs_vlm::HttpSelector`).
    pub selector: Arc<dyn Selector>,
    /// The instruction for line candidates (default: the paper's).
    pub prompt: PromptTemplate,
    /// Time allowed per answer, retries included.
    pub deadline: Duration,
}

impl std::fmt::Debug for VlmSetup {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("VlmSetup").field("selector", &self.selector.name()).field("deadline", &self.deadline).finish()
    }
}

/// The candidates of `set` that the selector is offered, as indices into the set, in the order
/// they are numbered for it: with `in_view`, the live loop's rule (only line candidates with a
/// part in the camera's view, numbered `0..m` without gaps, as
/// [`OverlayRenderer::render_in_view`] draws them; all of them when none is in view); without,
/// all. CoNVOI-style sets offer every sequence (their marks are drawn, not the lines).
pub fn offered(obs: &Observation<'_>, set: &CandidateSet, in_view: bool) -> Result<Vec<usize>, EvalError> {
    if !in_view || !set.marks.is_empty() || set.is_empty() {
        return Ok((0..set.len()).collect());
    }
    let drawn = OverlayRenderer::new(obs.camera.model).render(obs.image, &set.paths, None)?;
    let shown: Vec<usize> = drawn.labels.iter().filter(|l| l.center.is_some()).map(|l| l.candidate).collect();
    Ok(if shown.is_empty() { (0..set.len()).collect() } else { shown })
}

/// What the VLM would be shown for `set` on the frame seen as `obs`: the `offered` lines (the
/// paper's overlay, numbered from 0 in the order given) or, for CoNVOI-style sets, the numbered
/// marks. `selected` (an index into the set) is drawn green.
pub fn annotated_image(
    obs: &Observation<'_>,
    set: &CandidateSet,
    offered: &[usize],
    selected: Option<usize>,
) -> Result<RgbImage, EvalError> {
    let renderer = OverlayRenderer::new(obs.camera.model);
    if set.marks.is_empty() {
        let subset: Vec<Path2> = offered.iter().map(|&k| set.paths[k].clone()).collect();
        let selected = selected.and_then(|s| offered.iter().position(|&k| k == s));
        return Ok(renderer.render(obs.image, &subset, selected)?.image);
    }
    let dots: Vec<Path2> = set.marks.iter().map(|m| Path2::new(vec![*m])).collect::<Result<_, _>>()?;
    let renderer =
        renderer.with_projection(GroundProjection { include_origin: false, ..GroundProjection::default() })?;
    Ok(renderer.render(obs.image, &dots, None)?.image)
}

/// The selectors a run can ask besides the offline rules: a VLM, and the walkable-ground model.
#[derive(Debug, Clone, Copy, Default)]
pub struct Selectors<'a> {
    /// For [`SelectorKind::Vlm`].
    pub vlm: Option<&'a VlmSetup>,
    /// For [`SelectorKind::Learned`].
    pub learned: Option<&'a WalkableModel>,
}

/// The chosen candidate.
#[derive(Debug, Clone, PartialEq)]
pub struct Chosen {
    /// Its path (robot frame, origin excluded).
    pub path: Path2,
    /// Its index in the set (`None` when a VLM named a CoNVOI sequence the set did not list).
    pub index: Option<usize>,
}

/// Picks one of the `offered` candidates of `set` (indices into it, numbered 0.. for the
/// selector in that order, [`offered`]) with `kind`. Only the oracle reads `truth`.
pub fn choose(
    kind: SelectorKind,
    obs: &Observation<'_>,
    set: &CandidateSet,
    offered: &[usize],
    truth: &GroundTruth<'_>,
    selectors: Selectors<'_>,
) -> Result<Chosen, EvalError> {
    if offered.is_empty() || offered.iter().any(|&k| k >= set.len()) {
        return Err(EvalError::InvalidParameter {
            what: "offered candidates",
            expected: "at least one index into the set",
            value: offered.len() as f64,
        });
    }
    let goal = obs.goal;
    let candidates: Vec<OfferedCandidate> = offered
        .iter()
        .enumerate()
        .map(|(j, &k)| OfferedCandidate {
            id: CandidateId::new(j),
            goal_distance_m: goal_distance(&set.paths[k], &goal),
        })
        .collect();
    let number = match kind {
        SelectorKind::Heuristic => {
            // offline: the heuristic never looks at the image
            let image = ImageData::new(vec![0u8; 1], "image/png")?;
            let query = SelectionQuery::new(image, candidates, "offline selection")?;
            Heuristic.select_within(&query, Duration::from_secs(1))?.id.index()
        }
        SelectorKind::Oracle => {
            let paths: Vec<Path2> = offered.iter().map(|&k| set.paths[k].clone()).collect();
            vltgs_metrics::oracle_pick(&paths, truth.reference_path, truth.semantic_map)?.unwrap_or(0)
        }
        SelectorKind::Vlm => return ask_vlm(selectors.vlm.ok_or(EvalError::NoVlm)?, obs, set, offered, candidates),
        SelectorKind::Learned => {
            let model = selectors.learned.ok_or_else(|| EvalError::Argument {
                what: "selector",
                value: "learned".into(),
                expected: "the walkable-ground model in Selectors::learned",
            })?;
            learned_pick(model, obs, set, offered, &candidates)?
        }
    };
    let index = offered[number];
    Ok(Chosen { path: set.paths[index].clone(), index: Some(index) })
}

/// The walkable-ground model's pick among the offered candidates (numbered as offered).
fn learned_pick(
    model: &WalkableModel,
    obs: &Observation<'_>,
    set: &CandidateSet,
    offered: &[usize],
    candidates: &[OfferedCandidate],
) -> Result<usize, EvalError> {
    let mask = model.predict(obs.image)?;
    let footprint = Footprint::default();
    let scores: Vec<CandidateScore> = offered
        .iter()
        .enumerate()
        .map(|(j, &k)| CandidateScore {
            id: CandidateId::new(j),
            score: footprint_score(&mask, &obs.camera.model, &set.paths[k], &footprint),
        })
        .collect();
    Ok(pick_in_goal_order(&scores, candidates, DEFAULT_TOLERANCE).map_or(0, |id| id.index()))
}

fn ask_vlm(
    vlm: &VlmSetup,
    obs: &Observation<'_>,
    set: &CandidateSet,
    offered: &[usize],
    candidates: Vec<OfferedCandidate>,
) -> Result<Chosen, EvalError> {
    let annotated = annotated_image(obs, set, offered, None)?;
    let jpeg = encode_jpeg(&annotated, 85)?;
    let image = ImageData::new(jpeg.bytes, jpeg.mime)?;
    if set.marks.is_empty() {
        // The model sees the offered lines as 0..m; its answer maps back through `offered`.
        let prompt = vlm.prompt.render(&candidates);
        let query = SelectionQuery::new(image, candidates, prompt)?;
        let index = offered[vlm.selector.select_within(&query, vlm.deadline)?.id.index()];
        return Ok(Chosen { path: set.paths[index].clone(), index: Some(index) });
    }
    let goal = obs.goal;
    let marks: Vec<OfferedCandidate> = set
        .marks
        .iter()
        .enumerate()
        .map(|(k, m)| OfferedCandidate { id: CandidateId::new(k), goal_distance_m: (m - goal).norm() })
        .collect();
    let query = SelectionQuery::new(image, marks, CONVOI_PROMPT)?;
    // A CoNVOI answer names several marks, which the one-id answer rules of vltgs-vlm call
    // ambiguous: read the list from the answer they return with the refusal.
    let chosen = match vlm.selector.select_within(&query, vlm.deadline) {
        Ok(selection) => {
            let ids = mark_ids(&selection.raw_answer, set.marks.len());
            if ids.is_empty() { vec![selection.id.index()] } else { ids }
        }
        Err(vltgs_vlm::VlmError::Unparseable { answer, reason }) => {
            let ids = mark_ids(&answer, set.marks.len());
            if ids.is_empty() {
                return Err(vltgs_vlm::VlmError::Unparseable { answer, reason }.into());
            }
            ids
        }
        Err(e) => return Err(e.into()),
    };
    let mut by_range = chosen.clone();
    by_range.sort_by(|&a, &b| set.marks[a].coords.norm().total_cmp(&set.marks[b].coords.norm()));
    let index = set.sequences.iter().position(|s| *s == by_range);
    let points: Vec<Point2> = chosen.iter().map(|&i| set.marks[i]).collect();
    Ok(Chosen { path: join_marks(&points)?, index })
}

/// The distinct mark ids in the first `[...]` list after "trajectory" in a CoNVOI-style
/// answer, in the order given; unknown ids are dropped.
pub fn mark_ids(answer: &str, count: usize) -> Vec<usize> {
    let Some(start) = answer.find("trajectory") else { return Vec::new() };
    let rest = &answer[start..];
    let (Some(open), Some(close)) = (rest.find('['), rest.find(']')) else { return Vec::new() };
    if close < open {
        return Vec::new();
    }
    let mut ids = Vec::new();
    for tok in rest[open + 1..close].split(|c: char| !c.is_ascii_digit()).filter(|t| !t.is_empty()) {
        if let Ok(i) = tok.parse::<usize>()
            && i < count
            && !ids.contains(&i)
        {
            ids.push(i);
        }
    }
    ids
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mark_lists_are_read_in_order_without_unknown_ids() {
        assert_eq!(mark_ids("Sure. {'trajectory': [3, 1]}", 5), vec![3, 1]);
        assert_eq!(mark_ids("{\"trajectory\": [7, 2, 2]}", 5), vec![2]);
        assert!(mark_ids("no idea", 5).is_empty());
        assert!(mark_ids("trajectory ] [", 5).is_empty());
    }
}
