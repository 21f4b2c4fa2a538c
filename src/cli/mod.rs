//! Subcommands of the `vltgs` binary, one module each.

pub mod bench_nav;
pub mod dataset;
pub mod demo;
pub mod drive;
pub mod metrics;
pub mod plan;
pub mod plot;
pub mod select;
pub mod sim;
pub mod train;
pub mod vlm_eval;
