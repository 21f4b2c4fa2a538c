//! The shipped weights on simulated scenes none of the training scenes came from: walkable IoU
//! on a handful of frames, against the constant answer, and the learned selector on a frame
//! where the straight way leaves the pavement.

use std::sync::Arc;
use std::time::Duration;

use vltgs_core::{CandidateId, Path2, Pose2};
use vltgs_sim::{ScenarioKind, WorldConfig, generate, is_walkable_label};
use vltgs_vlm::{ImageData, OfferedCandidate, SelectionQuery, Selector};
use vltgs_walkable::{LearnedSelector, WalkableModel};

/// Walkable IoU of `model` on the frames seen from each world's start and three poses along its
/// route (benchmark seeds 0-1: below the training seeds), and of the all-walkable-below-the-
/// horizon answer the model must beat.
#[test]
fn shipped_weights_find_the_pavement_on_unseen_scenes() {
    let model = WalkableModel::embedded().unwrap();
    // docs/WALKABLE.md gives the network's size
    assert_eq!(model.parameter_count(), 45_345);
    let config = WorldConfig::default();
    let camera = config.camera.resized(256, 144).unwrap();
    let (mut tp, mut fp, mut fn_) = (0usize, 0usize, 0usize);
    let (mut ctp, mut cfp, mut cfn) = (0usize, 0usize, 0usize);
    for kind in ScenarioKind::BENCHMARK {
        for seed in 0..2 {
            let world = generate(kind, seed, &config).unwrap();
            let route = world.reference_path_world(&world.start_pose().translation()).unwrap();
            let poses: Vec<Pose2> = [0usize, route.len() / 3, 2 * route.len() / 3]
                .iter()
                .map(|&i| {
                    let (a, b) = (route[i], route[(i + 3).min(route.len() - 1)]);
                    Pose2::new(a.x, a.y, (b.y - a.y).atan2(b.x - a.x))
                })
                .collect();
            for pose in poses {
                let image = camera.render(&world, &pose);
                let labels = camera.render_labels(&world, &pose);
                let mask = model.predict(&image).unwrap();
                for (i, &l) in labels.as_raw().iter().enumerate() {
                    let (u, v) = ((i % 256) as f64, (i / 256) as f64);
                    let truth = is_walkable_label(l);
                    let predicted = mask.at(u, v).unwrap() >= 0.5;
                    // the constant answer: everything in the lower half is walkable
                    let constant = v >= 72.0;
                    match (predicted, truth) {
                        (true, true) => tp += 1,
                        (true, false) => fp += 1,
                        (false, true) => fn_ += 1,
                        _ => {}
                    }
                    match (constant, truth) {
                        (true, true) => ctp += 1,
                        (true, false) => cfp += 1,
                        (false, true) => cfn += 1,
                        _ => {}
                    }
                }
            }
        }
    }
    let iou = tp as f64 / (tp + fp + fn_) as f64;
    let constant = ctp as f64 / (ctp + cfp + cfn) as f64;
    println!("walkable IoU {iou:.3} (the lower half as walkable: {constant:.3})");
    assert!(iou >= 0.9, "walkable IoU {iou:.3}");
    // along a route the lower half is mostly pavement, so the constant does well here: the
    // model must make at most half its error
    assert!(1.0 - iou <= 0.5 * (1.0 - constant), "IoU {iou:.3} vs constant {constant:.3}");
}

#[test]
fn the_learned_selector_keeps_off_the_road_where_the_heuristic_goes_onto_it() {
    let config = WorldConfig::default();
    let world = generate(ScenarioKind::Curb, 0, &config).unwrap();
    let pose = world.start_pose();
    let camera = config.camera;
    let image = camera.render(&world, &pose);
    let selector = LearnedSelector::new(Arc::new(WalkableModel::embedded().unwrap()), camera.model);
    // a fan of straight 8 m candidates; the true traversability of each decides which is right
    let fan: Vec<Path2> = (-3..=3)
        .map(|i| {
            let a = f64::from(i) * 12f64.to_radians();
            Path2::from_xy(
                &(1..=16).map(|k| (0.5 * f64::from(k) * a.cos(), 0.5 * f64::from(k) * a.sin())).collect::<Vec<_>>(),
            )
            .unwrap()
        })
        .collect();
    let truth: Vec<f64> = fan
        .iter()
        .map(|p| {
            let on = p.points().iter().filter(|q| world.is_traversable(&pose.transform_point(q))).count();
            on as f64 / p.len() as f64
        })
        .collect();
    let goal = world.goal();
    let to_goal = |p: &Path2| (pose.transform_point(&p.last().unwrap()) - goal).norm();
    let mut order: Vec<usize> = (0..fan.len()).collect();
    order.sort_by(|&a, &b| to_goal(&fan[a]).total_cmp(&to_goal(&fan[b])));
    // numbered in goal order, as the loop numbers them
    let offered: Vec<(CandidateId, &Path2)> =
        order.iter().enumerate().map(|(j, &k)| (CandidateId::new(j), &fan[k])).collect();
    let candidates: Vec<OfferedCandidate> = order
        .iter()
        .enumerate()
        .map(|(j, &k)| OfferedCandidate { id: CandidateId::new(j), goal_distance_m: to_goal(&fan[k]) })
        .collect();
    let query = SelectionQuery::new(ImageData::new(vec![1u8], "image/png").unwrap(), candidates, "pick").unwrap();
    let view = selector.view(&image).unwrap();
    let scores = selector.score_query(&query, &view, &offered);
    let picked = selector.select_within(&query, Duration::from_secs(1)).unwrap().id.index();
    let heuristic_truth = truth[order[0]];
    let learned_truth = truth[order[picked]];
    println!("scores {scores:?}\ntruth in goal order {:?}", order.iter().map(|&k| truth[k]).collect::<Vec<_>>());
    assert!(learned_truth >= heuristic_truth, "learned pick {learned_truth:.2}, heuristic {heuristic_truth:.2}");
    assert!(learned_truth >= 0.8, "learned pick is {learned_truth:.2} traversable");
    // a query it was not given scores for falls back on the latest frame's; one with an id it
    // has no score for is refused
    let other = SelectionQuery::new(
        ImageData::new(vec![2u8], "image/png").unwrap(),
        vec![OfferedCandidate { id: CandidateId::new(40), goal_distance_m: 1.0 }],
        "pick",
    )
    .unwrap();
    assert!(selector.select_within(&other, Duration::from_secs(1)).is_err());
}
