//! `vltgs vlm-eval`: make the evaluation set of numbered overlays, and score selectors on it.

mod score;

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use vltgs_eval::vlm_eval::{SetFrame, SetMeta, SetSpec, frames_jsonl, make_set, meta_json, read_set, set_meta};
use vltgs_vlm::ProviderKind;

use score::score;

/// Arguments of `vltgs vlm-eval`.
#[derive(Debug, clap::Args)]
pub struct VlmEvalArgs {
    #[command(subcommand)]
    command: VlmEvalCommand,
}

#[derive(Debug, clap::Subcommand)]
enum VlmEvalCommand {
    /// Make the evaluation set (deterministic: the same files on every run).
    Make(MakeArgs),
    /// Score the offline selectors and, with --provider and --model, a model on a set.
    Run(RunArgs),
}

#[derive(Debug, clap::Args)]
#[command(
    after_help = "Writes <out>/set.json, <out>/frames.jsonl and <out>/images/<id>.jpg (schema: docs/VLM-EVAL.md)."
)]
struct MakeArgs {
    /// Output folder (created).
    #[arg(long)]
    out: PathBuf,
    /// The small set (2 scenes x 2 frames per scenario, 640-pixel images) instead of the full one.
    #[arg(long)]
    small: bool,
    /// Scenes per scenario (default: 10, or 2 with --small).
    #[arg(long)]
    scenes: Option<usize>,
    /// Frames per scene (default: 5, or 2 with --small).
    #[arg(long)]
    frames_per_scene: Option<usize>,
    /// Image width sent, pixels (default: 1024, or 640 with --small).
    #[arg(long)]
    max_width: Option<u32>,
    /// JPEG quality 1-100 (default: 85, or 80 with --small).
    #[arg(long)]
    jpeg_quality: Option<u8>,
    /// CVAE weights (default: the embedded weights).
    #[arg(long)]
    weights: Option<PathBuf>,
    /// Where the numbers go: `end` (each path's last point on the image, as the robot draws
    /// them) or `middle` (halfway along each visible line).
    #[arg(long, default_value = "end", value_parser = ["end", "middle"])]
    labels: String,
}

#[derive(Debug, clap::Args)]
#[command(
    after_help = "Always scores the heuristic, the learned selector (the walkable-ground model on each frame's camera\n\
image, re-rendered from its scene), the oracle (ground truth: a ceiling) and a random selector. With\n\
--provider and --model it also asks the model about every frame; answers are cached in\n\
<out>/answers/<provider>-<model>.jsonl and a rerun asks only the frames without a valid answer.\n\
Writes <out>/report.json, <out>/report.md and, for the model, <out>/wrong.png."
)]
struct RunArgs {
    /// The set folder (`vltgs vlm-eval make --out`).
    #[arg(long)]
    set: PathBuf,
    /// Output folder (default: <set>/results).
    #[arg(long)]
    out: Option<PathBuf>,
    /// The API protocol (openai, ollama, anthropic, gemini).
    #[arg(long, value_parser = parse_provider, requires = "model")]
    provider: Option<ProviderKind>,
    /// Model name.
    #[arg(long, requires = "provider")]
    model: Option<String>,
    /// Base URL (default: the provider's public endpoint).
    #[arg(long)]
    base_url: Option<String>,
    /// Environment variable with the API key ("" for none; default: the provider's usual variable,
    /// for its public endpoint only).
    #[arg(long)]
    api_key_env: Option<String>,
    /// A TOML prompt file with `template` and/or `system` (default: the paper's prompt).
    #[arg(long)]
    prompt: Option<PathBuf>,
    /// Read prose answers too (default: the strict rules the robot uses).
    #[arg(long)]
    lenient: bool,
    /// Questions in flight at once.
    #[arg(long, default_value_t = 4, value_parser = clap::value_parser!(u32).range(1..=64))]
    concurrency: u32,
    /// Time per question, retries included, seconds.
    #[arg(long, default_value_t = 30.0)]
    deadline_s: f64,
    /// Output token limit.
    #[arg(long)]
    max_tokens: Option<u32>,
    /// Seed of the random selector.
    #[arg(long, default_value_t = 0)]
    random_seed: u64,
}

fn parse_provider(s: &str) -> Result<ProviderKind, String> {
    s.parse::<ProviderKind>().map_err(|e| e.to_string())
}

/// Runs `vltgs vlm-eval`.
pub fn run(args: &VlmEvalArgs) -> Result<()> {
    match &args.command {
        VlmEvalCommand::Make(a) => make(a),
        VlmEvalCommand::Run(a) => score(a),
    }
}

fn make(args: &MakeArgs) -> Result<()> {
    let base = if args.small { SetSpec::small() } else { SetSpec::full() };
    let spec = SetSpec {
        scenes: args.scenes.unwrap_or(base.scenes),
        frames_per_scene: args.frames_per_scene.unwrap_or(base.frames_per_scene),
        max_width: args.max_width.unwrap_or(base.max_width),
        jpeg_quality: args.jpeg_quality.unwrap_or(base.jpeg_quality),
        labels: if args.labels == "middle" { vltgs_overlay::LabelAt::Middle } else { vltgs_overlay::LabelAt::End },
        ..base
    };
    let cvae = match &args.weights {
        Some(p) => vltgs_cvae::Generator::load(p).with_context(|| format!("CVAE weights {}", p.display()))?,
        None => vltgs_cvae::Generator::embedded().context("the embedded CVAE weights")?,
    };
    let frames = make_set(&spec, &cvae)?;
    let images = args.out.join("images");
    std::fs::create_dir_all(&images).with_context(|| format!("cannot create {}", images.display()))?;
    for f in &frames {
        write(&args.out.join(&f.record.image), &f.jpeg)?;
    }
    write(&args.out.join("frames.jsonl"), frames_jsonl(&frames).as_bytes())?;
    write(&args.out.join("set.json"), meta_json(&set_meta(&spec, &cvae, frames.len())).as_bytes())?;
    let matter = frames.iter().filter(|f| f.record.matters).count();
    println!("{} frames ({matter} where the choice matters) in {}", frames.len(), args.out.display());
    Ok(())
}

fn write(path: &Path, bytes: &[u8]) -> Result<()> {
    std::fs::write(path, bytes).with_context(|| format!("cannot write {}", path.display()))
}

/// Reads `set.json` and `frames.jsonl` of the set folder `dir`.
fn read_set_dir(dir: &Path) -> Result<(SetMeta, Vec<SetFrame>)> {
    let read = |name: &str, hint: &str| {
        let p = dir.join(name);
        std::fs::read_to_string(&p).with_context(|| format!("cannot read {}{hint}", p.display()))
    };
    let (meta, frames) = (read("set.json", " (not a set?)")?, read("frames.jsonl", "")?);
    read_set(&meta, &frames).with_context(|| format!("set {}", dir.display()))
}

fn slug(s: &str) -> String {
    s.chars().map(|c| if c.is_ascii_alphanumeric() || "-_.".contains(c) { c } else { '_' }).collect()
}
