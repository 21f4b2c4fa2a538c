//! One selection cycle without the VLM, on one thread: everything the loop does between a LiDAR
//! frame and the query it sends (range image from three scans → generator → pool → dedup →
//! order → project → draw → encode), on the shipped weights and the curb fixture frame, and
//! each stage alone.
//!
//! `cargo bench -p vltgs-husky --bench cycle`; figures in `crates/vltgs-husky/README.md`.

use std::hint::black_box;
use std::sync::Arc;

use criterion::{Criterion, criterion_group, criterion_main};
use vltgs_candidates::CandidateBuffer;
use vltgs_core::{Path2, PointCloud};
use vltgs_husky::{Goal, GoalResolver, Perception, Profile};
use vltgs_io::sim::scene::SceneTruth;
use vltgs_io::{Recording, TopicMap};
use vltgs_overlay::{OverlayRenderer, encode_jpeg};

fn benches(c: &mut Criterion) {
    // One worker for every kernel (the generator's gemm asks rayon how many threads it has).
    rayon::ThreadPoolBuilder::new().num_threads(1).build_global().expect("first rayon use");
    let rec =
        Recording::open(concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/scenes/curb.mcap")).expect("fixture");
    let mut replay = vltgs_husky::ReplayRobot::from_recording(&rec, &TopicMap::husky(), "curb").expect("a replay");
    let goal_fix = SceneTruth::read(&rec, "curb").expect("its goal").goal_fix;
    let frame = vltgs_husky::Robot::sense(&mut replay, f64::INFINITY).unwrap().frame.expect("a frame");
    let goal = GoalResolver::new(Goal::Gps(goal_fix)).in_robot_frame(&frame).unwrap();
    let profile = Profile::husky();
    let generator = Arc::new(vltgs_cvae::Generator::embedded().unwrap());
    let scans: Vec<PointCloud> = frame.scans.iter().map(|s| s.as_ref().clone()).collect();
    let image = generator.range_image(&scans).unwrap();
    let paths: Vec<Path2> = generator.generate(&image, &frame.velocities).unwrap();
    let camera = frame.image.as_deref().expect("the fixture has a camera image").clone();

    let mut g = c.benchmark_group("cycle");
    g.sample_size(20);
    g.bench_function("whole_cycle", |b| {
        let mut perception = Perception::new(generator.clone(), &profile, Default::default()).unwrap();
        b.iter(|| {
            perception.reset();
            perception.push(black_box(&frame)).unwrap();
            black_box(perception.prepare(&frame, goal).unwrap())
        })
    });
    g.bench_function("range_image", |b| b.iter(|| black_box(generator.range_image(black_box(&scans)).unwrap())));
    g.bench_function("generator", |b| {
        b.iter(|| black_box(generator.generate(black_box(&image), &frame.velocities).unwrap()))
    });
    g.bench_function("pool_dedup_order", |b| {
        b.iter(|| {
            let mut buffer = CandidateBuffer::new(profile.buffer_config()).unwrap();
            // Two generations, as Algorithm 1 pools them (t = 2).
            buffer.push(frame.stamp_s - 2.0, frame.odom_from_robot, paths.clone()).unwrap();
            buffer.push(frame.stamp_s, frame.odom_from_robot, paths.clone()).unwrap();
            let pool = buffer.candidates(frame.stamp_s, &frame.odom_from_robot).unwrap();
            black_box(pool.shortlist(goal, &profile.shortlist_config()).unwrap())
        })
    });
    let renderer =
        OverlayRenderer::new(profile.camera_model().unwrap()).with_max_width(profile.camera.overlay_max_width).unwrap();
    let renderer = if camera.dimensions() == (profile.camera.width, profile.camera.height) {
        renderer
    } else {
        OverlayRenderer::new(renderer.camera().resized(camera.width(), camera.height()).unwrap())
            .with_max_width(profile.camera.overlay_max_width)
            .unwrap()
    };
    g.bench_function("project_and_draw", |b| {
        b.iter(|| black_box(renderer.render_in_view(black_box(&camera), &paths, None).unwrap()))
    });
    let drawn = renderer.render_in_view(&camera, &paths, None).unwrap().overlay.image;
    g.bench_function("encode_jpeg", |b| {
        b.iter(|| black_box(encode_jpeg(black_box(&drawn), profile.camera.jpeg_quality).unwrap()))
    });
    g.finish();
}

criterion_group!(cycle, benches);
criterion_main!(cycle);
