//! The `vltgs` command-line tool.

use clap::{Parser, Subcommand};

mod cli;

/// VL-TGS: vision-language trajectory generation and selection for mapless outdoor navigation.
#[derive(Debug, Parser)]
#[command(name = "vltgs", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

// One variant per subcommand; each lives in its own module under `src/cli/`.
#[derive(Debug, Subcommand)]
enum Command {
    /// Run the whole VL-TGS pipeline on the four fixture scenes and write pictures and a score table.
    Demo(cli::demo::DemoArgs),
    /// Run the VL-TGS loop on a recording in real time and write the decision log (MCAP).
    Plan(cli::plan::PlanArgs),
    /// Convert KITTI raw / object folders or PCD sequences into a ROS 2 recording (MCAP) that `plan` replays.
    Convert(cli::convert::ConvertArgs),
    /// Drive the VL-TGS loop in closed loop in the simulator; print failures, distance and time.
    Drive(cli::drive::DriveArgs),
    /// Compare a candidate path with a reference path (Fréchet, Hausdorff, traversability).
    Metrics(cli::metrics::MetricsArgs),
    /// Write a simulated scene as a ROS 2 recording (MCAP) that Foxglove and `ros2 bag` open.
    Sim(cli::sim::SimArgs),
    /// Ask a vision-language model to pick one of the numbered trajectories drawn on an image.
    Select(cli::select::SelectArgs),
    /// Generate training frames for the MTG generator from the simulator.
    Dataset(cli::dataset::DatasetArgs),
    /// Train the MTG generator on `vltgs dataset` frames, or score weights with `--eval`.
    Train(cli::train::TrainArgs),
    /// Reproduce the paper's Table I and ablations on the simulator (VL-TGS vs MTG, PIVOT, CoNVOI).
    BenchNav(cli::bench_nav::BenchNavArgs),
    /// Reproduce the paper's Table II in closed loop on the simulator (failures, distance, time per route).
    BenchDrive(cli::bench_drive::BenchDriveArgs),
    /// Score a vision-language model's choices on a fixed set of numbered overlays with known best answers.
    VlmEval(cli::vlm_eval::VlmEvalArgs),
    /// Write the walkable-ground model's mask of an image (255 = walkable) and print the walkable share.
    Walkable(cli::walkable::WalkableArgs),
    /// Train the walkable-ground model on simulated camera images (the shipped weights' recipe).
    WalkableTrain(cli::walkable::WalkableTrainArgs),
    /// Drive a live robot over ROS 2 with the VL-TGS loop (feature `ros2`).
    #[cfg(feature = "ros2")]
    Run(cli::run::RunArgs),
    /// Play a simulated Husky on ROS 2 (loopback), for `vltgs run` without a robot (feature `ros2`).
    #[cfg(feature = "ros2")]
    SimRobot(cli::sim_robot::SimRobotArgs),
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Demo(args) => cli::demo::run(&args),
        Command::Plan(args) => cli::plan::run(&args),
        Command::Convert(args) => cli::convert::run(&args),
        Command::Drive(args) => cli::drive::run(&args),
        Command::Metrics(args) => cli::metrics::run(&args),
        Command::Sim(args) => cli::sim::run(&args),
        Command::Select(args) => cli::select::run(&args),
        Command::Dataset(args) => cli::dataset::run(&args),
        Command::Train(args) => cli::train::run(&args),
        Command::BenchNav(args) => cli::bench_nav::run(&args),
        Command::BenchDrive(args) => cli::bench_drive::run(&args),
        Command::VlmEval(args) => cli::vlm_eval::run(&args),
        Command::Walkable(args) => cli::walkable::run(&args),
        Command::WalkableTrain(args) => cli::walkable::train(&args),
        #[cfg(feature = "ros2")]
        Command::Run(args) => cli::run::run(&args),
        #[cfg(feature = "ros2")]
        Command::SimRobot(args) => cli::sim_robot::run(&args),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {err:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
