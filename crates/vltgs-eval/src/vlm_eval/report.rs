//! Scoring answers against the set's ground truth, as a table and a contact sheet.

use std::collections::HashMap;
use std::fmt::Write as _;

use image::RgbImage;
use serde::{Deserialize, Serialize};
use vltgs_overlay::draw_caption;

use super::{AnswerOutcome, FrameAnswer, OfflineSelector, SetFrame, offline_answers};

/// The figures of one selector on one set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SelectorReport {
    /// Its name (`openai:gpt-4o`, `heuristic`, `oracle (ground truth)`...).
    pub selector: String,
    /// Frames in the set.
    pub frames: usize,
    /// Frames where the choice matters.
    pub frames_that_matter: usize,
    /// Frames with a valid answer.
    pub answered: usize,
    /// Share of all frames whose answer is a best answer (a missing answer counts as wrong);
    /// `None` for an empty set.
    pub accuracy_all: Option<f64>,
    /// The same on the frames that matter.
    pub accuracy_matters: Option<f64>,
    /// Mean traversability (0..1) of the chosen candidates, over the answered frames.
    pub mean_traversability: Option<f64>,
    /// Mean Fréchet distance of the chosen candidates, metres, over the answered frames.
    pub mean_frechet_m: Option<f64>,
    /// The oracle's mean traversability over the same answered frames.
    pub oracle_traversability: Option<f64>,
    /// The oracle's mean Fréchet distance over the same answered frames, metres.
    pub oracle_frechet_m: Option<f64>,
    /// The heuristic's mean traversability over the same answered frames.
    pub heuristic_traversability: Option<f64>,
    /// The heuristic's mean Fréchet distance over the same answered frames, metres.
    pub heuristic_frechet_m: Option<f64>,
    /// Answers that could not be read (out of format, ambiguous, truncated).
    pub out_of_format: usize,
    /// Answers naming a number that was not drawn.
    pub invalid_ids: usize,
    /// No answer (transport, HTTP, deadline, refusal).
    pub errors: usize,
    /// Latency percentiles over all questions, milliseconds: p50, p90, max (`None` offline).
    pub latency_ms: Option<[f64; 3]>,
    /// Mean input and output tokens per answer, over the answers whose API reported them
    /// (`None` when none did).
    pub tokens_per_answer: Option<[f64; 2]>,
    /// How many answers reported tokens.
    pub answers_with_tokens: usize,
}

fn mean(values: &[f64]) -> Option<f64> {
    (!values.is_empty()).then(|| values.iter().sum::<f64>() / values.len() as f64)
}

/// The `q`-quantile (nearest rank) of sorted values.
fn quantile(sorted: &[f64], q: f64) -> f64 {
    let rank = ((q * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
    sorted[rank - 1]
}

/// Scores `answers` (any order; frames without an answer count as errors) on `set`.
pub fn score_answers(selector: &str, set: &[SetFrame], answers: &[FrameAnswer]) -> SelectorReport {
    let by_frame: HashMap<&str, &FrameAnswer> = answers.iter().map(|a| (a.frame.as_str(), a)).collect();
    let oracle = offline_answers(set, OfflineSelector::Oracle);
    let heuristic = offline_answers(set, OfflineSelector::Heuristic);
    let (mut right, mut right_matters, mut matters) = (0usize, 0usize, 0usize);
    let (mut out_of_format, mut invalid_ids, mut errors) = (0, 0, 0);
    let mut chosen_t = Vec::new();
    let mut chosen_f = Vec::new();
    let mut oracle_t = Vec::new();
    let mut oracle_f = Vec::new();
    let mut heur_t = Vec::new();
    let mut heur_f = Vec::new();
    let mut latencies = Vec::new();
    let mut tokens: Vec<[f64; 2]> = Vec::new();
    for (i, frame) in set.iter().enumerate() {
        matters += usize::from(frame.matters);
        let Some(answer) = by_frame.get(frame.id.as_str()) else {
            errors += 1;
            continue;
        };
        latencies.push(answer.latency_ms);
        if let Some(u) = answer.usage {
            tokens.push([u.input as f64, u.output as f64]);
        }
        match &answer.outcome {
            AnswerOutcome::Chosen(id) => {
                let Some(c) = frame.candidate(*id) else {
                    invalid_ids += 1;
                    continue;
                };
                let best = frame.best.contains(id);
                right += usize::from(best);
                right_matters += usize::from(best && frame.matters);
                chosen_t.push(c.traversability);
                chosen_f.push(c.frechet_m);
                for (picks, t, f) in [(&oracle, &mut oracle_t, &mut oracle_f), (&heuristic, &mut heur_t, &mut heur_f)] {
                    if let Some(o) = picks[i].chosen().and_then(|id| frame.candidate(id)) {
                        t.push(o.traversability);
                        f.push(o.frechet_m);
                    }
                }
            }
            AnswerOutcome::OutOfFormat(_) => out_of_format += 1,
            AnswerOutcome::InvalidId(_) => invalid_ids += 1,
            AnswerOutcome::Error(_) => errors += 1,
        }
    }
    latencies.sort_by(f64::total_cmp);
    let timed = latencies.iter().any(|&l| l > 0.0);
    SelectorReport {
        selector: selector.to_owned(),
        frames: set.len(),
        frames_that_matter: matters,
        answered: chosen_t.len(),
        accuracy_all: (!set.is_empty()).then(|| right as f64 / set.len() as f64),
        accuracy_matters: (matters > 0).then(|| right_matters as f64 / matters as f64),
        mean_traversability: mean(&chosen_t),
        mean_frechet_m: mean(&chosen_f),
        oracle_traversability: mean(&oracle_t),
        oracle_frechet_m: mean(&oracle_f),
        heuristic_traversability: mean(&heur_t),
        heuristic_frechet_m: mean(&heur_f),
        out_of_format,
        invalid_ids,
        errors,
        latency_ms: (timed && !latencies.is_empty())
            .then(|| [quantile(&latencies, 0.5), quantile(&latencies, 0.9), *latencies.last().expect("not empty")]),
        tokens_per_answer: (!tokens.is_empty()).then(|| {
            let n = tokens.len() as f64;
            [tokens.iter().map(|t| t[0]).sum::<f64>() / n, tokens.iter().map(|t| t[1]).sum::<f64>() / n]
        }),
        answers_with_tokens: tokens.len(),
    }
}

fn pct(x: Option<f64>) -> String {
    x.map_or_else(|| "–".into(), |v| format!("{:.1} %", 100.0 * v))
}

fn metres(x: Option<f64>) -> String {
    x.map_or_else(|| "–".into(), |v| format!("{v:.2} m"))
}

/// The report as Markdown: one row per selector, then what the options were.
pub fn report_markdown(rows: &[SelectorReport], options: &[(String, String)]) -> String {
    let mut t = String::new();
    let frames = rows.first().map_or(0, |r| r.frames);
    let matters = rows.first().map_or(0, |r| r.frames_that_matter);
    let _ = writeln!(
        t,
        "{frames} frames, {matters} where the choice matters. Accuracy: the answer is a best answer (missing answers \
         count as wrong). Traversability and Fréchet: means over the answered frames, with the oracle's and the \
         heuristic's on the same frames in brackets.\n"
    );
    let _ = writeln!(
        t,
        "| selector | accuracy | accuracy where it matters | traversability (oracle, heuristic) | Fréchet (oracle, heuristic) | answered | out of format | invalid ids | errors | latency p50 / p90 / max | tokens in / out per answer |"
    );
    let _ = writeln!(t, "|---|---|---|---|---|---|---|---|---|---|---|");
    for r in rows {
        let latency = r.latency_ms.map_or_else(|| "–".into(), |[a, b, c]| format!("{a:.0} / {b:.0} / {c:.0} ms"));
        let tokens = r.tokens_per_answer.map_or_else(|| "–".into(), |[i, o]| format!("{i:.0} / {o:.0}"));
        let _ = writeln!(
            t,
            "| {} | {} | {} | {} ({}, {}) | {} ({}, {}) | {} | {} | {} | {} | {} | {} |",
            r.selector,
            pct(r.accuracy_all),
            pct(r.accuracy_matters),
            pct(r.mean_traversability),
            pct(r.oracle_traversability),
            pct(r.heuristic_traversability),
            metres(r.mean_frechet_m),
            metres(r.oracle_frechet_m),
            metres(r.heuristic_frechet_m),
            r.answered,
            r.out_of_format,
            r.invalid_ids,
            r.errors,
            latency,
            tokens
        );
    }
    if !options.is_empty() {
        let _ = writeln!(t, "\nOptions:\n");
        for (k, v) in options {
            let _ = writeln!(t, "- {k}: {v}");
        }
    }
    t
}

/// A sheet of the frames `answers` got wrong (at most `max`, in set order): each image as the
/// selector saw it, captioned with its answer and the best answers. `images` maps a frame id to
/// its decoded image. `None` when nothing was wrong.
pub fn contact_sheet(
    set: &[SetFrame],
    answers: &[FrameAnswer],
    images: &dyn Fn(&SetFrame) -> Option<RgbImage>,
    max: usize,
) -> Option<RgbImage> {
    let by_frame: HashMap<&str, &FrameAnswer> = answers.iter().map(|a| (a.frame.as_str(), a)).collect();
    let wrong: Vec<(&SetFrame, String)> = set
        .iter()
        .filter_map(|f| {
            let said = match by_frame.get(f.id.as_str()).map(|a| &a.outcome) {
                Some(AnswerOutcome::Chosen(id)) if f.best.contains(id) => return None,
                Some(AnswerOutcome::Chosen(id)) => format!("chose {id}"),
                Some(AnswerOutcome::InvalidId(id)) => format!("named {id} (not drawn)"),
                Some(AnswerOutcome::OutOfFormat(_)) => "out of format".into(),
                Some(AnswerOutcome::Error(_)) | None => "no answer".into(),
            };
            let best: Vec<String> = f.best.iter().map(ToString::to_string).collect();
            Some((f, format!("{}: {said}, best {}", f.id, best.join("/"))))
        })
        .take(max)
        .collect();
    let tiles: Vec<RgbImage> = wrong
        .iter()
        .filter_map(|(f, caption)| {
            let img = images(f)?;
            // A fixed tile width keeps the sheet's grid regular whatever the set's image size.
            let h = (f64::from(img.height()) * 480.0 / f64::from(img.width().max(1))).round().max(1.0) as u32;
            let mut tile = image::imageops::resize(&img, 480, h, image::imageops::FilterType::Triangle);
            draw_caption(&mut tile, caption, 24);
            Some(tile)
        })
        .collect();
    let first = tiles.first()?;
    let (w, h) = (first.width(), tiles.iter().map(RgbImage::height).max().unwrap_or(1));
    let cols = tiles.len().min(3) as u32;
    let rows = tiles.len().div_ceil(3) as u32;
    let gap = 4;
    let mut sheet = RgbImage::from_pixel(cols * (w + gap) + gap, rows * (h + gap) + gap, image::Rgb([255, 255, 255]));
    for (k, tile) in tiles.iter().enumerate() {
        let (c, r) = (k as u32 % 3, k as u32 / 3);
        image::imageops::overlay(&mut sheet, tile, i64::from(gap + c * (w + gap)), i64::from(gap + r * (h + gap)));
    }
    Some(sheet)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vlm_eval::SetCandidate;
    use vltgs_core::CandidateId;

    fn frame(id: &str, cands: &[(f64, f64, f64)], best: &[usize], matters: bool) -> SetFrame {
        SetFrame {
            id: id.into(),
            scenario: "curb".into(),
            seed: 1,
            frame: 0,
            image: format!("images/{id}.jpg"),
            goal: [10.0, 0.0],
            candidates: cands
                .iter()
                .enumerate()
                .map(|(k, &(g, t, f))| SetCandidate {
                    id: CandidateId::new(k),
                    goal_distance_m: g,
                    traversability: t,
                    frechet_m: f,
                    path: vec![[1.0, 0.0]],
                })
                .collect(),
            best: best.iter().copied().map(CandidateId::new).collect(),
            all_good: false,
            all_bad: false,
            matters,
        }
    }

    fn answer(frame: &str, outcome: AnswerOutcome, ms: f64) -> FrameAnswer {
        let usage = matches!(outcome, AnswerOutcome::Chosen(_))
            .then_some(vltgs_vlm::TokenUsage { input: 1000, output: ms as u64 / 10 });
        FrameAnswer { frame: frame.into(), outcome, latency_ms: ms, raw_answer: None, usage }
    }

    #[test]
    fn every_figure_of_a_small_report() {
        // a: the heuristic's 0 is bad, 1 is best. b: 0 is best. c: only one candidate (does not matter).
        let set = vec![
            frame("a", &[(1.0, 0.4, 3.0), (2.0, 1.0, 0.5)], &[1], true),
            frame("b", &[(1.0, 1.0, 0.2), (2.0, 0.5, 2.0)], &[0], true),
            frame("c", &[(1.0, 1.0, 0.4)], &[0], false),
            frame("d", &[(1.0, 1.0, 0.4), (2.0, 1.0, 0.6)], &[0, 1], false),
        ];
        let answers = vec![
            answer("a", AnswerOutcome::Chosen(CandidateId::new(1)), 100.0),
            answer("b", AnswerOutcome::Chosen(CandidateId::new(1)), 300.0),
            answer("c", AnswerOutcome::OutOfFormat("prose".into()), 200.0),
            answer("d", AnswerOutcome::InvalidId(7), 400.0),
        ];
        let r = score_answers("m", &set, &answers);
        assert_eq!((r.frames, r.frames_that_matter, r.answered), (4, 2, 2));
        assert_eq!(r.accuracy_all, Some(0.25));
        assert_eq!(r.accuracy_matters, Some(0.5));
        assert_eq!((r.out_of_format, r.invalid_ids, r.errors), (1, 1, 0));
        assert_eq!(r.mean_traversability, Some(0.75)); // 1.0 on a, 0.5 on b
        assert_eq!(r.mean_frechet_m, Some(1.25));
        assert_eq!(r.oracle_traversability, Some(1.0));
        assert_eq!(r.oracle_frechet_m, Some(0.35));
        assert_eq!(r.heuristic_traversability, Some(0.7)); // 0.4 and 1.0
        assert_eq!(r.latency_ms, Some([200.0, 400.0, 400.0]));
        // The two valid answers reported 1000 in and 10, 30 out.
        assert_eq!((r.tokens_per_answer, r.answers_with_tokens), (Some([1000.0, 20.0]), 2));
        let oracle = score_answers("o", &set, &offline_answers(&set, OfflineSelector::Oracle));
        assert_eq!((oracle.accuracy_all, oracle.latency_ms), (Some(1.0), None));
        let heuristic = score_answers("h", &set, &offline_answers(&set, OfflineSelector::Heuristic));
        assert_eq!(heuristic.accuracy_all, Some(0.75));
        // Missing answers are errors and wrong.
        let r = score_answers("m", &set, &answers[..1]);
        assert_eq!((r.errors, r.accuracy_all), (3, Some(0.25)));
        let md = report_markdown(&[r, oracle], &[("prompt".into(), "the paper's".into())]);
        assert!(md.contains("| m | 25.0 % | 50.0 % |") && md.contains("- prompt: the paper's"), "{md}");
        // The contact sheet shows the three frames the model got wrong.
        let img = |_: &SetFrame| Some(RgbImage::from_pixel(64, 36, image::Rgb([90, 90, 90])));
        let sheet = contact_sheet(&set, &answers, &img, 10).unwrap();
        assert_eq!(sheet.width(), 3 * 484 + 4);
        assert!(contact_sheet(&set, &offline_answers(&set, OfflineSelector::Oracle), &img, 10).is_none());
    }

    #[test]
    fn random_answers_are_drawn_numbers_and_repeat() {
        let set: Vec<SetFrame> =
            (0..20).map(|i| frame(&format!("f{i}"), &[(1.0, 1.0, 0.1), (2.0, 0.0, 5.0)], &[0], true)).collect();
        let a = offline_answers(&set, OfflineSelector::Random(7));
        assert_eq!(a, offline_answers(&set, OfflineSelector::Random(7)));
        let zeros = a.iter().filter(|x| x.chosen() == Some(CandidateId::new(0))).count();
        assert!((3..=17).contains(&zeros), "{zeros}");
    }
}
