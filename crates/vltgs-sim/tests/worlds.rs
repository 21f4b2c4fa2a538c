//! Scenario generation, ground truth, reference paths, determinism and errors.

mod common;

use common::{flat_world, small_config};
use vltgs_core::{ClassTable, Point2, Pose2, SemanticClass as C, Twist2};
use vltgs_sim::reference::MAX_CURVATURE;
use vltgs_sim::{
    CurbParams, FlowerBedParams, FrameOptions, MapSpec, ScenarioKind, SimError, WorldConfig, classes_on_segment,
    generate,
};

fn quick_opts() -> FrameOptions {
    FrameOptions {
        map: MapSpec { x_min: -5.0, x_max: 30.0, y_min: -20.0, y_max: 20.0, resolution: 0.2 },
        ..FrameOptions::default()
    }
}

#[test]
fn same_seed_gives_an_identical_frame() {
    let config = small_config();
    let a = generate(ScenarioKind::Crosswalk, 11, &config).unwrap();
    let b = generate(ScenarioKind::Crosswalk, 11, &config).unwrap();
    let (fa, fb) = (
        a.frame(a.start_pose(), &a.approach_velocities(), 2.0, &quick_opts()).unwrap(),
        b.frame(b.start_pose(), &b.approach_velocities(), 2.0, &quick_opts()).unwrap(),
    );
    for (sa, sb) in fa.scans.iter().zip(&fb.scans) {
        assert!(sa.cloud == sb.cloud, "clouds differ");
        assert!(sa.ranges.iter().zip(&sb.ranges).all(|(a, b)| a.to_bits() == b.to_bits()), "range images differ");
    }
    assert_eq!(fa.image, fb.image);
    assert_eq!(fa.semantic_map, fb.semantic_map);
    assert_eq!(fa.geometric_map, fb.geometric_map);
    assert_eq!(fa.reference_path, fb.reference_path);
    assert_eq!(fa.odometry, fb.odometry);
    assert_eq!(fa.goal_fix, fb.goal_fix);
    let c = generate(ScenarioKind::Crosswalk, 12, &config).unwrap();
    assert_ne!(c.goal(), a.goal());
}

/// The reference path never leaves sidewalk/pavement/crosswalk (checked every 5 cm, so it
/// crosses the road only on the zebra crossing) and is smooth.
fn check_reference(world: &vltgs_sim::World) {
    let path = world.reference_path_world(&world.start_pose().translation()).unwrap();
    assert!((path[path.len() - 1] - world.goal()).norm() < 1e-9);
    for w in path.windows(2) {
        for c in classes_on_segment(world, &w[0], &w[1]) {
            assert!(matches!(c, C::Sidewalk | C::Crosswalk), "{}: path crosses {}", world.scenario().name(), c.name());
        }
        assert!(world.is_traversable(&w[1]), "{}: waypoint on an obstacle", world.scenario().name());
    }
    let k = vltgs_sim::reference::max_curvature(&path);
    assert!(k <= MAX_CURVATURE * 1.5, "{}: curvature {k}", world.scenario().name());
}

#[test]
fn benchmark_scenarios_are_hard_and_have_human_routes() {
    let config = small_config();
    for seed in 0..3 {
        for kind in ScenarioKind::BENCHMARK {
            let w = generate(kind, seed, &config).unwrap_or_else(|e| panic!("{} seed {seed}: {e}", kind.name()));
            let line = classes_on_segment(&w, &w.start_pose().translation(), &w.goal());
            let forbidden = match kind {
                ScenarioKind::FlowerBed => C::FlowerBed,
                ScenarioKind::Curb => C::Curb,
                ScenarioKind::Crosswalk => C::Road,
                _ => C::Building,
            };
            assert!(line.contains(&forbidden), "{} seed {seed}: straight line {line:?}", kind.name());
            check_reference(&w);
        }
    }
}

#[test]
fn campus_worlds_mix_the_elements() {
    let w = generate(ScenarioKind::Campus, 3, &small_config()).unwrap();
    let classes: std::collections::HashSet<_> =
        w.layout().patches.iter().map(|p| p.class).chain(w.layout().buildings.iter().map(|_| C::Building)).collect();
    for c in [C::Sidewalk, C::Crosswalk, C::Road, C::Grass, C::FlowerBed, C::Curb, C::Building] {
        assert!(classes.contains(&c), "campus lacks {}", c.name());
    }
    check_reference(&w);
}

#[test]
fn frame_contents_are_consistent() {
    let w = generate(ScenarioKind::Curb, 4, &small_config()).unwrap();
    let f = w.frame(w.start_pose(), &w.approach_velocities(), 5.0, &quick_opts()).unwrap();
    assert_eq!(f.scans.len(), 3);
    assert!((f.scans[0].stamp - 4.8).abs() < 1e-9 && (f.scans[2].stamp - 5.0).abs() < 1e-9);
    assert_eq!((f.image.width(), f.image.height()), (160, 90));
    // odometry: integrating the samples from the oldest pose lands on the current one
    let mut p = f.odometry.poses[0];
    for t in &f.odometry.velocities[..9] {
        p = p.compose(&t.integrate(0.1));
    }
    assert!((p.translation() - f.world_from_robot.translation()).norm() < 1e-9);
    // the goal as a GNSS fix maps back to the robot-frame goal
    let g = w.tangent_plane().to_robot(&f.goal_fix, &f.world_from_robot);
    assert!((g - f.goal).norm() < 1e-6);
    // semantic vs geometric: the road is traversable only geometrically; the robot's cell is both
    let road_cell = f.semantic_map.cells().iter().position(|&c| c == C::Road.id()).unwrap();
    assert!(f.geometric_map.classes().is_traversable(f.geometric_map.cells()[road_cell]));
    assert!(!f.semantic_map.classes().is_traversable(C::Road.id()));
    assert!(f.semantic_map.is_traversable(&Point2::new(0.0, 0.0)));
    assert!(f.geometric_map.is_traversable(&Point2::new(0.0, 0.0)));
    assert_eq!(f.semantic_map.classes(), &ClassTable::semantic());
    // the curb cells are blocked on geometry too
    let curb_cells = f.geometric_map.cells().iter().filter(|&&c| c == C::Curb.id()).count();
    assert!(curb_cells > 20, "{curb_cells} curb cells in the geometric map");
    // the reference path in the robot frame starts near the robot and ends at the goal
    assert!(f.reference_path.points()[0].coords.norm() < 0.5);
    assert!((f.reference_path.last().unwrap() - f.goal).norm() < 1e-9);
}

#[test]
fn closed_loop_sensing_from_a_moved_pose() {
    let w = generate(ScenarioKind::FlowerBed, 2, &small_config()).unwrap();
    let mut pose = w.start_pose();
    let mut history = w.approach_velocities();
    for _ in 0..5 {
        let cmd = Twist2::new(0.8, 0.0);
        pose = pose.compose(&cmd.integrate(0.1));
        history.remove(0);
        history.push(cmd);
    }
    let opts = FrameOptions { image: false, ..quick_opts() };
    let f = w.frame(pose, &history, 0.5, &opts).unwrap();
    assert_eq!(f.world_from_robot, pose);
    assert!(f.image.is_empty());
    assert!((f.reference_path.last().unwrap() - f.goal).norm() < 1e-9);
}

#[test]
fn bad_parameters_are_typed_errors() {
    let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(1);
    let config = small_config();
    let bad = CurbParams { sidewalk_width: -2.0, ..CurbParams::random(&mut rng) };
    assert!(matches!(bad.build(1, &config), Err(SimError::InvalidParameter { .. })));
    let bad = FlowerBedParams { bed_width: -1.0, ..FlowerBedParams::random(&mut rng) };
    assert!(matches!(bad.build(1, &config), Err(SimError::InvalidParameter { .. })));
    let bad = FlowerBedParams { border_height: 0.4, ..FlowerBedParams::random(&mut rng) };
    assert!(matches!(bad.build(1, &config), Err(SimError::InvalidParameter { .. })));
    let zero_res = WorldConfig { resolution: 0.0, ..WorldConfig::default() };
    assert!(matches!(generate(ScenarioKind::Corner, 1, &zero_res), Err(SimError::InvalidParameter { .. })));
    let mut corner = generate(ScenarioKind::Corner, 1, &config).unwrap();
    let b = corner.layout().buildings[0].rect.center;
    assert!(matches!(corner.set_goal(b), Err(SimError::NotTraversable { what: "goal", .. })));
    assert!(matches!(corner.set_goal(Point2::new(f64::NAN, 0.0)), Err(SimError::InvalidParameter { .. })));
    let flat = flat_world(small_config());
    let spec = MapSpec { resolution: 0.0, ..MapSpec::default() };
    assert!(matches!(flat.semantic_map(&Pose2::IDENTITY, &spec), Err(SimError::InvalidParameter { .. })));
    let few = [Twist2::ZERO; 2];
    assert!(matches!(
        flat.frame(Pose2::IDENTITY, &few, 0.0, &FrameOptions::default()),
        Err(SimError::InvalidParameter { .. })
    ));
    assert!(matches!(generate(ScenarioKind::Custom, 1, &config), Err(SimError::Generation { .. })));
}
