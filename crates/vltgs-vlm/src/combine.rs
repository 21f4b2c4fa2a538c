//! Combinators: [`Fallback`] (try in turn) and [`Vote`] (ask several, keep the majority).

use std::collections::BTreeMap;
use std::sync::Arc;
use std::thread;
use std::time::{Duration, Instant};

use crate::{CandidateId, Selection, SelectionQuery, Selector, VlmError};

struct Stage {
    selector: Box<dyn Selector>,
    cap: Option<Duration>,
}

/// Tries selectors in turn until one gives a valid id, all within one deadline.
///
/// A stage may be capped ([`Fallback::capped`]) so that a slow model leaves time for the next:
/// it then gets `min(deadline, its start + cap)`. Every stage runs even when the deadline has
/// passed, so an offline selector placed last (e.g. [`crate::Heuristic`]) always answers; HTTP
/// stages with no time left fail at once.
///
/// ```
/// use std::time::Duration;
/// use vltgs_vlm::{OfferedCandidate, CandidateId, Fallback, Heuristic, ImageData, Oracle, SelectionQuery, Selector};
/// let image = ImageData::new(vec![1], "image/png").unwrap();
/// let c = vec![OfferedCandidate { id: CandidateId::new(1), goal_distance_m: 2.0 }, OfferedCandidate { id: CandidateId::new(2), goal_distance_m: 1.0 }];
/// let q = SelectionQuery::new(image, c, "pick").unwrap();
/// // The oracle has no scores, so it fails, and the heuristic answers.
/// let chain = Fallback::new(Oracle::default()).then(Heuristic);
/// let s = chain.select_within(&q, Duration::from_secs(1)).unwrap();
/// assert_eq!((s.id, s.provider.as_str()), (CandidateId::new(2), "heuristic"));
/// ```
pub struct Fallback {
    stages: Vec<Stage>,
}

impl std::fmt::Debug for Fallback {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.name())
    }
}

impl Fallback {
    /// A chain that starts with `first`.
    pub fn new(first: impl Selector + 'static) -> Self {
        Self { stages: vec![Stage { selector: Box::new(first), cap: None }] }
    }

    /// Adds `next`, tried when every earlier stage failed.
    pub fn then(mut self, next: impl Selector + 'static) -> Self {
        self.stages.push(Stage { selector: Box::new(next), cap: None });
        self
    }

    /// Limits the last added stage to `cap` of wall time.
    pub fn capped(mut self, cap: Duration) -> Self {
        if let Some(last) = self.stages.last_mut() {
            last.cap = Some(cap);
        }
        self
    }
}

impl Selector for Fallback {
    fn name(&self) -> String {
        let names: Vec<String> = self.stages.iter().map(|s| s.selector.name()).collect();
        format!("fallback({})", names.join(", "))
    }

    fn select(&self, query: &SelectionQuery, deadline: Instant) -> Result<Selection, VlmError> {
        let start = Instant::now();
        let mut errors: Vec<(String, VlmError)> = Vec::new();
        for stage in &self.stages {
            let stage_deadline = stage.cap.map_or(deadline, |cap| deadline.min(crate::selector::deadline_after(cap)));
            match stage.selector.select(query, stage_deadline) {
                Ok(mut s) if query.contains(s.id) => {
                    s.latency = start.elapsed();
                    if !errors.is_empty() {
                        let failed: Vec<String> = errors.iter().map(|(n, e)| format!("{n} failed: {e}")).collect();
                        let own = s.reasoning.take().map(|r| format!("; {r}")).unwrap_or_default();
                        s.reasoning = Some(format!("{}{own}", failed.join("; ")));
                    }
                    return Ok(s);
                }
                Ok(s) => errors.push((
                    stage.selector.name(),
                    VlmError::InvalidId { id: crate::error::named(s.id), valid: query.ids() },
                )),
                Err(e) => {
                    tracing::info!(stage = %stage.selector.name(), "fallback stage failed: {e}");
                    errors.push((stage.selector.name(), e));
                }
            }
        }
        Err(VlmError::AllFailed { errors })
    }
}

/// Asks several selectors in parallel and keeps the id most of them chose, ties to the lower
/// id (the lower number is the shorter path in the paper's overlay).
///
/// "Majority" is a plurality of the valid answers: failed members do not vote. A quorum
/// ([`Vote::with_quorum`], default 1) sets how many valid answers are needed at all.
/// [`Vote::repeat`] asks one selector N times (useful with a temperature above 0).
///
/// ```
/// use std::time::Duration;
/// use vltgs_vlm::{OfferedCandidate, CandidateId, Heuristic, ImageData, Oracle, SelectionQuery, Selector, Vote};
/// let image = ImageData::new(vec![1], "image/png").unwrap();
/// let c = vec![OfferedCandidate { id: CandidateId::new(1), goal_distance_m: 2.0 }, OfferedCandidate { id: CandidateId::new(2), goal_distance_m: 1.0 }];
/// let q = SelectionQuery::new(image, c, "pick").unwrap();
/// let vote = Vote::new(vec![
///     Box::new(Heuristic),                             // votes 2
///     Box::new(Oracle::new([(CandidateId::new(1), 0.9), (CandidateId::new(2), 0.1)])), // votes 1
///     Box::new(Oracle::new([(CandidateId::new(1), 0.2), (CandidateId::new(2), 0.8)])), // votes 2
/// ]);
/// assert_eq!(vote.select_within(&q, Duration::from_secs(1)).unwrap().id, CandidateId::new(2));
/// ```
pub struct Vote {
    members: Vec<Arc<dyn Selector>>,
    quorum: usize,
}

impl std::fmt::Debug for Vote {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.name())
    }
}

impl Vote {
    /// A vote among `members`.
    pub fn new(members: Vec<Box<dyn Selector>>) -> Self {
        Self { members: members.into_iter().map(Arc::from).collect(), quorum: 1 }
    }

    /// `n` queries of the same selector.
    pub fn repeat(selector: Arc<dyn Selector>, n: usize) -> Self {
        Self { members: vec![selector; n], quorum: 1 }
    }

    /// Requires at least `quorum` valid answers (clamped to 1..=members).
    pub fn with_quorum(mut self, quorum: usize) -> Self {
        self.quorum = quorum.clamp(1, self.members.len().max(1));
        self
    }
}

/// The id with the most votes, ties to the lower id, and its count; `None` for no votes.
///
/// ```
/// use vltgs_vlm::CandidateId;
/// let votes: Vec<CandidateId> = [3, 1, 3, 1, 2].into_iter().map(CandidateId::new).collect();
/// assert_eq!(vltgs_vlm::majority(&votes), Some((CandidateId::new(1), 2)));
/// ```
pub fn majority(votes: &[CandidateId]) -> Option<(CandidateId, usize)> {
    let mut counts: BTreeMap<CandidateId, usize> = BTreeMap::new();
    for &v in votes {
        *counts.entry(v).or_default() += 1;
    }
    // BTreeMap iterates ascending: keeping only strictly greater counts leaves the lowest id.
    counts.into_iter().fold(None, |best, (id, n)| match best {
        Some((_, m)) if m >= n => best,
        _ => Some((id, n)),
    })
}

impl Selector for Vote {
    fn name(&self) -> String {
        let names: Vec<String> = self.members.iter().map(|m| m.name()).collect();
        format!("vote({})", names.join(", "))
    }

    fn select(&self, query: &SelectionQuery, deadline: Instant) -> Result<Selection, VlmError> {
        let start = Instant::now();
        let results: Vec<(String, Result<Selection, VlmError>)> = thread::scope(|scope| {
            let handles: Vec<_> = self
                .members
                .iter()
                .map(|m| {
                    let m = Arc::clone(m);
                    scope.spawn(move || m.select(query, deadline))
                })
                .collect();
            handles
                .into_iter()
                .zip(&self.members)
                .map(|(h, m)| (m.name(), h.join().unwrap_or(Err(VlmError::WorkerGone))))
                .collect()
        });
        let mut valid: Vec<Selection> = Vec::new();
        let mut errors: Vec<(String, VlmError)> = Vec::new();
        for (name, r) in results {
            match r {
                Ok(s) if query.contains(s.id) => valid.push(s),
                Ok(s) => errors.push((name, VlmError::InvalidId { id: crate::error::named(s.id), valid: query.ids() })),
                Err(e) => errors.push((name, e)),
            }
        }
        if valid.is_empty() && !errors.is_empty() && self.quorum <= 1 {
            return Err(VlmError::AllFailed { errors });
        }
        if valid.len() < self.quorum {
            return Err(VlmError::NoQuorum { needed: self.quorum, got: valid.len() });
        }
        let ids: Vec<CandidateId> = valid.iter().map(|s| s.id).collect();
        let Some((id, count)) = majority(&ids) else {
            return Err(VlmError::NoQuorum { needed: self.quorum, got: 0 });
        };
        let mut tally: Vec<String> = Vec::new();
        let mut sorted = ids.clone();
        sorted.sort_unstable();
        sorted.dedup();
        for v in sorted {
            tally.push(format!("{v}×{}", ids.iter().filter(|&&x| x == v).count()));
        }
        let raw_answer = valid.iter().find(|s| s.id == id).map(|s| s.raw_answer.clone()).unwrap_or_default();
        Ok(Selection {
            id,
            raw_answer,
            latency: start.elapsed(),
            provider: self.name(),
            usage: None,
            reasoning: Some(format!(
                "{count} of {} valid vote(s) for {id} (tally {}; {} failed)",
                valid.len(),
                tally.join(", "),
                errors.len()
            )),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ImageData, OfferedCandidate};
    use proptest::prelude::*;

    /// Answers a fixed id (valid or not) or fails, after a delay.
    struct Fixed {
        id: Option<CandidateId>,
        delay: Duration,
    }

    impl Selector for Fixed {
        fn name(&self) -> String {
            format!("fixed{:?}", self.id)
        }
        fn select(&self, _: &SelectionQuery, deadline: Instant) -> Result<Selection, VlmError> {
            if Instant::now() + self.delay > deadline {
                thread::sleep(deadline.saturating_duration_since(Instant::now()));
                return Err(VlmError::DeadlineExceeded { elapsed: self.delay, attempts: 1, last: "none".into() });
            }
            thread::sleep(self.delay);
            let id = self.id.ok_or(VlmError::NoAnswer { provider: "fixed".into(), reason: "none".into() })?;
            Ok(Selection {
                id,
                raw_answer: id.to_string(),
                latency: self.delay,
                provider: self.name(),
                usage: None,
                reasoning: None,
            })
        }
    }

    fn fixed(id: Option<usize>, ms: u64) -> Fixed {
        Fixed { id: id.map(CandidateId::new), delay: Duration::from_millis(ms) }
    }

    fn query() -> SelectionQuery {
        let image = ImageData::new(vec![0u8; 4], "image/png").unwrap();
        let c = (1..=4u8)
            .map(|id| OfferedCandidate { id: CandidateId::new(id.into()), goal_distance_m: f64::from(id) })
            .collect();
        SelectionQuery::new(image, c, "pick").unwrap()
    }

    #[test]
    fn fallback_uses_the_first_success_and_reports_earlier_failures() {
        let chain = Fallback::new(fixed(None, 0)).then(fixed(Some(3), 0)).then(fixed(Some(1), 0));
        let s = chain.select_within(&query(), Duration::from_secs(1)).unwrap();
        assert_eq!(s.id, CandidateId::new(3));
        assert!(s.reasoning.unwrap().contains("failed"));
    }

    #[test]
    fn fallback_rejects_an_invalid_id_from_a_member() {
        let chain = Fallback::new(fixed(Some(9), 0)).then(fixed(Some(2), 0));
        assert_eq!(chain.select_within(&query(), Duration::from_secs(1)).unwrap().id, CandidateId::new(2));
        let alone = Fallback::new(fixed(Some(9), 0));
        match alone.select_within(&query(), Duration::from_secs(1)) {
            Err(VlmError::AllFailed { errors }) => {
                assert!(matches!(errors[0].1, VlmError::InvalidId { id: 9, .. }))
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn a_capped_stage_leaves_time_for_the_next() {
        // The slow stage would take 2 s; capped at 100 ms it gives up, and the next answers
        // well within the 1 s deadline.
        let chain = Fallback::new(fixed(Some(1), 2000)).capped(Duration::from_millis(100)).then(fixed(Some(2), 50));
        let t = Instant::now();
        let s = chain.select_within(&query(), Duration::from_secs(1)).unwrap();
        assert_eq!(s.id, CandidateId::new(2));
        assert!(t.elapsed() < Duration::from_millis(600), "{:?}", t.elapsed());
    }

    #[test]
    fn vote_majority_ties_and_quorum() {
        let q = query();
        let d = Duration::from_secs(1);
        let v = Vote::new(vec![Box::new(fixed(Some(3), 0)), Box::new(fixed(Some(2), 0)), Box::new(fixed(Some(3), 0))]);
        assert_eq!(v.select_within(&q, d).unwrap().id, CandidateId::new(3));
        let tie = Vote::new(vec![Box::new(fixed(Some(4), 0)), Box::new(fixed(Some(2), 0))]);
        assert_eq!(tie.select_within(&q, d).unwrap().id, CandidateId::new(2));
        // Failures and invalid ids do not vote.
        let v = Vote::new(vec![Box::new(fixed(None, 0)), Box::new(fixed(Some(9), 0)), Box::new(fixed(Some(4), 0))]);
        assert_eq!(v.select_within(&q, d).unwrap().id, CandidateId::new(4));
        let v = Vote::new(vec![Box::new(fixed(None, 0)), Box::new(fixed(Some(4), 0))]).with_quorum(2);
        assert_eq!(v.select_within(&q, d), Err(VlmError::NoQuorum { needed: 2, got: 1 }));
        let none = Vote::new(vec![Box::new(fixed(None, 0))]);
        assert!(matches!(none.select_within(&q, d), Err(VlmError::AllFailed { .. })));
    }

    #[test]
    fn vote_members_run_in_parallel() {
        let slow: Arc<dyn Selector> = Arc::new(fixed(Some(1), 300));
        let v = Vote::repeat(slow, 4);
        let t = Instant::now();
        let s = v.select_within(&query(), Duration::from_secs(2)).unwrap();
        assert_eq!(s.id, CandidateId::new(1));
        assert!(t.elapsed() < Duration::from_millis(900), "{:?}", t.elapsed());
        assert!(s.reasoning.unwrap().contains("4 of 4"));
    }

    proptest! {
        #[test]
        fn majority_matches_a_brute_force_count(votes in proptest::collection::vec(0usize..6, 0..20)) {
            let votes: Vec<CandidateId> = votes.into_iter().map(CandidateId::new).collect();
            let got = majority(&votes);
            if votes.is_empty() {
                prop_assert_eq!(got, None);
            } else {
                let best = (0..6).map(|id| votes.iter().filter(|v| v.index() == id).count()).max().unwrap();
                let id = (0..6).find(|&id| votes.iter().filter(|v| v.index() == id).count() == best).unwrap();
                let id = CandidateId::new(id);
                prop_assert_eq!(got, Some((id, best)));
            }
        }
    }
}
