//! Scene files replay as frames of the loop; GPS goals land where the simulator put them;
//! late answers keep the current path.

use std::sync::Arc;
use std::time::Duration;

use std::io::Cursor;
use vltgs_core::{CandidateId, Point2, Pose2};

use vltgs_husky::{ChoiceSource, Goal, GoalResolver, Outcome, Perception, Profile, Robot, resolve};
use vltgs_io::sim::scene::{crop_scan, simulate_scene, write_scene_into};
use vltgs_io::{Recording, RecordingWriter};
use vltgs_sim::ScenarioKind;
use vltgs_vlm::{Heuristic, Selector};

mod common;
use common::scene::{Scene, fixture};

#[test]
fn a_written_scene_replays_as_one_frame_of_the_loop() {
    // What the scene writer stores (vltgs_io::sim::scene, tested there) is what the loop reads.
    let frame = simulate_scene(ScenarioKind::Corner, 3).unwrap();
    let mut w = RecordingWriter::new(Cursor::new(Vec::new())).unwrap();
    write_scene_into(&mut w, &frame).unwrap();
    let rec = Recording::from_bytes(w.finish().unwrap().into_inner()).unwrap();
    let mut scene = Scene::from_recording(&rec, "corner");
    let f = scene.replay.sense(0.0).unwrap().frame.expect("one frame");
    assert_eq!(f.scans.len(), 3);
    assert_eq!(f.velocities.len(), 10);
    assert_eq!(f.image.as_ref().unwrap().dimensions(), (640, 360));
    assert_eq!(f.scans[2].len(), crop_scan(&frame.scans[2].cloud).len());
    assert_eq!(scene.reference_path.len(), frame.reference_path.len());
}

#[test]
fn the_gps_goal_lands_on_the_reference_paths_end() {
    for name in ["flower_bed", "curb", "crosswalk", "corner"] {
        let mut scene = fixture(name);
        let frame = scene.replay.sense(0.0).unwrap().frame.unwrap();
        let goal = GoalResolver::new(Goal::Gps(scene.goal_fix)).in_robot_frame(&frame).unwrap();
        let end = scene.reference_path.last().unwrap();
        assert!((goal - end).norm() < 0.05, "{name}: goal {goal:?}, reference ends at {end:?}");
    }
}

#[test]
fn a_metric_goal_is_taken_in_the_odometry_frame() {
    let mut scene = fixture("curb");
    let mut frame = scene.replay.sense(0.0).unwrap().frame.unwrap();
    frame.odom_from_robot = Pose2::new(1.0, 2.0, std::f64::consts::FRAC_PI_2);
    let g = GoalResolver::new(Goal::Odom(Point2::new(1.0, 7.0))).in_robot_frame(&frame).unwrap();
    assert!((g - Point2::new(5.0, 0.0)).norm() < 1e-9, "{g:?}");
    frame.fix = None;
    assert!(GoalResolver::new(Goal::Gps(scene.goal_fix)).in_robot_frame(&frame).is_err());
}

#[test]
fn the_inset_when_the_goal_is_hidden_is_drawn_only_for_a_goal_outside_the_view() {
    let mut scene = fixture("crosswalk");
    let frame = scene.replay.sense(0.0).unwrap().frame.unwrap();
    let mut profile = Profile::husky();
    profile.selector.inset = true;
    profile.selector.inset_when_goal_hidden = true;
    assert_eq!(vltgs_husky::Offer::for_profile(&profile), vltgs_husky::Offer::InsetWhenGoalHidden);
    let mut p =
        Perception::new(Arc::new(vltgs_cvae::Generator::embedded().unwrap()), &profile, Default::default()).unwrap();
    p.push(&frame).unwrap();
    let ahead = p.prepare(&frame, Point2::new(15.0, 0.0)).unwrap();
    assert_eq!(ahead.overlay.image.dimensions(), (640, 360), "the goal in view: no panel");
    assert!(!ahead.query.instruction().contains(vltgs_vlm::INSET_NOTE));
    let behind = p.prepare(&frame, Point2::new(-15.0, 3.0)).unwrap();
    assert_eq!(behind.overlay.image.dimensions(), (640 + 360, 360), "the goal behind: the panel beside");
    assert!(behind.query.instruction().ends_with(vltgs_vlm::INSET_NOTE));
    assert_eq!(behind.shown.len(), behind.candidates.len(), "every candidate offered");
}

#[test]
fn late_answers_keep_the_current_path_or_fall_back() {
    let mut scene = fixture("crosswalk");
    let frame = scene.replay.sense(0.0).unwrap().frame.unwrap();
    let profile = Profile::husky();
    let mut p =
        Perception::new(Arc::new(vltgs_cvae::Generator::embedded().unwrap()), &profile, Default::default()).unwrap();
    let goal = GoalResolver::new(Goal::Gps(scene.goal_fix)).in_robot_frame(&frame).unwrap();
    p.push(&frame).unwrap();
    let prepared = p.prepare(&frame, goal).unwrap();
    let answer = Heuristic.select_within(&prepared.query, Duration::from_secs(1));
    let limit = Duration::from_secs(5);
    assert!(matches!(resolve(&prepared, &answer, Duration::from_secs(1), limit, true), Outcome::Applied(_)));
    let late = Duration::from_secs(6);
    let Outcome::Kept { reason } = resolve(&prepared, &answer, late, limit, true) else { panic!() };
    assert!(reason.contains("after the frame"), "{reason}");
    let Outcome::Fallback { choice, .. } = resolve(&prepared, &answer, late, limit, false) else { panic!() };
    assert_eq!(choice.source, ChoiceSource::Fallback);
    // An id that is not a candidate is never applied.
    let mut wrong = answer.unwrap();
    wrong.id = CandidateId::new(99);
    assert!(matches!(resolve(&prepared, &Ok(wrong), Duration::ZERO, limit, true), Outcome::Kept { .. }));
}

#[test]
fn the_selector_is_offered_the_numbers_drawn_without_gaps() {
    let profile = Profile::husky();
    let mut p =
        Perception::new(Arc::new(vltgs_cvae::Generator::embedded().unwrap()), &profile, Default::default()).unwrap();
    let mut gaps = 0;
    for name in ["flower_bed", "curb", "crosswalk", "corner"] {
        let mut scene = fixture(name);
        let frame = scene.replay.sense(0.0).unwrap().frame.unwrap();
        let goal = GoalResolver::new(Goal::Gps(scene.goal_fix)).in_robot_frame(&frame).unwrap();
        p.reset();
        p.push(&frame).unwrap();
        let prepared = p.prepare(&frame, goal).unwrap();
        let m = prepared.shown.len();
        assert_eq!(prepared.query.ids(), (0..m).map(CandidateId::new).collect::<Vec<_>>(), "{name}");
        let visible = prepared.overlay.visible_numbers();
        assert!(visible.is_empty() || visible == (0..m).collect::<Vec<_>>(), "{name}: {visible:?}");
        gaps += usize::from(prepared.shown.iter().enumerate().any(|(j, &k)| j != k));
        // The highest number drawn is applied as the pooled candidate behind it.
        let mut answer = Heuristic.select_within(&prepared.query, Duration::from_secs(1)).unwrap();
        let highest = CandidateId::new(m - 1);
        answer.id = highest;
        let Outcome::Applied(choice) = resolve(&prepared, &Ok(answer), Duration::ZERO, Duration::MAX, true) else {
            panic!("{name}")
        };
        let k = prepared.shown[highest.index()];
        assert_eq!((choice.id, choice.candidate), (highest, prepared.candidates[k].id), "{name}");
        assert_eq!(choice.path, prepared.candidates[k].path, "{name}");
        assert_eq!(prepared.drawn_number(k), Some(highest));
    }
    println!("{gaps} of 4 scenes had candidates out of view");
}

#[test]
fn a_bad_profile_file_names_the_file_and_the_key() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("robot.toml");
    std::fs::write(&path, "[camera]\nfocal = 3\n").unwrap();
    let e = Profile::load(&path).unwrap_err().to_string();
    assert!(e.contains("robot.toml") && e.contains("focal"), "{e}");
    assert!(Profile::load(dir.path().join("missing.toml")).unwrap_err().to_string().contains("missing.toml"));
}
