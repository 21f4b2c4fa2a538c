//! A whole training run: render the splits, train with checkpoints, evaluate each epoch,
//! write the weights. `vltgs walkable-train` calls it.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use super::dataset::{DatasetSpec, LabelledFrame, Split, render_frames};
use super::{Checkpoint, Evaluation, TrainConfig, Trainer, constant_mask_evaluation, evaluate};
use crate::WalkableError;

/// What a run does.
#[derive(Debug, Clone)]
pub struct RunSpec {
    /// The training split's frames.
    pub train: DatasetSpec,
    /// The held-out split's frames.
    pub validation: DatasetSpec,
    /// Network, optimiser, augmentation.
    pub config: TrainConfig,
    /// Epochs in all (a resumed run goes on to this many).
    pub epochs: usize,
    /// Steps between checkpoints.
    pub checkpoint_every: usize,
    /// Where the checkpoint (`ckpt/`), the loss log (`losses.csv`) and the weights
    /// (`walkable.bpk`, half floats) go.
    pub out_dir: PathBuf,
    /// Continue from `out_dir/ckpt` when it is there.
    pub resume: bool,
}

/// What a run measured: the held-out figures after the last epoch and the constant mask's.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct RunReport {
    /// The model on the held-out frames.
    pub model: Evaluation,
    /// The constant mask (the training frames' per-pixel majority) on the same frames.
    pub constant: Evaluation,
    /// Epochs completed.
    pub epochs: usize,
    /// Steps completed.
    pub steps: u64,
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> WalkableError + '_ {
    move |source| WalkableError::Io { path: path.to_path_buf(), source }
}

/// Runs training as `spec` says, printing progress through `log`.
pub fn run(spec: &RunSpec, log: &mut dyn FnMut(&str)) -> Result<RunReport, WalkableError> {
    std::fs::create_dir_all(&spec.out_dir).map_err(io(&spec.out_dir))?;
    let ckpt_dir = spec.out_dir.join("ckpt");
    let t0 = Instant::now();
    let train = render_frames(&spec.train, Split::Train)?;
    let val = render_frames(&spec.validation, Split::Validation)?;
    log(&format!(
        "rendered {} training and {} held-out frames in {:.0} s",
        train.len(),
        val.len(),
        t0.elapsed().as_secs_f64()
    ));
    let constant = constant_mask_evaluation(&train, &val)?;
    log(&format!(
        "constant mask on the held-out frames: walkable IoU {:.3}, accuracy {:.3}",
        constant.walkable_iou, constant.accuracy
    ));
    let mut trainer = if spec.resume && ckpt_dir.join("state.json").exists() {
        let t = Trainer::resume(&Checkpoint::load(&ckpt_dir)?)?;
        log(&format!("resumed at epoch {} step {}", t.state().epoch, t.state().step));
        t
    } else {
        Trainer::new(spec.config.clone())?
    };
    let losses_path = spec.out_dir.join("losses.csv");
    let mut losses =
        std::fs::OpenOptions::new().create(true).append(true).open(&losses_path).map_err(io(&losses_path))?;
    if trainer.state().step == 0 {
        writeln!(losses, "epoch,step,loss,val_iou,val_accuracy").map_err(io(&losses_path))?;
    }
    let batch = trainer.state().config.batch_size;
    let mut last = evaluate(&trainer.model(), &val)?;
    while trainer.state().epoch < spec.epochs {
        let order = trainer.epoch_order(train.len());
        let steps_per_epoch = order.len().div_ceil(batch) as u64;
        // a resumed run skips the batches of this epoch it already did
        let done = (trainer.state().step % steps_per_epoch.max(1)) as usize;
        let (mut sum, mut n) = (0.0, 0usize);
        for chunk in order.chunks(batch).skip(done) {
            let frames: Vec<&LabelledFrame> = chunk.iter().map(|&i| &train[i]).collect();
            sum += trainer.step(&frames)?;
            n += 1;
            if trainer.state().step % spec.checkpoint_every.max(1) as u64 == 0 {
                trainer.checkpoint()?.save(&ckpt_dir)?;
                log(&format!(
                    "epoch {} step {}: loss {:.4} ({:.0} s)",
                    trainer.state().epoch,
                    trainer.state().step,
                    sum / n.max(1) as f64,
                    t0.elapsed().as_secs_f64()
                ));
            }
        }
        trainer.finish_epoch();
        last = evaluate(&trainer.model(), &val)?;
        writeln!(
            losses,
            "{},{},{:.5},{:.4},{:.4}",
            trainer.state().epoch,
            trainer.state().step,
            sum / n.max(1) as f64,
            last.walkable_iou,
            last.accuracy
        )
        .map_err(io(&losses_path))?;
        trainer.checkpoint()?.save(&ckpt_dir)?;
        let weights = spec.out_dir.join("walkable.bpk");
        std::fs::write(&weights, trainer.model().to_bytes_half()?).map_err(io(&weights))?;
        log(&format!(
            "epoch {} done: loss {:.4}, held-out walkable IoU {:.3}, accuracy {:.3} ({:.0} s)",
            trainer.state().epoch,
            sum / n.max(1) as f64,
            last.walkable_iou,
            last.accuracy,
            t0.elapsed().as_secs_f64()
        ));
    }
    // every fifth held-out frame, up to six rows
    let shown: Vec<LabelledFrame> = val.iter().step_by(5).take(6).cloned().collect();
    let figure_path = spec.out_dir.join("held_out.png");
    super::held_out_figure(&trainer.model(), &shown)?
        .save(&figure_path)
        .map_err(|e| WalkableError::Image { what: figure_path.display().to_string(), reason: e.to_string() })?;
    Ok(RunReport { model: last, constant, epochs: trainer.state().epoch, steps: trainer.state().step })
}
