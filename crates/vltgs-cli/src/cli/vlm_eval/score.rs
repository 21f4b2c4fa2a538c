//! `vltgs vlm-eval run`: score the offline selectors and, with a provider and a model, a VLM on
//! a set, asking only the frames its answer cache lacks.

use std::io::Write;
use std::sync::Mutex;

use anyhow::{Context, Result};
use vltgs_eval::vlm_eval::{
    OfflineSelector, SetFrame, ask_all, contact_sheet, learned_answers, offline_answers, read_answers, report_markdown,
    score_answers, split_by_cache,
};
use vltgs_vlm::{HttpOptions, HttpSelector, ParseMode, ProviderConfig, RetryPolicy};

use super::{RunArgs, read_set_dir, slug, write};

pub(super) fn score(args: &RunArgs) -> Result<()> {
    let (meta, set) = read_set_dir(&args.set)?;
    let out = args.out.clone().unwrap_or_else(|| args.set.join("results"));
    std::fs::create_dir_all(&out).with_context(|| format!("cannot create {}", out.display()))?;
    let mut options = vec![
        ("set".to_string(), args.set.display().to_string()),
        ("images".to_string(), format!("{} px wide, JPEG quality {}", meta.spec.max_width, meta.spec.jpeg_quality)),
        (
            "numbers".to_string(),
            match meta.spec.labels {
                vltgs_overlay::LabelAt::End => "at the last point of each path in view, 0..m without gaps",
                vltgs_overlay::LabelAt::Middle => "halfway along each path in view, 0..m without gaps",
            }
            .into(),
        ),
        ("generator".to_string(), meta.generator.clone()),
    ];
    let mut rows = vec![
        score_answers("heuristic", &set, &offline_answers(&set, OfflineSelector::Heuristic)),
        score_answers("oracle (ground truth)", &set, &offline_answers(&set, OfflineSelector::Oracle)),
        score_answers("random", &set, &offline_answers(&set, OfflineSelector::Random(args.random_seed))),
    ];
    // the learned selector reads each frame's camera image, re-rendered from its scene
    let model = vltgs_walkable::WalkableModel::embedded().context("cannot load the shipped walkable-ground weights")?;
    let learned = learned_answers(&set, &meta, &model).context("the learned selector on the set")?;
    rows.insert(1, score_answers("learned", &set, &learned));
    let mut wrong = None;
    if let (Some(kind), Some(model)) = (args.provider, &args.model) {
        let prompt = crate::cli::load_prompt(args.prompt.as_deref())?;
        options.push(("prompt".into(), args.prompt.as_ref().map_or("the paper's".into(), |p| p.display().to_string())));
        options.push(("answers read".into(), if args.lenient { "lenient rules" } else { "strict rules" }.into()));
        let deadline = crate::cli::seconds("deadline-s", args.deadline_s)?;
        options
            .push(("deadline per question".into(), format!("{} s, concurrency {}", args.deadline_s, args.concurrency)));
        let mut config =
            ProviderConfig::for_endpoint(kind, model.clone(), args.base_url.as_deref(), args.api_key_env.as_deref())?;
        config.system = prompt.system().map(str::to_owned);
        config.max_tokens = args.max_tokens;
        let options_http = HttpOptions {
            request_timeout: deadline,
            retry: RetryPolicy::default(),
            use_system_proxy: true,
            parse: if args.lenient { ParseMode::Lenient } else { ParseMode::Strict },
        };
        let selector = HttpSelector::new(config, options_http)?;
        let name = format!("{kind}:{model}");
        let cache_dir = out.join("answers");
        std::fs::create_dir_all(&cache_dir).with_context(|| format!("cannot create {}", cache_dir.display()))?;
        let cache_path = cache_dir.join(format!("{}.jsonl", slug(&format!("{kind}-{model}"))));
        // No cache yet is an empty cache.
        let cached = read_answers(&std::fs::read_to_string(&cache_path).unwrap_or_default());
        let (mut answers, todo) = split_by_cache(&set, cached);
        let done = answers.len();
        let todo: Vec<(SetFrame, Vec<u8>)> = todo
            .into_iter()
            .map(|f| {
                let p = args.set.join(&f.image);
                std::fs::read(&p).map(|b| (f.clone(), b)).with_context(|| format!("cannot read {}", p.display()))
            })
            .collect::<Result<_>>()?;
        eprintln!("{name}: {done} frames cached, asking {}", todo.len());
        let file = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&cache_path)
            .with_context(|| format!("cannot open {}", cache_path.display()))?;
        let file = Mutex::new(file);
        let fresh = ask_all(&todo, &selector, &prompt, deadline, args.concurrency as usize, &|a| {
            if let (Ok(line), Ok(mut f)) = (serde_json::to_string(a), file.lock()) {
                let _ = writeln!(f, "{line}");
            }
        });
        answers.extend(fresh);
        rows.push(score_answers(&name, &set, &answers));
        let image = |f: &SetFrame| image::open(args.set.join(&f.image)).ok().map(|i| i.to_rgb8());
        wrong = contact_sheet(&set, &answers, &image, 24);
    }
    let report = serde_json::json!({"set": meta, "options": options, "rows": rows});
    write(&out.join("report.json"), format!("{}\n", serde_json::to_string_pretty(&report)?).as_bytes())?;
    let md = report_markdown(&rows, &options);
    write(&out.join("report.md"), md.as_bytes())?;
    if let Some(sheet) = wrong {
        let p = out.join("wrong.png");
        sheet.save(&p).with_context(|| format!("cannot write {}", p.display()))?;
    }
    print!("{md}");
    Ok(())
}
