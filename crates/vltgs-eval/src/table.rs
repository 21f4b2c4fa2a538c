//! `table.md`: the report laid out like the paper's Table I, then what the means hide (failures,
//! candidates offered, candidate ceilings), the improvements and the ablations.

use std::fmt::Write;

use crate::STOP_HORIZON_M;
use crate::summary::{BenchReport, CANDIDATE_CEILING_TRAVERSABILITY, Cell};

fn title(s: &str) -> String {
    match s {
        "flower_bed" => "Flower bed".into(),
        "curb" => "Curb".into(),
        "crosswalk" => "Crosswalk".into(),
        "corner" => "Corner".into(),
        other => other.to_string(),
    }
}

/// Metric rows: all-frames means (a failure counted as stopping) or, with `answered`, the means
/// over the answered frames.
fn rows(report: &BenchReport, methods: &[String], answered: bool, out: &mut String) {
    let _ = write!(out, "| Metric | Method | Input |");
    for s in &report.scenarios {
        let _ = write!(out, " {} |", title(s));
    }
    let _ = writeln!(out, " Average |");
    let _ = writeln!(out, "|---|---|---|{}---|", "---|".repeat(report.scenarios.len()));
    for (metric, frechet) in [("Traversability (%) ↑", false), ("Fréchet distance (m) ↓", true)] {
        for name in methods {
            let Some(info) = report.methods.iter().find(|m| &m.name == name) else { continue };
            let _ = write!(out, "| {metric} | {name} | {} |", info.input);
            let mut means = Vec::new();
            for s in &report.scenarios {
                let sm = report.cell(name, s).map(|c| match (answered, frechet) {
                    (false, false) => c.traversability_pct,
                    (false, true) => c.frechet_m,
                    (true, false) => c.answered_traversability_pct,
                    (true, true) => c.answered_frechet_m,
                });
                match sm {
                    Some(sm) if sm.n > 0 => {
                        let _ = write!(out, " {:.2} ± {:.2} |", sm.mean, sm.std);
                        means.push(sm.mean);
                    }
                    _ => {
                        let _ = write!(out, " – |");
                    }
                }
            }
            if means.len() == report.scenarios.len() {
                let _ = writeln!(out, " {:.2} |", means.iter().sum::<f64>() / means.len() as f64);
            } else {
                let _ = writeln!(out, " – |");
            }
        }
    }
}

/// A method x scenario table of one figure per cell (`–` where `cell` gives none).
fn per_scenario(report: &BenchReport, methods: &[String], cell: impl Fn(&Cell) -> Option<String>, out: &mut String) {
    let _ = write!(out, "| Method |");
    for s in &report.scenarios {
        let _ = write!(out, " {} |", title(s));
    }
    let _ = writeln!(out, "\n|---|{}", "---|".repeat(report.scenarios.len()));
    for name in methods {
        let _ = write!(out, "| {name} |");
        for s in &report.scenarios {
            let v = report.cell(name, s).and_then(&cell).unwrap_or_else(|| "–".into());
            let _ = write!(out, " {v} |");
        }
        let _ = writeln!(out);
    }
}

fn failures(c: &Cell) -> String {
    let mut s = format!("{}/{}", c.answered, c.frames);
    if c.failures > 0 {
        let causes: Vec<String> = c.failures_by_cause.iter().map(|(k, n)| format!("{k} {n}")).collect();
        let _ = write!(s, " ({}; {} fallbacks)", causes.join(", "), c.fallbacks);
    }
    s
}

fn improvements(report: &BenchReport, ours: &str, baselines: &[String], out: &mut String) {
    let found: Vec<_> = baselines.iter().filter_map(|b| report.improvement(ours, b)).collect();
    if found.is_empty() {
        let _ = writeln!(out, "(no row with the same selector to compare with)");
        return;
    }
    let _ = writeln!(out, "| {ours} over | Traversability | Fréchet distance |");
    let _ = writeln!(out, "|---|---|---|");
    for i in &found {
        let _ = writeln!(out, "| {} | {:+.2} % | {:+.2} % |", i.baseline, i.traversability_pct, i.frechet_pct);
    }
    if found.len() > 1 {
        let n = found.len() as f64;
        let t = found.iter().map(|i| i.traversability_pct).sum::<f64>() / n;
        let f = found.iter().map(|i| i.frechet_pct).sum::<f64>() / n;
        let _ = writeln!(out, "| mean | {t:+.2} % | {f:+.2} % |");
    }
}

/// The markdown of `table.md`.
pub fn markdown_table(report: &BenchReport) -> String {
    let mut out = String::new();
    let label = &report.selector_label;
    let frames = report.only_frames.as_ref().map_or(report.frames, |f| f.len());
    let _ = writeln!(
        out,
        "## Table I (simulator): {} frames x {} scenes (seeds {}..={}) x {} repetition{} per scenario; image rows selected by: {label}\n",
        frames,
        report.seeds.len(),
        report.seeds.first().copied().unwrap_or(0),
        report.seeds.last().copied().unwrap_or(0),
        report.reps,
        if report.reps == 1 { "" } else { "s" },
    );
    let main = &report.main_rows;
    rows(report, main, false, &mut out);
    let n = frames * report.seeds.len() * report.reps;
    let _ = writeln!(
        out,
        "\nMean ± sample std over the {n} frames of each scenario (a failed frame counts as the robot stopping: 0 % traversable, Fréchet distance to the reference's first {STOP_HORIZON_M:.0} m); Average = mean of the scenario means. Both metrics over the same arc length from the robot (the shorter of path and reference). Each row names who chose; an `oracle` row reads the ground truth: a ceiling, not a method. Pooling odometry: {}.\n",
        report.odometry
    );
    let every: Vec<String> = report.methods.iter().map(|m| m.name.clone()).collect();
    let _ = writeln!(out, "### Frames answered / run (failures by cause; fallbacks the live loop would drive)\n");
    per_scenario(report, &every, |c| Some(failures(c)), &mut out);
    let _ = writeln!(out, "\n### Means over the answered frames only\n");
    rows(report, main, true, &mut out);
    let _ = writeln!(out, "\n### Mean compared length, m (answered frames)\n");
    per_scenario(report, main, |c| (c.answered > 0).then(|| format!("{:.1}", c.compared_length_m.mean)), &mut out);
    let _ = writeln!(
        out,
        "\n### Candidates per frame: offered to the selector (in the camera's view for image rows) / generated\n"
    );
    per_scenario(
        report,
        &every,
        |c| c.candidates_mean.is_finite().then(|| format!("{:.1} / {:.1}", c.offered_mean, c.candidates_mean)),
        &mut out,
    );
    let _ = writeln!(
        out,
        "\n### Candidate sets: share of frames whose offered candidates hold a path of ≥ {:.0} % semantic traversability (what a perfect selector could pick); in brackets, over every candidate generated, offered or not (for image rows, those outside the camera's view too)\n",
        100.0 * CANDIDATE_CEILING_TRAVERSABILITY
    );
    let mut generators = main.clone();
    generators.extend(report.generator_ablation.iter().filter(|n| !main.contains(n)).cloned());
    per_scenario(
        report,
        &generators,
        |c| Some(format!("{:.0} % ({:.0} %)", 100.0 * c.good_candidate_share, 100.0 * c.good_generated_share)),
        &mut out,
    );
    if let Some(vltgs) = main.last().filter(|n| n.starts_with("VL-TGS")) {
        let _ = writeln!(
            out,
            "\n### Improvement of {vltgs} (as the paper computes it, over the average of the scenario means; only over rows with the same selector: {label})\n"
        );
        improvements(report, vltgs, &main[..main.len() - 1], &mut out);
    }
    if report.generator_ablation.len() > 1 {
        let _ = writeln!(out, "\n### Ablation: generator (same selector: {label})\n");
        rows(report, &report.generator_ablation, false, &mut out);
        let _ = writeln!(out);
        improvements(report, &report.generator_ablation[0], &report.generator_ablation[1..], &mut out);
    }
    if report.selector_ablation.len() > 1 {
        let _ = writeln!(
            out,
            "\n### Ablation: selector (same VL-TGS candidates; no improvement rates across selectors, the oracle is a ceiling)\n"
        );
        rows(report, &report.selector_ablation, false, &mut out);
    }
    out
}
