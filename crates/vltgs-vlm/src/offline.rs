//! Selectors that need no model: the MTG rule and a ground-truth oracle.

use std::collections::HashMap;
use std::sync::{Mutex, PoisonError};
use std::time::Instant;

use crate::{CandidateId, OfferedCandidate, Selection, SelectionQuery, Selector, VlmError};

/// The candidate with the lowest goal distance, ties to the lower id; `None` when empty.
pub fn closest(candidates: &[OfferedCandidate]) -> Option<&OfferedCandidate> {
    candidates.iter().min_by(|a, b| a.goal_distance_m.total_cmp(&b.goal_distance_m).then(a.id.cmp(&b.id)))
}

/// Picks the candidate closest to the goal (MTG's rule, the paper's baseline), ties to the
/// lower id. Answers at once; ignores the deadline.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Heuristic;

impl Selector for Heuristic {
    fn name(&self) -> String {
        "heuristic".into()
    }

    fn select(&self, query: &SelectionQuery, _deadline: Instant) -> Result<Selection, VlmError> {
        let start = Instant::now();
        let best = closest(query.candidates())
            .ok_or_else(|| VlmError::InvalidQuery { reason: "no candidate trajectories".into() })?;
        Ok(Selection {
            id: best.id,
            raw_answer: String::new(),
            latency: start.elapsed(),
            provider: self.name(),
            usage: None,
            reasoning: Some(format!("lowest goal distance, {:.2} m", best.goal_distance_m)),
        })
    }
}

/// **For benchmark ceilings only.** Picks the candidate with the highest ground-truth score
/// (e.g. the simulator's traversability of each trajectory), ties to the lower id. It needs
/// information no robot has; use it to bound what a perfect selector could reach.
///
/// Scores are set per step with [`Oracle::set_scores`] (the handle is shared, so a benchmark
/// can update scores while the oracle sits inside a combinator). A candidate without a score,
/// or with a non-finite one, is an error: a silently skipped candidate would flatter the ceiling.
#[derive(Debug, Default)]
pub struct Oracle {
    scores: Mutex<HashMap<CandidateId, f64>>,
}

impl Oracle {
    /// An oracle with `(id, score)` pairs; higher score is better.
    pub fn new(scores: impl IntoIterator<Item = (CandidateId, f64)>) -> Self {
        Self { scores: Mutex::new(scores.into_iter().collect()) }
    }

    /// Replaces all scores.
    pub fn set_scores(&self, scores: impl IntoIterator<Item = (CandidateId, f64)>) {
        let mut guard = self.scores.lock().unwrap_or_else(PoisonError::into_inner);
        *guard = scores.into_iter().collect();
    }
}

impl Selector for Oracle {
    fn name(&self) -> String {
        "oracle".into()
    }

    fn select(&self, query: &SelectionQuery, _deadline: Instant) -> Result<Selection, VlmError> {
        let start = Instant::now();
        let scores = self.scores.lock().unwrap_or_else(PoisonError::into_inner);
        let mut best: Option<(CandidateId, f64)> = None;
        for c in query.candidates() {
            let score = match scores.get(&c.id) {
                Some(s) if s.is_finite() => *s,
                Some(s) => {
                    return Err(VlmError::InvalidQuery {
                        reason: format!("oracle score of candidate {} is {s}", c.id),
                    });
                }
                None => {
                    return Err(VlmError::InvalidQuery {
                        reason: format!("the oracle has no score for candidate {}", c.id),
                    });
                }
            };
            let better = match best {
                None => true,
                Some((id, s)) => score > s || (score == s && c.id < id),
            };
            if better {
                best = Some((c.id, score));
            }
        }
        let (id, score) = best.ok_or_else(|| VlmError::InvalidQuery { reason: "no candidate trajectories".into() })?;
        Ok(Selection {
            id,
            raw_answer: String::new(),
            latency: start.elapsed(),
            provider: self.name(),
            usage: None,
            reasoning: Some(format!("highest ground-truth score, {score}")),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ImageData;
    use proptest::prelude::*;
    use std::time::Duration;

    fn query(c: &[(usize, f64)]) -> SelectionQuery {
        let image = ImageData::new(vec![0u8; 4], "image/png").unwrap();
        let c = c.iter().map(|&(id, d)| OfferedCandidate { id: CandidateId::new(id), goal_distance_m: d }).collect();
        SelectionQuery::new(image, c, "pick").unwrap()
    }

    fn scores(s: &[(usize, f64)]) -> Vec<(CandidateId, f64)> {
        s.iter().map(|&(id, score)| (CandidateId::new(id), score)).collect()
    }

    #[test]
    fn heuristic_picks_the_closest_ties_to_lower_id() {
        let q = query(&[(3, 4.0), (1, 2.5), (2, 2.5), (4, 9.0)]);
        let s = Heuristic.select_within(&q, Duration::ZERO).unwrap();
        assert_eq!(s.id, CandidateId::new(1));
        assert_eq!(s.provider, "heuristic");
    }

    #[test]
    fn oracle_picks_the_best_score_and_refuses_missing_scores() {
        let q = query(&[(1, 1.0), (2, 2.0), (3, 3.0)]);
        let oracle = Oracle::new(scores(&[(1, 0.2), (2, 0.9), (3, 0.9)]));
        assert_eq!(oracle.select_within(&q, Duration::ZERO).unwrap().id, CandidateId::new(2));
        oracle.set_scores(scores(&[(1, 0.95), (2, 0.9)]));
        assert!(matches!(oracle.select_within(&q, Duration::ZERO), Err(VlmError::InvalidQuery { .. })));
        oracle.set_scores(scores(&[(1, 0.1), (2, f64::NAN), (3, 0.3)]));
        assert!(oracle.select_within(&q, Duration::ZERO).is_err());
    }

    proptest! {
        #[test]
        fn heuristic_agrees_with_a_sort(dists in proptest::collection::vec(-100.0f64..100.0, 1..12)) {
            let c: Vec<(usize, f64)> = dists.iter().enumerate().map(|(i, &d)| (i * 2 + 1, d)).collect();
            let s = Heuristic.select_within(&query(&c), Duration::ZERO).unwrap();
            let mut sorted = c.clone();
            sorted.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
            prop_assert_eq!(s.id.index(), sorted[0].0);
        }
    }
}
