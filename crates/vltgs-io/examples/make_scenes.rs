//! Writes the four scenario scenes of `fixtures/scenes/` (one simulated frame each, with its
//! ground truth; see `vltgs_io::sim::scene`).
//!
//! `cargo run -p vltgs-io --features sim --example make_scenes -- fixtures/scenes`

use anyhow::{Context, Result};
use vltgs_io::sim::scene::{SCENARIOS, simulate_scene, write_scene};

fn main() -> Result<()> {
    let dir = std::env::args().nth(1).unwrap_or_else(|| "fixtures/scenes".into());
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {dir}"))?;
    for kind in SCENARIOS {
        let frame = simulate_scene(kind, 0).with_context(|| format!("cannot simulate {}", kind.name()))?;
        let path = std::path::Path::new(&dir).join(format!("{}.mcap", kind.name()));
        write_scene(&path, &frame).with_context(|| format!("cannot write {}", path.display()))?;
        let size = std::fs::metadata(&path)?.len();
        println!("{} ({:.0} kB)", path.display(), size as f64 / 1e3);
    }
    Ok(())
}
