//! The crate's one error type.

use std::time::Duration;

use vltgs_core::CandidateId;

/// Why no valid selection came back.
///
/// Messages never contain an API key: keys live in [`crate::ApiKey`], which has no way to print
/// itself, and provider error bodies are scrubbed of the key before they are stored here.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum VlmError {
    /// The query itself is unusable (no candidates, duplicate ids, non-finite distance, empty image...).
    #[error("invalid query: {reason}")]
    InvalidQuery {
        /// What is wrong with the query.
        reason: String,
    },
    /// A configuration value (prompt template, provider settings, TOML) is unusable.
    #[error("invalid configuration `{field}`: {reason}")]
    InvalidConfig {
        /// The configuration key or argument at fault.
        field: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The environment variable that should hold the API key is unset or not valid UTF-8.
    #[error("API key environment variable `{var}` is not set (or not valid UTF-8)")]
    MissingApiKey {
        /// Name of the variable (never its value).
        var: String,
    },
    /// The model answered, but no unambiguous candidate id could be read from the answer.
    #[error("cannot read a trajectory id from the answer ({reason}): {answer:?}")]
    Unparseable {
        /// Which parsing rule rejected the answer.
        reason: String,
        /// The answer text, truncated to 200 characters.
        answer: String,
    },
    /// The model named an id that is not among the candidates.
    #[error("the answer names trajectory {id}, which is not a candidate (valid: {valid:?})")]
    InvalidId {
        /// The id the model named.
        id: i64,
        /// The candidate ids of the query.
        valid: Vec<CandidateId>,
    },
    /// The provider's response body is not the JSON the protocol expects.
    #[error("malformed {provider} response: {reason}")]
    MalformedResponse {
        /// The provider kind (`openai`, `ollama`, `anthropic`, `gemini`).
        provider: String,
        /// What was missing or wrong.
        reason: String,
    },
    /// The model declined or was blocked (refusal, safety filter, empty content).
    #[error("{provider} returned no answer: {reason}")]
    NoAnswer {
        /// The provider kind.
        provider: String,
        /// The refusal text, block reason or finish reason.
        reason: String,
    },
    /// The answer was cut off by the output token limit (finish reason `length`, `max_tokens`,
    /// `MAX_TOKENS`); it is never parsed.
    #[error("{provider} cut the answer off at the token limit ({reason}): {answer:?}")]
    Truncated {
        /// The provider kind.
        provider: String,
        /// The finish reason as the server named it.
        reason: String,
        /// The partial answer, truncated to 200 characters.
        answer: String,
    },
    /// The server answered with a non-success status that is not worth retrying, or the last
    /// retryable one before time ran out.
    #[error("HTTP {status} from {provider}: {message}")]
    Http {
        /// The provider kind.
        provider: String,
        /// HTTP status code.
        status: u16,
        /// The provider's error message (scrubbed of the API key, truncated).
        message: String,
    },
    /// Connecting, sending or reading failed (refused connection, reset, per-request timeout).
    #[error("transport error talking to {provider}: {message}")]
    Transport {
        /// The provider kind.
        provider: String,
        /// What failed.
        message: String,
        /// True when the per-request timeout fired.
        timed_out: bool,
    },
    /// The overall deadline passed before a valid answer came back.
    #[error("deadline exceeded after {elapsed:?} ({attempts} attempt(s)); last error: {last}")]
    DeadlineExceeded {
        /// Time spent, from the start of the selection.
        elapsed: Duration,
        /// How many HTTP attempts were made.
        attempts: u32,
        /// The last error seen, or `none` when no attempt could start.
        last: String,
    },
    /// Every selector of a [`crate::Fallback`] or [`crate::Vote`] failed.
    #[error("all {} selector(s) failed: {}", .errors.len(), summarize(.errors))]
    AllFailed {
        /// `(selector name, its error)` in the order they were tried.
        errors: Vec<(String, VlmError)>,
    },
    /// A [`crate::Vote`] got fewer valid answers than its quorum.
    #[error("vote needs {needed} valid answer(s), got {got}")]
    NoQuorum {
        /// Valid answers required.
        needed: usize,
        /// Valid answers received.
        got: usize,
    },
    /// [`crate::AsyncSelection::submit`] was called while a request is in flight.
    #[error("a selection is already in flight")]
    Busy,
    /// The worker thread of an [`crate::AsyncSelection`] is gone (it panicked).
    #[error("the selection worker thread stopped")]
    WorkerGone,
}

fn summarize(errors: &[(String, VlmError)]) -> String {
    errors.iter().map(|(name, e)| format!("{name}: {e}")).collect::<Vec<_>>().join("; ")
}

/// `id` as [`VlmError::InvalidId`] names it: the field is signed because a model can write
/// `-1`, and no candidate list is long enough for the saturation to matter.
pub(crate) fn named(id: CandidateId) -> i64 {
    i64::try_from(id.index()).unwrap_or(i64::MAX)
}

/// Truncates `text` to at most `max` characters (on a char boundary), adding `…` when cut.
pub(crate) fn truncate(text: &str, max: usize) -> String {
    match text.char_indices().nth(max) {
        Some((cut, _)) => format!("{}…", &text[..cut]),
        None => text.to_owned(),
    }
}
