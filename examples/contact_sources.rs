//! Where a generator's obstacle contacts come from, on held-out frames: the contact figure of
//! `vltgs train --eval` (path points every 0.25 m within the Husky's half width of a geometric
//! obstacle) split by whether a path is *matched* (the nearest, within 1 m average Hausdorff
//! distance, of some label path) or not, and by distance along the path; and the share of
//! contacts with a LiDAR obstacle return (the live loop's height band) within 0.6 m, i.e.
//! those a LiDAR-based step could see.
//!
//! `cargo run --release --example contact_sources -- DATA_DIR [WEIGHTS.bpk]` (without weights:
//! the embedded ones). `DATA_DIR` is a `vltgs dataset` output of the current recipe.

use anyhow::{Context, Result};
use vltgs::core::Path2;
use vltgs::cvae::Generator;
use vltgs::cvae::train::{
    DistanceField, EvalOptions, arc_points, average_hausdorff, frame_obstacles, generate_all, read_dataset_dir,
};

#[derive(Default)]
struct Count {
    hits: usize,
    probes: usize,
}

impl Count {
    fn percent(&self) -> f64 {
        100.0 * self.hits as f64 / self.probes.max(1) as f64
    }
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let data = args.get(1).context("usage: contact_sources DATA_DIR [WEIGHTS.bpk]")?;
    let generator = match args.get(2) {
        Some(w) => Generator::load(w).with_context(|| format!("loading {w}"))?,
        None => Generator::embedded()?,
    };
    let samples = read_dataset_dir(data)?;
    // The validation's rules (`vltgs train --eval`).
    let opts = EvalOptions::default();
    let obstacles = frame_obstacles(&samples)?;
    let generated = generate_all(&generator, &samples)?;
    let (mut matched, mut unmatched) = (Count::default(), Count::default());
    let mut by_metre: Vec<Count> = (0..12).map(|_| Count::default()).collect();
    let mut seen = Count::default();
    let xy = |p: &Path2| p.points().iter().map(|q| [q.x, q.y]).collect::<Vec<_>>();
    for ((paths, sample), lidar) in generated.iter().zip(&samples).zip(&obstacles) {
        let field = DistanceField::from_map(&sample.map);
        let mut is_matched = vec![false; paths.len()];
        for truth in &sample.paths {
            let t = xy(truth);
            let best = paths
                .iter()
                .enumerate()
                .map(|(i, p)| (i, average_hausdorff(&t, &xy(p)).0))
                .min_by(|a, b| a.1.total_cmp(&b.1));
            if let Some((i, _)) = best.filter(|(_, d)| *d <= opts.coverage_threshold_m) {
                is_matched[i] = true;
            }
        }
        for (path, m) in paths.iter().zip(&is_matched) {
            let count = if *m { &mut matched } else { &mut unmatched };
            for (k, q) in arc_points(path, opts.contact_step_m).into_iter().enumerate() {
                let s = (k + 1) as f64 * opts.contact_step_m;
                let hit = field.sample(q.x, q.y).0 < opts.half_width_m;
                count.probes += 1;
                let bucket = &mut by_metre[(s as usize).min(11)];
                bucket.probes += 1;
                if hit {
                    count.hits += 1;
                    bucket.hits += 1;
                    seen.probes += 1;
                    seen.hits += usize::from(lidar.iter().any(|o| (o - q).norm() < 0.6));
                }
            }
        }
    }
    let all = Count { hits: matched.hits + unmatched.hits, probes: matched.probes + unmatched.probes };
    println!("{} frames; obstacle contact {:.1} % of {} path points", samples.len(), all.percent(), all.probes);
    println!("  matched paths:   {:.1} % of {} points", matched.percent(), matched.probes);
    println!("  unmatched paths: {:.1} % of {} points", unmatched.percent(), unmatched.probes);
    println!("  contacts with a LiDAR obstacle return within 0.6 m: {:.1} %", seen.percent());
    for (m, c) in by_metre.iter().enumerate().filter(|(_, c)| c.probes > 0) {
        println!("  {m:2}-{:2} m along the path: {:5.1} % of {}", m + 1, c.percent(), c.probes);
    }
    Ok(())
}
