//! `vltgs convert`: KITTI raw drives, KITTI object frames and PCD sequences as ROS 2 recordings
//! (MCAP) that `vltgs plan --bag` replays and Foxglove opens.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};
use vltgs_io::RecordingWriter;
use vltgs_io::import::{self, ImportOptions};

/// Arguments of `vltgs convert`.
#[derive(Debug, clap::Args)]
#[command(group(clap::ArgGroup::new("input").required(true).args(["kitti_raw", "kitti_object", "pcd_dir"])))]
#[command(after_help = "Topics: the Husky's (/velodyne_points, /camera/color/image_raw/compressed +\n\
/camera/color/camera_info, /odometry/filtered, /gps/fix), /tf_static (base_link → velodyne,\n\
base_link → camera_color_optical_frame) and, with KITTI raw OXTS, /tf (odom → base_link).\n\
KITTI object frames are single frames from different drives: they are written as a sequence at\n\
--rate-hz in file order. Without odometry (object frames, PCD) replay with `vltgs plan --assume-still`.")]
pub struct ConvertArgs {
    /// A KITTI raw drive folder (…/2011_09_26/2011_09_26_drive_0001_sync), calibration files in
    /// its parent (the date folder).
    #[arg(long)]
    kitti_raw: Option<PathBuf>,
    /// A KITTI object folder with velodyne/, image_2/ and calib/ (e.g. …/training).
    #[arg(long)]
    kitti_object: Option<PathBuf>,
    /// A folder of .pcd files, one scan each, in name order.
    #[arg(long)]
    pcd_dir: Option<PathBuf>,
    /// Frame rate of inputs without timestamps (KITTI object, PCD), Hz.
    #[arg(long, default_value_t = 10.0)]
    rate_hz: f64,
    /// The LiDAR's height above the ground (base_link), metres, level. Default: KITTI's 1.73 m
    /// for KITTI; none for PCD (no /tf_static then).
    #[arg(long)]
    lidar_height: Option<f64>,
    /// Output MCAP file.
    #[arg(long)]
    out: PathBuf,
}

/// Runs `vltgs convert`.
pub fn run(args: &ConvertArgs) -> Result<()> {
    let mut opts = ImportOptions { rate_hz: args.rate_hz, ..ImportOptions::default() };
    if let Some(h) = args.lidar_height {
        opts = opts.with_lidar_height(h).context("--lidar-height")?;
    }
    let mut w = RecordingWriter::create(&args.out).with_context(|| format!("cannot create {}", args.out.display()))?;
    let start = Instant::now();
    let report = if let Some(dir) = &args.kitti_raw {
        import::kitti_raw(dir, &mut w, &opts)
    } else if let Some(dir) = &args.kitti_object {
        import::kitti_object(dir, &mut w, &opts)
    } else if let Some(dir) = &args.pcd_dir {
        import::pcd_dir(dir, &mut w, &opts)
    } else {
        anyhow::bail!("give one of --kitti-raw, --kitti-object, --pcd-dir");
    }
    .context("cannot convert")?;
    w.finish().with_context(|| format!("cannot finish {}", args.out.display()))?;
    println!("wrote {} in {:.2} s\n{report}", args.out.display(), start.elapsed().as_secs_f64());
    Ok(())
}
