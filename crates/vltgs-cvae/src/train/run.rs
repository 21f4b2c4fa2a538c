//! A training run on disk: the checkpoint directory, the loss history (a typed CSV), one epoch
//! over a dataset with progress (the validation table is in `report.rs`).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::CvaeError;

use super::{Checkpoint, DistanceField, LossReport, TrainState, Trainer, TrainingSample};

fn file_error(path: &Path, reason: impl std::fmt::Display) -> CvaeError {
    CvaeError::TrainingFile { path: path.to_path_buf(), reason: reason.to_string() }
}

/// The files of a checkpoint directory.
const CHECKPOINT_FILES: [&str; 3] = ["model.bpk", "optimizer.bpk", "state.json"];

impl Checkpoint {
    /// Writes the checkpoint as a directory: `model.bpk` (a weight file), `optimizer.bpk`
    /// (Adam's moments) and `state.json` (the schedule). Each file is written beside and
    /// renamed, so an interrupted save never leaves a half-written file.
    ///
    /// # Errors
    /// [`CvaeError::TrainingFile`] naming the file that could not be written.
    pub fn write_dir(&self, dir: impl AsRef<Path>) -> Result<(), CvaeError> {
        let dir = dir.as_ref();
        std::fs::create_dir_all(dir).map_err(|e| file_error(dir, format!("cannot create: {e}")))?;
        let state = serde_json::to_vec_pretty(&self.state).map_err(|e| file_error(dir, e))?;
        for (name, bytes) in CHECKPOINT_FILES.iter().zip([&self.model, &self.optimizer, &state]) {
            let tmp = dir.join(format!("{name}.tmp"));
            std::fs::write(&tmp, bytes).map_err(|e| file_error(&tmp, format!("cannot write: {e}")))?;
            std::fs::rename(&tmp, dir.join(name))
                .map_err(|e| file_error(&dir.join(name), format!("cannot write: {e}")))?;
        }
        Ok(())
    }

    /// Reads a directory written by [`Checkpoint::write_dir`].
    ///
    /// # Errors
    /// [`CvaeError::TrainingFile`] naming the missing or unreadable file.
    pub fn read_dir(dir: impl AsRef<Path>) -> Result<Self, CvaeError> {
        let dir = dir.as_ref();
        let read = |name: &str| {
            let path = dir.join(name);
            std::fs::read(&path).map_err(|e| file_error(&path, format!("cannot read: {e}")))
        };
        let state_path = dir.join("state.json");
        let state: TrainState = serde_json::from_slice(&read("state.json")?)
            .map_err(|e| file_error(&state_path, format!("not a training state: {e}")))?;
        Ok(Checkpoint { model: read("model.bpk")?, optimizer: read("optimizer.bpk")?, state })
    }
}

/// The columns of the loss history, in order; `epoch` first.
pub const LOSS_COLUMNS: [&str; 14] = [
    "epoch",
    "total",
    "coverage_mean_m",
    "coverage_max_m",
    "end_mean_m",
    "end_max_m",
    "traversability_mean",
    "traversability_max",
    "diversity",
    "vae_kl",
    "dlow_kl",
    "contact",
    "unmatched_m",
    "repair_m",
];

fn loss_values(r: &LossReport) -> [f64; 13] {
    let w = &r.waypoints;
    [
        r.total,
        w.coverage_mean,
        w.coverage_max,
        w.end_mean,
        w.end_max,
        w.traversability_mean,
        w.traversability_max,
        w.diversity,
        r.vae_kl,
        r.dlow_kl,
        w.contact,
        w.unmatched,
        w.repair,
    ]
}

fn loss_field<'a>(r: &'a mut LossReport, column: &str) -> Option<&'a mut f64> {
    let w = &mut r.waypoints;
    Some(match column {
        "total" => &mut r.total,
        "coverage_mean_m" => &mut w.coverage_mean,
        "coverage_max_m" => &mut w.coverage_max,
        "end_mean_m" => &mut w.end_mean,
        "end_max_m" => &mut w.end_max,
        "traversability_mean" => &mut w.traversability_mean,
        "traversability_max" => &mut w.traversability_max,
        "diversity" => &mut w.diversity,
        "vae_kl" => &mut r.vae_kl,
        "dlow_kl" => &mut r.dlow_kl,
        "contact" => &mut w.contact,
        "unmatched_m" => &mut w.unmatched,
        "repair_m" => &mut w.repair,
        _ => return None,
    })
}

/// The mean losses of each epoch of a run, as `<out>.losses.csv` holds them (columns
/// [`LOSS_COLUMNS`], read by name).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LossHistory {
    /// `(epoch, mean losses)`, epochs counted from 1.
    pub epochs: Vec<(usize, LossReport)>,
}

impl LossHistory {
    /// The CSV text.
    pub fn to_csv(&self) -> String {
        let mut t = LOSS_COLUMNS.join(",");
        t.push('\n');
        for (e, r) in &self.epochs {
            let values: Vec<String> = loss_values(r).iter().map(f64::to_string).collect();
            let _ = writeln!(t, "{e},{}", values.join(","));
        }
        t
    }

    /// Parses CSV text written by [`LossHistory::to_csv`] (or any CSV with those column names,
    /// in any order; `epoch` and `total` are required, other columns default to 0). `path`
    /// names the source in errors.
    ///
    /// # Errors
    /// [`CvaeError::TrainingFile`] for a missing column, an unknown one, a short line or a
    /// value that is not a number.
    pub fn parse_csv(text: &str, path: &Path) -> Result<Self, CvaeError> {
        let mut lines = text.lines().filter(|l| !l.trim().is_empty());
        let header: Vec<&str> =
            lines.next().ok_or_else(|| file_error(path, "empty loss history"))?.split(',').map(str::trim).collect();
        for required in ["epoch", "total"] {
            if !header.contains(&required) {
                return Err(file_error(path, format!("no `{required}` column in {header:?}")));
            }
        }
        if let Some(c) = header.iter().find(|c| **c != "epoch" && loss_field(&mut LossReport::default(), c).is_none()) {
            return Err(file_error(path, format!("unknown column `{c}` (known: {})", LOSS_COLUMNS.join(", "))));
        }
        let mut epochs = Vec::new();
        for (n, line) in lines.enumerate() {
            let cells: Vec<&str> = line.split(',').map(str::trim).collect();
            if cells.len() != header.len() {
                return Err(file_error(
                    path,
                    format!("line {} has {} fields, the header {}", n + 2, cells.len(), header.len()),
                ));
            }
            let mut r = LossReport::default();
            let mut epoch = 0;
            for (column, cell) in header.iter().zip(cells) {
                let bad =
                    |e: &dyn std::fmt::Display| file_error(path, format!("line {}, `{column}` = {cell:?}: {e}", n + 2));
                if *column == "epoch" {
                    epoch = cell.parse::<usize>().map_err(|e| bad(&e))?;
                } else if let Some(f) = loss_field(&mut r, column) {
                    *f = cell.parse::<f64>().map_err(|e| bad(&e))?;
                }
            }
            epochs.push((epoch, r));
        }
        Ok(LossHistory { epochs })
    }

    /// Reads a history file.
    ///
    /// # Errors
    /// As [`LossHistory::parse_csv`], and a file that cannot be read.
    pub fn read(path: impl AsRef<Path>) -> Result<Self, CvaeError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| file_error(path, format!("cannot read: {e}")))?;
        Self::parse_csv(&text, path)
    }

    /// Writes the history file.
    ///
    /// # Errors
    /// [`CvaeError::TrainingFile`] when it cannot be written.
    pub fn write(&self, path: impl AsRef<Path>) -> Result<(), CvaeError> {
        let path = path.as_ref();
        std::fs::write(path, self.to_csv()).map_err(|e| file_error(path, format!("cannot write: {e}")))
    }

    /// Keeps the epochs up to `epoch` (a run resumed from an earlier checkpoint).
    pub fn truncate_to(&mut self, epoch: usize) {
        self.epochs.retain(|(e, _)| *e <= epoch);
    }
}

impl LossReport {
    /// The figures of an epoch (or a step) on one line, for logs.
    pub fn summary(&self) -> String {
        let w = &self.waypoints;
        format!(
            "loss {:.2}  coverage {:.3} m (max {:.3})  end {:.3} m  traversability {:.5}  contact {:.5}  unmatched {:.3} m  repair {:.4} m  vae kl {:.4}  dlow kl {:.4}  diversity {:.3}",
            self.total,
            w.coverage_mean,
            w.coverage_max,
            w.end_mean,
            w.traversability_mean,
            w.contact,
            w.unmatched,
            w.repair,
            self.vae_kl,
            self.dlow_kl,
            w.diversity
        )
    }
}

/// Values that replace a run's settings when it starts or resumes (`None` keeps the run's or
/// the default).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TrainOverrides {
    /// Initial learning rate (the decay schedule continues from the run's epoch).
    pub learning_rate: Option<f64>,
    /// Scale of the latent noise during training.
    pub latent_noise: Option<f64>,
    /// Weight of the mean traversability term.
    pub traversability_mean: Option<f64>,
    /// Weight of the max traversability term.
    pub traversability_max: Option<f64>,
    /// Weight of the contact term along the path segments.
    pub contact: Option<f64>,
    /// Weight of the pull of unmatched paths towards the nearest ground-truth path.
    pub unmatched: Option<f64>,
    /// Weight of the pull towards the cleared paths.
    pub repair: Option<f64>,
}

impl TrainOverrides {
    /// Applies the values given to `config`; a fine-tune may re-weigh the obstacle terms while
    /// the other loss weights stay the run's.
    pub fn apply(&self, config: &mut super::TrainConfig) {
        config.learning_rate = self.learning_rate.unwrap_or(config.learning_rate);
        config.latent_noise = self.latent_noise.unwrap_or(config.latent_noise);
        config.weights.traversability_mean = self.traversability_mean.unwrap_or(config.weights.traversability_mean);
        config.weights.traversability_max = self.traversability_max.unwrap_or(config.weights.traversability_max);
        config.weights.contact = self.contact.unwrap_or(config.weights.contact);
        config.weights.unmatched = self.unmatched.unwrap_or(config.weights.unmatched);
        config.weights.repair = self.repair.unwrap_or(config.weights.repair);
    }
}

/// Where an epoch stands after one step (for progress bars).
#[derive(Debug, Clone, Copy)]
pub struct StepProgress<'a> {
    /// The epoch being trained, from 1.
    pub epoch: usize,
    /// Frames of this epoch done.
    pub frames_done: usize,
    /// Frames in the epoch.
    pub frames: usize,
    /// Frames per second so far in this epoch.
    pub frames_per_s: f64,
    /// The step's losses.
    pub losses: &'a LossReport,
}

impl Trainer {
    /// Trains one epoch over `samples` (their `fields` in the same order), in the run's shuffled
    /// order and batch size, calling `progress` after every step; ends the epoch and gives its
    /// mean losses (weighted by frames).
    ///
    /// # Errors
    /// [`CvaeError::Dataset`] when `fields` does not match `samples`, and any step's error.
    pub fn train_epoch(
        &mut self,
        samples: &[TrainingSample],
        fields: &[DistanceField],
        mut progress: impl FnMut(&StepProgress<'_>),
    ) -> Result<LossReport, CvaeError> {
        if samples.len() != fields.len() || samples.is_empty() {
            return Err(CvaeError::Dataset(format!(
                "{} samples and {} distance fields: one field per sample, at least one",
                samples.len(),
                fields.len()
            )));
        }
        let batch = self.state().config.batch_size.max(1);
        let epoch = self.state().epoch + 1;
        let order = self.epoch_order(samples.len());
        let mut mean = LossReport::default();
        let started = Instant::now();
        let mut done = 0;
        for chunk in order.chunks(batch) {
            let s: Vec<&TrainingSample> = chunk.iter().map(|&i| &samples[i]).collect();
            let f: Vec<&DistanceField> = chunk.iter().map(|&i| &fields[i]).collect();
            let r = self.step(&s, &f)?;
            mean.add_scaled(&r, chunk.len() as f64 / samples.len() as f64);
            done += chunk.len();
            progress(&StepProgress {
                epoch,
                frames_done: done,
                frames: samples.len(),
                frames_per_s: done as f64 / started.elapsed().as_secs_f64().max(1e-9),
                losses: &r,
            });
        }
        self.finish_epoch();
        Ok(mean)
    }
}

/// The files a training run writes beside its weights `<out>`: the checkpoint directory
/// (`<out>.ckpt` unless given), `<out>.losses.csv` and `<out>.losses.png`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunFiles {
    /// The weights.
    pub weights: PathBuf,
    /// The checkpoint directory.
    pub checkpoint: PathBuf,
    /// The loss history.
    pub losses_csv: PathBuf,
    /// The loss curves.
    pub losses_png: PathBuf,
}

impl RunFiles {
    /// The files of a run writing `out`, with its checkpoint at `checkpoint` (default
    /// `<out>.ckpt`).
    pub fn new(out: impl Into<PathBuf>, checkpoint: Option<PathBuf>) -> Self {
        let weights = out.into();
        RunFiles {
            checkpoint: checkpoint.unwrap_or_else(|| weights.with_extension("ckpt")),
            losses_csv: weights.with_extension("losses.csv"),
            losses_png: weights.with_extension("losses.png"),
            weights,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn report(total: f64) -> LossReport {
        let mut r = LossReport { total, vae_kl: 0.5, dlow_kl: 0.25, ..LossReport::default() };
        r.waypoints.coverage_mean = 1.5;
        r.waypoints.diversity = 6.0;
        r
    }

    #[test]
    fn loss_history_round_trips_and_reads_columns_by_name() {
        let h = LossHistory { epochs: vec![(1, report(10.0)), (2, report(7.5))] };
        let back = LossHistory::parse_csv(&h.to_csv(), Path::new("x.csv")).unwrap();
        assert_eq!(back, h);
        // Columns in another order, some missing: read by name.
        let text = "total,epoch,vae_kl\n3.5,4,0.1\n";
        let h = LossHistory::parse_csv(text, Path::new("y.csv")).unwrap();
        assert_eq!(h.epochs.len(), 1);
        assert_eq!((h.epochs[0].0, h.epochs[0].1.total, h.epochs[0].1.vae_kl), (4, 3.5, 0.1));
    }

    #[test]
    fn bad_loss_histories_are_named() {
        let p = Path::new("run.losses.csv");
        for (text, says) in [
            ("", "empty"),
            ("epoch,loss\n1,2\n", "`total`"),
            ("epoch,total,speed\n1,2,3\n", "unknown column `speed`"),
            ("epoch,total\n1\n", "line 2 has 1 fields"),
            ("epoch,total\n1,abc\n", "`total` = \"abc\""),
        ] {
            let e = LossHistory::parse_csv(text, p).unwrap_err().to_string();
            assert!(e.contains("run.losses.csv") && e.contains(says), "{text:?}: {e}");
        }
        let mut h = LossHistory { epochs: vec![(1, report(1.0)), (2, report(2.0)), (3, report(3.0))] };
        h.truncate_to(2);
        assert_eq!(h.epochs.len(), 2);
    }

    #[test]
    fn overrides_replace_only_what_is_given() {
        let mut c = super::super::TrainConfig::new(crate::MtgConfig::tiny());
        let before = c.clone();
        TrainOverrides { learning_rate: Some(3e-3), traversability_max: Some(10.0), ..Default::default() }
            .apply(&mut c);
        assert_eq!((c.learning_rate, c.weights.traversability_max), (3e-3, 10.0));
        assert_eq!(
            (c.latent_noise, c.weights.traversability_mean),
            (before.latent_noise, before.weights.traversability_mean)
        );
        assert!(report(2.0).summary().starts_with("loss 2.00  coverage 1.500 m"));
    }

    #[test]
    fn run_files_sit_beside_the_weights() {
        let f = RunFiles::new("out/mtg.bpk", None);
        assert_eq!(f.checkpoint, PathBuf::from("out/mtg.ckpt"));
        assert_eq!(f.losses_csv, PathBuf::from("out/mtg.losses.csv"));
        assert_eq!(f.losses_png, PathBuf::from("out/mtg.losses.png"));
        assert_eq!(RunFiles::new("w.bpk", Some("ck".into())).checkpoint, PathBuf::from("ck"));
    }

    #[test]
    fn a_missing_checkpoint_file_is_named() {
        let dir = std::env::temp_dir().join(format!("vltgs-ckpt-test-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let e = Checkpoint::read_dir(&dir).unwrap_err().to_string();
        assert!(e.contains("state.json"), "{e}");
    }
}
