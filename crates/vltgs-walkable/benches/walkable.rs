//! One-thread inference time of the shipped walkable-ground model on burn's flex backend: a
//! 640x360 simulator frame (the area resize included) and an image already at the network's
//! 128x72 input.

use criterion::{Criterion, criterion_group, criterion_main};
use vltgs_walkable::WalkableModel;

fn bench(c: &mut Criterion) {
    // One worker for every flex kernel (gemm asks rayon how many threads it has).
    rayon::ThreadPoolBuilder::new().num_threads(1).build_global().expect("first rayon use");
    let model = WalkableModel::embedded().expect("the shipped weights load");
    let frame = image::RgbImage::from_fn(640, 360, |x, y| image::Rgb([(x % 251) as u8, (y % 241) as u8, 120]));
    let small = image::RgbImage::from_fn(128, 72, |x, y| image::Rgb([(x * 2) as u8, (y * 3) as u8, 120]));
    let mut group = c.benchmark_group("walkable_1_thread");
    group.bench_function("predict_640x360", |b| b.iter(|| model.predict(&frame).expect("predicts")));
    group.bench_function("predict_128x72", |b| b.iter(|| model.predict(&small).expect("predicts")));
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
