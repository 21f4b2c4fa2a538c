//! `vltgs demo`: the whole VL-TGS pipeline on the four fixture scenes, offline by default.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::{Context, Result};
use vltgs_cvae::Generator;
use vltgs_eval::demo::{Scene, run_scene, summary_table};
use vltgs_husky::{Perception, Profile, SelectorProfile, SelectorProvider, selector_setup};
use vltgs_io::sim::scene::SCENARIOS;
use vltgs_vlm::PromptTemplate;

/// Flags that swap the profile's selector for a real VLM.
#[derive(Debug, Clone, clap::Args)]
pub struct VlmArgs {
    /// Base URL of a VLM server (e.g. http://localhost:8000/v1; default: the provider's public endpoint).
    #[arg(long, requires = "vlm_model")]
    pub vlm_base_url: Option<String>,
    /// Model name for the VLM (asks a real VLM instead of the offline heuristic).
    #[arg(long)]
    pub vlm_model: Option<String>,
    /// API protocol: openai (vLLM, llama.cpp, LM Studio too), ollama, anthropic, gemini.
    #[arg(long, default_value = "openai")]
    pub vlm_provider: SelectorProvider,
    /// Environment variable with the VLM's API key ("" for none; default: the provider's usual
    /// variable, for its public endpoint only).
    #[arg(long, requires = "vlm_model")]
    pub vlm_api_key_env: Option<String>,
}

impl VlmArgs {
    /// Puts the VLM into the profile when a model is named.
    pub fn apply(&self, profile: &mut Profile) -> Result<()> {
        if let Some(model) = &self.vlm_model {
            profile.selector = SelectorProfile {
                provider: self.vlm_provider,
                model: model.clone(),
                base_url: self.vlm_base_url.clone().unwrap_or_default(),
                api_key_env: self.vlm_api_key_env.clone(),
                ..profile.selector.clone()
            };
            profile.validate()?;
        }
        Ok(())
    }
}

/// Reads `--profile` or gives the Husky.
pub fn load_profile(path: Option<&PathBuf>) -> Result<Profile> {
    Ok(match path {
        Some(p) => Profile::load(p)?,
        None => Profile::husky(),
    })
}

/// Arguments of `vltgs demo`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Offline by default: the selector is the shortest-to-goal heuristic (candidate 0), and the\n\
ground-truth oracle's pick is shown beside it. With --vlm-base-url and --vlm-model a real\n\
vision-language model picks (the key comes from --vlm-api-key-env, or from OPENAI_API_KEY /\n\
ANTHROPIC_API_KEY / GEMINI_API_KEY for the provider's public endpoint only). Writes <out>/<scenario>/{camera.png, sent.jpg, topdown.png} and <out>/summary.md.")]
pub struct DemoArgs {
    /// Output directory.
    #[arg(long, default_value = "vltgs-demo")]
    out: PathBuf,
    /// Directory of the scene recordings (default: the repository's fixtures/scenes).
    #[arg(long)]
    scenes: Option<PathBuf>,
    #[command(flatten)]
    vlm: VlmArgs,
    /// A robot profile TOML (default: the Husky).
    #[arg(long)]
    profile: Option<PathBuf>,
}

/// Runs `vltgs demo`.
pub fn run(args: &DemoArgs) -> Result<()> {
    let started = Instant::now();
    let mut profile = load_profile(args.profile.as_ref())?;
    args.vlm.apply(&mut profile)?;
    let setup = selector_setup(&profile)?;
    let selector = setup.selector;
    let budget = Duration::from_secs_f64(profile.selector.deadline_s);
    let generator =
        Arc::new(profile.apply_lidar(Generator::embedded().context("cannot load the embedded trajectory generator")?)?);
    let mut perception = Perception::new(generator, &profile, PromptTemplate::default())?.with_learned(setup.learned);
    let scenes = args
        .scenes
        .clone()
        .unwrap_or_else(|| PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/scenes")));
    std::fs::create_dir_all(&args.out).with_context(|| format!("cannot create {}", args.out.display()))?;
    let offline = profile.selector.provider.is_offline();
    println!(
        "selector: {}{}",
        selector.name(),
        if offline { " (offline: shortest path to the goal, no VLM)" } else { "" }
    );
    let mut results = Vec::new();
    for kind in SCENARIOS {
        let path = scenes.join(format!("{}.mcap", kind.name()));
        let mut scene = Scene::open(&path).with_context(|| {
            format!("cannot read scene {} (pass --scenes DIR with the repository's fixtures/scenes)", path.display())
        })?;
        let out = args.out.join(kind.name());
        let r = run_scene(&mut scene, &mut perception, selector.as_ref(), budget, &out)
            .with_context(|| format!("scenario {}", kind.name()))?;
        match &r.answer {
            Ok(a) => println!(
                "{:<18} {} candidates ({} in view), {} picked {} in {:.0} ms{}",
                r.name,
                r.prepared.candidates.len(),
                r.prepared.overlay.visible_numbers().len(),
                r.selector,
                a.id,
                a.latency.as_secs_f64() * 1e3,
                if a.raw_answer.is_empty() { String::new() } else { format!(", answer {:?}", a.raw_answer) }
            ),
            Err(e) => println!("{:<18} {} failed ({e}); heuristic fallback {:?}", r.name, r.selector, r.chosen),
        }
        results.push(r);
    }
    let table = summary_table(&results);
    let summary = args.out.join("summary.md");
    std::fs::write(&summary, &table).with_context(|| format!("cannot write {}", summary.display()))?;
    println!("\n{table}");
    println!("pictures: {}/<scenario>/camera.png, sent.jpg, topdown.png", args.out.display());
    println!("summary:  {}", summary.display());
    println!("done in {:.1} s", started.elapsed().as_secs_f64());
    Ok(())
}
