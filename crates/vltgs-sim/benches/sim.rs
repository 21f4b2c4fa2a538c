//! Sensor and frame timings. Targets on one core: a VLP-16 scan ≤ 20 ms, a 640x360 render
//! ≤ 100 ms. `cargo bench -p vltgs-sim -- --quick`

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use vltgs_core::Twist2;
use vltgs_sim::{FrameOptions, ScenarioKind, WorldConfig, generate};

fn one_core() -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("a one-thread pool")
}

fn sensors(c: &mut Criterion) {
    let pool = one_core();
    let campus = generate(ScenarioKind::Campus, 1, &WorldConfig::default()).expect("campus world");
    let crosswalk = generate(ScenarioKind::Crosswalk, 1, &WorldConfig::default()).expect("crosswalk world");
    let mut g = c.benchmark_group("sim");
    g.sample_size(10);
    for (name, w) in [("campus", &campus), ("crosswalk", &crosswalk)] {
        let pose = w.start_pose();
        g.bench_function(format!("vlp16_scan_1core_{name}"), |b| {
            pool.install(|| b.iter(|| black_box(w.scan(&pose, &Twist2::new(0.8, 0.1), 0.0))))
        });
        g.bench_function(format!("render_640x360_1core_{name}"), |b| {
            pool.install(|| b.iter(|| black_box(w.render(&pose))))
        });
        let mut no_shadow = w.config().camera;
        no_shadow.shadows = false;
        g.bench_function(format!("render_640x360_noshadow_1core_{name}"), |b| {
            pool.install(|| b.iter(|| black_box(no_shadow.render(w, &pose))))
        });
    }
    let v = campus.approach_velocities();
    let opts = FrameOptions::default();
    g.bench_function("frame_1core_campus", |b| {
        pool.install(|| b.iter(|| black_box(campus.frame(campus.start_pose(), &v, 0.0, &opts).expect("frame"))))
    });
    g.bench_function("frame_all_cores_campus", |b| {
        b.iter(|| black_box(campus.frame(campus.start_pose(), &v, 0.0, &opts).expect("frame")))
    });
    g.bench_function("world_generation_campus", |b| {
        b.iter(|| black_box(generate(ScenarioKind::Campus, 1, &WorldConfig::default()).expect("campus")))
    });
    g.finish();
}

criterion_group!(benches, sensors);
criterion_main!(benches);
