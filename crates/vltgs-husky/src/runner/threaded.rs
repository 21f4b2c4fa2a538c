//! A [`LoopSink`] on its own thread, so that a log's encoding, compression and disk writes never
//! run on the 20 Hz control thread.

use std::thread::JoinHandle;

use crossbeam_channel::{Receiver, Sender, TrySendError};

use crate::HuskyError;
use crate::records::{DecisionRecord, DroppedRecord, FaultRecord, LoopSink, ReplanRecord, TickRecord};

enum Record {
    Decision(DecisionRecord),
    Replan(Box<ReplanRecord>),
    Tick(TickRecord),
    PerceptionError(f64, String),
    Fault(FaultRecord),
    Dropped(DroppedRecord),
}

/// Hands every record to `inner` on a writer thread through a bounded queue. When the writer
/// falls behind by `capacity` records the oldest waiting one is dropped (and counted): the
/// control thread never waits for a disk. An error of `inner` is returned by the next call on
/// the control side (which ends the run, as a sink error does on one thread) and by
/// [`ThreadedSink::finish`].
pub struct ThreadedSink<S: LoopSink + Send + 'static> {
    tx: Option<Sender<Record>>,
    // A receiver on the sending side, to drop the oldest record when the queue is full.
    oldest: Receiver<Record>,
    failed: Receiver<String>,
    worker: Option<JoinHandle<(S, Result<(), HuskyError>)>>,
    dropped: u64,
}

impl<S: LoopSink + Send + 'static> std::fmt::Debug for ThreadedSink<S> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ThreadedSink").field("dropped", &self.dropped).finish()
    }
}

impl<S: LoopSink + Send + 'static> ThreadedSink<S> {
    /// Starts the writer thread for `inner` with a queue of `capacity` records (at least 1).
    pub fn spawn(inner: S, capacity: usize) -> Result<Self, HuskyError> {
        let (tx, rx) = crossbeam_channel::bounded::<Record>(capacity.max(1));
        let (fail_tx, failed) = crossbeam_channel::bounded::<String>(1);
        let oldest = rx.clone();
        let worker = std::thread::Builder::new()
            .name("vltgs-husky-log".into())
            .spawn(move || {
                let mut inner = inner;
                let mut result = Ok(());
                for record in rx {
                    let r = match record {
                        Record::Decision(r) => inner.decision(&r),
                        Record::Replan(r) => inner.replan(&r),
                        Record::Tick(r) => inner.tick(&r),
                        Record::PerceptionError(stamp_s, e) => {
                            let e = HuskyError::Recording { what: format!("frame at {stamp_s:.3} s"), reason: e };
                            inner.perception_error(stamp_s, &e);
                            Ok(())
                        }
                        Record::Fault(r) => inner.fault(&r),
                        Record::Dropped(r) => inner.input_dropped(&r),
                    };
                    if let Err(e) = r {
                        let _ = fail_tx.try_send(e.to_string());
                        result = Err(e);
                        break;
                    }
                }
                (inner, result)
            })
            .map_err(|e| HuskyError::file("log thread", e))?;
        Ok(ThreadedSink { tx: Some(tx), oldest, failed, worker: Some(worker), dropped: 0 })
    }

    /// Records dropped because the writer fell behind.
    pub fn dropped(&self) -> u64 {
        self.dropped
    }

    fn send(&mut self, record: Record) -> Result<(), HuskyError> {
        if let Ok(e) = self.failed.try_recv() {
            return Err(HuskyError::Recording { what: "log thread".into(), reason: e });
        }
        let Some(tx) = &self.tx else { return Ok(()) };
        let mut record = record;
        loop {
            match tx.try_send(record) {
                Ok(()) => return Ok(()),
                Err(TrySendError::Full(r)) => {
                    if self.oldest.try_recv().is_ok() {
                        self.dropped += 1;
                    }
                    record = r;
                }
                Err(TrySendError::Disconnected(_)) => {
                    return Err(HuskyError::Recording { what: "log thread".into(), reason: "it stopped".into() });
                }
            }
        }
    }

    /// Waits for the writer to write every queued record; gives back the inner sink and the
    /// number of records dropped, or the inner sink's first error.
    pub fn finish(mut self) -> Result<(S, u64), HuskyError> {
        self.tx = None;
        let worker = self
            .worker
            .take()
            .ok_or_else(|| HuskyError::Recording { what: "log thread".into(), reason: "already finished".into() })?;
        let (inner, result) = worker
            .join()
            .map_err(|_| HuskyError::Recording { what: "log thread".into(), reason: "it panicked".into() })?;
        result.map(|()| (inner, self.dropped))
    }
}

impl<S: LoopSink + Send + 'static> LoopSink for ThreadedSink<S> {
    fn decision(&mut self, record: &DecisionRecord) -> Result<(), HuskyError> {
        self.send(Record::Decision(record.clone()))
    }
    fn replan(&mut self, record: &ReplanRecord) -> Result<(), HuskyError> {
        self.send(Record::Replan(Box::new(record.clone())))
    }
    fn tick(&mut self, record: &TickRecord) -> Result<(), HuskyError> {
        self.send(Record::Tick(*record))
    }
    fn perception_error(&mut self, stamp_s: f64, error: &HuskyError) {
        // Nothing to return it through: a failed send shows at the next record.
        let _ = self.send(Record::PerceptionError(stamp_s, error.to_string()));
    }
    fn fault(&mut self, record: &FaultRecord) -> Result<(), HuskyError> {
        self.send(Record::Fault(record.clone()))
    }
    fn input_dropped(&mut self, record: &DroppedRecord) -> Result<(), HuskyError> {
        self.send(Record::Dropped(record.clone()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::{Arc, Mutex};
    use std::time::Duration;
    use vltgs_core::Twist2;
    use vltgs_dwa::TrackStatus;

    /// Writes slowly, and fails on the tick at `fail_at_s`.
    #[derive(Debug)]
    struct Slow {
        seen: Arc<Mutex<Vec<f64>>>,
        delay: Duration,
        fail_at_s: f64,
    }
    impl LoopSink for Slow {
        fn tick(&mut self, r: &TickRecord) -> Result<(), HuskyError> {
            std::thread::sleep(self.delay);
            if r.now_s == self.fail_at_s {
                return Err(HuskyError::Goal("disk full".into()));
            }
            self.seen.lock().unwrap().push(r.now_s);
            Ok(())
        }
    }

    fn tick(now_s: f64) -> TickRecord {
        TickRecord {
            now_s,
            command: Twist2::ZERO,
            status: TrackStatus::Idle { command: Twist2::ZERO },
            recovery: None,
            tracking: None,
            work: Duration::ZERO,
        }
    }

    #[test]
    fn records_arrive_in_order_and_a_slow_writer_loses_the_oldest() {
        let seen = Arc::new(Mutex::new(Vec::new()));
        let slow = Slow { seen: seen.clone(), delay: Duration::from_millis(20), fail_at_s: -1.0 };
        let mut sink = ThreadedSink::spawn(slow, 4).unwrap();
        let start = std::time::Instant::now();
        for k in 0..50 {
            sink.tick(&tick(k as f64)).unwrap();
        }
        // 50 records to a 20 ms writer took no time on this side.
        assert!(start.elapsed() < Duration::from_millis(200), "{:?}", start.elapsed());
        let (_, dropped) = sink.finish().unwrap();
        let seen = seen.lock().unwrap().clone();
        assert!(dropped > 0 && dropped as usize + seen.len() == 50, "{dropped} + {}", seen.len());
        assert!(seen.windows(2).all(|w| w[0] < w[1]), "{seen:?}");
        assert_eq!(seen.last(), Some(&49.0), "the newest is kept");
    }

    #[test]
    fn an_error_of_the_writer_reaches_the_control_side() {
        let slow = Slow { seen: Default::default(), delay: Duration::ZERO, fail_at_s: 3.0 };
        let mut sink = ThreadedSink::spawn(slow, 64).unwrap();
        let mut failed = None;
        for k in 0..200 {
            if let Err(e) = sink.tick(&tick(k as f64)) {
                failed = Some(e);
                break;
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        assert!(failed.expect("an error came back").to_string().contains("disk full"));
        assert!(sink.finish().unwrap_err().to_string().contains("disk full"));
    }
}
