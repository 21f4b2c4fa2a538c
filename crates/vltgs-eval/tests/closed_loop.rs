//! The closed-loop benchmark on short routes: rows name who chose, MTG is offered every
//! candidate, the oracle reads ground truth, failures and completion are measured.

use std::sync::{Arc, Mutex};
use std::time::Duration;

use vltgs_eval::EvalError;
use vltgs_eval::closed_loop::drive::{DriveOptions, cut_route, drive};
use vltgs_eval::closed_loop::{
    BenchDrive, BenchDriveResults, DriveMethod, DriveSettings, RouteSpec, default_routes, route_picture, summarise,
    table_markdown,
};
use vltgs_husky::{Collect, Offer, Profile};
use vltgs_sim::{ScenarioKind, WorldConfig};
use vltgs_vlm::Heuristic;

fn bench() -> BenchDrive {
    BenchDrive::new(Profile::husky(), Arc::new(vltgs_cvae::Generator::embedded().unwrap()))
}

#[test]
fn route_names_parse_with_their_lengths() {
    let r = RouteSpec::parse("corner-100m", 3).unwrap();
    assert_eq!((r.scenario, r.seed, r.length_m), (ScenarioKind::Corner, 3, Some(100.0)));
    let r = RouteSpec::parse("Flower-Bed", 0).unwrap();
    assert_eq!((r.scenario, r.length_m), (ScenarioKind::FlowerBed, None));
    assert!(matches!(RouteSpec::parse("meadow", 0), Err(EvalError::Sim(_))));
    let e = RouteSpec::parse("corner-0m", 0).unwrap_err();
    assert!(e.to_string().contains("corner-0m"), "{e}");
    let d = default_routes(&[0, 1]);
    assert_eq!(d.len(), 12);
    assert_eq!((d[0].name.as_str(), d[0].scenario), ("paper_route", ScenarioKind::PaperRoute));
    assert_eq!((d[2].name.as_str(), d[2].scenario), ("campus-100m", ScenarioKind::Campus));
    assert_eq!(d.iter().filter(|r| r.name == "crosswalk").count(), 2);
}

#[test]
fn bad_settings_are_refused_by_name() {
    let e = bench().with_settings(DriveSettings { goal_radius_m: 0.0, ..DriveSettings::default() }).err().unwrap();
    assert!(e.to_string().contains("goal radius"), "{e}");
    let e = bench().with_settings(DriveSettings { latency_s: f64::NAN, ..DriveSettings::default() }).err().unwrap();
    assert!(e.to_string().contains("latency"), "{e}");
}

#[test]
fn mtg_is_offered_every_candidate_and_vltgs_only_those_in_view_or_with_the_inset_all_drawn() {
    let profile = Profile::husky();
    let generator = Arc::new(vltgs_cvae::Generator::embedded().unwrap());
    let half_fov = 0.5 * profile.camera_model().unwrap().intrinsics().hfov();
    let mut panels = [0usize; 2];
    for offer in [Offer::All, Offer::InView, Offer::Inset, Offer::InsetWhenGoalHidden] {
        let all = offer == Offer::All;
        let mut world = vltgs_sim::generate(ScenarioKind::Corner, 0, &WorldConfig::default()).unwrap();
        cut_route(&mut world, 6.0).unwrap();
        let options = DriveOptions {
            latency: Duration::from_secs(1),
            max_time: Duration::from_secs(4),
            goal_radius: 1.0,
            offer,
            operator: false,
            learned: None,
        };
        let mut rec = Collect::default();
        drive(world, &profile, generator.clone(), &Heuristic, &options, &mut rec).unwrap();
        assert!(!rec.decisions.is_empty());
        for d in &rec.decisions {
            let p = &d.prepared;
            let hidden = p.goal.y.atan2(p.goal.x).abs() > half_fov;
            let offer = match offer {
                Offer::InsetWhenGoalHidden if hidden => {
                    panels[0] += 1;
                    Offer::Inset
                }
                Offer::InsetWhenGoalHidden => {
                    panels[1] += 1;
                    assert_eq!(p.overlay.image.width(), 640, "no panel while the goal is in view");
                    Offer::InView
                }
                other => other,
            };
            match offer {
                Offer::All => assert_eq!(p.shown, (0..p.candidates.len()).collect::<Vec<_>>()),
                Offer::InView => {
                    assert!(p.shown.len() <= p.candidates.len());
                    assert_eq!(p.shown.len(), p.overlay.labels.len(), "offered = drawn");
                }
                Offer::Inset => {
                    // Every candidate offered, each number drawn once, on the image or the panel.
                    let mut sorted = p.shown.clone();
                    sorted.sort_unstable();
                    assert_eq!(sorted, (0..p.candidates.len()).collect::<Vec<_>>());
                    assert_eq!(p.overlay.labels.len(), p.shown.len());
                    assert!(p.overlay.labels.iter().all(|l| l.center.is_some()), "every number drawn");
                    assert_eq!(p.overlay.image.width(), p.overlay.image.height() + 640, "the panel beside the image");
                    assert!(p.query.instruction().ends_with(vltgs_vlm::INSET_NOTE));
                }
                Offer::InsetWhenGoalHidden => unreachable!("mapped above"),
            }
            assert_eq!(p.query.candidates().len(), p.shown.len());
        }
        if all {
            // The offer matters: some candidate offered to MTG was out of the camera's view.
            let out_of_view =
                rec.decisions.iter().any(|d| d.prepared.overlay.labels.iter().any(|l| l.center.is_none()));
            assert!(out_of_view, "no decision had a candidate out of view: the check shows nothing");
        }
    }
    // This short route keeps its goal in view; husky's scene_and_goal test hides it.
    assert!(panels[1] > 0, "{panels:?}");
}

#[test]
fn short_routes_are_driven_scored_and_drawn_for_every_method() {
    let bench = bench()
        .with_settings(DriveSettings {
            latency_s: 1.0,
            time_factor: 2.0,
            time_margin_s: 10.0,
            ..DriveSettings::default()
        })
        .unwrap();
    let routes = [RouteSpec::parse("corner-12m", 0).unwrap()];
    let methods = [DriveMethod::MtgHeuristic, DriveMethod::VltgsOracle];
    let seen = Mutex::new(0);
    let runs = bench.run(&routes, &methods, |_| *seen.lock().unwrap() += 1).unwrap();
    assert_eq!(*seen.lock().unwrap(), 2);
    assert_eq!(runs.len(), 2);
    assert_eq!(runs[0].method, "MTG (heuristic)");
    assert_eq!(runs[1].method, "VL-TGS (oracle: ground truth)");
    assert!(DriveMethod::VltgsOracle.uses_ground_truth() && !DriveMethod::MtgHeuristic.uses_ground_truth());
    for r in &runs {
        assert!((11.9..12.1).contains(&r.route_m), "{}", r.line());
        assert!((0.0..=1.0).contains(&r.completion), "{}", r.line());
        assert!(r.distance_m > 1.0, "the robot moved: {}", r.line());
        assert!(r.decisions >= 1, "{}", r.line());
        assert_eq!(r.failures.timeout, usize::from(!r.arrived));
        assert!(r.trace.len() > 10);
        if r.arrived {
            assert_eq!(r.completion, 1.0);
        }
    }
    let results = BenchDriveResults::new(*bench.settings(), routes.to_vec(), runs.clone());
    assert_eq!(results.summaries.len(), 4, "2 methods on one route, then 2 'all' rows");
    let table = table_markdown(&summarise(&runs), bench.settings());
    assert!(table.contains("| corner-12m (12 m) | VL-TGS (oracle: ground truth) |"), "{table}");
    let (world, _) = bench.world(&routes[0]).unwrap();
    let picture = route_picture(&world, &runs.iter().collect::<Vec<_>>()).unwrap();
    assert!(picture.width() > 100 && picture.height() > 100);
}

#[test]
fn the_closed_loop_oracle_arrives_on_a_short_corner_route_and_answers_in_drawn_numbers() {
    use vltgs_eval::closed_loop::{GroundTruthOracle, progress_pick};
    use vltgs_husky::FrameSelector;

    let profile = Profile::husky();
    let generator = Arc::new(vltgs_cvae::Generator::embedded().unwrap());
    let mut world = vltgs_sim::generate(ScenarioKind::Corner, 0, &WorldConfig::default()).unwrap();
    let route_m = cut_route(&mut world, 14.0).unwrap();
    let oracle = GroundTruthOracle::new(world.clone());
    let check = GroundTruthOracle::new(world.clone());
    let options = DriveOptions {
        latency: Duration::from_secs(2),
        max_time: Duration::from_secs_f64(3.0 * route_m / profile.dwa.v_max + 30.0),
        goal_radius: 1.0,
        offer: Offer::InView,
        operator: false,
        learned: None,
    };
    let mut rec = Collect::default();
    let report = drive(world.clone(), &profile, generator, &oracle, &options, &mut rec).unwrap();
    assert!(
        report.arrived,
        "the oracle did not arrive: {:.1} m driven, failures {:?}",
        report.distance_m, report.failures
    );
    let mut answered = 0;
    for d in &rec.decisions {
        let Ok(sel) = &d.result else { continue };
        let p = &d.prepared;
        // The answer is a number drawn on the image; the pool's candidate behind it is what
        // the outcome tracks, and it is the one the ranking picks among the offered paths.
        assert!(sel.id.index() < p.shown.len(), "answer {} of {} drawn", sel.id, p.shown.len());
        let again = check.select_frame(p, Duration::from_secs(1)).unwrap();
        assert_eq!(again.id, sel.id, "the oracle is deterministic");
        if let Some(choice) = d.outcome.choice() {
            assert_eq!(choice.candidate.index(), p.shown[sel.id.index()]);
            assert_eq!(p.candidate(sel.id).map(|c| c.id), Some(choice.candidate));
        }
        answered += 1;
    }
    assert!(answered >= 2, "{answered} answers");
    // progress_pick itself (the default ranking): a candidate list in another order gives the
    // same path.
    let d = rec.decisions.iter().find(|d| d.prepared.shown.len() >= 2).expect("a frame with two offered candidates");
    let offered: Vec<_> = d.prepared.shown.iter().map(|&k| d.prepared.candidates[k].path.clone()).collect();
    let reversed: Vec<_> = offered.iter().rev().cloned().collect();
    let world_from_robot = d.prepared.odom_from_robot;
    let map = world.semantic_map(&world_from_robot, &vltgs_sim::MapSpec::default()).unwrap();
    let route = world.reference_path_world(&world_from_robot.translation()).unwrap();
    let robot_from_world = world_from_robot.inverse();
    let reference =
        vltgs_core::Path2::new(route.iter().skip(1).map(|p| robot_from_world.transform_point(p)).collect()).unwrap();
    let a = progress_pick(&offered, &reference, &map).unwrap().unwrap();
    let b = progress_pick(&reversed, &reference, &map).unwrap().unwrap();
    assert_eq!(offered[a], reversed[b]);
}

#[test]
fn with_an_operator_every_failure_is_an_intervention_and_the_robot_is_put_back_on_the_route() {
    let bench = bench()
        .with_settings(DriveSettings {
            protocol: vltgs_eval::closed_loop::Protocol::Interventions,
            latency_s: 2.0,
            ..DriveSettings::default()
        })
        .unwrap();
    // corner seed 5: the heuristic cuts the corner over the lawn once (grass is flush with the
    // walk, so nothing geometric shows it)
    let routes = [RouteSpec::parse("corner", 5).unwrap()];
    let runs = bench.run(&routes, &[DriveMethod::VltgsHeuristic], |_| {}).unwrap();
    let r = &runs[0];
    let failures = r.failures.collision + r.failures.off_traversable + r.failures.stuck;
    assert_eq!(r.interventions, failures, "{}", r.line());
    assert!(r.interventions > 0, "no failure to intervene on: the check shows nothing ({})", r.line());
    let table = table_markdown(&summarise(&runs), bench.settings());
    assert!(table.contains("protocol (b)"), "{table}");
}
