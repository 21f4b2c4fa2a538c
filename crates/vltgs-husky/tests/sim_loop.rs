//! The loop on a simulated clock in closed loop with vltgs-sim.

use std::sync::Arc;
use std::time::Duration;

use vltgs_core::Twist2;
use vltgs_husky::sim::SimRobot;
use vltgs_husky::{
    ChoiceSource, Collect, Controller, Goal, GoalResolver, HuskyError, LoopConfig, Perception, Profile, Robot, Sensed,
    run_realtime, run_simulated,
};
use vltgs_sim::{ScenarioKind, WorldConfig};
use vltgs_vlm::Heuristic;

#[test]
fn the_simulated_robot_moves_under_the_loops_commands() {
    let world = vltgs_sim::generate(ScenarioKind::Curb, 1, &WorldConfig::default()).unwrap();
    let start = world.start_pose().translation();
    let goal = GoalResolver::new(Goal::Gps(world.goal_fix()));
    let mut goal = goal;
    let profile = Profile::husky();
    let mut robot = SimRobot::new(world, profile.dwa.footprint, 1.0);
    let mut perception =
        Perception::new(Arc::new(vltgs_cvae::Generator::embedded().unwrap()), &profile, Default::default()).unwrap();
    let mut controller = Controller::new(&profile).unwrap();
    let config = LoopConfig {
        simulated_latency: Duration::from_millis(1500),
        ..LoopConfig::from_profile(&profile, Duration::from_secs(5))
    };
    let mut rec = Collect::default();
    let report =
        run_simulated(&mut robot, &mut perception, &Heuristic, &mut goal, &mut controller, &config, &mut rec).unwrap();
    // 20 Hz on the simulated clock, 0..=5 s.
    assert_eq!(report.ticks, 101);
    assert!((rec.ticks[1].now_s - rec.ticks[0].now_s - 0.05).abs() < 1e-9);
    // The first frame completes after 3 scans (0.2 s); its answer is applied 1.5 s later, and the
    // next query goes out at once: decisions are 1.5 s apart at most a LiDAR period more.
    assert!(rec.decisions.len() >= 2, "{} decisions", rec.decisions.len());
    for d in &rec.decisions {
        let wait = d.applied_at_s - d.prepared.stamp_s;
        assert!((1.5 - 1e-9..1.5 + 0.051).contains(&wait), "applied {wait:.3} s after its frame");
    }
    for w in rec.decisions.windows(2) {
        let gap = w[1].prepared.stamp_s - w[0].applied_at_s;
        assert!((-1e-9..0.1 + 1e-9).contains(&gap), "re-prompted {gap:.3} s after an answer");
    }
    // Algorithm 1 pools one generation per selection cycle: the two pooled generations are one
    // answer (1.5 s) apart, not one LiDAR frame (0.1 s).
    assert_eq!(rec.decisions[0].prepared.pooled_stamps.len(), 1);
    for d in &rec.decisions[1..] {
        let s = &d.prepared.pooled_stamps;
        assert_eq!(s.len(), 2, "t = 2 generations: {s:?}");
        assert_eq!(s[0], d.prepared.stamp_s);
        assert!(s[0] - s[1] >= 1.5 - 1e-9, "pooled generations {:.2} s apart", s[0] - s[1]);
    }
    // The fast planner tracks a path from the first frame on (0.2 s), before any answer; the
    // robot moved.
    assert!(rec.ticks.iter().filter(|t| t.now_s >= 0.2 + 1e-9).all(|t| t.tracking.is_some()));
    assert!(report.switches >= 1, "the planner chose a path");
    // Every switch reaches the sink, with what is tracked from then on.
    assert_eq!(rec.replans.len(), report.switches);
    let first = &rec.replans[0];
    assert!((first.now_s - 0.2).abs() < 1e-9, "first switch at {:.2} s", first.now_s);
    assert_eq!(first.choice.source, ChoiceSource::Planner);
    assert!(first.choice.id.index() < first.replan.generated(), "{}", first.summary());
    assert!(
        first.summary().starts_with(&format!("planner: path {} of ", first.choice.id.index())),
        "{}",
        first.summary()
    );
    assert!(robot.distance() > 0.5, "drove {:.2} m", robot.distance());
    assert!((robot.pose().translation() - start).norm() > 0.5);
}

#[test]
fn a_pool_period_adds_generations_between_cycles() {
    // A 3 s selector and `candidates.pool_period_s = 0.5`: the pool gets a generation every
    // 0.5 s and one when the cycle starts, so the two pooled ones are at most 0.5 s apart, not
    // one cycle (3 s).
    let world = vltgs_sim::generate(ScenarioKind::Curb, 1, &WorldConfig::default()).unwrap();
    let mut goal = GoalResolver::new(Goal::Gps(world.goal_fix()));
    let profile = Profile::from_toml_str("[candidates]\npool_period_s = 0.5\n").unwrap();
    let mut robot = SimRobot::new(world, profile.dwa.footprint, 1.0);
    let mut perception =
        Perception::new(Arc::new(vltgs_cvae::Generator::embedded().unwrap()), &profile, Default::default()).unwrap();
    let mut controller = Controller::new(&profile).unwrap();
    let config = LoopConfig {
        simulated_latency: Duration::from_secs(3),
        ..LoopConfig::from_profile(&profile, Duration::from_secs(7))
    };
    let mut rec = Collect::default();
    run_simulated(&mut robot, &mut perception, &Heuristic, &mut goal, &mut controller, &config, &mut rec).unwrap();
    assert!(rec.decisions.len() >= 2, "{} decisions", rec.decisions.len());
    for d in &rec.decisions[1..] {
        let s = &d.prepared.pooled_stamps;
        assert_eq!(s.len(), 2, "{s:?}");
        assert_eq!(s[0], d.prepared.stamp_s, "the newest is the cycle's own");
        assert!((0.05..=0.5 + 1e-9).contains(&(s[0] - s[1])), "pooled generations {:.2} s apart", s[0] - s[1]);
    }
}

/// A simulated robot whose sensors fail (an error, or a panic in the driver) from `fail_at_s`.
struct Faulty {
    inner: SimRobot,
    fail_at_s: f64,
    panic: bool,
    commands: Vec<(f64, Twist2)>,
}

impl Robot for Faulty {
    fn sense(&mut self, now_s: f64) -> Result<Sensed, HuskyError> {
        if now_s >= self.fail_at_s {
            if self.panic {
                panic!("injected driver panic");
            }
            return Err(HuskyError::Recording { what: "faulty robot".into(), reason: "injected sensor fault".into() });
        }
        self.inner.sense(now_s)
    }
    fn command(&mut self, now_s: f64, command: Twist2) -> Result<(), HuskyError> {
        self.commands.push((now_s, command));
        self.inner.command(now_s, command)
    }
    fn camera_image(&mut self) -> Result<Option<Arc<image::RgbImage>>, HuskyError> {
        self.inner.camera_image()
    }
}

fn faulty(panic: bool, fail_at_s: f64) -> (Faulty, GoalResolver, Perception, Controller, Profile) {
    let world = vltgs_sim::generate(ScenarioKind::Curb, 1, &WorldConfig::default()).unwrap();
    let goal = GoalResolver::new(Goal::Gps(world.goal_fix()));
    let profile = Profile::husky();
    let robot =
        Faulty { inner: SimRobot::new(world, profile.dwa.footprint, 1.0), fail_at_s, panic, commands: Vec::new() };
    let perception =
        Perception::new(Arc::new(vltgs_cvae::Generator::embedded().unwrap()), &profile, Default::default()).unwrap();
    let controller = Controller::new(&profile).unwrap();
    (robot, goal, perception, controller, profile)
}

#[test]
fn every_exit_stops_the_robot() {
    // A sensor that keeps failing is a fault: the robot brakes once its odometry is stale, and
    // the run ends with a stop when the fault has lasted the profile's timeout (2 s here).
    let (mut robot, mut goal, mut perception, mut controller, mut profile) = faulty(false, 3.0);
    profile.watchdog.fault_timeout_s = 2.0;
    let config = LoopConfig {
        simulated_latency: Duration::from_millis(500),
        ..LoopConfig::from_profile(&profile, Duration::from_secs(10))
    };
    let mut rec = Collect::default();
    let e = run_simulated(&mut robot, &mut perception, &Heuristic, &mut goal, &mut controller, &config, &mut rec)
        .unwrap_err();
    assert!(e.to_string().contains("stopped the robot") && e.to_string().contains("odometry"), "{e}");
    assert!(robot.commands.iter().any(|(_, c)| c.v > 0.05), "it was driving");
    assert_eq!(robot.commands.last().map(|c| c.1), Some(Twist2::ZERO));
    // Braking started once odometry was 0.15 s old; the run ended 2 s later, at rest.
    let last_moving = robot.commands.iter().rev().find(|(_, c)| *c != Twist2::ZERO).map_or(0.0, |c| c.0);
    assert!((3.0..3.8).contains(&last_moving), "last moving command at {last_moving:.2} s");
    let end = robot.commands.last().unwrap().0;
    assert!((5.1..5.4).contains(&end), "ended at {end:.2} s");
    // A panic in the driver: the stop is sent, then the panic goes on.
    let (mut robot, mut goal, mut perception, mut controller, _) = faulty(true, 3.0);
    let mut rec = Collect::default();
    let panicked = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        run_simulated(&mut robot, &mut perception, &Heuristic, &mut goal, &mut controller, &config, &mut rec)
    }));
    assert!(panicked.is_err());
    assert!(robot.commands.iter().any(|(_, c)| c.v > 0.05));
    assert_eq!(robot.commands.last().map(|c| c.1), Some(Twist2::ZERO));
    // The real-time loop likewise, on a normal end too.
    for (fail_at_s, max_s) in [(0.6, 5.0), (f64::INFINITY, 0.6)] {
        let (mut robot, goal, perception, mut controller, mut profile) = faulty(false, fail_at_s);
        profile.watchdog.fault_timeout_s = 1.0;
        let config = LoopConfig::from_profile(&profile, Duration::from_secs_f64(max_s));
        let mut rec = Collect::default();
        let result = run_realtime(&mut robot, perception, Heuristic, goal, &mut controller, &config, &mut rec);
        assert_eq!(result.is_err(), fail_at_s.is_finite(), "{result:?}");
        assert_eq!(robot.commands.last().map(|c| c.1), Some(Twist2::ZERO), "fail at {fail_at_s}");
    }
}

#[test]
fn the_learned_selector_answers_from_the_perceptions_scores_and_is_the_fallback() {
    // provider "learned": the perception scores every prepared frame's offer with the
    // walkable-ground model; the selector answers from those scores; the fallback is their pick
    let world = vltgs_sim::generate(ScenarioKind::Curb, 1, &WorldConfig::default()).unwrap();
    let mut goal = GoalResolver::new(Goal::Gps(world.goal_fix()));
    let mut profile = Profile::husky();
    profile.selector.provider = vltgs_husky::SelectorProvider::Learned;
    let setup = vltgs_husky::selector_setup(&profile).unwrap();
    let mut robot = SimRobot::new(world, profile.dwa.footprint, 1.0);
    let mut perception =
        Perception::new(Arc::new(vltgs_cvae::Generator::embedded().unwrap()), &profile, Default::default())
            .unwrap()
            .with_learned(setup.learned);
    let mut controller = Controller::new(&profile).unwrap();
    let config = LoopConfig {
        simulated_latency: Duration::from_millis(500),
        ..LoopConfig::from_profile(&profile, Duration::from_secs(3))
    };
    let mut rec = Collect::default();
    run_simulated(&mut robot, &mut perception, &setup.selector, &mut goal, &mut controller, &config, &mut rec).unwrap();
    assert!(!rec.decisions.is_empty());
    for d in &rec.decisions {
        let p = &d.prepared;
        assert_eq!(p.learned.len(), p.shown.len(), "one score per number drawn");
        // what the selector answered is what the fallback would pick: the same scores, same rule
        let answered = d.result.as_ref().map(|s| s.id).expect("the learned selector answers");
        assert_eq!(Some(answered), p.fallback_id(), "decision at {:.1} s", p.stamp_s);
    }
}
