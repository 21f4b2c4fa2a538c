//! Single-core sensor timings that survive a busy machine: besides wall time, reports the
//! thread's on-CPU time from `/proc/thread-self/schedstat` (Linux), which excludes time spent
//! waiting for a core. `cargo run -p vltgs-sim --release --example sim_timing`

use std::time::Instant;
use vltgs_core::Twist2;
use vltgs_sim::{ScenarioKind, WorldConfig, generate};

fn on_cpu_ns() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    s.split_whitespace().next()?.parse().ok()
}

fn time<T>(reps: usize, mut f: impl FnMut() -> T) -> (f64, Option<f64>) {
    let (t0, c0) = (Instant::now(), on_cpu_ns());
    for _ in 0..reps {
        std::hint::black_box(f());
    }
    let wall = t0.elapsed().as_secs_f64() * 1e3 / reps as f64;
    let cpu = c0.zip(on_cpu_ns()).map(|(a, b)| (b - a) as f64 / 1e6 / reps as f64);
    (wall, cpu)
}

fn main() -> anyhow::Result<()> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    for kind in [ScenarioKind::Campus, ScenarioKind::Crosswalk, ScenarioKind::FlowerBed] {
        let w = generate(kind, 1, &WorldConfig::default())?;
        let pose = w.start_pose();
        let mut no_shadow = w.config().camera;
        no_shadow.shadows = false;
        pool.install(|| {
            let scan = time(20, || w.scan(&pose, &Twist2::new(0.8, 0.1), 0.0));
            let render = time(5, || w.render(&pose));
            let flat = time(5, || no_shadow.render(&w, &pose));
            let fmt = |(wall, cpu): (f64, Option<f64>)| match cpu {
                Some(c) => format!("{wall:6.1} ms wall, {c:6.1} ms on CPU"),
                None => format!("{wall:6.1} ms wall"),
            };
            println!("{:>10}: VLP-16 scan {}", kind.name(), fmt(scan));
            println!("{:>10}: 640x360 render {}", kind.name(), fmt(render));
            println!("{:>10}: 640x360 render, no shadows {}", kind.name(), fmt(flat));
        });
    }
    Ok(())
}
