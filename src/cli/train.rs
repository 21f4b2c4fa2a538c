//! `vltgs train`: trains the MTG generator on `vltgs dataset` frames, or (`--eval`) scores a
//! weight file on held-out frames against two floors.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use vltgs_cvae::train::{
    Checkpoint, DistanceField, EvalOptions, EvalReport, LossReport, TrainConfig, TrainState, Trainer, TrainingSample,
    best_straight_fan, evaluate, evaluate_constant, evaluate_generator, mean_paths,
};
use vltgs_cvae::{Generator, MtgConfig};

use super::dataset;
use super::plot;

/// The network sizes `--config` names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ConfigName {
    /// The CPU default (2.8 M parameters): what ships.
    Small,
    /// The authors' released sizes (29.8 M parameters).
    Paper,
    /// A test-sized network on a 16 x 64 range image.
    Tiny,
}

impl ConfigName {
    fn config(self) -> MtgConfig {
        match self {
            ConfigName::Small => MtgConfig::small(),
            ConfigName::Paper => MtgConfig::paper(),
            ConfigName::Tiny => MtgConfig::tiny(),
        }
    }
}

/// Arguments of `vltgs train`.
#[derive(Debug, Args)]
pub struct TrainArgs {
    /// The dataset directory (`vltgs dataset --out`); with `--eval`, the held-out frames.
    #[arg(long, required_unless_present = "convert")]
    data: Option<PathBuf>,
    /// Network sizes.
    #[arg(long, value_enum, default_value = "small")]
    config: ConfigName,
    /// Epochs to train (in total, counting those of a resumed run).
    #[arg(long, default_value_t = 10)]
    epochs: usize,
    /// Where the trained weights go.
    #[arg(long, default_value = "weights.bpk")]
    out: PathBuf,
    /// Frames per step.
    #[arg(long, default_value_t = 16)]
    batch: usize,
    /// Initial learning rate (Adam; default 1e-4). With `--resume` it replaces the run's
    /// initial rate (the decay schedule continues from the run's epoch).
    #[arg(long)]
    lr: Option<f64>,
    /// Learning-rate factor applied every `--lr-decay-every` epochs.
    #[arg(long, default_value_t = 0.95)]
    lr_decay: f64,
    /// Epochs between learning-rate decays.
    #[arg(long, default_value_t = 2)]
    lr_decay_every: usize,
    /// Weight of the mean traversability term (MTG: 1e5). With `--resume` it replaces the run's.
    #[arg(long)]
    traversability_weight: Option<f64>,
    /// Scale of the latent noise during training (default 1, as published; 0 trains on `z = μ`,
    /// as inference runs). With `--resume` it replaces the run's scale.
    #[arg(long)]
    latent_noise: Option<f64>,
    /// Epochs at the start that match ground-truth paths to generated paths by bearing sector.
    #[arg(long, default_value_t = 0)]
    sector_epochs: usize,
    /// Weight of the max traversability term (MTG: 100). With `--resume` it replaces the run's.
    #[arg(long)]
    traversability_max_weight: Option<f64>,
    /// Seed of the initial weights, the shuffles and the latent noise.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Checkpoint directory, written after every epoch (default: `<out>.ckpt`).
    #[arg(long)]
    checkpoint: Option<PathBuf>,
    /// Resume from this checkpoint directory.
    #[arg(long)]
    resume: Option<PathBuf>,
    /// Use at most this many frames of the dataset.
    #[arg(long)]
    max_samples: Option<usize>,
    /// Score `--weights` on `--data` instead of training.
    #[arg(long)]
    eval: bool,
    /// The weight file to score (`--eval`); default the embedded weights.
    #[arg(long)]
    weights: Option<PathBuf>,
    /// Average-Hausdorff distance under which a ground-truth path counts as covered, metres.
    #[arg(long, default_value_t = 1.0)]
    coverage_threshold: f64,
    /// Store the weights written as half floats (half the size; how the embedded weights ship).
    #[arg(long)]
    half: bool,
    /// Rewrite `--weights` as `--out` (with `--half`: as half floats) instead of training.
    #[arg(long, conflicts_with = "eval")]
    convert: bool,
    /// Print the `--eval` figures as JSON.
    #[arg(long)]
    json: bool,
    /// With `--eval`: also score these weights (e.g. an earlier release) in the same table.
    #[arg(long)]
    compare: Vec<PathBuf>,
}

/// Runs `vltgs train`.
pub fn run(args: &TrainArgs) -> anyhow::Result<()> {
    if args.convert {
        let from = args.weights.as_ref().ok_or_else(|| anyhow::anyhow!("--convert needs --weights IN"))?;
        let g = Generator::load(from).with_context(|| format!("loading {}", from.display()))?;
        return save(&g, &args.out, args.half);
    }
    if args.eval { run_eval(args) } else { run_train(args) }
}

fn save(g: &Generator, out: &Path, half: bool) -> anyhow::Result<()> {
    let bytes = if half { g.to_bytes_half()? } else { g.to_bytes()? };
    std::fs::write(out, bytes).with_context(|| format!("writing {}", out.display()))
}

fn load_samples(args: &TrainArgs) -> anyhow::Result<Vec<TrainingSample>> {
    let data = args.data.as_ref().ok_or_else(|| anyhow::anyhow!("--data DIR is required"))?;
    let mut samples = dataset::load(data)?;
    if let Some(m) = args.max_samples {
        samples.truncate(m);
    }
    anyhow::ensure!(!samples.is_empty(), "{} holds no samples", data.display());
    Ok(samples)
}

fn run_train(args: &TrainArgs) -> anyhow::Result<()> {
    let samples = load_samples(args)?;
    let fields: Vec<DistanceField> = samples.par_iter().map(|s| DistanceField::from_map(&s.map)).collect();
    let ckpt_dir = args.checkpoint.clone().unwrap_or_else(|| args.out.with_extension("ckpt"));
    let mut trainer = match &args.resume {
        Some(dir) => {
            let mut ck = read_checkpoint(dir)?;
            if let Some(lr) = args.lr {
                ck.state.config.learning_rate = lr;
            }
            if let Some(noise) = args.latent_noise {
                ck.state.config.latent_noise = noise;
            }
            // A fine-tune may re-weigh the obstacle terms; the other weights stay the run's.
            if let Some(w) = args.traversability_max_weight {
                ck.state.config.weights.traversability_max = w;
            }
            if let Some(w) = args.traversability_weight {
                ck.state.config.weights.traversability_mean = w;
            }
            let t = Trainer::resume(&ck)?;
            eprintln!("resumed {} at epoch {} (step {})", dir.display(), t.state().epoch, t.state().step);
            t
        }
        None => {
            let mut config = TrainConfig::new(args.config.config());
            config.batch_size = args.batch;
            config.learning_rate = args.lr.unwrap_or(1e-4);
            config.lr_decay = args.lr_decay;
            config.lr_decay_every = args.lr_decay_every;
            config.seed = args.seed;
            config.latent_noise = args.latent_noise.unwrap_or(1.0);
            config.sector_epochs = args.sector_epochs;
            if let Some(w) = args.traversability_max_weight {
                config.weights.traversability_max = w;
            }
            if let Some(w) = args.traversability_weight {
                config.weights.traversability_mean = w;
            }
            Trainer::new(config)?
        }
    };
    let batch = trainer.state().config.batch_size;
    let csv_path = args.out.with_extension("losses.csv");
    let mut history = if args.resume.is_some() { read_history(&csv_path).unwrap_or_default() } else { Vec::new() };
    history.retain(|(e, _)| *e <= trainer.state().epoch);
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
    let steps_per_epoch = samples.len().div_ceil(batch);
    let bar = ProgressBar::new(((args.epochs - start_epoch) * steps_per_epoch) as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} steps  {elapsed_precise} ETA {eta_precise}  {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    for _ in start_epoch..args.epochs {
        let epoch = trainer.state().epoch + 1;
        let order = trainer.epoch_order(samples.len());
        let mut mean = LossReport::default();
        let t0 = Instant::now();
        for (i, chunk) in order.chunks(batch).enumerate() {
            let s: Vec<&TrainingSample> = chunk.iter().map(|&i| &samples[i]).collect();
            let f: Vec<&DistanceField> = chunk.iter().map(|&i| &fields[i]).collect();
            let r = trainer.step(&s, &f)?;
            mean.add_scaled(&r, chunk.len() as f64 / samples.len() as f64);
            let seen = (i * batch + chunk.len()) as f64;
            bar.set_message(format!(
                "epoch {epoch} loss {:.1} cov {:.2} m end {:.2} m trav {:.4} kl {:.3} | {:.1} frames/s",
                r.total,
                r.waypoints.coverage_mean,
                r.waypoints.end_mean,
                r.waypoints.traversability_mean,
                r.vae_kl,
                seen / t0.elapsed().as_secs_f64()
            ));
            bar.inc(1);
        }
        trainer.finish_epoch();
        history.push((epoch, mean));
        write_checkpoint(&ckpt_dir, &trainer.checkpoint()?)?;
        write_history(&csv_path, &history)?;
        save(&trainer.generator()?, &args.out, args.half)?;
        let line = format!(
            "epoch {epoch}: loss {:.2}  coverage {:.3} m (max {:.3})  end {:.3} m  traversability {:.5}  vae kl {:.4}  dlow kl {:.4}  diversity {:.3}  ({:.0} s)",
            mean.total,
            mean.waypoints.coverage_mean,
            mean.waypoints.coverage_max,
            mean.waypoints.end_mean,
            mean.waypoints.traversability_mean,
            mean.vae_kl,
            mean.dlow_kl,
            mean.waypoints.diversity,
            t0.elapsed().as_secs_f64()
        );
        // A hidden bar (no terminal) prints nothing, not even its `println`.
        if bar.is_hidden() { eprintln!("{line}") } else { bar.println(line) }
    }
    bar.finish_and_clear();
    let png = args.out.with_extension("losses.png");
    plot::loss_curves(&history, &png)?;
    println!(
        "trained {} epochs in {:.0} s; weights {}, checkpoint {}, losses {} and {}",
        args.epochs - start_epoch,
        started.elapsed().as_secs_f64(),
        args.out.display(),
        ckpt_dir.display(),
        csv_path.display(),
        png.display()
    );
    Ok(())
}

fn run_eval(args: &TrainArgs) -> anyhow::Result<()> {
    let samples = load_samples(args)?;
    let trained = match &args.weights {
        Some(w) => Generator::load(w).with_context(|| format!("loading {}", w.display()))?,
        None => Generator::embedded()?,
    };
    let opts = EvalOptions { coverage_threshold_m: args.coverage_threshold, ..EvalOptions::default() };
    let (k, n) = (trained.config().paths, trained.config().waypoints);
    let t0 = Instant::now();
    let (trained_report, trained_paths) = evaluate_generator(&trained, &samples, &opts)?;
    let per_frame_ms = t0.elapsed().as_secs_f64() * 1e3 / (2 * samples.len()) as f64;
    let mut rows: Vec<(String, EvalReport)> = vec![("trained".into(), trained_report)];
    for w in &args.compare {
        let g = Generator::load(w).with_context(|| format!("loading {}", w.display()))?;
        let name = w.file_name().map_or_else(|| w.display().to_string(), |f| f.to_string_lossy().into_owned());
        rows.push((format!("compare: {name}"), evaluate_generator(&g, &samples, &opts)?.0));
    }
    let (fan, half, length) = best_straight_fan(&samples, k, n, &opts)?;
    rows.push((
        format!("constant: best straight fan ({k} x {length:.0} m, ±{:.0}°)", half.to_degrees()),
        evaluate_constant(&fan, &samples, &opts)?,
    ));
    rows.push((
        "constant: mean of the trained paths".into(),
        evaluate_constant(&mean_paths(&trained_paths), &samples, &opts)?,
    ));
    let random = Generator::random(trained.config().clone(), 12345)?;
    rows.push(("random init".into(), evaluate_generator(&random, &samples, &opts)?.0));
    // what a generator that knew the map would give: the label paths themselves (up to 5 per
    // frame, on the true geometric map), for scale
    let labels: Vec<Vec<vltgs_core::Path2>> = samples.iter().map(|s| s.paths.clone()).collect();
    rows.push(("ground truth: the label paths (true map)".into(), evaluate(&labels, None, &samples, &opts)?));
    if args.json {
        let obj: serde_json::Map<String, serde_json::Value> =
            rows.iter().map(|(name, r)| (name.clone(), serde_json::to_value(r).unwrap_or_default())).collect();
        println!("{}", serde_json::Value::Object(obj));
        return Ok(());
    }
    let r0: &EvalReport = &rows[0].1;
    println!(
        "{} held-out frames, {} ground-truth paths, coverage threshold {} m (average Hausdorff), contact within {} m; {:.1} ms per frame",
        r0.frames, r0.truth_paths, opts.coverage_threshold_m, opts.half_width_m, per_frame_ms
    );
    println!(
        "| generator | traversability | coverage | matched distance | diversity | obstacle contact | scan sensitivity | spread |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for (name, r) in &rows {
        // the label paths have no scans to swap: no sensitivity figure
        let sensitivity =
            if name.starts_with("ground truth") { "–".to_string() } else { format!("{:.2} m", r.scan_sensitivity_m) };
        println!(
            "| {name} | {:.1} % | {:.1} % | {:.2} m | {:.2} m | {:.1} % | {sensitivity} | {:.2} m |",
            100.0 * r.traversability,
            100.0 * r.coverage,
            r.matched_distance_m,
            r.diversity_m,
            100.0 * r.obstacle_contact,
            r.spread_m
        );
    }
    Ok(())
}

fn write_checkpoint(dir: &Path, ck: &Checkpoint) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    // Write beside and rename, so an interrupted save never leaves a half checkpoint.
    for (name, bytes) in [
        ("model.bpk", ck.model.clone()),
        ("optimizer.bpk", ck.optimizer.clone()),
        ("state.json", serde_json::to_vec_pretty(&ck.state)?),
    ] {
        let tmp = dir.join(format!("{name}.tmp"));
        std::fs::write(&tmp, bytes).with_context(|| format!("writing {}", tmp.display()))?;
        std::fs::rename(&tmp, dir.join(name))?;
    }
    Ok(())
}

fn read_checkpoint(dir: &Path) -> anyhow::Result<Checkpoint> {
    let read =
        |name: &str| std::fs::read(dir.join(name)).with_context(|| format!("reading {}", dir.join(name).display()));
    let state: TrainState = serde_json::from_slice(&read("state.json")?)
        .with_context(|| format!("parsing {}", dir.join("state.json").display()))?;
    Ok(Checkpoint { model: read("model.bpk")?, optimizer: read("optimizer.bpk")?, state })
}

const CSV_HEADER: &str = "epoch,total,coverage_mean_m,coverage_max_m,end_mean_m,end_max_m,traversability_mean,traversability_max,diversity,vae_kl,dlow_kl";

fn write_history(path: &Path, history: &[(usize, LossReport)]) -> anyhow::Result<()> {
    let mut f = std::fs::File::create(path).with_context(|| format!("writing {}", path.display()))?;
    writeln!(f, "{CSV_HEADER}")?;
    for (e, r) in history {
        let w = &r.waypoints;
        writeln!(
            f,
            "{e},{},{},{},{},{},{},{},{},{},{}",
            r.total,
            w.coverage_mean,
            w.coverage_max,
            w.end_mean,
            w.end_max,
            w.traversability_mean,
            w.traversability_max,
            w.diversity,
            r.vae_kl,
            r.dlow_kl
        )?;
    }
    Ok(())
}

fn read_history(path: &Path) -> anyhow::Result<Vec<(usize, LossReport)>> {
    let text = std::fs::read_to_string(path)?;
    let mut out = Vec::new();
    for line in text.lines().skip(1) {
        let v: Vec<f64> = line.split(',').map(str::parse).collect::<Result<_, _>>()?;
        anyhow::ensure!(v.len() == 11, "{}: a line with {} fields", path.display(), v.len());
        let mut r = LossReport { total: v[1], vae_kl: v[9], dlow_kl: v[10], ..LossReport::default() };
        let w = &mut r.waypoints;
        (w.coverage_mean, w.coverage_max, w.end_mean, w.end_max) = (v[2], v[3], v[4], v[5]);
        (w.traversability_mean, w.traversability_max, w.diversity) = (v[6], v[7], v[8]);
        out.push((v[0] as usize, r));
    }
    Ok(out)
}
