//! The LiDAR clearance step on one generation (K = 5 straight 10 m paths over ±40°, 16
//! waypoints each) beside a 1 m block 5 m ahead, whose distance comes from a 0.1 m grid as the
//! DWA's field gives it: cut at the contact (`max_detour = 0`) against replanned round it (the
//! default), and the same paths in free space (nothing to do).
//!
//! `cargo bench -p vltgs-candidates --bench clearance`

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use vltgs_candidates::{ClearanceConfig, keep_clear};
use vltgs_core::{Path2, Point2};

fn generation() -> Vec<Path2> {
    (0..5)
        .map(|k| {
            let a = (-40.0 + 20.0 * k as f64).to_radians();
            Path2::new((1..=16).map(|i| Point2::new(0.625 * i as f64 * a.cos(), 0.625 * i as f64 * a.sin())).collect())
                .unwrap()
        })
        .collect()
}

/// Distance to a 1 m x 1 m block at x 5-6 m, y ±0.5 m, looked up on a 0.1 m grid with bilinear
/// interpolation (as `vltgs_dwa::ObstacleField::interpolated_distance_at` does).
fn block_distance() -> impl Fn(Point2) -> f64 {
    let (w, h, x0, y0, cell) = (200usize, 200usize, -2.0, -10.0, 0.1);
    let exact = |p: Point2| {
        let dx = (5.0 - p.x).max(p.x - 6.0).max(0.0);
        let dy = (p.y.abs() - 0.5).max(0.0);
        dx.hypot(dy)
    };
    let grid: Vec<f64> =
        (0..w * h).map(|i| exact(Point2::new(x0 + (i % w) as f64 * cell, y0 + (i / w) as f64 * cell))).collect();
    move |p: Point2| {
        let (fx, fy) = ((p.x - x0) / cell, (p.y - y0) / cell);
        if fx < 0.0 || fy < 0.0 || fx >= (w - 1) as f64 || fy >= (h - 1) as f64 {
            return f64::INFINITY;
        }
        let (ix, iy) = (fx as usize, fy as usize);
        let (tx, ty) = (fx - ix as f64, fy - iy as f64);
        let at = |x: usize, y: usize| grid[y * w + x];
        let top = at(ix, iy) * (1.0 - tx) + at(ix + 1, iy) * tx;
        let bottom = at(ix, iy + 1) * (1.0 - tx) + at(ix + 1, iy + 1) * tx;
        top * (1.0 - ty) + bottom * ty
    }
}

fn bench(c: &mut Criterion) {
    let paths = generation();
    let d = block_distance();
    let replan = ClearanceConfig::default();
    let cut = ClearanceConfig { max_detour: 0.0, ..replan };
    let mut g = c.benchmark_group("keep_clear");
    g.bench_function("block ahead, cut", |b| b.iter(|| keep_clear(black_box(&paths), &d, &cut).unwrap()));
    g.bench_function("block ahead, replanned", |b| b.iter(|| keep_clear(black_box(&paths), &d, &replan).unwrap()));
    g.bench_function("free space", |b| b.iter(|| keep_clear(black_box(&paths), |_| f64::INFINITY, &replan).unwrap()));
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
