//! The VLM's input end to end: a 1280x720 frame, 10 candidates, resized to 1024 px wide,
//! projected, drawn and JPEG-encoded; and its parts, with image's own JPEG encoder beside ours.
#![allow(missing_docs)]

#[path = "../tests/common/mod.rs"]
mod common;

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use vltgs_overlay::{
    CameraModel, Chroma, GroundProjection, OverlayCamera, OverlayRenderer, OverlayStyle, draw_overlay, encode_jpeg,
    encode_jpeg_with, encode_png, resize_to_width, synthetic_frame,
};

fn bench(c: &mut Criterion) {
    let camera = CameraModel::d435i_on_husky();
    let frame = synthetic_frame(&camera, 0.0);
    let candidates = common::fan(10, 10.0, 0.15);
    let renderer = OverlayRenderer::new(camera);
    let small_cam = camera.resized(1024, 576).unwrap();
    let small = resize_to_width(&frame, 1024).unwrap();
    let drawn = renderer.render(&frame, &candidates, Some(3)).unwrap().image;

    let mut g = c.benchmark_group("overlay");
    g.bench_function("pipeline_1280x720_to_1024_10cand_jpeg85", |b| {
        b.iter(|| {
            let o = renderer.render(black_box(&frame), black_box(&candidates), Some(3)).unwrap();
            encode_jpeg(&o.image, 85).unwrap().bytes.len()
        })
    });
    g.bench_function("resize_1280x720_to_1024", |b| b.iter(|| resize_to_width(black_box(&frame), 1024).unwrap()));
    g.bench_function("project_10cand", |b| {
        let opts = GroundProjection::default();
        b.iter(|| {
            candidates
                .iter()
                .map(|p| small_cam.project_ground_path(black_box(p), &opts).unwrap().runs.len())
                .sum::<usize>()
        })
    });
    g.bench_function("project_and_draw_10cand_1024", |b| {
        let style = OverlayStyle::default();
        let opts = GroundProjection::default();
        b.iter_batched_ref(
            || small.clone(),
            |img| draw_overlay(img, &small_cam, &candidates, Some(3), &style, &opts).unwrap().len(),
            criterion::BatchSize::LargeInput,
        )
    });
    g.bench_function("jpeg85_420_1024x576_jpeg_encoder", |b| b.iter(|| encode_jpeg(black_box(&drawn), 85).unwrap()));
    g.bench_function("jpeg85_444_1024x576_jpeg_encoder", |b| {
        b.iter(|| encode_jpeg_with(black_box(&drawn), 85, Chroma::Full).unwrap())
    });
    g.bench_function("jpeg85_1024x576_image_crate", |b| {
        b.iter(|| {
            let mut out = Vec::new();
            image::codecs::jpeg::JpegEncoder::new_with_quality(&mut out, 85).encode_image(black_box(&drawn)).unwrap();
            out
        })
    });
    g.bench_function("png_fast_1024x576", |b| b.iter(|| encode_png(black_box(&drawn)).unwrap()));
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
