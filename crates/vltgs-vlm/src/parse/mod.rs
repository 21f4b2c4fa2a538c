//! Reading a trajectory id out of what a model wrote.
//!
//! Two modes. [`ParseMode::Strict`], the default ([`parse_answer`]) and what the robot loop and
//! the benchmark use, accepts only the paper's keyed form in the spellings real models produce;
//! [`ParseMode::Lenient`] (`vltgs select --lenient`) also reads prose. The rules, in order; the
//! first that finds anything decides:
//!
//! 0. **Thinking is set aside.** `<think>…</think>` and `<thinking>…</thinking>` blocks (reasoning
//!    models served by vLLM, Ollama or llama.cpp put them in the content) are removed from the
//!    text and returned as reasoning. An unclosed block runs to the end of the text.
//! 1. **Keyed answer** (both modes). Every `trajectory` key (quoted with `'`, `"` or `` ` ``, or
//!    bare), followed by `:` or `=`, and a value that is a number (`3`), a quoted number (`"3"`)
//!    or a list of those (`[3]`, `['3']`). This covers the prompt's form with single or double
//!    quotes, `{"trajectory": 3}`, JSON inside fenced code blocks (fences are just text) and JSON
//!    inside prose. An empty list is rejected; a list with several different ids is rejected as
//!    ambiguous; the same id repeated (`[3, 3]`, or the object written twice) is one answer.
//!    A key whose value is none of these (`Trajectory: the left one`) is not an answer and is
//!    skipped.
//! 2. **Bare answer** (both modes). The whole answer, fences, `**` and a final `.` aside, is one
//!    number or a one-number list: `3`, `[3]`, `` ```\n[3]\n``` ``.
//! 3. **Named answer** (lenient only). `trajectory 3`, `path #3`, `option 3`, `candidate no. 3`,
//!    `number 3` (case-insensitive), and numbers listed right after one (`trajectory 1 or 2`,
//!    `path 2, 3 and 4`). Exactly one distinct id must be named: `trajectory 1 hits the curb, so
//!    trajectory 2` is ambiguous and rejected.
//! 4. **Lone number** (lenient only). When the text contains exactly one integer that is not a
//!    quantity (`The best one is 3.`), that is the answer. Digits inside words (`GPT4`, `2nd`) do
//!    not count, nor do numbers followed by a unit or a plural (`3 paths`, `2 m`, `40 %`).
//!
//! **Negation never yields an id**: a number (or key) whose clause, up to it, holds `not`, `n't`,
//! `never`, `avoid`, `except`, `without`, `instead of`, `rather than`... is dropped, in both
//! modes (`Avoid trajectory 2` names nothing; `Avoid trajectory 2; take trajectory 3` names 3).
//! Clauses end at `.`, `,`, `;`, `:`, `!`, `?`, a line break and `but`.
//!
//! Whatever rule matched, the id must be a candidate: `-1`, `7` of ids 0–4, or `2.5` are
//! errors, never clamped or rounded. Any other text is rejected with the rule that failed.
//! The parser never panics, whatever the input (property tests check it; the long run,
//! `cargo test --workspace --test parse_long -- --ignored`, feeds it and the four response
//! decoders 200,000 cases per property: 10 s for both properties on 2 cores, December 2026).

mod negation;

use negation::{negated, quantity_after};

use crate::error::truncate;
use crate::{CandidateId, VlmError};

/// Which rules of the module documentation apply.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ParseMode {
    /// Rules 0-2: the keyed form and a bare answer only. What a robot should act on.
    #[default]
    Strict,
    /// Rules 0-4: also prose (`trajectory 3`, a lone number), for interactive use.
    Lenient,
}

/// Which rule of the module documentation produced the id.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParseRule {
    /// Rule 1: a `trajectory` key with a value.
    Keyed,
    /// Rule 2: the whole answer is one number or a one-number list.
    Bare,
    /// Rule 3: `trajectory 3`, `path #3`, `option 3`...
    Named,
    /// Rule 4: the only integer in the text.
    LoneNumber,
}

/// A successfully read answer.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParsedAnswer {
    /// The chosen id, one of the valid ids.
    pub id: CandidateId,
    /// The rule that found it.
    pub rule: ParseRule,
    /// Text of `<think>` blocks, when there were any.
    pub thinking: Option<String>,
}

/// Reads one candidate id from `answer` with the strict rules; `valid` are the candidate ids of
/// the query.
///
/// # Errors
/// [`VlmError::Unparseable`] when no rule finds an id or the answer is ambiguous;
/// [`VlmError::InvalidId`] when the id is not in `valid`.
///
/// ```
/// use vltgs_vlm::{parse_answer, CandidateId, ParseRule};
/// let ids: Vec<CandidateId> = (0..3).map(CandidateId::new).collect();
/// let a = parse_answer("Sure! ```json\n{\"trajectory\": [2]}\n```", &ids).unwrap();
/// assert_eq!((a.id, a.rule), (CandidateId::new(2), ParseRule::Keyed));
/// assert!(parse_answer("{'trajectory': [7]}", &ids).is_err());
/// assert!(parse_answer("Trajectory 2", &ids).is_err(), "prose is for the lenient mode");
/// ```
pub fn parse_answer(answer: &str, valid: &[CandidateId]) -> Result<ParsedAnswer, VlmError> {
    parse_answer_with(answer, valid, ParseMode::Strict)
}

/// Reads one candidate id from `answer` with the rules of `mode`.
///
/// # Errors
/// As [`parse_answer`].
///
/// ```
/// use vltgs_vlm::{parse_answer_with, CandidateId, ParseMode, ParseRule};
/// let ids: Vec<CandidateId> = (0..4).map(CandidateId::new).collect();
/// let a = parse_answer_with("I would take trajectory #1.", &ids[..3], ParseMode::Lenient).unwrap();
/// assert_eq!((a.id, a.rule), (CandidateId::new(1), ParseRule::Named));
/// assert!(parse_answer_with("Avoid trajectory 2", &ids[..3], ParseMode::Lenient).is_err());
/// assert!(parse_answer_with("all 3 paths hit the curb", &ids, ParseMode::Lenient).is_err());
/// ```
pub fn parse_answer_with(answer: &str, valid: &[CandidateId], mode: ParseMode) -> Result<ParsedAnswer, VlmError> {
    let (visible, thinking) = split_thinking(answer);
    let chars: Vec<char> = visible.chars().collect();
    let reject = |reason: String| VlmError::Unparseable { reason, answer: truncate(answer, 200) };

    let (values, rule) = {
        let (keyed, negated_keys) = keyed_values(&chars).map_err(reject)?;
        if keyed.is_empty() && negated_keys > 0 {
            // "Do not pick {'trajectory': [2]}": the only keyed answer is a negative one.
            return Err(reject("the answer's trajectory key is negated".into()));
        }
        if !keyed.is_empty() {
            (keyed, ParseRule::Keyed)
        } else if let Some(n) = bare_value(&chars) {
            (vec![n], ParseRule::Bare)
        } else if mode == ParseMode::Strict {
            (Vec::new(), ParseRule::Keyed)
        } else {
            let named = named_values(&chars);
            if !named.is_empty() { (named, ParseRule::Named) } else { (lone_numbers(&chars), ParseRule::LoneNumber) }
        }
    };
    let mut distinct: Vec<Number> = Vec::new();
    for v in values {
        if !distinct.contains(&v) {
            distinct.push(v);
        }
    }
    let number = match distinct.as_slice() {
        [] if mode == ParseMode::Strict => {
            return Err(reject("no {'trajectory': [n]} answer (strict rules; prose needs the lenient mode)".into()));
        }
        [] => return Err(reject("no trajectory id in the answer".into())),
        [one] => *one,
        many => {
            let shown: Vec<String> = many.iter().map(Number::to_string).collect();
            return Err(reject(format!("ambiguous: several trajectories named ({})", shown.join(", "))));
        }
    };
    let id = match number {
        Number::Int(i) => i,
        Number::Fraction(text) => return Err(reject(format!("{text} is not an integer id"))),
    };
    // Negative numbers (and, on 32-bit targets, numbers past usize) are no candidate either: the
    // error names the number as written.
    match usize::try_from(id).map(CandidateId::new) {
        Ok(id) if valid.contains(&id) => Ok(ParsedAnswer { id, rule, thinking }),
        _ => {
            let mut valid = valid.to_vec();
            valid.sort_unstable();
            Err(VlmError::InvalidId { id, valid })
        }
    }
}

/// A number as written: an integer, or a non-integer kept as text for the error message.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Number {
    Int(i64),
    Fraction(f64),
}

impl std::fmt::Display for Number {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Number::Int(i) => write!(f, "{i}"),
            Number::Fraction(x) => write!(f, "{x}"),
        }
    }
}

/// Removes `<think>`/`<thinking>` blocks; returns (visible text, thinking text).
pub fn split_thinking(text: &str) -> (String, Option<String>) {
    let mut visible = String::with_capacity(text.len());
    let mut thinking: Vec<String> = Vec::new();
    let mut rest = text;
    loop {
        let lower = rest.to_ascii_lowercase();
        let open = ["<think>", "<thinking>"]
            .iter()
            .filter_map(|tag| lower.find(tag).map(|at| (at, *tag)))
            .min_by_key(|(at, _)| *at);
        let Some((at, tag)) = open else {
            visible.push_str(rest);
            break;
        };
        visible.push_str(&rest[..at]);
        let inner_start = at + tag.len();
        let close = format!("</{}", &tag[1..]);
        match lower[inner_start..].find(&close) {
            Some(len) => {
                thinking.push(rest[inner_start..inner_start + len].trim().to_owned());
                rest = &rest[inner_start + len + close.len()..];
            }
            None => {
                thinking.push(rest[inner_start..].trim().to_owned());
                break;
            }
        }
    }
    let thinking = thinking.join("\n");
    (visible, (!thinking.is_empty()).then_some(thinking))
}

fn is_word(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

fn starts_word_at(chars: &[char], at: usize, word: &str) -> bool {
    let n = word.chars().count();
    at + n <= chars.len()
        && chars[at..at + n].iter().zip(word.chars()).all(|(a, b)| a.to_ascii_lowercase() == b)
        && (at == 0 || !is_word(chars[at - 1]))
}

fn skip_ws(chars: &[char], mut at: usize) -> usize {
    while at < chars.len() && chars[at].is_whitespace() {
        at += 1;
    }
    at
}

fn is_quote(c: char) -> bool {
    matches!(c, '\'' | '"' | '`' | '‘' | '’' | '“' | '”')
}

/// Reads a number at `at`: `-`? digits (`.` digits)?, not glued to a following word character.
/// Returns the number and the index after it.
fn read_number(chars: &[char], at: usize) -> Option<(Number, usize)> {
    let mut i = at;
    let negative = chars.get(i) == Some(&'-');
    if negative {
        i += 1;
    }
    let int_start = i;
    while i < chars.len() && chars[i].is_ascii_digit() {
        i += 1;
    }
    if i == int_start {
        return None;
    }
    let int_text: String = chars[int_start..i].iter().collect();
    let mut fraction = String::new();
    if chars.get(i) == Some(&'.') && chars.get(i + 1).is_some_and(char::is_ascii_digit) {
        i += 1;
        while i < chars.len() && chars[i].is_ascii_digit() {
            fraction.push(chars[i]);
            i += 1;
        }
    }
    if chars.get(i).is_some_and(|&c| is_word(c)) {
        return None;
    }
    let sign = if negative { "-" } else { "" };
    let number = if fraction.chars().all(|c| c == '0') {
        // "3.0" is 3; a number too large for i64 is no id, say so as a fraction-like error.
        match format!("{sign}{int_text}").parse::<i64>() {
            Ok(v) => Number::Int(v),
            Err(_) => Number::Fraction(f64::INFINITY),
        }
    } else {
        let text = format!("{sign}{int_text}.{fraction}");
        Number::Fraction(text.parse().unwrap_or(f64::NAN))
    };
    Some((number, i))
}

/// Reads `3`, `"3"`, `'3'` at `at`.
fn read_scalar(chars: &[char], at: usize) -> Option<(Number, usize)> {
    let at = skip_ws(chars, at);
    match chars.get(at) {
        Some(&q) if is_quote(q) => {
            let (n, end) = read_number(chars, skip_ws(chars, at + 1))?;
            let end = skip_ws(chars, end);
            chars.get(end).filter(|c| is_quote(**c)).map(|_| (n, end + 1))
        }
        Some(&'#') => read_number(chars, at + 1),
        _ => read_number(chars, at),
    }
}

/// Rule 1: the values, and how many keys were dropped as negated. `Err` carries the rejection
/// reason (an empty or non-numeric list).
fn keyed_values(chars: &[char]) -> Result<(Vec<Number>, usize), String> {
    let mut out = Vec::new();
    let mut dropped = 0;
    let mut at = 0;
    while at < chars.len() {
        if !starts_word_at(chars, at, "trajectory") {
            at += 1;
            continue;
        }
        let key_at = at;
        let mut i = at + "trajectory".len();
        at = i;
        if chars.get(i).is_some_and(|&c| is_word(c)) {
            continue; // "trajectory_id", "trajectorys": another word
        }
        let negative = negated(chars, key_at);
        if chars.get(i).is_some_and(|&c| is_quote(c)) {
            i += 1;
        }
        i = skip_ws(chars, i);
        if !matches!(chars.get(i), Some(':' | '=')) {
            continue;
        }
        i = skip_ws(chars, i + 1);
        if chars.get(i) == Some(&'[') {
            let mut items = Vec::new();
            let mut j = skip_ws(chars, i + 1);
            if chars.get(j) == Some(&']') {
                return Err("the answer's trajectory list is empty".into());
            }
            loop {
                let Some((n, end)) = read_scalar(chars, j) else {
                    return Err("the answer's trajectory list holds something that is not a number".into());
                };
                items.push(n);
                j = skip_ws(chars, end);
                match chars.get(j) {
                    Some(',') => j += 1,
                    Some(']') => break,
                    _ => return Err("the answer's trajectory list is not closed".into()),
                }
            }
            if negative {
                dropped += 1;
            } else {
                out.extend(items);
            }
            at = j;
        } else if let Some((n, end)) = read_scalar(chars, i) {
            if negative {
                dropped += 1;
            } else {
                out.push(n);
            }
            at = end;
        }
    }
    Ok((out, dropped))
}

/// Rule 2.
fn named_values(chars: &[char]) -> Vec<Number> {
    // Plurals first: "path" would stop at the "s" of "paths".
    const WORDS: [&str; 9] =
        ["trajectories", "trajectory", "paths", "path", "options", "option", "candidates", "candidate", "number"];
    let mut out = Vec::new();
    for at in 0..chars.len() {
        let Some(word) = WORDS.iter().find(|w| starts_word_at(chars, at, w)) else {
            continue;
        };
        let mut i = at + word.len();
        if chars.get(i).is_some_and(|&c| is_word(c)) {
            continue;
        }
        i = skip_ws(chars, i);
        // Optional "#", "no.", "number" between the word and the number.
        if chars.get(i) == Some(&'#') {
            i = skip_ws(chars, i + 1);
        } else if starts_word_at(chars, i, "no.") {
            i = skip_ws(chars, i + 3);
        } else if *word != "number" && starts_word_at(chars, i, "number") {
            i = skip_ws(chars, i + 6);
        }
        let Some((n, mut end)) = read_number(chars, i) else {
            continue;
        };
        let negative = negated(chars, at);
        if !negative {
            out.push(n);
        }
        // "trajectory 1 or 2", "paths 2, 3 and 4": the numbers that follow are named too.
        loop {
            let j = skip_ws(chars, end);
            let k = if matches!(chars.get(j), Some(',' | '/' | '&')) {
                j + 1
            } else if starts_word_at(chars, j, "or") && !chars.get(j + 2).is_some_and(|&c| is_word(c)) {
                j + 2
            } else if starts_word_at(chars, j, "and") && !chars.get(j + 3).is_some_and(|&c| is_word(c)) {
                j + 3
            } else {
                break;
            };
            let k = skip_ws(chars, k);
            let k = if chars.get(k) == Some(&'#') { k + 1 } else { k };
            match read_number(chars, k) {
                Some((n, e)) => {
                    if !negative {
                        out.push(n);
                    }
                    end = e;
                }
                None => break,
            }
        }
    }
    out
}

/// Rule 2: the whole text is `3`, `[3]`, `**3**`, `` `3` `` or a fenced block holding one of
/// those, optionally followed by a full stop.
fn bare_value(chars: &[char]) -> Option<Number> {
    let text: String = chars.iter().collect();
    let mut t = text.trim();
    if let Some(inner) = t.strip_prefix("```").and_then(|r| r.strip_suffix("```")) {
        // A fence may name a language on its first line: "```json\n[3]\n```".
        t = match inner.split_once('\n') {
            Some((first, rest)) if first.trim().chars().all(char::is_alphanumeric) => rest,
            _ => inner,
        }
        .trim();
    }
    let t = t.strip_suffix('.').unwrap_or(t).trim();
    let t = t.trim_matches(|c| c == '*' || c == '`').trim();
    let t = t.strip_prefix('[').and_then(|r| r.strip_suffix(']')).unwrap_or(t);
    let inner: Vec<char> = t.chars().collect();
    let (n, end) = read_scalar(&inner, 0)?;
    (skip_ws(&inner, end) == inner.len()).then_some(n)
}

/// Rule 4: every free-standing number of the text that is neither negated nor a quantity.
fn lone_numbers(chars: &[char]) -> Vec<Number> {
    let mut out = Vec::new();
    let mut at = 0;
    while at < chars.len() {
        let glued = at > 0 && (is_word(chars[at - 1]) || chars[at - 1] == '.');
        let starts =
            chars[at].is_ascii_digit() || (chars[at] == '-' && chars.get(at + 1).is_some_and(char::is_ascii_digit));
        if starts && !glued {
            match read_number(chars, at) {
                Some((n, end)) => {
                    if !negated(chars, at) && !quantity_after(chars, end) {
                        out.push(n);
                    }
                    at = end;
                }
                None => {
                    // Digits glued to a word ("2nd"): skip the whole word.
                    at += 1;
                    while at < chars.len() && is_word(chars[at]) {
                        at += 1;
                    }
                }
            }
        } else {
            at += 1;
        }
    }
    out
}

#[cfg(test)]
mod tests;
