//! The set's and the answer cache's text formats (the caller reads and writes the files).

use std::collections::HashSet;

use super::{FrameAnswer, MadeFrame, SCHEMA_VERSION, SetFrame, SetMeta};
use crate::EvalError;

fn bad(what: &str, reason: String) -> EvalError {
    EvalError::SetFile { what: what.to_owned(), reason }
}

/// `set.json` as written: pretty JSON and a final newline.
pub fn meta_json(meta: &SetMeta) -> String {
    format!("{}\n", serde_json::to_string_pretty(meta).expect("a SetMeta always serialises"))
}

/// `frames.jsonl` as written: one [`SetFrame`] per line, in set order.
pub fn frames_jsonl(frames: &[MadeFrame]) -> String {
    frames
        .iter()
        .map(|f| format!("{}\n", serde_json::to_string(&f.record).expect("a SetFrame always serialises")))
        .collect()
}

/// Reads `set.json` and `frames.jsonl`: the schema must be this crate's and the frame count
/// the one `set.json` states; a bad line is named by its number.
///
/// # Errors
/// [`EvalError::SetFile`] naming the file and what is wrong.
pub fn read_set(meta_json: &str, frames_jsonl: &str) -> Result<(SetMeta, Vec<SetFrame>), EvalError> {
    let meta: SetMeta = serde_json::from_str(meta_json).map_err(|e| bad("set.json", format!("not a set.json: {e}")))?;
    if meta.schema != SCHEMA_VERSION {
        return Err(bad("set.json", format!("schema {} (this vltgs reads {SCHEMA_VERSION})", meta.schema)));
    }
    let mut frames = Vec::new();
    for (n, line) in frames_jsonl.lines().enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let frame = serde_json::from_str(line)
            .map_err(|e| bad("frames.jsonl", format!("line {} is not a frame: {e}", n + 1)))?;
        frames.push(frame);
    }
    if frames.len() != meta.frames {
        return Err(bad("frames.jsonl", format!("holds {} frames, set.json says {}", frames.len(), meta.frames)));
    }
    Ok((meta, frames))
}

/// The answers of an answer cache; a line cut off by an interrupted run is dropped, so that its
/// frame is asked again.
pub fn read_answers(text: &str) -> Vec<FrameAnswer> {
    text.lines().filter_map(|l| serde_json::from_str(l).ok()).collect()
}

/// Splits `set` by a cache: the valid cached answer of each frame that has one, and the frames
/// still to ask (no answer, or only errors), in set order.
pub fn split_by_cache(set: &[SetFrame], cached: Vec<FrameAnswer>) -> (Vec<FrameAnswer>, Vec<&SetFrame>) {
    let mut seen = HashSet::new();
    let valid: Vec<FrameAnswer> =
        cached.into_iter().filter(|a| a.chosen().is_some() && seen.insert(a.frame.clone())).collect();
    let todo = set.iter().filter(|f| !seen.contains(&f.id)).collect();
    (valid, todo)
}

#[cfg(test)]
mod tests {
    use super::super::{AnswerOutcome, SetSpec};
    use super::*;

    fn answer(frame: &str, outcome: AnswerOutcome) -> FrameAnswer {
        FrameAnswer { frame: frame.into(), outcome, latency_ms: 1.0, raw_answer: None, usage: None }
    }

    #[test]
    fn a_set_reads_back_and_bad_files_are_named() {
        let meta = SetMeta {
            schema: SCHEMA_VERSION,
            spec: SetSpec::small(),
            generator: "g".into(),
            frames: 0,
            best_margins: [0.02, 0.5],
        };
        let (back, frames) = read_set(&meta_json(&meta), "").unwrap();
        assert_eq!((back, frames.len()), (meta.clone(), 0));
        let e = read_set(&meta_json(&meta), "{\"id\": 1}\n").unwrap_err().to_string();
        assert!(e.contains("frames.jsonl") && e.contains("line 1"), "{e}");
        let old = SetMeta { schema: 99, ..meta.clone() };
        assert!(read_set(&meta_json(&old), "").unwrap_err().to_string().contains("schema 99"));
        let more = SetMeta { frames: 3, ..meta };
        assert!(read_set(&meta_json(&more), "").unwrap_err().to_string().contains("set.json says 3"));
    }

    #[test]
    fn the_cache_keeps_valid_answers_and_asks_the_rest_again() {
        let text = [
            serde_json::to_string(&answer("a", AnswerOutcome::Chosen(vltgs_core::CandidateId::new(1)))).unwrap(),
            serde_json::to_string(&answer("b", AnswerOutcome::Error("timeout".into()))).unwrap(),
            "{\"frame\": \"c\", \"outc".to_owned(), // cut off by an interrupted run
        ]
        .join("\n");
        let cached = read_answers(&text);
        assert_eq!(cached.len(), 2);
        let frame = |id: &str| SetFrame {
            id: id.into(),
            scenario: "curb".into(),
            seed: 1,
            frame: 0,
            image: String::new(),
            goal: [0.0, 0.0],
            candidates: Vec::new(),
            best: Vec::new(),
            all_good: false,
            all_bad: false,
            matters: false,
        };
        let set = vec![frame("a"), frame("b"), frame("c")];
        let (valid, todo) = split_by_cache(&set, cached);
        assert_eq!(valid.iter().map(|a| a.frame.as_str()).collect::<Vec<_>>(), ["a"]);
        assert_eq!(todo.iter().map(|f| f.id.as_str()).collect::<Vec<_>>(), ["b", "c"]);
    }
}
