//! `vltgs select`: ask a vision-language model to pick one of the numbered trajectories drawn on
//! an image, with the paper's prompt.

use super::seconds;
use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use vltgs_vlm::{
    CandidateId, HttpOptions, HttpSelector, ImageData, OfferedCandidate, ParseMode, ProviderConfig, ProviderKind,
    RetryPolicy, SelectionQuery, Selector, sniff_mime,
};

/// Arguments of `vltgs select`.
#[derive(Debug, clap::Args)]
#[command(after_help = "The image is the camera frame with the candidate trajectories drawn and numbered 0..=N-1,\n\
as `vltgs demo`, `vltgs plan` and the overlay library draw them.\n\
The key is read from --api-key-env, which must then be set (\"\" for none). Without it, the provider's\n\
usual variable (OPENAI_API_KEY, ANTHROPIC_API_KEY, GEMINI_API_KEY) is used only for the provider's\n\
public endpoint: a --base-url server gets no key unless one is named. Keys travel only over https,\n\
or over http to a loopback address. Answers are read by the strict rules (the {'trajectory': [n]}\n\
form) unless --lenient. Exit status 1 when no valid choice came back.")]
pub struct SelectArgs {
    /// The annotated image (PNG, JPEG, GIF or WebP).
    #[arg(long)]
    image: PathBuf,
    /// How many numbered trajectories the image shows (ids 0..=N-1).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=100))]
    candidates: u32,
    /// Goal distance of each candidate in id order, metres, comma-separated (only used by
    /// prompt templates with {distances} or {closest}; default: ordered as the ids).
    #[arg(long, value_delimiter = ',')]
    distances: Option<Vec<f64>>,
    /// The API protocol.
    #[arg(long, value_parser = parse_provider)]
    provider: ProviderKind,
    /// Base URL (default: the provider's public endpoint; e.g. http://localhost:8000/v1 for vLLM,
    /// http://localhost:11434 for Ollama).
    #[arg(long)]
    base_url: Option<String>,
    /// Model name.
    #[arg(long)]
    model: String,
    /// Environment variable holding the API key ("" for none).
    #[arg(long)]
    api_key_env: Option<String>,
    /// Also read prose answers ("trajectory 3", a lone number), not only {'trajectory': [n]}.
    #[arg(long)]
    lenient: bool,
    /// A TOML file with `template` and/or `system` (default: the paper's prompt).
    #[arg(long)]
    prompt: Option<PathBuf>,
    /// Output token limit.
    #[arg(long)]
    max_tokens: Option<u32>,
    /// Sampling temperature (default: the server's).
    #[arg(long)]
    temperature: Option<f64>,
    /// Limit for one HTTP attempt, seconds.
    #[arg(long, default_value_t = 10.0)]
    timeout_s: f64,
    /// Overall limit, retries included, seconds.
    #[arg(long, default_value_t = 20.0)]
    deadline_s: f64,
    /// Attempts in all on 429, 5xx and connection errors.
    #[arg(long, default_value_t = 4, value_parser = clap::value_parser!(u32).range(1..=20))]
    attempts: u32,
    /// Print exactly one JSON object: {"id", "latency_ms", "provider", "model", "raw_answer", "reasoning"}.
    #[arg(long)]
    json: bool,
}

fn parse_provider(s: &str) -> Result<ProviderKind, String> {
    s.parse::<ProviderKind>().map_err(|e| e.to_string())
}

fn read_image(path: &PathBuf) -> Result<ImageData> {
    let bytes = std::fs::read(path).with_context(|| format!("cannot read image {}", path.display()))?;
    let mime =
        sniff_mime(&bytes).with_context(|| format!("{} is not a PNG, JPEG, GIF or WebP image", path.display()))?;
    ImageData::new(bytes, mime).with_context(|| format!("image {}", path.display()))
}

fn candidates(args: &SelectArgs) -> Result<Vec<OfferedCandidate>> {
    let n = args.candidates as usize;
    let distances = match &args.distances {
        Some(d) if d.len() != n => bail!("--distances has {} values for {n} candidates", d.len()),
        Some(d) if d.iter().any(|x| !x.is_finite()) => bail!("--distances holds a value that is not a number"),
        Some(d) => d.clone(),
        // The overlay numbers candidates by goal distance: ordered as the ids.
        None => (0..args.candidates).map(|id| f64::from(id) + 1.0).collect(),
    };
    Ok((0..n)
        .zip(distances)
        .map(|(id, goal_distance_m)| OfferedCandidate { id: CandidateId::new(id), goal_distance_m })
        .collect())
}

/// Runs `vltgs select`.
pub fn run(args: &SelectArgs) -> Result<()> {
    let image = read_image(&args.image)?;
    let candidates = candidates(args)?;
    let prompt = super::load_prompt(args.prompt.as_deref())?;
    let mut config = ProviderConfig::for_endpoint(
        args.provider,
        args.model.clone(),
        args.base_url.as_deref(),
        args.api_key_env.as_deref(),
    )?;
    config.system = prompt.system().map(str::to_owned);
    config.max_tokens = args.max_tokens;
    config.temperature = args.temperature;
    let options = HttpOptions {
        request_timeout: seconds("timeout-s", args.timeout_s)?,
        retry: RetryPolicy { max_attempts: args.attempts, ..RetryPolicy::default() },
        use_system_proxy: true,
        parse: if args.lenient { ParseMode::Lenient } else { ParseMode::Strict },
    };
    let deadline = seconds("deadline-s", args.deadline_s)?;
    let selector = HttpSelector::new(config, options)?;
    let instruction = prompt.render(&candidates);
    let query = SelectionQuery::new(image, candidates, instruction)?;
    let selection = selector.select_within(&query, deadline).context("no valid trajectory choice came back")?;
    let latency_ms = selection.latency.as_secs_f64() * 1000.0;
    if args.json {
        let out = serde_json::json!({
            "id": selection.id.index(),
            "latency_ms": (latency_ms * 1000.0).round() / 1000.0,
            "provider": args.provider.as_str(),
            "model": args.model,
            "raw_answer": selection.raw_answer,
            "reasoning": selection.reasoning,
        });
        println!("{out}");
    } else {
        println!("trajectory {} ({latency_ms:.0} ms, {})", selection.id, selection.provider);
    }
    Ok(())
}
