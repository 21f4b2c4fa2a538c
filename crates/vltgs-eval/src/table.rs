//! `table.md`: the report laid out like the paper's Table I, with the improvements and ablations.

use std::fmt::Write;

use crate::bench::BenchReport;

fn title(s: &str) -> String {
    match s {
        "flower_bed" => "Flower bed".into(),
        "curb" => "Curb".into(),
        "crosswalk" => "Crosswalk".into(),
        "corner" => "Corner".into(),
        other => other.to_string(),
    }
}

fn rows(report: &BenchReport, methods: &[String], out: &mut String) {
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
            for s in &report.scenarios {
                match report.cell(name, s) {
                    Some(c) if c.n > 0 => {
                        let sm = if frechet { c.frechet_m } else { c.traversability_pct };
                        let _ = write!(out, " {:.2} ± {:.2}", sm.mean, sm.std);
                        if c.failures > 0 {
                            let _ = write!(out, " ({} failed)", c.failures);
                        }
                        let _ = write!(out, " |");
                    }
                    _ => {
                        let _ = write!(out, " – |");
                    }
                }
            }
            match report.means(name, frechet) {
                Some(m) => {
                    let _ = writeln!(out, " {:.2} |", m.iter().sum::<f64>() / m.len() as f64);
                }
                None => {
                    let _ = writeln!(out, " – |");
                }
            }
        }
    }
}

/// A method x scenario table of one figure per cell (`–` where `cell` gives none).
fn per_scenario(
    report: &BenchReport,
    methods: &[String],
    cell: impl Fn(&crate::bench::Cell) -> Option<String>,
    out: &mut String,
) {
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

fn improvements(report: &BenchReport, ours: &str, baselines: &[String], out: &mut String) {
    let _ = writeln!(out, "| {ours} over | Traversability | Fréchet distance |");
    let _ = writeln!(out, "|---|---|---|");
    let mut t = Vec::new();
    let mut f = Vec::new();
    for b in baselines {
        if let Some(i) = report.improvement(ours, b) {
            let _ = writeln!(out, "| {b} | {:+.2} % | {:+.2} % |", i.traversability_pct, i.frechet_pct);
            t.push(i.traversability_pct);
            f.push(i.frechet_pct);
        }
    }
    if t.len() > 1 {
        let avg = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        let _ = writeln!(out, "| mean | {:+.2} % | {:+.2} % |", avg(&t), avg(&f));
    }
}

/// The markdown of `table.md`.
pub fn markdown_table(report: &BenchReport) -> String {
    let mut out = String::new();
    let n = report.seeds.len() * report.frames;
    let _ = writeln!(
        out,
        "## Table I (simulator): {} frames x {} scenes (seeds {}..={}) per scenario; main-row selector: {}\n",
        report.frames,
        report.seeds.len(),
        report.seeds.first().copied().unwrap_or(0),
        report.seeds.last().copied().unwrap_or(0),
        report.selector.as_str()
    );
    let main: Vec<String> = ["MTG", "PIVOT", "CoNVOI", "VL-TGS"].iter().map(|s| s.to_string()).collect();
    rows(report, &main, &mut out);
    let _ = writeln!(
        out,
        "\nMean ± sample std over the {n} frames of each scenario; Average = mean of the scenario means."
    );
    let _ = writeln!(
        out,
        "Both metrics over the same arc length from the robot (the shorter of path and reference); mean compared length, m:\n"
    );
    per_scenario(report, &main, |c| (c.n > 0).then(|| format!("{:.1}", c.compared_length_m.mean)), &mut out);
    let _ = writeln!(
        out,
        "\nCandidate sets: share of frames whose candidates hold a path of ≥ {:.0} % semantic traversability (what a perfect selector could pick; failures count as misses):\n",
        100.0 * crate::bench::CANDIDATE_CEILING_TRAVERSABILITY
    );
    per_scenario(report, &main, |c| Some(format!("{:.0} %", 100.0 * c.good_candidate_share)), &mut out);
    let _ = writeln!(out);
    let _ =
        writeln!(out, "### Improvement of VL-TGS (as the paper computes it: over the average of the scenario means)\n");
    improvements(report, "VL-TGS", &main[..3], &mut out);
    if report.generator_ablation.len() == 2 {
        let _ = writeln!(out, "\n### Ablation: generator (random straight lines vs CVAE, same selector)\n");
        rows(report, &report.generator_ablation, &mut out);
        let _ = writeln!(out);
        improvements(report, &report.generator_ablation[1], &report.generator_ablation[..1], &mut out);
    }
    if report.selector_ablation.len() > 1 {
        let _ = writeln!(out, "\n### Ablation: selector (same VL-TGS candidates)\n");
        rows(report, &report.selector_ablation, &mut out);
        let heuristic = report
            .selector_ablation
            .iter()
            .find(|n| n.ends_with("heuristic"))
            .cloned()
            .or_else(|| (report.selector == crate::SelectorKind::Heuristic).then(|| "VL-TGS".to_string()));
        if let Some(h) = heuristic {
            for other in report.selector_ablation.iter().filter(|n| **n != h) {
                let _ = writeln!(out);
                improvements(report, other, std::slice::from_ref(&h), &mut out);
            }
        }
    }
    let failed: usize = report.cells.iter().map(|c| c.failures).sum();
    if failed > 0 {
        let _ = writeln!(
            out,
            "\n{failed} method-frames failed (no candidate or an error); they are left out of the statistics (results.json has the reasons)."
        );
    }
    out
}
