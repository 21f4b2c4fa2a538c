//! `cmd_vel` against a real RustDDS reader that stops acknowledging: the reader runs in a
//! child process of this test binary, which is frozen with `SIGSTOP` (its DDS threads, its
//! acknowledgements and its sockets all stall, as a wedged robot driver's would) while
//! `Ros2Robot` keeps commanding at 20 Hz, then thawed with `SIGCONT` before the stop.
//!
//! Checked: no `command` call waits on DDS while the reader is frozen (the 20 Hz thread's
//! cycles start on time), no write failure ends the run, and the stop goes out after the stall
//! (a reader that joins after it gets the zero twist). Measured, not asserted: whether the
//! thawed reader itself gets the zero twist. A RustDDS 0.15 reader frozen this way mostly
//! receives nothing more from the same writer once it thaws (after 1 s and 3 s freezes every
//! time here, after 300 ms in one run of two), while a fresh reader does;
//! crates/vltgs-husky/README.md says so. Unix only (`kill -STOP`); skips with a message
//! where `kill` is missing.
#![cfg(all(feature = "ros2", unix))]

mod common;
use common::ros2::{LOOPBACK, node, subscription};

use std::io::{BufRead, BufReader, Write};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::thread;
use std::time::{Duration, Instant};

use ros2_client::{Node, Subscription};
use vltgs_core::Twist2;
use vltgs_husky::ros2::Ros2Robot;
use vltgs_husky::{Profile, Robot};
use vltgs_io::msg::Twist;

const CHILD_VAR: &str = "VLTGS_STALLED_READER_DOMAIN";
const PERIOD: Duration = Duration::from_millis(50);
const DRIVE: Twist2 = Twist2 { v: 0.4, omega: 0.1 };

fn signal(pid: u32, sig: &str) -> bool {
    Command::new("kill").args([sig, &pid.to_string()]).status().is_ok_and(|s| s.success())
}

fn kill_available() -> bool {
    let ok = Command::new("kill").arg("-l").output().is_ok();
    if !ok {
        println!("skipped: no `kill` command to freeze the reader with");
    }
    ok
}

/// A node and a `cmd_vel` subscription (reliable, keep-last 10: ROS's defaults) on `domain`.
fn reader(domain: u16, name: &str) -> (Node, Subscription<Twist>) {
    let mut node = node(domain, name);
    let sub = subscription(&mut node, &Profile::default().topics.command);
    (node, sub)
}

/// Commands at 20 Hz for `period`; gives how late each cycle started and how long each
/// `command` call took, seconds.
fn drive(robot: &mut Ros2Robot, start: Instant, period: Duration) -> (Vec<f64>, Vec<f64>) {
    let (mut late, mut took) = (Vec::new(), Vec::new());
    let begin = Instant::now();
    let mut next = begin;
    while begin.elapsed() < period {
        late.push(Instant::now().saturating_duration_since(next).as_secs_f64());
        let now_s = start.elapsed().as_secs_f64();
        robot.sense(now_s).expect("sense");
        let t = Instant::now();
        robot.command(now_s, DRIVE).expect("a command never fails the run");
        took.push(t.elapsed().as_secs_f64());
        next += PERIOD;
        thread::sleep(next.saturating_duration_since(Instant::now()));
    }
    (late, took)
}

fn p99(v: &[f64]) -> f64 {
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    v[((v.len() as f64 * 0.99) as usize).min(v.len() - 1)]
}

fn max(v: &[f64]) -> f64 {
    v.iter().copied().fold(0.0, f64::max)
}

/// The reader child and the lines it prints, each with when it arrived here.
struct ReaderChild {
    child: Child,
    lines: mpsc::Receiver<(Instant, String)>,
}

impl ReaderChild {
    fn spawn(domain: u16) -> Self {
        let mut child = Command::new(std::env::current_exe().unwrap())
            .args(["--exact", "child_reads_cmd_vel", "--ignored", "--nocapture"])
            .env(CHILD_VAR, domain.to_string())
            .stdout(Stdio::piped())
            .stdin(Stdio::piped())
            .spawn()
            .unwrap();
        let (tx, lines) = mpsc::channel();
        let stdout = child.stdout.take().unwrap();
        thread::spawn(move || {
            for line in BufReader::new(stdout).lines().map_while(Result::ok) {
                if tx.send((Instant::now(), line)).is_err() {
                    break;
                }
            }
        });
        ReaderChild { child, lines }
    }

    /// When the first zero twist printed after `since` arrived, waiting up to `wait`.
    fn zero_after(&self, since: Instant, wait: Duration) -> Option<Instant> {
        let deadline = Instant::now() + wait;
        while Instant::now() < deadline {
            if let Ok((at, line)) = self.lines.recv_timeout(Duration::from_millis(50))
                && at >= since
                && line == "twist 0 0"
            {
                return Some(at);
            }
        }
        None
    }
}

impl Drop for ReaderChild {
    fn drop(&mut self) {
        signal(self.child.id(), "-CONT");
        if let Some(mut stdin) = self.child.stdin.take() {
            let _ = stdin.write_all(b"quit\n");
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// What one freeze showed.
struct Freeze {
    took_before: Vec<f64>,
    late_before: Vec<f64>,
    took: Vec<f64>,
    late: Vec<f64>,
    /// Failed writes the robot reported as dropped on the command topic while frozen.
    failed_writes: usize,
    /// How long after the thaw the frozen reader got the zero twist.
    thawed_reader_stop_s: Option<f64>,
    /// How long after the thaw a reader that joined after it got the zero twist.
    fresh_reader_stop_s: Option<f64>,
}

fn freeze(domain: u16, frozen_for: Duration) -> Freeze {
    let child = ReaderChild::spawn(domain);
    let pid = child.child.id();
    let profile = Profile::default();
    let mut robot = Ros2Robot::connect(&profile, domain, Some(&LOOPBACK)).unwrap();
    let start = Instant::now();
    // Until the reader has matched and taken a command.
    let mut seen = false;
    while !seen {
        assert!(start.elapsed() < Duration::from_secs(20), "the reader never received a command");
        drive(&mut robot, start, Duration::from_millis(500));
        seen = child.lines.try_iter().any(|(_, l)| l.starts_with("twist "));
    }
    let (late_before, took_before) = drive(&mut robot, start, Duration::from_secs(1));
    assert!(signal(pid, "-STOP"), "could not freeze the reader");
    let (mut late, mut took) = (Vec::new(), Vec::new());
    let mut failed_writes = 0;
    let frozen = Instant::now();
    let mut next = frozen;
    while frozen.elapsed() < frozen_for {
        late.push(Instant::now().saturating_duration_since(next).as_secs_f64());
        let now_s = start.elapsed().as_secs_f64();
        let sensed = robot.sense(now_s).expect("sense");
        failed_writes += sensed.dropped.iter().filter(|d| d.topic == profile.topics.command).count();
        let t = Instant::now();
        robot.command(now_s, DRIVE).expect("a command never fails the run");
        took.push(t.elapsed().as_secs_f64());
        next += PERIOD;
        thread::sleep(next.saturating_duration_since(Instant::now()));
    }
    assert!(signal(pid, "-CONT"), "could not thaw the reader");
    let thawed = Instant::now();
    // A reader that joins after the stall, and a few cycles for the thawed one to catch up
    // and the new one to match, as a loop that goes on after a stall would give them.
    let fresh = reader(domain, "fresh_reader");
    drive(&mut robot, start, Duration::from_secs(2));
    let stop_sent = Instant::now();
    robot.stop(start.elapsed().as_secs_f64(), 0.5).expect("the stop is written");
    let thawed_reader_stop_s = child.zero_after(stop_sent, Duration::from_secs(3)).map(|t| (t - thawed).as_secs_f64());
    let mut fresh_reader_stop_s = None;
    let deadline = Instant::now() + Duration::from_secs(3);
    while fresh_reader_stop_s.is_none() && Instant::now() < deadline {
        while let Ok(Some((m, _))) = fresh.1.take() {
            if m.to_twist2() == Twist2::ZERO {
                fresh_reader_stop_s = Some(thawed.elapsed().as_secs_f64());
            }
        }
        thread::sleep(Duration::from_millis(5));
    }
    Freeze { took_before, late_before, took, late, failed_writes, thawed_reader_stop_s, fresh_reader_stop_s }
}

fn report(name: &str, f: &Freeze) {
    let ms = |v: f64| v * 1e3;
    println!(
        "{name}: command call p99 {:.3} ms before, {:.3} ms frozen (slowest {:.3} ms); cycle start late p99 \
         {:.2} ms before, {:.2} ms frozen; {} failed writes reported; zero twist at the thawed reader {:?} s, \
         at a fresh reader {:?} s after the thaw",
        ms(p99(&f.took_before)),
        ms(p99(&f.took)),
        ms(max(&f.took)),
        ms(p99(&f.late_before)),
        ms(p99(&f.late)),
        f.failed_writes,
        f.thawed_reader_stop_s,
        f.fresh_reader_stop_s,
    );
}

/// Holds for any freeze: the control thread never waits, and the stop goes out.
fn check_loop_side(f: &Freeze) {
    let ms = |v: f64| v * 1e3;
    // A reliable write that waits blocks up to 100 ms: calls far under that did not wait (the
    // bounds leave room for a busy 2-core machine preempting the thread).
    assert!(p99(&f.took) < 0.025, "a command waited on DDS: p99 {:.3} ms", ms(p99(&f.took)));
    assert!(max(&f.took) < 0.05, "a command call took {:.1} ms", ms(max(&f.took)));
    assert!(p99(&f.late) < 0.02, "cycles started late while the reader was frozen: p99 {:.1} ms", ms(p99(&f.late)));
    assert!(f.fresh_reader_stop_s.is_some(), "the stop never reached a reader that joined after the stall");
}

#[test]
fn a_reader_frozen_for_3_s_holds_up_no_cycle_and_the_stop_still_goes_out() {
    if !kill_available() {
        return;
    }
    let f = freeze(94, Duration::from_secs(3));
    report("frozen 3 s", &f);
    check_loop_side(&f);
}

/// Run by the tests above in a child process; on its own it does nothing. Prints each
/// `cmd_vel` twist it takes as `twist <v> <omega>`, until a line on stdin or 60 s.
#[test]
#[ignore = "the child of the frozen-reader tests"]
fn child_reads_cmd_vel() {
    let Some(domain) = std::env::var(CHILD_VAR).ok().and_then(|d| d.parse::<u16>().ok()) else {
        return;
    };
    let (_node, sub) = reader(domain, "frozen_reader");
    let (quit_tx, quit_rx) = mpsc::channel::<()>();
    thread::spawn(move || {
        let mut line = String::new();
        let _ = std::io::stdin().read_line(&mut line);
        let _ = quit_tx.send(());
    });
    let begin = Instant::now();
    let mut out = std::io::stdout();
    while begin.elapsed() < Duration::from_secs(60) && quit_rx.try_recv().is_err() {
        while let Ok(Some((m, _))) = sub.take() {
            let t = m.to_twist2();
            let _ = writeln!(out, "twist {} {}", t.v, t.omega);
            let _ = out.flush();
        }
        thread::sleep(Duration::from_millis(5));
    }
}
