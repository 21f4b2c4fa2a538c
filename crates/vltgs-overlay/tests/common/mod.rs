//! Helpers shared by the tests, the example and the bench (included with `#[path]`).
#![allow(dead_code)]

use std::path::PathBuf;

use vltgs_core::Path2;

/// `n` constant-curvature arcs of `length` metres from the robot's origin, curvatures spread
/// evenly over `[-max_curvature, max_curvature]` (1/m), left-turning first; waypoints every 0.5 m.
pub fn fan(n: usize, length: f64, max_curvature: f64) -> Vec<Path2> {
    (0..n)
        .map(|k| {
            let kappa = if n > 1 { max_curvature * (1.0 - 2.0 * k as f64 / (n - 1) as f64) } else { 0.0 };
            let steps = (length / 0.5).ceil() as usize;
            let pts: Vec<(f64, f64)> = (1..=steps)
                .map(|j| {
                    let s = length * j as f64 / steps as f64;
                    if kappa.abs() < 1e-9 {
                        (s, 0.0)
                    } else {
                        ((s * kappa).sin() / kappa, (1.0 - (s * kappa).cos()) / kappa)
                    }
                })
                .collect();
            Path2::from_xy(&pts).expect("finite arc")
        })
        .collect()
}

/// `shared/realdata/kitti_object_vis`, when present.
pub fn kitti_dir() -> Option<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/realdata/kitti_object_vis");
    dir.join("calib/000000.txt").is_file().then_some(dir)
}
