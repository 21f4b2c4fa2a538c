//! A writer thread with a latest-value slot: the control thread hands over its newest command
//! and never waits on the transport. A reliable DDS writer blocks (RustDDS: up to 100 ms per
//! write) when a matched reader's window is full; called from the 20 Hz thread, one slow
//! reader could stall every cycle and hold back the stop. Here a slow write only delays the
//! *next* write, and what is written next is always the newest value (a stop overrides any
//! command still waiting).
//!
//! ```
//! use std::sync::{Arc, Mutex};
//! use std::time::Duration;
//! use vltgs_husky::latest::LatestWriter;
//!
//! let seen = Arc::new(Mutex::new(Vec::new()));
//! let sink = seen.clone();
//! let writer = LatestWriter::spawn("doc", move |v: u32| {
//!     sink.lock().unwrap().push(v);
//!     Ok(())
//! })
//! .unwrap();
//! writer.put(7);
//! assert!(writer.flush(Duration::from_secs(1)));
//! assert_eq!(seen.lock().unwrap().last(), Some(&7));
//! ```

use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crate::HuskyError;

#[derive(Debug)]
struct Slot<T> {
    /// The newest value not yet taken by the writer.
    value: Option<T>,
    /// A write is under way.
    writing: bool,
    closed: bool,
    written: u64,
    /// The newest write error not yet reported.
    error: Option<String>,
}

#[derive(Debug)]
struct Shared<T> {
    slot: Mutex<Slot<T>>,
    changed: Condvar,
}

impl<T> Shared<T> {
    fn lock(&self) -> MutexGuard<'_, Slot<T>> {
        // A panicking write closure poisons nothing worth refusing: the slot's fields stay valid.
        self.slot.lock().unwrap_or_else(|p| p.into_inner())
    }
}

/// See the module docs.
#[derive(Debug)]
pub struct LatestWriter<T: Send + 'static> {
    shared: Arc<Shared<T>>,
    thread: Option<JoinHandle<()>>,
}

/// How long dropping a writer waits for a write under way before it leaves the thread.
const DROP_GRACE: Duration = Duration::from_millis(250);

impl<T: Send + 'static> LatestWriter<T> {
    /// Starts the writer thread `name`; `write` sends one value (an error is kept and reported
    /// by the next [`LatestWriter::put`]).
    ///
    /// # Errors
    /// The thread cannot be started.
    pub fn spawn(
        name: &str,
        mut write: impl FnMut(T) -> Result<(), String> + Send + 'static,
    ) -> Result<Self, HuskyError> {
        let shared = Arc::new(Shared {
            slot: Mutex::new(Slot { value: None, writing: false, closed: false, written: 0, error: None }),
            changed: Condvar::new(),
        });
        let inner = shared.clone();
        let thread = std::thread::Builder::new()
            .name(format!("vltgs-husky-{name}-writer"))
            .spawn(move || {
                loop {
                    let value = {
                        let mut slot = inner.lock();
                        loop {
                            if let Some(v) = slot.value.take() {
                                slot.writing = true;
                                break v;
                            }
                            if slot.closed {
                                return;
                            }
                            slot = inner.changed.wait(slot).unwrap_or_else(|p| p.into_inner());
                        }
                    };
                    let result = write(value);
                    let mut slot = inner.lock();
                    slot.writing = false;
                    slot.written += 1;
                    if let Err(e) = result {
                        slot.error = Some(e);
                    }
                    inner.changed.notify_all();
                }
            })
            .map_err(|e| HuskyError::file(format!("{name} writer thread"), e))?;
        Ok(LatestWriter { shared, thread: Some(thread) })
    }

    /// Hands `value` to the writer, replacing one it has not taken yet; never waits on a
    /// write. Returns the error of a write since the last call, if one failed.
    pub fn put(&self, value: T) -> Result<(), String> {
        let mut slot = self.shared.lock();
        slot.value = Some(value);
        let error = slot.error.take();
        drop(slot);
        self.shared.changed.notify_all();
        error.map_or(Ok(()), Err)
    }

    /// Waits up to `timeout` until the newest value has been written; `false` when a write is
    /// still waiting (a stalled reader).
    pub fn flush(&self, timeout: Duration) -> bool {
        let deadline = Instant::now() + timeout;
        let mut slot = self.shared.lock();
        while slot.value.is_some() || slot.writing {
            let now = Instant::now();
            if now >= deadline {
                return false;
            }
            slot = self.shared.changed.wait_timeout(slot, deadline - now).unwrap_or_else(|p| p.into_inner()).0;
        }
        true
    }

    /// The error of a write since the last [`LatestWriter::put`] (or call of this), if one
    /// failed.
    pub fn take_error(&self) -> Option<String> {
        self.shared.lock().error.take()
    }

    /// Values written so far.
    pub fn written(&self) -> u64 {
        self.shared.lock().written
    }
}

impl<T: Send + 'static> Drop for LatestWriter<T> {
    fn drop(&mut self) {
        // The value still in the slot is written first (the thread takes values before it
        // looks at `closed`).
        self.shared.lock().closed = true;
        self.shared.changed.notify_all();
        if let Some(t) = self.thread.take() {
            let start = Instant::now();
            while !t.is_finished() && start.elapsed() < DROP_GRACE {
                std::thread::sleep(Duration::from_millis(2));
            }
            if t.is_finished() {
                let _ = t.join();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stalled_write_never_holds_up_put_and_the_newest_value_goes_next() {
        // A transport that blocks 300 ms per write (a reader whose window is full).
        let seen = Arc::new(Mutex::new(Vec::new()));
        let sink = seen.clone();
        let writer = LatestWriter::spawn("test", move |v: i32| {
            std::thread::sleep(Duration::from_millis(300));
            sink.lock().unwrap().push(v);
            Ok(())
        })
        .unwrap();
        let start = Instant::now();
        let mut slowest = Duration::ZERO;
        // 20 Hz for 0.5 s, then the stop (0).
        for k in 1..=10 {
            let t = Instant::now();
            writer.put(k).unwrap();
            slowest = slowest.max(t.elapsed());
            std::thread::sleep(Duration::from_millis(50));
        }
        writer.put(0).unwrap();
        assert!(slowest < Duration::from_millis(20), "put waited {slowest:?}");
        assert!(writer.flush(Duration::from_secs(2)), "the stop was not written");
        let seen = seen.lock().unwrap().clone();
        // The first value, then whatever was newest at each free moment, the stop last.
        assert_eq!(seen.first(), Some(&1));
        assert_eq!(seen.last(), Some(&0), "{seen:?}");
        assert!(seen.len() <= 4, "stale values were written: {seen:?}");
        assert!(start.elapsed() < Duration::from_secs(2));
    }

    #[test]
    fn a_failed_write_is_reported_by_the_next_put_and_flush_times_out_on_a_stall() {
        let writer =
            LatestWriter::spawn("test", |v: i32| if v < 0 { Err("refused".to_string()) } else { Ok(()) }).unwrap();
        writer.put(-1).unwrap();
        assert!(writer.flush(Duration::from_secs(1)));
        assert_eq!(writer.put(1), Err("refused".to_string()));
        assert!(writer.flush(Duration::from_secs(1)));
        assert_eq!(writer.written(), 2);
        let stalled = LatestWriter::spawn("test", |_: i32| {
            std::thread::sleep(Duration::from_secs(5));
            Ok(())
        })
        .unwrap();
        stalled.put(1).unwrap();
        let t = Instant::now();
        assert!(!stalled.flush(Duration::from_millis(100)));
        drop(stalled);
        assert!(t.elapsed() < Duration::from_secs(1), "dropping waited for the stalled write");
    }
}
