//! The [`Selector`] trait and [`AsyncSelection`], the handle a control loop polls.
//!
//! # Blocking, and how a control loop avoids it
//! [`Selector::select`] is synchronous: an HTTP selector blocks its caller for up to the
//! deadline (the paper measured 2–4 s per GPT-4V answer). A 20 Hz loop must never call it
//! directly. It owns an [`AsyncSelection`] instead: [`AsyncSelection::submit`] hands the query to
//! one worker thread and returns at once, [`AsyncSelection::poll`] returns the result when there
//! is one and `None` otherwise, and never waits. At most one request is in flight: a second
//! `submit` while one runs is refused with [`VlmError::Busy`], so a slow provider cannot pile up
//! stale queries (the paper re-prompts each time an answer returns). Plain threads and channels:
//! no async runtime.

use std::sync::Arc;
use std::sync::mpsc::{self, Receiver, Sender, TryRecvError};
use std::thread;
use std::time::{Duration, Instant};

use crate::{Selection, SelectionQuery, VlmError};

/// Picks one candidate trajectory for a query.
///
/// Contract: on `Ok`, `selection.id` is one of `query`'s candidate ids. Implementations that
/// do I/O give up by `deadline` (returning [`VlmError::DeadlineExceeded`] or a transport error);
/// offline selectors answer at once and ignore it.
pub trait Selector: Send + Sync {
    /// A short name for logs and [`Selection::provider`] (`openai:gpt-4o`, `heuristic`).
    fn name(&self) -> String;

    /// Chooses one candidate, finishing by `deadline`. Blocks the calling thread.
    ///
    /// # Errors
    /// Any [`VlmError`]; no invalid id ever comes out as `Ok`.
    fn select(&self, query: &SelectionQuery, deadline: Instant) -> Result<Selection, VlmError>;

    /// [`Selector::select`] with a deadline `budget` from now.
    ///
    /// # Errors
    /// As [`Selector::select`].
    fn select_within(&self, query: &SelectionQuery, budget: Duration) -> Result<Selection, VlmError> {
        self.select(query, deadline_after(budget))
    }
}

/// The instant `budget` from now, saturating: a budget too large for an [`Instant`] (a profile
/// saying `1e30` seconds) means "no deadline in practice" instead of a panic.
pub fn deadline_after(budget: Duration) -> Instant {
    let now = Instant::now();
    now.checked_add(budget).or_else(|| now.checked_add(Duration::from_secs(100 * 365 * 86_400))).unwrap_or(now)
}

impl<S: Selector + ?Sized> Selector for Arc<S> {
    fn name(&self) -> String {
        (**self).name()
    }
    fn select(&self, query: &SelectionQuery, deadline: Instant) -> Result<Selection, VlmError> {
        (**self).select(query, deadline)
    }
}

impl<S: Selector + ?Sized> Selector for Box<S> {
    fn name(&self) -> String {
        (**self).name()
    }
    fn select(&self, query: &SelectionQuery, deadline: Instant) -> Result<Selection, VlmError> {
        (**self).select(query, deadline)
    }
}

struct Job {
    query: SelectionQuery,
    deadline: Instant,
}

/// A selector running on its own thread, polled without blocking (see the module docs).
///
/// ```
/// use std::time::Duration;
/// use vltgs_vlm::{AsyncSelection, OfferedCandidate, CandidateId, Heuristic, ImageData, SelectionQuery};
/// let mut worker = AsyncSelection::spawn(Heuristic);
/// let image = ImageData::new(vec![1, 2, 3], "image/png").unwrap();
/// let c = vec![OfferedCandidate { id: CandidateId::new(1), goal_distance_m: 5.0 }, OfferedCandidate { id: CandidateId::new(2), goal_distance_m: 3.0 }];
/// worker.submit(SelectionQuery::new(image, c, "pick").unwrap(), Duration::from_secs(1)).unwrap();
/// // A control loop would call `poll()` once per tick; here we wait for the answer.
/// let selection = worker.wait(Duration::from_secs(1)).unwrap().unwrap();
/// assert_eq!(selection.id, CandidateId::new(2));
/// ```
pub struct AsyncSelection {
    jobs: Sender<Job>,
    results: Receiver<Result<Selection, VlmError>>,
    in_flight: bool,
    name: String,
}

impl std::fmt::Debug for AsyncSelection {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("AsyncSelection").field("selector", &self.name).field("in_flight", &self.in_flight).finish()
    }
}

impl AsyncSelection {
    /// Starts the worker thread for `selector`.
    ///
    /// Dropping the handle does not wait for a request in flight: the worker finishes it (by
    /// its deadline), drops the result and exits.
    pub fn spawn(selector: impl Selector + 'static) -> Self {
        let name = selector.name();
        let (jobs, job_rx) = mpsc::channel::<Job>();
        let (result_tx, results) = mpsc::channel();
        let spawned = thread::Builder::new().name("vltgs-vlm-selector".into()).spawn(move || {
            for job in job_rx {
                // A panicking selector is a bug, but it must not take the handle with it.
                let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    selector.select(&job.query, job.deadline)
                }))
                .unwrap_or(Err(VlmError::WorkerGone));
                if result_tx.send(outcome).is_err() {
                    break;
                }
            }
        });
        if let Err(e) = spawned {
            // Without a thread every submit reports WorkerGone (the receiver is dropped).
            tracing::error!("cannot spawn the selector thread: {e}");
        }
        Self { jobs, results, in_flight: false, name }
    }

    /// Hands `query` to the worker with a deadline `budget` from now; returns at once.
    ///
    /// # Errors
    /// [`VlmError::Busy`] while a request is in flight; [`VlmError::WorkerGone`] when the
    /// worker thread is gone.
    pub fn submit(&mut self, query: SelectionQuery, budget: Duration) -> Result<(), VlmError> {
        if self.in_flight {
            return Err(VlmError::Busy);
        }
        let job = Job { query, deadline: deadline_after(budget) };
        self.jobs.send(job).map_err(|_| VlmError::WorkerGone)?;
        self.in_flight = true;
        Ok(())
    }

    /// The result of the request in flight if it has arrived; `None` otherwise. Never blocks.
    pub fn poll(&mut self) -> Option<Result<Selection, VlmError>> {
        if !self.in_flight {
            return None;
        }
        match self.results.try_recv() {
            Ok(result) => {
                self.in_flight = false;
                Some(result)
            }
            Err(TryRecvError::Empty) => None,
            Err(TryRecvError::Disconnected) => {
                self.in_flight = false;
                Some(Err(VlmError::WorkerGone))
            }
        }
    }

    /// Waits up to `timeout` for the result of the request in flight (for tools and tests,
    /// not for control loops). `None` when nothing is in flight or the wait timed out.
    pub fn wait(&mut self, timeout: Duration) -> Option<Result<Selection, VlmError>> {
        if !self.in_flight {
            return None;
        }
        match self.results.recv_timeout(timeout) {
            Ok(result) => {
                self.in_flight = false;
                Some(result)
            }
            Err(mpsc::RecvTimeoutError::Timeout) => None,
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                self.in_flight = false;
                Some(Err(VlmError::WorkerGone))
            }
        }
    }

    /// Whether a request is in flight.
    pub fn is_busy(&self) -> bool {
        self.in_flight
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{CandidateId, ImageData, OfferedCandidate};

    struct Slow(Duration);
    impl Selector for Slow {
        fn name(&self) -> String {
            "slow".into()
        }
        fn select(&self, q: &SelectionQuery, _: Instant) -> Result<Selection, VlmError> {
            thread::sleep(self.0);
            Ok(Selection {
                id: q.ids()[0],
                raw_answer: String::new(),
                latency: self.0,
                provider: self.name(),
                usage: None,
                reasoning: None,
            })
        }
    }

    struct Panics;
    impl Selector for Panics {
        fn name(&self) -> String {
            "panics".into()
        }
        fn select(&self, _: &SelectionQuery, _: Instant) -> Result<Selection, VlmError> {
            panic!("bug in a selector")
        }
    }

    fn query() -> SelectionQuery {
        let image = ImageData::new(vec![0u8; 4], "image/png").unwrap();
        let c = vec![OfferedCandidate { id: CandidateId::new(4), goal_distance_m: 1.0 }];
        SelectionQuery::new(image, c, "pick").unwrap()
    }

    #[test]
    fn poll_never_blocks_and_one_request_at_a_time() {
        let mut worker = AsyncSelection::spawn(Slow(Duration::from_millis(300)));
        assert!(worker.poll().is_none(), "nothing in flight");
        worker.submit(query(), Duration::from_secs(2)).unwrap();
        let t = Instant::now();
        for _ in 0..10 {
            assert!(worker.poll().is_none());
        }
        assert!(t.elapsed() < Duration::from_millis(50), "poll blocked");
        assert_eq!(worker.submit(query(), Duration::from_secs(2)), Err(VlmError::Busy));
        assert!(worker.is_busy());
        let got = worker.wait(Duration::from_secs(5)).unwrap().unwrap();
        assert_eq!(got.id, CandidateId::new(4));
        assert!(!worker.is_busy());
        worker.submit(query(), Duration::from_secs(2)).unwrap();
        assert!(worker.wait(Duration::from_secs(5)).unwrap().is_ok());
    }

    #[test]
    fn a_panicking_selector_reports_an_error_and_the_worker_survives() {
        let mut worker = AsyncSelection::spawn(Panics);
        worker.submit(query(), Duration::from_secs(1)).unwrap();
        assert_eq!(worker.wait(Duration::from_secs(5)), Some(Err(VlmError::WorkerGone)));
        worker.submit(query(), Duration::from_secs(1)).unwrap();
        assert_eq!(worker.wait(Duration::from_secs(5)), Some(Err(VlmError::WorkerGone)));
    }

    #[test]
    fn dropping_the_handle_with_a_request_in_flight_does_not_block() {
        let mut worker = AsyncSelection::spawn(Slow(Duration::from_millis(500)));
        worker.submit(query(), Duration::from_secs(2)).unwrap();
        let t = Instant::now();
        drop(worker);
        assert!(t.elapsed() < Duration::from_millis(100));
    }
}
