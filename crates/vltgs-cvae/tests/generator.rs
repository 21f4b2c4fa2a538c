//! The inference API: shapes, determinism, step bounds, weight files and typed errors.

mod common;

use vltgs_core::{Path2, PointCloud, Twist2};
use vltgs_cvae::{CvaeError, Generator, MtgConfig, RangeImage};

fn tiny() -> Generator {
    Generator::random(MtgConfig::tiny(), 11).unwrap()
}

fn scans() -> Vec<PointCloud> {
    vec![common::synthetic_scan(6.0), common::synthetic_scan(5.9), common::synthetic_scan(5.8)]
}

/// Largest |Δx| or |Δy| between consecutive waypoints, the robot's origin first.
fn largest_step(path: &Path2) -> f64 {
    path.with_start(vltgs_core::Point2::origin())
        .segments()
        .map(|(a, b)| (b.x - a.x).abs().max((b.y - a.y).abs()))
        .fold(0.0, f64::max)
}

#[test]
fn shapes_and_step_bound() {
    let g = tiny();
    let paths = g.generate(&scans(), &common::velocities()).unwrap();
    assert_eq!(paths.len(), 5);
    for p in &paths {
        assert_eq!(p.len(), 16);
        let step = largest_step(p);
        assert!(step <= 1.0 + 1e-6, "step of {step} m");
        assert!(step > 0.0);
    }
    // The five heads give five different paths.
    assert_ne!(paths[0], paths[1]);
}

#[test]
fn inference_is_deterministic() {
    let g = tiny();
    let (s, v) = (scans(), common::velocities());
    let first = g.generate(&s, &v).unwrap();
    for _ in 0..3 {
        assert_eq!(g.generate(&s, &v).unwrap(), first);
    }
    // The same seed builds the same network.
    assert_eq!(Generator::random(MtgConfig::tiny(), 11).unwrap().generate(&s, &v).unwrap(), first);
    assert_ne!(Generator::random(MtgConfig::tiny(), 12).unwrap().generate(&s, &v).unwrap(), first);
}

#[test]
fn batch_matches_single_frames() {
    let g = tiny();
    let images: Vec<RangeImage> = [6.0, 4.0, 9.0]
        .iter()
        .map(|d| {
            g.range_image(&[common::synthetic_scan(*d), common::synthetic_scan(*d), common::synthetic_scan(*d)])
                .unwrap()
        })
        .collect();
    let v = common::velocities();
    let slow: Vec<Twist2> = v.iter().map(|t| Twist2::new(t.v * 0.5, -t.omega)).collect();
    let vels: [&[Twist2]; 3] = [&v, &slow, &v];
    let batch = g.generate_batch(&images, &vels).unwrap();
    assert_eq!(batch.len(), 3);
    for (i, frame) in batch.iter().enumerate() {
        let single = g.generate(&images[i], vels[i]).unwrap();
        for (a, b) in frame.iter().zip(&single) {
            for (p, q) in a.points().iter().zip(b.points()) {
                assert!((p - q).norm() < 1e-5, "frame {i}");
            }
        }
    }
}

#[test]
fn save_then_load_gives_identical_outputs() {
    let g = Generator::random(MtgConfig::tiny().with_cumulative(false), 3).unwrap();
    let (s, v) = (scans(), common::velocities());
    let before = g.generate(&s, &v).unwrap();
    let bytes = g.to_bytes().unwrap();
    let loaded = Generator::from_bytes(bytes.clone()).unwrap();
    assert_eq!(loaded.config(), g.config());
    assert_eq!(loaded.generate(&s, &v).unwrap(), before);
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("mtg.bpk");
    g.save(&file).unwrap();
    assert_eq!(Generator::load(&file).unwrap().generate(&s, &v).unwrap(), before);
    // Without cumulative output each waypoint itself is a tanh output.
    assert!(before.iter().flat_map(|p| p.points()).all(|p| p.x.abs() <= 1.0 && p.y.abs() <= 1.0));
}

#[test]
fn weight_files_for_another_network_are_refused() {
    let g = tiny();
    let bytes = g.to_bytes().unwrap();
    let other = MtgConfig::tiny().with_latent(16);
    assert!(matches!(Generator::from_bytes_for(bytes.clone(), &other), Err(CvaeError::ConfigMismatch(_))));
    assert!(Generator::from_bytes_for(bytes.clone(), &MtgConfig::tiny()).is_ok());
    assert!(matches!(Generator::from_bytes(vec![0u8; 64]), Err(CvaeError::WeightFormat(_))));
    assert!(matches!(Generator::from_bytes(Vec::new()), Err(CvaeError::WeightFormat(_))));
    assert!(matches!(Generator::load("/nonexistent/mtg.bpk"), Err(CvaeError::Io { .. })));
    // A truncated file is not silently accepted.
    assert!(Generator::from_bytes(bytes[..bytes.len() / 2].to_vec()).is_err());
}

#[test]
fn bad_inputs_are_typed_errors() {
    let g = tiny();
    let (s, v) = (scans(), common::velocities());
    assert!(matches!(g.generate(&s[..2], &v), Err(CvaeError::ScanCount { expected: 3, got: 2 })));
    let with_empty = vec![s[0].clone(), PointCloud::default(), s[2].clone()];
    assert!(matches!(g.generate(&with_empty, &v), Err(CvaeError::Core(vltgs_core::CoreError::EmptyScan { index: 1 }))));
    let mut nan = v.clone();
    nan[4] = Twist2::new(f64::NAN, 0.0);
    assert!(matches!(g.generate(&s, &nan), Err(CvaeError::NonFiniteVelocity { index: 4, .. })));
    let mut inf = v.clone();
    inf[9].omega = f64::INFINITY;
    assert!(matches!(g.generate(&s, &inf), Err(CvaeError::NonFiniteVelocity { index: 9, .. })));
    assert!(matches!(g.generate(&s, &v[..9]), Err(CvaeError::VelocityCount { expected: 10, got: 9 })));
    let wide = RangeImage::new(3, 16, 65, vec![1.0; 3 * 16 * 65]).unwrap();
    assert!(matches!(g.generate(&wide, &v), Err(CvaeError::RangeImageShape { what: "columns", .. })));
    let one = RangeImage::new(1, 16, 64, vec![1.0; 16 * 64]).unwrap();
    assert!(matches!(g.generate(&one, &v), Err(CvaeError::ScanCount { expected: 3, got: 1 })));
    assert!(g.generate(&one.repeated(3), &v).is_ok());
    let image = g.range_image(&s).unwrap();
    let vels: [&[Twist2]; 1] = [&v];
    assert!(matches!(g.generate_batch(&[image.clone(), image], &vels), Err(CvaeError::BatchMismatch { .. })));
    assert!(matches!(g.generate_batch(&[], &[]), Err(CvaeError::BatchMismatch { .. })));
    assert!(matches!(Generator::random(MtgConfig::tiny().with_attention_heads(5), 0), Err(CvaeError::Config(_))));
}

#[test]
fn parameter_counts_agree_with_the_config_arithmetic() {
    for cfg in [MtgConfig::tiny(), MtgConfig::small()] {
        let g = Generator::random(cfg.clone(), 0).unwrap();
        assert_eq!(g.parameter_count(), cfg.parameter_count());
    }
}

#[test]
fn paper_network_builds_runs_and_has_29_8_m_parameters() {
    let cfg = MtgConfig::paper();
    assert_eq!(cfg.parameter_count(), 29_790_642);
    let g = Generator::random(cfg.clone(), 1).unwrap();
    assert_eq!(g.parameter_count(), cfg.parameter_count());
    let paths = g.generate(&scans(), &common::velocities()).unwrap();
    assert_eq!(paths.len(), 5);
    assert!(paths.iter().all(|p| p.len() == 16 && largest_step(p) <= 1.0 + 1e-6));
}

#[test]
fn seeded_builds_do_not_depend_on_other_threads() {
    let (s, v) = (scans(), common::velocities());
    let reference = Generator::random(MtgConfig::tiny(), 42).unwrap().generate(&s, &v).unwrap();
    let handles: Vec<_> = (0..4)
        .map(|i| {
            std::thread::spawn(move || {
                let g = Generator::random(MtgConfig::tiny(), 42 + (i % 2)).unwrap();
                (i % 2, g.generate(&scans(), &common::velocities()).unwrap())
            })
        })
        .collect();
    for h in handles {
        let (odd, paths) = h.join().unwrap();
        assert_eq!(odd == 0, paths == reference);
    }
}

#[test]
fn generator_moves_between_threads() {
    fn send_sync<T: Send + Sync>() {}
    send_sync::<Generator>();
}

#[test]
fn half_precision_files_are_half_the_size_and_load_as_f32() {
    let g = tiny();
    let full = g.to_bytes().unwrap();
    let half = g.to_bytes_half().unwrap();
    assert!(half.len() * 10 < full.len() * 6, "{} vs {} bytes", half.len(), full.len());
    let back = Generator::from_bytes(half).unwrap();
    assert_eq!(back.config(), g.config());
    let (s, v) = (scans(), common::velocities());
    let (a, b) = (g.generate(&s, &v).unwrap(), back.generate(&s, &v).unwrap());
    for (p, q) in a.iter().zip(&b) {
        for (x, y) in p.points().iter().zip(q.points()) {
            assert!((x - y).norm() < 0.02, "{x} vs {y}");
        }
    }
}

#[test]
fn embedded_weights_load_as_the_small_network() {
    let g = Generator::embedded().unwrap();
    assert_eq!(g.config(), &MtgConfig::small());
    let paths = g.generate(&vec![common::synthetic_scan(6.0); 3], &common::velocities()).unwrap();
    assert_eq!(paths.len(), 5);
    assert!(paths.iter().all(|p| p.len() == 16 && largest_step(p) <= 1.0 + 1e-6));
}
