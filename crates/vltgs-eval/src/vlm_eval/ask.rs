//! Asking a selector about every frame of a set, and the offline answers beside it.

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use vltgs_vlm::{
    CandidateId, ImageData, OfferedCandidate, PromptTemplate, SelectionQuery, Selector, TokenUsage, VlmError,
};

use super::SetFrame;

/// What became of one question.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AnswerOutcome {
    /// A valid number.
    Chosen(CandidateId),
    /// The answer could not be read (out of format, ambiguous, cut off at the token limit).
    OutOfFormat(String),
    /// The answer named a number that was not drawn.
    InvalidId(i64),
    /// No answer: transport, HTTP, deadline, refusal.
    Error(String),
}

/// One frame's answer, as cached in `answers-*.jsonl`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrameAnswer {
    /// [`SetFrame::id`].
    pub frame: String,
    /// What came of it.
    pub outcome: AnswerOutcome,
    /// Wall time of the question, milliseconds (0 for offline selectors).
    pub latency_ms: f64,
    /// The model's text, when there was one.
    pub raw_answer: Option<String>,
    /// Tokens the API reported for the answer (valid answers only).
    #[serde(default)]
    pub usage: Option<TokenUsage>,
}

impl FrameAnswer {
    /// The chosen number, if valid.
    pub fn chosen(&self) -> Option<CandidateId> {
        match self.outcome {
            AnswerOutcome::Chosen(id) => Some(id),
            _ => None,
        }
    }
}

/// Selectors that need no server: the floor and the ceiling beside a model's score.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OfflineSelector {
    /// The candidate ending closest to the goal (MTG's rule; number 0 in goal order).
    Heuristic,
    /// The candidate with the best ground truth: highest traversability, then lowest Fréchet
    /// (it knows the truth; a ceiling, not a method).
    Oracle,
    /// A uniformly random drawn number, seeded per frame from this seed.
    Random(u64),
}

impl OfflineSelector {
    /// `heuristic`, `oracle (ground truth)`, `random`.
    pub fn name(self) -> &'static str {
        match self {
            OfflineSelector::Heuristic => "heuristic",
            OfflineSelector::Oracle => "oracle (ground truth)",
            OfflineSelector::Random(_) => "random",
        }
    }
}

/// FNV-1a of the frame id: a per-frame seed that does not depend on the set's order.
fn frame_hash(id: &str) -> u64 {
    id.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
}

/// The answers of an offline selector on every frame.
pub fn offline_answers(set: &[SetFrame], selector: OfflineSelector) -> Vec<FrameAnswer> {
    set.iter()
        .map(|f| {
            let pick = match selector {
                OfflineSelector::Heuristic => {
                    f.candidates.iter().min_by(|a, b| a.goal_distance_m.total_cmp(&b.goal_distance_m)).map(|c| c.id)
                }
                OfflineSelector::Oracle => f
                    .candidates
                    .iter()
                    .min_by(|a, b| {
                        b.traversability.total_cmp(&a.traversability).then(a.frechet_m.total_cmp(&b.frechet_m))
                    })
                    .map(|c| c.id),
                OfflineSelector::Random(seed) => {
                    let mut rng = <ChaCha8Rng as rand::SeedableRng>::seed_from_u64(seed ^ frame_hash(&f.id));
                    (!f.candidates.is_empty()).then(|| f.candidates[rng.random_range(0..f.candidates.len())].id)
                }
            };
            FrameAnswer {
                frame: f.id.clone(),
                outcome: pick.map_or_else(|| AnswerOutcome::Error("no candidate".into()), AnswerOutcome::Chosen),
                latency_ms: 0.0,
                raw_answer: None,
                usage: None,
            }
        })
        .collect()
}

/// The query a selector gets for `frame`: its image, its drawn candidates, the prompt.
pub fn frame_query(frame: &SetFrame, jpeg: Vec<u8>, prompt: &PromptTemplate) -> Result<SelectionQuery, VlmError> {
    let candidates: Vec<OfferedCandidate> =
        frame.candidates.iter().map(|c| OfferedCandidate { id: c.id, goal_distance_m: c.goal_distance_m }).collect();
    let instruction = prompt.render(&candidates);
    SelectionQuery::new(ImageData::new(jpeg, "image/jpeg")?, candidates, instruction)
}

fn classify(frame: &SetFrame, result: Result<vltgs_vlm::Selection, VlmError>, latency: Duration) -> FrameAnswer {
    let usage = result.as_ref().ok().and_then(|s| s.usage);
    let (outcome, raw_answer) = match result {
        Ok(s) => (AnswerOutcome::Chosen(s.id), Some(s.raw_answer)),
        Err(VlmError::InvalidId { id, .. }) => (AnswerOutcome::InvalidId(id), None),
        Err(ref e @ VlmError::Unparseable { ref answer, .. }) => {
            (AnswerOutcome::OutOfFormat(e.to_string()), Some(answer.clone()))
        }
        Err(e @ VlmError::Truncated { .. }) => (AnswerOutcome::OutOfFormat(e.to_string()), None),
        Err(e) => (AnswerOutcome::Error(e.to_string()), None),
    };
    FrameAnswer { frame: frame.id.clone(), outcome, latency_ms: latency.as_secs_f64() * 1e3, raw_answer, usage }
}

/// Asks `selector` about each `(frame, jpeg)` with `prompt`, at most `concurrency` questions at
/// a time, each within `deadline` (the client's retries included). `on_answer` sees every
/// answer as it arrives (to cache it); the result is in the order of `frames`.
pub fn ask_all(
    frames: &[(SetFrame, Vec<u8>)],
    selector: &dyn Selector,
    prompt: &PromptTemplate,
    deadline: Duration,
    concurrency: usize,
    on_answer: &(dyn Fn(&FrameAnswer) + Sync),
) -> Vec<FrameAnswer> {
    let next = AtomicUsize::new(0);
    let answers: Mutex<Vec<Option<FrameAnswer>>> = Mutex::new(vec![None; frames.len()]);
    std::thread::scope(|scope| {
        for _ in 0..concurrency.clamp(1, 64).min(frames.len().max(1)) {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some((frame, jpeg)) = frames.get(i) else { break };
                    let start = Instant::now();
                    let result =
                        frame_query(frame, jpeg.clone(), prompt).and_then(|q| selector.select_within(&q, deadline));
                    let answer = classify(frame, result, start.elapsed());
                    on_answer(&answer);
                    if let Ok(mut all) = answers.lock() {
                        all[i] = Some(answer);
                    }
                }
            });
        }
    });
    let answers = answers.into_inner().unwrap_or_else(std::sync::PoisonError::into_inner);
    answers
        .into_iter()
        .zip(frames)
        .map(|(a, (f, _))| {
            a.unwrap_or_else(|| FrameAnswer {
                frame: f.id.clone(),
                outcome: AnswerOutcome::Error("not asked".into()),
                latency_ms: 0.0,
                raw_answer: None,
                usage: None,
            })
        })
        .collect()
}
