//! `vltgs bench-nav`: the paper's Table I and ablations on the simulator (`vltgs-eval`).

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use indicatif::{ProgressBar, ProgressStyle};
use vltgs_candidates::ClearanceConfig;
use vltgs_eval::{
    BenchConfig, OdometryModel, Protocol, SelectorKind, VlmSetup, markdown_table, paper_methods, render_figure,
    run_benchmark,
};
use vltgs_sim::{ScenarioKind, WorldConfig};
use vltgs_vlm::{HttpOptions, HttpSelector, ParseMode, PromptTemplate, ProviderConfig, ProviderKind, RetryPolicy};

/// Arguments of `vltgs bench-nav`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Writes DIR/results.json (per method and scenario: frames, failures by cause, fallbacks, the\n\
means over all frames (a failure counted as stopping) and over the answered ones, and every\n\
per-frame record), DIR/table.md (laid out like the paper's Table I, then failures, candidates in\n\
view, candidate ceilings, improvements between rows with the same selector, and both ablations)\n\
and DIR/figure_<scenario>.png. Every row names its selector; oracle rows read the ground truth and\n\
are ceilings. A scene is a seed (below 1,000,000, the training split); a frame is a pose along the\n\
scene's reference path; a repetition asks every method again. docs/BENCHMARK.md explains.")]
pub struct BenchNavArgs {
    /// Output directory (created).
    #[arg(long)]
    out: PathBuf,
    /// Frames per scene.
    #[arg(long, default_value_t = 20)]
    frames: usize,
    /// Scenes (seeds) per scenario.
    #[arg(long, default_value_t = 5)]
    scenes: usize,
    /// Repetitions: how often every method is asked on each frame (a VLM at temperature > 0
    /// answers differently; random generators draw anew).
    #[arg(long, default_value_t = 1)]
    reps: usize,
    /// Seed of the first scene (scene r uses first-seed + r).
    #[arg(long, default_value_t = 1)]
    first_seed: u64,
    /// Selector of the PIVOT, CoNVOI, VL-TGS and ablation rows: heuristic, learned (the
    /// walkable-ground model on the camera image), oracle (the ground-truth ceiling) or vlm
    /// (needs --vlm-base-url).
    #[arg(long, default_value = "heuristic")]
    selector: SelectorKind,
    /// Pool with the simulator's exact poses instead of the default noisy wheel/IMU odometry.
    #[arg(long)]
    exact_odometry: bool,
    /// Run the LiDAR clearance step on every CVAE generation (the profile's
    /// `candidates.lidar_clearance`; off by default, as in the live loop).
    #[arg(long)]
    clearance: bool,
    /// The walkable-ground model's weights for `--selector learned` (`vltgs walkable-train`'s
    /// walkable.bpk; default: the shipped weights).
    #[arg(long)]
    walkable_weights: Option<PathBuf>,
    /// PIVOT's selection rounds (1: the paper's ablation without iterative refit; 3: PIVOT's refit).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=10))]
    pivot_rounds: u32,
    /// Scenarios, comma-separated (default: flower_bed,curb,crosswalk,corner).
    #[arg(long, value_delimiter = ',')]
    scenarios: Option<Vec<String>>,
    /// Frame of the first repetition drawn in each figure.
    #[arg(long, default_value_t = 0)]
    figure_frame: usize,
    /// A CVAE weight file (default: the embedded weights, `Generator::embedded()`).
    #[arg(long)]
    weights: Option<PathBuf>,
    /// A VLM's base URL (e.g. http://localhost:8000/v1): adds a `VL-TGS (vlm: MODEL)` row, and lets --selector vlm run.
    #[arg(long)]
    vlm_base_url: Option<String>,
    /// The VLM's API protocol.
    #[arg(long, default_value = "openai", value_parser = parse_provider)]
    vlm_provider: ProviderKind,
    /// The VLM's model name.
    #[arg(long, default_value = "gpt-4o")]
    vlm_model: String,
    /// Environment variable holding the VLM's API key (none: the provider's usual variable, and
    /// only when --vlm-base-url is its public endpoint; else no key, for local servers).
    #[arg(long)]
    vlm_api_key_env: Option<String>,
    /// Time allowed per VLM answer, retries included, seconds.
    #[arg(long, default_value_t = 30.0)]
    vlm_deadline_s: f64,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

fn parse_provider(s: &str) -> Result<ProviderKind, String> {
    s.parse::<ProviderKind>().map_err(|e| e.to_string())
}

fn scenarios(names: &Option<Vec<String>>) -> Result<Vec<ScenarioKind>> {
    let Some(names) = names else { return Ok(ScenarioKind::BENCHMARK.to_vec()) };
    names
        .iter()
        .map(|n| {
            let kind: ScenarioKind = n.parse()?;
            if !ScenarioKind::BENCHMARK.contains(&kind) {
                bail!("scenario '{n}' is not a benchmark scenario (flower_bed, curb, crosswalk or corner)");
            }
            Ok(kind)
        })
        .collect()
}

fn vlm(args: &BenchNavArgs) -> Result<Option<VlmSetup>> {
    let Some(url) = &args.vlm_base_url else {
        if args.selector == SelectorKind::Vlm {
            bail!("--selector vlm needs --vlm-base-url");
        }
        return Ok(None);
    };
    let deadline = super::seconds("vlm-deadline-s", args.vlm_deadline_s)?;
    let config = ProviderConfig::for_endpoint(
        args.vlm_provider,
        args.vlm_model.clone(),
        Some(url),
        args.vlm_api_key_env.as_deref(),
    )?;
    let options = HttpOptions {
        request_timeout: deadline,
        retry: RetryPolicy::default(),
        use_system_proxy: true,
        parse: ParseMode::Strict,
    };
    let selector = HttpSelector::new(config, options)?;
    Ok(Some(VlmSetup { selector: Arc::new(selector), prompt: PromptTemplate::default(), deadline }))
}

/// Runs `vltgs bench-nav`.
pub fn run(args: &BenchNavArgs) -> Result<()> {
    let vlm = vlm(args)?;
    let protocol = Protocol {
        scenarios: scenarios(&args.scenarios)?,
        frames: args.frames,
        scenes: args.scenes,
        reps: args.reps,
        first_seed: args.first_seed,
        odometry: if args.exact_odometry { OdometryModel::Exact } else { OdometryModel::default() },
        ..Protocol::default()
    };
    protocol.validate()?;
    let (cvae, weights) = match &args.weights {
        Some(p) => (
            vltgs_cvae::Generator::load(p).with_context(|| format!("CVAE weights {}", p.display()))?,
            p.display().to_string(),
        ),
        None => (vltgs_cvae::Generator::embedded().context("the embedded CVAE weights")?, "embedded".to_string()),
    };
    let vlm_model = vlm.as_ref().map(|_| args.vlm_model.clone());
    let config = BenchConfig {
        methods: paper_methods(args.selector, args.pivot_rounds as usize, vlm_model.as_deref()),
        protocol,
        selector: args.selector,
        vlm_model,
        figure_frame: args.figure_frame,
        world: WorldConfig::default(),
        clearance: args.clearance.then(ClearanceConfig::default),
        learned: match &args.walkable_weights {
            Some(p) => Some(std::sync::Arc::new(
                vltgs_walkable::WalkableModel::load(p).with_context(|| format!("walkable weights {}", p.display()))?,
            )),
            None => None,
        },
    };
    std::fs::create_dir_all(&args.out).with_context(|| format!("cannot create {}", args.out.display()))?;
    let total = config.protocol.scenarios.len() * config.protocol.scenes * config.protocol.frames;
    let bar = if args.quiet { ProgressBar::hidden() } else { ProgressBar::new(total as u64) };
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} frames  {elapsed_precise} ETA {eta_precise}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let started = Instant::now();
    let report = run_benchmark(&config, &cvae, vlm.as_ref(), &|done, _| bar.set_position(done as u64))?;
    bar.finish_and_clear();
    let wall_s = started.elapsed().as_secs_f64();

    let mut json = serde_json::to_value(&report)?;
    json["weights"] = serde_json::json!(weights);
    json["cvae_parameters"] = serde_json::json!(cvae.parameter_count());
    json["pivot_rounds"] = serde_json::json!(args.pivot_rounds);
    json["lidar_clearance"] = serde_json::json!(args.clearance);
    json["vlm"] = serde_json::json!(vlm.as_ref().map(|v| v.selector.name()));
    json["wall_s"] = serde_json::json!((wall_s * 10.0).round() / 10.0);
    json["threads"] = serde_json::json!(rayon::current_num_threads());
    let path = args.out.join("results.json");
    std::fs::write(&path, serde_json::to_string_pretty(&json)?)
        .with_context(|| format!("cannot write {}", path.display()))?;
    let mut table = markdown_table(&report);
    table.push_str(&format!(
        "\nCVAE weights: {weights}. PIVOT rounds: {}. Wall time {wall_s:.0} s on {} threads.\n",
        args.pivot_rounds,
        rayon::current_num_threads()
    ));
    let path = args.out.join("table.md");
    std::fs::write(&path, &table).with_context(|| format!("cannot write {}", path.display()))?;
    for fig in &report.figures {
        let path = args.out.join(format!("figure_{}.png", fig.frame.frame.scenario.name()));
        render_figure(fig)?.save(&path).with_context(|| format!("cannot write {}", path.display()))?;
    }
    print!("{table}");
    println!("wrote {}", args.out.display());
    Ok(())
}
