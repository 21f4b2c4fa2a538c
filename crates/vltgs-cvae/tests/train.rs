//! The training loop: deterministic from its seed, resumable, and it learns.
#![cfg(feature = "train")]

use vltgs_core::{ClassTable, GridMap, Path2, Pose2, SemanticClass, Twist2};
use vltgs_cvae::train::{
    Checkpoint, DistanceField, SampleSource, TrainConfig, Trainer, TrainingSample, decode_shard, encode_shard,
    read_dataset_dir,
};
use vltgs_cvae::{MtgConfig, RangeImage};

fn sample(seed: u64, bend: f64) -> TrainingSample {
    let cfg = MtgConfig::tiny();
    let data: Vec<f32> = (0..3 * 16 * cfg.columns).map(|i| 3.0 + ((i as u64 * 31 + seed) % 17) as f32 * 0.25).collect();
    let image = RangeImage::new(3, 16, cfg.columns, data).unwrap();
    let (w, h) = (200, 200);
    let mut cells = vec![SemanticClass::Sidewalk.id(); w * h];
    for iy in 120..140 {
        for ix in 100..130 {
            cells[iy * w + ix] = SemanticClass::Building.id();
        }
    }
    let map = GridMap::from_cells(0.1, Pose2::new(-4.0, -10.0, 0.0), w, h, cells, ClassTable::geometric()).unwrap();
    let path = Path2::from_xy(&(1..=16).map(|i| (i as f64 * 0.6, bend * (i as f64 * 0.1).powi(2))).collect::<Vec<_>>())
        .unwrap();
    let source = SampleSource { scenario: "test".into(), seed, world_from_robot: Pose2::new(1.0, 2.0, 0.3) };
    TrainingSample { image, velocities: vec![Twist2::new(0.7, 0.05); 10], map, paths: vec![path], source }
}

#[test]
fn shards_round_trip_and_reject_damage() {
    let samples = vec![sample(1, 0.5), sample(2, -0.5)];
    let bytes = encode_shard(&samples).unwrap();
    let back = decode_shard(&bytes).unwrap();
    assert_eq!(back.len(), 2);
    assert_eq!(back[1].source, samples[1].source);
    assert_eq!(back[0].map.cells(), samples[0].map.cells());
    assert_eq!(back[0].paths[0].len(), 16);
    let max_err =
        back[0].image.data().iter().zip(samples[0].image.data()).map(|(a, b)| (a - b).abs()).fold(0.0, f32::max);
    assert!(max_err <= 0.005, "ranges are kept to 1 cm: {max_err}");
    assert!(decode_shard(&bytes[..bytes.len() - 7]).is_err());
    assert!(decode_shard(b"not a shard").is_err());
}

#[test]
fn a_dataset_directory_reads_back_in_shard_order_and_bad_ones_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let empty = read_dataset_dir(dir.path()).unwrap_err().to_string();
    assert!(empty.contains("no dataset shards") && empty.contains(&dir.path().display().to_string()), "{empty}");
    std::fs::write(dir.path().join("shard-00001.bin"), encode_shard(&[sample(2, -0.5)]).unwrap()).unwrap();
    std::fs::write(dir.path().join("shard-00000.bin"), encode_shard(&[sample(1, 0.5)]).unwrap()).unwrap();
    std::fs::write(dir.path().join("meta.json"), "{}").unwrap();
    let seeds: Vec<u64> = read_dataset_dir(dir.path()).unwrap().iter().map(|s| s.source.seed).collect();
    assert_eq!(seeds, vec![1, 2]);
    std::fs::write(dir.path().join("shard-00002.bin"), b"not a shard").unwrap();
    let bad = read_dataset_dir(dir.path()).unwrap_err().to_string();
    assert!(bad.contains("shard-00002.bin") && bad.contains("bad magic"), "{bad}");
}

fn run(trainer: &mut Trainer, samples: &[TrainingSample], fields: &[DistanceField], steps: usize) -> Vec<f64> {
    (0..steps)
        .map(|_| {
            let s: Vec<&TrainingSample> = samples.iter().collect();
            let f: Vec<&DistanceField> = fields.iter().collect();
            trainer.step(&s, &f).unwrap().total
        })
        .collect()
}

#[test]
fn training_is_deterministic_resumable_and_learns() {
    let samples = vec![sample(1, 0.5), sample(2, -0.5)];
    let fields: Vec<DistanceField> = samples.iter().map(|s| DistanceField::from_map(&s.map)).collect();
    let mut config = TrainConfig::new(MtgConfig::tiny());
    config.learning_rate = 1e-3;
    config.seed = 42;

    let mut a = Trainer::new(config.clone()).unwrap();
    let mut b = Trainer::new(config.clone()).unwrap();
    let la = run(&mut a, &samples, &fields, 3);
    let lb = run(&mut b, &samples, &fields, 3);
    assert_eq!(la, lb, "same seed, same losses");

    // Resume from a checkpoint: the next steps are the same as without the interruption.
    let ck = a.checkpoint().unwrap();
    let ck = Checkpoint { model: ck.model.clone(), optimizer: ck.optimizer.clone(), state: ck.state.clone() };
    let mut resumed = Trainer::resume(&ck).unwrap();
    assert_eq!(resumed.state().step, 3);
    let next_a = run(&mut a, &samples, &fields, 2);
    let next_r = run(&mut resumed, &samples, &fields, 2);
    for (x, y) in next_a.iter().zip(&next_r) {
        assert!((x - y).abs() <= 1e-6 * x.abs().max(1.0), "{x} vs {y}");
    }

    // It learns: after some steps the loss is well below the start.
    let later = run(&mut a, &samples, &fields, 25);
    assert!(later[later.len() - 1] < 0.8 * la[0], "{la:?} -> {later:?}");
    let other = Trainer::new(TrainConfig { seed: 7, ..config }).unwrap();
    let mut other = other;
    assert_ne!(run(&mut other, &samples, &fields, 1)[0], la[0], "another seed, another start");
}

#[test]
fn a_negative_loss_weight_is_an_error_naming_it() {
    let mut config = TrainConfig::new(MtgConfig::tiny());
    config.weights.repair = -1.0;
    let Err(e) = Trainer::new(config.clone()) else { panic!("a negative weight is refused") };
    let e = e.to_string();
    assert!(e.contains("repair") && e.contains("-1"), "{e}");
    config.weights.repair = 0.0;
    config.weights.contact = f64::NAN;
    let Err(e) = Trainer::new(config) else { panic!("a NaN weight is refused") };
    let e = e.to_string();
    assert!(e.contains("contact"), "{e}");
}
