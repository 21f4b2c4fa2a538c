//! Subcommands of the `vltgs` binary, one module each.

pub mod bench_drive;
pub mod bench_nav;
pub mod convert;
pub mod dataset;
pub mod demo;
pub mod drive;
pub mod metrics;
pub mod plan;
pub mod plot;
#[cfg(feature = "ros2")]
pub mod run;
pub mod select;
pub mod sim;
#[cfg(feature = "ros2")]
pub mod sim_robot;
pub mod train;
pub mod vlm_eval;
pub mod walkable;

use std::time::Duration;

/// The prompt of `--prompt FILE` (a `vltgs_vlm::PromptTemplate` TOML file), or the paper's
/// prompt without one; errors name the file.
pub fn load_prompt(path: Option<&std::path::Path>) -> anyhow::Result<vltgs_vlm::PromptTemplate> {
    use anyhow::Context;
    let Some(path) = path else { return Ok(vltgs_vlm::PromptTemplate::default()) };
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read prompt file {}", path.display()))?;
    vltgs_vlm::PromptTemplate::from_toml_str(&text).with_context(|| format!("prompt file {}", path.display()))
}

/// The value of flag `--{flag}` as a duration: a positive, finite number of seconds that fits.
pub fn seconds(flag: &str, s: f64) -> anyhow::Result<Duration> {
    if !(s.is_finite() && s > 0.0) {
        anyhow::bail!("--{flag} must be a positive number of seconds, got {s}");
    }
    anyhow::Context::with_context(Duration::try_from_secs_f64(s), || format!("--{flag} {s}"))
}
