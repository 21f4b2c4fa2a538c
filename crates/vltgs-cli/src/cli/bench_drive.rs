//! `vltgs bench-drive`: the paper's Table II (closed loop) on the simulator.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use vltgs_cvae::Generator;
use vltgs_eval::closed_loop::{
    BenchDrive, BenchDriveResults, DriveMethod, DriveSettings, OracleRanking, Protocol, RouteSpec,
    cause_table_markdown, default_routes, route_picture, table_markdown,
};
use vltgs_husky::build_selector;

use super::demo::{VlmArgs, load_profile};

/// Arguments of `vltgs bench-drive`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Every method drives every route from its start to its goal (given as a GPS fix), with the\n\
20 Hz DWA and its selector as in `vltgs drive`. Methods: mtg (MTG: the current generation, all\n\
candidates, shortest to goal), heuristic (VL-TGS with the shortest-to-goal selector), learned\n\
(VL-TGS with the walkable-ground model's pick on the camera image, offline), oracle\n\
(VL-TGS with the ground-truth ceiling; reads the simulator's maps), convoi (the CoNVOI-style\n\
baseline: marks on rings joined by straight lines, shortest to goal), and a VLM row when\n\
--vlm-model is given. Writes DIR/table.md, DIR/causes.md (every failure and non-arrival by cause),\n\
DIR/results.json, DIR/traces/<route>-seed<n>-<method>.json (every decision) and\n\
DIR/routes/<route>-seed<n>.png (every method's trace). docs/BENCHMARK.md explains.")]
pub struct BenchDriveArgs {
    /// Output directory (created).
    #[arg(long)]
    out: PathBuf,
    /// Seeds per route: seeds first-seed .. first-seed + seeds - 1.
    #[arg(long, default_value_t = 5)]
    seeds: u64,
    /// Seed of the first world.
    #[arg(long, default_value_t = 0)]
    first_seed: u64,
    /// Routes, comma-separated: a scenario (its whole route) or <scenario>-<metres>m (default:
    /// paper_route,campus-100m,flower_bed,curb,crosswalk,corner).
    #[arg(long, value_delimiter = ',')]
    routes: Option<Vec<String>>,
    /// Methods, comma-separated, of mtg, heuristic, oracle, convoi (a VLM row is added with
    /// --vlm-model).
    #[arg(long, value_delimiter = ',', default_value = "mtg,heuristic,oracle")]
    methods: Vec<String>,
    /// Modelled selector latency, seconds of simulated time.
    #[arg(long, default_value_t = 2.0)]
    latency_s: f64,
    /// How failures are counted: no-help (protocol a: counted, the drive goes on) or
    /// interventions (protocol b, the paper's: an operator puts the robot back on the route).
    #[arg(long, default_value = "no-help")]
    protocol: String,
    /// How the ground-truth oracle ranks: progress (progress along the route less the metres
    /// off it and off walkable ground, one cost), route (traversability, then progress along
    /// the route: the default until 24 December) or frechet (traversability, then Fréchet
    /// distance: the oracle before issue 32).
    #[arg(long, default_value = "progress")]
    oracle_ranking: String,
    /// A robot profile TOML (default: the Husky).
    #[arg(long)]
    profile: Option<PathBuf>,
    /// Do not write the route pictures.
    #[arg(long)]
    no_pictures: bool,
    #[command(flatten)]
    vlm: VlmArgs,
}

fn methods(args: &BenchDriveArgs) -> Result<Vec<DriveMethod>> {
    let mut out = Vec::new();
    for m in &args.methods {
        out.push(match m.trim() {
            "mtg" => DriveMethod::MtgHeuristic,
            "heuristic" => DriveMethod::VltgsHeuristic,
            "oracle" => DriveMethod::VltgsOracle,
            "learned" => DriveMethod::VltgsLearned,
            "convoi" => DriveMethod::ConvoiHeuristic,
            other => bail!("unknown method {other:?} in --methods (mtg, heuristic, learned, oracle, convoi)"),
        });
    }
    if let Some(model) = &args.vlm.vlm_model {
        let mut profile = load_profile(args.profile.as_ref())?;
        args.vlm.apply(&mut profile)?;
        let selector = build_selector(&profile.selector)?;
        out.push(DriveMethod::Selector { label: format!("vlm: {model}"), selector: Arc::from(selector) });
    }
    if out.is_empty() {
        bail!("no method to run: --methods is empty and no --vlm-model was given");
    }
    Ok(out)
}

/// Runs `vltgs bench-drive`.
pub fn run(args: &BenchDriveArgs) -> Result<()> {
    let started = Instant::now();
    if args.seeds == 0 {
        bail!("--seeds must be at least 1");
    }
    let seeds: Vec<u64> = (0..args.seeds).map(|k| args.first_seed + k).collect();
    let routes = match &args.routes {
        None => default_routes(&seeds),
        Some(names) => {
            let mut routes = Vec::new();
            for name in names {
                for &seed in &seeds {
                    routes.push(RouteSpec::parse(name, seed).with_context(|| format!("--routes {name:?}"))?);
                }
            }
            routes
        }
    };
    let methods = methods(args)?;
    let profile = load_profile(args.profile.as_ref())?;
    let generator = Arc::new(Generator::embedded().context("cannot load the embedded trajectory generator")?);
    let protocol = match args.protocol.trim() {
        "no-help" | "a" => Protocol::NoHelp,
        "interventions" | "b" => Protocol::Interventions,
        other => bail!("unknown --protocol {other:?} (no-help, interventions)"),
    };
    let oracle = match args.oracle_ranking.trim() {
        "route" => OracleRanking::Route,
        "progress" => OracleRanking::Progress,
        "frechet" => OracleRanking::Frechet,
        other => bail!("unknown --oracle-ranking {other:?} (route, progress, frechet)"),
    };
    let settings = DriveSettings { latency_s: args.latency_s, protocol, oracle, ..DriveSettings::default() };
    let bench = BenchDrive::new(profile, generator).with_settings(settings)?;
    println!("{} routes x {} methods = {} drives", routes.len(), methods.len(), routes.len() * methods.len());
    let runs = bench.run(&routes, &methods, |r| println!("{}", r.line()))?;
    std::fs::create_dir_all(&args.out).with_context(|| format!("cannot create {}", args.out.display()))?;
    if !args.no_pictures {
        let dir = args.out.join("routes");
        std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
        for route in &routes {
            let (world, _) = bench.world(route)?;
            let these: Vec<_> = runs.iter().filter(|r| r.route == route.name && r.seed == route.seed).collect();
            let path = dir.join(format!("{}-seed{}.png", route.name, route.seed));
            route_picture(&world, &these)?.save(&path).with_context(|| format!("cannot write {}", path.display()))?;
        }
    }
    let dir = args.out.join("traces");
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    for r in &runs {
        let slug: String =
            r.method.chars().map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_lowercase() } else { '_' }).collect();
        let path = dir.join(format!("{}-seed{}-{}.json", r.route, r.seed, slug.trim_matches('_')));
        std::fs::write(&path, serde_json::to_string(&r.decision_trace)?)
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    let causes = cause_table_markdown(&runs);
    let results = BenchDriveResults::new(*bench.settings(), routes, runs);
    let table = table_markdown(&results.summaries, bench.settings());
    std::fs::write(args.out.join("table.md"), &table).context("cannot write table.md")?;
    std::fs::write(args.out.join("causes.md"), &causes).context("cannot write causes.md")?;
    println!("{causes}");
    std::fs::write(args.out.join("results.json"), serde_json::to_string_pretty(&results)?)
        .context("cannot write results.json")?;
    println!("{table}");
    println!("wrote {} in {:.0} s", args.out.display(), started.elapsed().as_secs_f64());
    Ok(())
}
