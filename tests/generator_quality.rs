//! The shipped generator must look at the scene: on held-out scenes (validation seeds that no
//! training or model-selection run used) it must beat both constant answers, the best straight
//! fan and the mean of its own paths, on coverage and obstacle contact, and its paths must move
//! when the scans change.

use vltgs::cvae::Generator;
use vltgs::cvae::train::dataset::{DatasetSpec, Split, scene_samples};
use vltgs::cvae::train::{EvalOptions, best_straight_fan, evaluate_constant, evaluate_generator, mean_paths};

#[test]
fn shipped_weights_beat_the_constant_baselines_on_held_out_scenes() {
    let spec = DatasetSpec::default();
    // 1000 seeds past the start of the validation split: outside the 400-frame validation set
    let first = Split::Validation.first_seed() + 1000;
    let mut samples = Vec::new();
    for seed in first..first + 4 {
        samples.extend(scene_samples(seed, &spec).expect("held-out scene"));
    }
    assert!(samples.len() >= 30, "{} frames", samples.len());
    let g = Generator::embedded().expect("embedded weights");
    let opts = EvalOptions::default();
    let (k, n) = (g.config().paths, g.config().waypoints);
    let (trained, paths) = evaluate_generator(&g, &samples, &opts).unwrap();
    let (fan, ..) = best_straight_fan(&samples, k, n, &opts).unwrap();
    let fan = evaluate_constant(&fan, &samples, &opts).unwrap();
    let mean = evaluate_constant(&mean_paths(&paths), &samples, &opts).unwrap();
    println!("trained {trained:?}\nbest fan {fan:?}\nmean paths {mean:?}");
    // Margins: measured 68 % coverage against 41 % (fan) and 56 % (mean), contact 0.21 against
    // 0.31 and 0.30; the first shipped weights (an unconditional fan) fail every one of them.
    for (name, c, margin) in [("best straight fan", &fan, 0.15), ("mean of the trained paths", &mean, 0.05)] {
        assert!(
            trained.coverage >= c.coverage + margin,
            "coverage {:.3} does not beat the {name}'s {:.3}",
            trained.coverage,
            c.coverage
        );
        assert!(
            trained.obstacle_contact <= 0.8 * c.obstacle_contact,
            "obstacle contact {:.3} does not beat the {name}'s {:.3}",
            trained.obstacle_contact,
            c.obstacle_contact
        );
    }
    assert!(trained.scan_sensitivity_m >= 0.5, "scan sensitivity {:.2} m", trained.scan_sensitivity_m);
    assert!(trained.spread_m >= 0.4, "spread {:.2} m", trained.spread_m);
}

#[test]
fn lidar_obstacles_are_regenerated_from_each_frames_scene_and_the_clearance_step_keeps_off_them() {
    use vltgs::core::Path2;
    use vltgs::cvae::RangeImage;
    use vltgs::cvae::train::{cleared, frame_obstacles, point_contact, straight_fan};

    let spec = DatasetSpec::default();
    let seed = Split::Validation.first_seed() + 1004;
    let mut samples = scene_samples(seed, &spec).expect("held-out scene");
    samples.truncate(4);
    let obstacles = frame_obstacles(&samples).expect("the scene reproduces its frames");
    assert_eq!(obstacles.len(), samples.len());
    assert!(obstacles.iter().any(|o| !o.is_empty()), "a cluttered scene shows obstacles");
    // The straight fan through them, before and after the clearance step: contact with the
    // LiDAR's own obstacle points falls (to about nothing: a contact is where a path is cut).
    let fan: Vec<Vec<Path2>> = vec![straight_fan(5, 16, 10.0, 60f64.to_radians()); samples.len()];
    let after = cleared(&fan, &obstacles, &vltgs::candidates::ClearanceConfig::default()).unwrap();
    let contact = |sets: &[Vec<Path2>]| -> f64 {
        sets.iter().zip(&obstacles).map(|(p, o)| point_contact(p, o, 0.34, 0.25)).sum::<f64>() / sets.len() as f64
    };
    let (before, now) = (contact(&fan), contact(&after));
    println!("LiDAR contact of the fan: {before:.3} before, {now:.3} after the clearance step");
    assert!(now < 0.02 && now < before, "{before} -> {now}");

    // A frame whose stored range image does not match its scene is named, not silently used.
    let s = &samples[2];
    let blank = RangeImage::new(s.image.channels(), s.image.rows(), s.image.columns(), vec![0.0; s.image.data().len()]);
    samples[2].image = blank.unwrap();
    let e = frame_obstacles(&samples).unwrap_err().to_string();
    assert!(e.contains("frame 2") && e.contains(&seed.to_string()), "{e}");
}
