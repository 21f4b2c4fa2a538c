//! `vltgs run` drives a robot over ROS 2 until it arrives: here the robot is `vltgs sim-robot`,
//! a simulated Husky in another process, both on 127.0.0.1 only and on a private domain id.
//! Runs with `cargo test --workspace` (the `ros2` feature is on by default); alone: `cargo test --workspace --test cli_run`.
#![cfg(feature = "ros2")]

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use vltgs_core::Twist2;
use vltgs_io::Recording;
use vltgs_io::msg::Twist;

const DOMAIN: &str = "93";

fn spawn(args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_vltgs"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the vltgs binary runs")
}

/// Waits up to `limit` for `child`; kills it after that. Gives (success, stdout, stderr).
fn finish(mut child: Child, limit: Duration) -> (bool, String, String) {
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break Some(s);
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            break None;
        }
        std::thread::sleep(Duration::from_millis(100));
    };
    let _ = child.wait();
    let read = |r: Option<Box<dyn std::io::Read>>| {
        r.map(|r| BufReader::new(r).lines().map_while(Result::ok).collect::<Vec<_>>().join("\n")).unwrap_or_default()
    };
    let out = read(child.stdout.take().map(|s| Box::new(s) as Box<dyn std::io::Read>));
    let err = read(child.stderr.take().map(|s| Box::new(s) as Box<dyn std::io::Read>));
    (status.is_some_and(|s| s.success()), out, err)
}

#[test]
fn vltgs_run_drives_a_simulated_husky_over_ros2_until_it_arrives() {
    let dir = tempfile::tempdir().unwrap();
    let peer = spawn(&[
        "sim-robot",
        "--scenario",
        "campus",
        "--seed",
        "3",
        "--goal-ahead",
        "5",
        "--domain",
        DOMAIN,
        "--max-time",
        "90",
    ]);
    let run = spawn(&[
        "run",
        "--goal-topic",
        "/goal/fix",
        "--domain",
        DOMAIN,
        "--out",
        dir.path().to_str().unwrap(),
        "--max-time",
        "60",
    ]);
    let (ok, out, err) = finish(run, Duration::from_secs(90));
    let (peer_ok, peer_out, peer_err) = finish(peer, Duration::from_secs(20));
    println!("--- vltgs run\n{out}\n{err}\n--- vltgs sim-robot\n{peer_out}\n{peer_err}");
    assert!(ok, "vltgs run failed");
    assert!(out.contains("arrived at the goal"), "{out}");
    assert!(out.contains("127.0.0.1"), "loopback only by default: {out}");
    assert!(peer_ok, "the simulated robot failed");
    // The robot (ground truth, on the peer's side) stopped within the radius.
    let line = peer_out.lines().find(|l| l.starts_with("arrived:")).unwrap_or_else(|| panic!("{peer_out}"));
    let metres: f64 = line["arrived: ".len()..].split(" m from").next().unwrap().parse().unwrap();
    assert!(metres <= 1.2, "{line}");
    // The decision log holds the drive: commands that moved, the last a stop.
    let rec = Recording::open(dir.path().join("decisions.mcap")).unwrap();
    let commands = rec.read_topic::<Twist>("/cmd_vel").unwrap();
    assert!(commands.iter().any(|(_, c)| c.to_twist2().v > 0.2), "never drove");
    assert_eq!(commands.last().map(|(_, c)| c.to_twist2()), Some(Twist2::ZERO));
    assert!(!rec.read_topic::<vltgs_io::msg::StringMsg>("/vltgs/outcome").unwrap().is_empty());
    for (t, f) in rec.read_topic::<vltgs_io::msg::StringMsg>("/vltgs/fault").unwrap() {
        println!("fault at {t}: {}", f.data);
    }
}

#[test]
fn run_refuses_a_bad_interface_and_a_missing_goal() {
    let o = Command::new(env!("CARGO_BIN_EXE_vltgs"))
        .args(["run", "--goal", "1,2", "--ros-interface", "eth0", "--out", "/nonexistent"])
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--ros-interface \"eth0\""), "{o:?}");
    let o = Command::new(env!("CARGO_BIN_EXE_vltgs")).args(["run", "--out", "/nonexistent"]).output().unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("give the goal"), "{o:?}");
}
