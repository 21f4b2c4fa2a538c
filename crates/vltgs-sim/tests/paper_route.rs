//! The paper's real-robot route: ~100 m of sidewalk round a building, past a flower bed, a curb,
//! the building's corner and a zebra crossing.
//!
//! `VLTGS_SIM_PICTURES=DIR cargo test -p vltgs-sim --test paper_route` also writes the top-down
//! picture of seed 0 to `DIR/paper_route_seed0.png`, for people to look at.

mod common;

use common::small_config;
use vltgs_core::{Point2, Pose2, SemanticClass as C};
use vltgs_sim::reference::{MAX_CURVATURE, max_curvature};
use vltgs_sim::{
    MapLayer, MapSpec, PaperRouteElements, PaperRouteParams, Rect, ScenarioKind, SimError, World, class_colour,
    classes_on_segment, generate, render_map_layers,
};

const SEEDS: [u64; 6] = [0, 1, 2, 3, 4, 5];

fn route(seed: u64) -> (World, Vec<Point2>, PaperRouteElements) {
    let world =
        generate(ScenarioKind::PaperRoute, seed, &small_config()).unwrap_or_else(|e| panic!("seed {seed}: {e}"));
    let path = world.reference_path_world(&world.start_pose().translation()).unwrap();
    (world, path, PaperRouteParams::for_seed(seed).elements())
}

fn length(path: &[Point2]) -> f64 {
    path.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}

/// Metres from `p` to the rectangle (0 inside).
fn distance_to(r: &Rect, p: &Point2) -> f64 {
    let (u, v) = r.local(p);
    (u.abs() - r.half_length).max(0.0).hypot((v.abs() - r.half_width).max(0.0))
}

/// The index of the waypoint closest to an element, and its distance, metres.
fn closest(path: &[Point2], d: impl Fn(&Point2) -> f64) -> (usize, f64) {
    path.iter().map(d).enumerate().fold((0, f64::INFINITY), |best, (i, x)| if x < best.1 { (i, x) } else { best })
}

#[test]
fn the_reference_path_follows_the_sidewalks_through_all_four_elements() {
    for seed in SEEDS {
        let (w, path, e) = route(seed);
        let len = length(&path);
        println!("paper_route seed {seed}: reference path {len:.1} m, {} waypoints", path.len());
        assert!((90.0..=110.0).contains(&len), "seed {seed}: reference path {len:.1} m");
        assert!((path[path.len() - 1] - w.goal()).norm() < 1e-9);
        for p in [w.start_pose().translation(), w.goal()] {
            assert_eq!(w.class_at(&p), C::Sidewalk, "seed {seed}: {p:?}");
        }
        for p in &path {
            assert!(w.is_traversable(p), "seed {seed}: waypoint {p:?} on {}", w.class_at(p).name());
        }
        // every 5 cm: sidewalk, or crosswalk inside the crossing only; never road, curb or bed
        let mut on_crossing = 0;
        for s in path.windows(2) {
            for c in classes_on_segment(&w, &s[0], &s[1]) {
                assert!(matches!(c, C::Sidewalk | C::Crosswalk), "seed {seed}: path crosses {}", c.name());
            }
            if w.class_at(&s[1]) == C::Crosswalk {
                assert!(e.crossing.contains(&s[1]), "seed {seed}: crosswalk at {:?} off the crossing", s[1]);
                on_crossing += 1;
            }
        }
        // it does cross the street: from south of the road to north of it, on the zebra
        let (lo, hi) = e.crossing.bounds();
        assert!(path.iter().any(|p| p.y < lo.y) && path.iter().any(|p| p.y > hi.y), "seed {seed}");
        assert!(on_crossing as f64 * vltgs_sim::reference::PATH_SPACING > 0.8 * (hi.y - lo.y), "seed {seed}");
        // it passes every element, in the paper's order
        let passes = [
            ("flower bed", closest(&path, |p| distance_to(&e.flower_bed, p))),
            ("curb", closest(&path, |p| distance_to(&e.curb, p))),
            ("corner", closest(&path, |p| (p - e.corner).norm())),
            ("crossing", closest(&path, |p| distance_to(&e.crossing, p))),
        ];
        for (what, (_, d)) in passes {
            assert!(d <= 1.5, "seed {seed}: the path passes {d:.2} m from the {what}");
        }
        let order: Vec<usize> = passes.iter().map(|(_, (i, _))| *i).collect();
        assert!(order.windows(2).all(|o| o[0] < o[1]), "seed {seed}: elements passed at waypoints {order:?}");
        let k = max_curvature(&path);
        assert!(k <= MAX_CURVATURE * 1.5, "seed {seed}: curvature {k}");
    }
}

#[test]
fn the_elements_are_where_they_are_said_to_be() {
    for seed in SEEDS {
        let (w, _, e) = route(seed);
        assert_eq!(w.class_at(&e.flower_bed.center), C::FlowerBed, "seed {seed}");
        assert_eq!(w.class_at(&e.curb.center), C::Curb, "seed {seed}");
        assert_eq!(w.class_at(&e.crossing.center), C::Crosswalk, "seed {seed}");
        assert_eq!(w.class_at(&(e.corner + vltgs_core::Vector2::new(-0.2, 0.2))), C::Building, "seed {seed}");
        // round the corner: the sidewalk south of it (behind a verge) and the walkway east of it
        let q = PaperRouteParams::for_seed(seed);
        for d in [(-1.0, -q.verge - 0.5 * q.sidewalk_width), (0.5 * q.walkway_width, 1.0)] {
            let p = e.corner + vltgs_core::Vector2::new(d.0, d.1);
            assert_eq!(w.class_at(&p), C::Sidewalk, "seed {seed}: {p:?}");
        }
        assert_eq!(w.layout().buildings.len(), 1);
        assert_eq!(w.layout().buildings[0].rect, e.building);
        // the road beside the crossing is road; the straight lines the scenario is about
        for dx in [-1.0, 1.0] {
            let p = e.crossing.center + vltgs_core::Vector2::new(dx * (e.crossing.half_length + 0.5), 0.0);
            assert_eq!(w.class_at(&p), C::Road, "seed {seed}: {p:?}");
        }
        let line = classes_on_segment(&w, &w.start_pose().translation(), &w.goal());
        assert!(line.contains(&C::Building), "seed {seed}: the goal is not behind the building: {line:?}");
    }
}

#[test]
fn paper_routes_are_deterministic_per_seed_and_vary_between_seeds() {
    let config = small_config();
    let a = generate(ScenarioKind::PaperRoute, 7, &config).unwrap();
    let b = generate(ScenarioKind::PaperRoute, 7, &config).unwrap();
    assert_eq!(a.layout(), b.layout());
    assert_eq!((a.start_pose(), a.goal()), (b.start_pose(), b.goal()));
    assert_eq!(a.scenario(), ScenarioKind::PaperRoute);
    let c = generate(ScenarioKind::PaperRoute, 8, &config).unwrap();
    assert_ne!(a.goal(), c.goal());
    assert_ne!(PaperRouteParams::for_seed(7), PaperRouteParams::for_seed(8));
}

#[test]
fn paper_route_names_and_parameters() {
    for name in ["paper_route", "paper-route", "Paper Route", "paperroute"] {
        assert_eq!(name.parse::<ScenarioKind>().unwrap(), ScenarioKind::PaperRoute, "{name}");
    }
    assert_eq!(ScenarioKind::PaperRoute.name(), "paper_route");
    assert!(ScenarioKind::NAMED.contains(&ScenarioKind::PaperRoute));
    assert!(!ScenarioKind::BENCHMARK.contains(&ScenarioKind::PaperRoute));
    let p = PaperRouteParams::for_seed(1);
    let bad = PaperRouteParams { curb_height: 0.3, ..p.clone() };
    assert!(matches!(bad.build(1, &small_config()), Err(SimError::InvalidParameter { .. })));
    let bad = PaperRouteParams { building_length: f64::NAN, ..p.clone() };
    assert!(matches!(bad.validate(), Err(SimError::InvalidParameter { .. })));
    // hand-set parameters build too, and the elements follow them
    let wide = PaperRouteParams { sidewalk_width: 3.0, crossing_shift: 0.0, ..p };
    let w = wide.build(1, &small_config()).unwrap();
    assert_eq!(w.class_at(&wide.elements().crossing.center), C::Crosswalk);
}

/// The whole world from above, north up, with the reference path and the four elements marked.
#[test]
fn the_top_down_picture_shows_the_route_round_the_building() {
    let (w, path, e) = route(0);
    let start = w.start_pose().translation();
    // a robot frame at the start with x north: the picture's up is north, its left west
    let pose = Pose2::new(start.x, start.y, std::f64::consts::FRAC_PI_2);
    let (lo, hi) = (w.layout().min, w.layout().max);
    let spec = MapSpec {
        resolution: 0.1,
        x_min: lo.y - start.y,
        x_max: hi.y - start.y,
        y_min: -(hi.x - start.x),
        y_max: -(lo.x - start.x),
    };
    let map = w.semantic_map(&pose, &spec).unwrap();
    let inv = pose.inverse();
    let local = |pts: &[Point2]| pts.iter().map(|p| inv.transform_point(p)).collect::<Vec<_>>();
    let ring = |r: &Rect| {
        let c = r.corners();
        local(&[c[0], c[1], c[2], c[3], c[0]])
    };
    let corner = e.corner;
    let layers = [
        MapLayer::new(local(&path), [220, 20, 30], 3.0, "reference path"),
        MapLayer::new(ring(&e.flower_bed), [20, 20, 20], 2.0, "1 flower bed"),
        MapLayer::new(ring(&e.curb), [0, 200, 255], 2.0, "2 curb"),
        MapLayer::new(local(&[corner]), [255, 230, 0], 6.0, "3 corner"),
        MapLayer::new(ring(&e.crossing), [30, 30, 240], 2.0, "4 crossing"),
    ];
    let img = render_map_layers(&map, &layers, Some(inv.transform_point(&w.goal())), 1);
    assert_eq!((img.width() as usize, img.height() as usize), (map.height(), map.width()));
    let colours: std::collections::HashSet<[u8; 3]> = img.pixels().map(|p| p.0).collect();
    assert!(colours.contains(&[220, 20, 30]), "no reference path");
    assert!(colours.contains(&class_colour(C::Sidewalk)), "no sidewalk");
    assert!(colours.contains(&class_colour(C::Crosswalk)), "no crossing");
    if let Some(dir) = std::env::var_os("VLTGS_SIM_PICTURES") {
        let out = std::path::Path::new(&dir).join("paper_route_seed0.png");
        img.save(&out).unwrap();
        println!("wrote {}", out.display());
    }
}
