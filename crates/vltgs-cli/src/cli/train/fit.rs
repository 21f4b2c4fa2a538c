//! `vltgs train`: the training run.

use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use vltgs_cvae::train::{Checkpoint, DistanceField, LossHistory, RunFiles, TrainConfig, TrainOverrides, Trainer};

use super::{TrainArgs, load_samples, save};
use crate::cli::plot;

pub(super) fn run_train(args: &TrainArgs) -> anyhow::Result<()> {
    let samples = load_samples(args)?;
    let fields: Vec<DistanceField> = samples.par_iter().map(|s| DistanceField::from_map(&s.map)).collect();
    let files = RunFiles::new(&args.out, args.checkpoint.clone());
    let overrides = TrainOverrides {
        learning_rate: args.lr,
        latent_noise: args.latent_noise,
        traversability_mean: args.traversability_weight,
        traversability_max: args.traversability_max_weight,
        contact: args.contact_weight,
        unmatched: args.unmatched_weight,
        repair: args.repair_weight,
    };
    let mut trainer = match &args.resume {
        Some(dir) => {
            let mut ck = Checkpoint::read_dir(dir)?;
            overrides.apply(&mut ck.state.config);
            let t = Trainer::resume(&ck)?;
            eprintln!("resumed {} at epoch {} (step {})", dir.display(), t.state().epoch, t.state().step);
            t
        }
        None => {
            let mut config = TrainConfig::new(args.config.config());
            config.batch_size = args.batch;
            config.learning_rate = 1e-4;
            config.latent_noise = 1.0;
            (config.lr_decay, config.lr_decay_every) = (args.lr_decay, args.lr_decay_every);
            (config.seed, config.sector_epochs) = (args.seed, args.sector_epochs);
            overrides.apply(&mut config);
            Trainer::new(config)?
        }
    };
    let batch = trainer.state().config.batch_size;
    let mut history = if args.resume.is_some() {
        LossHistory::read(&files.losses_csv).unwrap_or_default()
    } else {
        LossHistory::default()
    };
    history.truncate_to(trainer.state().epoch);
    let start_epoch = trainer.state().epoch;
    anyhow::ensure!(args.epochs > start_epoch, "the run already has {start_epoch} epochs; ask for more with --epochs");
    eprintln!(
        "training {} frames ({} ground-truth paths), batch {batch}, epochs {}..{}, lr {:.2e}",
        samples.len(),
        samples.iter().map(|s| s.paths.len()).sum::<usize>(),
        start_epoch + 1,
        args.epochs,
        trainer.learning_rate()
    );
    let started = Instant::now();
    let bar = ProgressBar::new(((args.epochs - start_epoch) * samples.len().div_ceil(batch)) as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} steps  {elapsed_precise} ETA {eta_precise}  {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    for _ in start_epoch..args.epochs {
        let t0 = Instant::now();
        let mean = trainer.train_epoch(&samples, &fields, |p| {
            let r = p.losses;
            bar.set_message(format!(
                "epoch {} loss {:.1} cov {:.2} m end {:.2} m trav {:.4} kl {:.3} | {:.1} frames/s",
                p.epoch,
                r.total,
                r.waypoints.coverage_mean,
                r.waypoints.end_mean,
                r.waypoints.traversability_mean,
                r.vae_kl,
                p.frames_per_s
            ));
            bar.inc(1);
        })?;
        let epoch = trainer.state().epoch;
        history.epochs.push((epoch, mean));
        trainer.checkpoint()?.write_dir(&files.checkpoint)?;
        history.write(&files.losses_csv)?;
        save(&trainer.generator()?, &files.weights, args.half)?;
        let line = format!("epoch {epoch}: {}  ({:.0} s)", mean.summary(), t0.elapsed().as_secs_f64());
        // A hidden bar (no terminal) prints nothing, not even its `println`.
        if bar.is_hidden() { eprintln!("{line}") } else { bar.println(line) }
    }
    bar.finish_and_clear();
    plot::loss_curves(&history.epochs, &files.losses_png)?;
    println!(
        "trained {} epochs in {:.0} s; weights {}, checkpoint {}, losses {} and {}",
        args.epochs - start_epoch,
        started.elapsed().as_secs_f64(),
        files.weights.display(),
        files.checkpoint.display(),
        files.losses_csv.display(),
        files.losses_png.display()
    );
    Ok(())
}
