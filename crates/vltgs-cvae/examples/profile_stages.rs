//! Per-stage timings of one `generate` (one thread), to see where the time goes:
//! `cargo run --release -p vltgs-cvae --features bench --example profile_stages`. The stages
//! are timed inside the pass `generate` runs (`Generator::profile_stages`, feature `bench`).

use vltgs_core::Twist2;
use vltgs_cvae::{Generator, MtgConfig, RangeImage};

fn main() -> Result<(), vltgs_cvae::CvaeError> {
    rayon::ThreadPoolBuilder::new().num_threads(1).build_global().expect("first rayon use");
    for cfg in [MtgConfig::small(), MtgConfig::paper()] {
        let g = Generator::random(cfg.clone(), 0)?;
        let n = cfg.scans * cfg.rows * cfg.columns;
        let image = RangeImage::new(cfg.scans, cfg.rows, cfg.columns, (0..n).map(|i| 1.0 + (i % 29) as f32).collect())?;
        let vel = vec![Twist2::new(0.5, 0.1); cfg.velocity_samples];
        for _ in 0..5 {
            g.generate(&image, &vel)?;
        }
        let mut totals: Vec<(&'static str, f64)> = Vec::new();
        let runs = 30;
        for _ in 0..runs {
            for (i, (name, ms)) in g.profile_stages(&image, &vel)?.into_iter().enumerate() {
                if totals.len() <= i {
                    totals.push((name, 0.0));
                }
                totals[i].1 += ms / runs as f64;
            }
        }
        // Whole frames: min and median of 100, the same statistics scripts/torch_reference.py
        // prints (the minimum is the least disturbed by other processes on a shared machine).
        let mut frame: Vec<f64> = Vec::new();
        let mut decoder: Vec<f64> = Vec::new();
        for _ in 0..100 {
            let t = std::time::Instant::now();
            g.generate(&image, &vel)?;
            frame.push(t.elapsed().as_secs_f64() * 1e3);
            let t = std::time::Instant::now();
            std::hint::black_box(g.bench_decoder(cfg.paths));
            decoder.push(t.elapsed().as_secs_f64() * 1e3);
        }
        for v in [&mut frame, &mut decoder] {
            v.sort_by(f64::total_cmp);
        }
        println!(
            "{} parameters: generate median {:.3} ms, min {:.3} ms; decoder median {:.3} ms, min {:.3} ms",
            cfg.parameter_count(),
            frame[50],
            frame[0],
            decoder[50],
            decoder[0]
        );
        for (name, ms) in totals {
            println!("  {name:<26} {ms:8.3} ms");
        }
    }
    Ok(())
}
