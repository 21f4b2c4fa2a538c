//! The loop of Algorithm 1 on a fixture scene, in real time: a slow selector must not slow the
//! 20 Hz controller, its answer is applied when it arrives, a failing one falls back.

use std::sync::Arc;
use std::time::{Duration, Instant};

use vltgs_husky::{
    ChoiceSource, Collect, Controller, Goal, GoalResolver, LoopConfig, Outcome, Perception, Profile, run_realtime,
};
use vltgs_vlm::{Selection, SelectionQuery, Selector, VlmError};

mod common;
use common::scene::{Scene, fixture};

fn scene() -> Scene {
    fixture("curb")
}

/// Answers the highest visible id after `delay`, or fails at once.
struct Fake {
    delay: Duration,
    fail: bool,
}

impl Selector for Fake {
    fn name(&self) -> String {
        "fake".into()
    }
    fn select(&self, query: &SelectionQuery, _deadline: Instant) -> Result<Selection, VlmError> {
        if self.fail {
            return Err(VlmError::InvalidQuery { reason: "the fake selector always fails".into() });
        }
        std::thread::sleep(self.delay);
        let id = *query.ids().iter().max().expect("a query has candidates");
        Ok(Selection {
            id,
            raw_answer: format!("{{'trajectory': [{id}]}}"),
            latency: self.delay,
            provider: "fake".into(),
            usage: None,
            reasoning: None,
        })
    }
}

fn run(selector: Fake, seconds: f64) -> (Collect, vltgs_husky::LoopReport) {
    run_on(selector, seconds, false)
}

fn run_on(selector: Fake, seconds: f64, without_images: bool) -> (Collect, vltgs_husky::LoopReport) {
    // The selector's answers as such: without the fast planner, which would track a path of its
    // own before the first answer (its tests: `control::fast`, `tests/sim_loop.rs`).
    let mut profile = Profile::husky();
    profile.planner.enabled = false;
    let scene = scene();
    let generator = Arc::new(vltgs_cvae::Generator::embedded().expect("embedded weights"));
    let perception = Perception::new(generator, &profile, Default::default()).unwrap();
    let mut controller = Controller::new(&profile).unwrap();
    let replay = if without_images { scene.replay.without_images() } else { scene.replay };
    let mut replay = replay.with_linger(seconds);
    let config = LoopConfig::from_profile(&profile, Duration::from_secs_f64(seconds + 5.0));
    let mut sink = Collect::default();
    let report = run_realtime(
        &mut replay,
        perception,
        selector,
        GoalResolver::new(Goal::Gps(scene.goal_fix)),
        &mut controller,
        &config,
        &mut sink,
    )
    .unwrap();
    assert!(sink.perception_errors.is_empty(), "perception failed: {:?}", sink.perception_errors);
    (sink, report)
}

#[test]
fn a_slow_selector_does_not_slow_the_controller_and_is_applied_when_it_answers() {
    let (rec, report) = run(Fake { delay: Duration::from_secs(3), fail: false }, 4.5);
    // 20 Hz for at least 4.5 s: ~90 cycles. Tolerant: a busy machine may lose some.
    let span = rec.ticks.last().unwrap().now_s - rec.ticks[0].now_s;
    let rate = (rec.ticks.len() - 1) as f64 / span;
    println!("{} ticks in {span:.2} s ({rate:.1} Hz), max gap {:.3} s", rec.ticks.len(), report.max_tick_gap_s);
    assert!(span >= 4.4, "ran {span} s");
    assert!(rate > 12.0, "controller rate {rate:.1} Hz with a 3 s selector");
    // Ticks went on while the answer was pending: more than 2 s worth before it arrived.
    let first = rec.decisions.first().expect("the answer came back");
    let before = rec.ticks.iter().filter(|t| t.now_s < first.applied_at_s).count();
    assert!(before as f64 > 2.0 * 12.0, "{before} ticks before the answer");
    assert!(first.applied_at_s >= 2.9, "applied at {:.2} s, the selector takes 3 s", first.applied_at_s);
    let Outcome::Applied(choice) = &first.outcome else { panic!("{:?}", first.outcome) };
    assert_eq!(choice.source, ChoiceSource::Selector);
    assert_eq!(Some(choice.id), first.prepared.query.ids().iter().max().copied());
    // Nothing was tracked before the answer, the selected id from then on.
    for t in &rec.ticks {
        if t.now_s < first.applied_at_s {
            assert_eq!(t.tracking, None, "at {:.2} s", t.now_s);
        } else {
            assert_eq!(t.tracking, Some(choice.id), "at {:.2} s", t.now_s);
        }
    }
}

#[test]
fn a_failing_selector_falls_back_to_the_heuristic() {
    let (rec, report) = run(Fake { delay: Duration::ZERO, fail: true }, 1.0);
    let first = rec.decisions.first().expect("a decision");
    let Outcome::Fallback { choice, reason } = &first.outcome else { panic!("{:?}", first.outcome) };
    assert_eq!(choice.source, ChoiceSource::Fallback);
    assert_eq!(Some(choice.id), first.prepared.heuristic_id());
    assert!(reason.contains("always fails"), "{reason}");
    assert!(first.result.is_err());
    assert!(report.fallbacks >= 1);
    // Later failures keep the fallback path rather than replace it.
    assert!(rec.decisions.iter().skip(1).all(|d| matches!(d.outcome, Outcome::Kept { .. })));
    assert_eq!(rec.ticks.last().unwrap().tracking, Some(choice.id));
}

#[test]
fn without_a_camera_image_the_selector_is_not_asked_and_the_heuristic_drives() {
    // A selector that would fail the test if it were asked: its answer would be the highest id.
    let (rec, report) = run_on(Fake { delay: Duration::ZERO, fail: false }, 1.0, true);
    let first = rec.decisions.first().expect("a decision");
    assert!(!first.prepared.camera_image);
    let Outcome::Fallback { choice, reason } = &first.outcome else { panic!("{:?}", first.outcome) };
    assert!(reason.contains("no camera image"), "{reason}");
    assert_eq!(choice.source, ChoiceSource::Fallback);
    assert_eq!(Some(choice.id), first.prepared.heuristic_id());
    assert!(
        rec.decisions
            .iter()
            .all(|d| d.result.as_ref().is_err_and(|e| e.to_string().contains("selector was not asked")))
    );
    assert!(report.fallbacks >= 1);
}
