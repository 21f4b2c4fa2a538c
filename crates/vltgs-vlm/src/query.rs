//! What a selector is asked ([`SelectionQuery`]) and what it answers ([`Selection`]).

use std::sync::Arc;
use std::time::Duration;

use base64::Engine as _;
use vltgs_core::CandidateId;

use crate::VlmError;

/// An encoded image (PNG, JPEG, ...) with its MIME type, shared cheaply between threads.
#[derive(Clone, PartialEq, Eq)]
pub struct ImageData {
    bytes: Arc<[u8]>,
    mime: String,
}

impl ImageData {
    /// Wraps encoded image bytes. `mime` is e.g. `image/jpeg` or `image/png`.
    ///
    /// # Errors
    /// [`VlmError::InvalidQuery`] when `bytes` is empty or `mime` does not start with `image/`.
    pub fn new(bytes: impl Into<Arc<[u8]>>, mime: impl Into<String>) -> Result<Self, VlmError> {
        let bytes = bytes.into();
        let mime = mime.into().trim().to_ascii_lowercase();
        if bytes.is_empty() {
            return Err(VlmError::InvalidQuery { reason: "image is empty".into() });
        }
        let subtype = mime.strip_prefix("image/").unwrap_or("");
        if subtype.is_empty() || !subtype.chars().all(|c| c.is_ascii_alphanumeric() || "+-.".contains(c)) {
            return Err(VlmError::InvalidQuery { reason: format!("image MIME type {mime:?} is not image/<subtype>") });
        }
        Ok(Self { bytes, mime })
    }

    /// Wraps bytes whose type is recognised from their magic number (PNG, JPEG, GIF, WebP).
    ///
    /// # Errors
    /// [`VlmError::InvalidQuery`] when the format is not recognised.
    pub fn sniff(bytes: impl Into<Arc<[u8]>>) -> Result<Self, VlmError> {
        let bytes = bytes.into();
        let mime = sniff_mime(&bytes).ok_or_else(|| VlmError::InvalidQuery {
            reason: "image format not recognised (expected PNG, JPEG, GIF or WebP)".into(),
        })?;
        Self::new(bytes, mime)
    }

    /// The encoded bytes.
    pub fn bytes(&self) -> &[u8] {
        &self.bytes
    }

    /// The MIME type, lower case.
    pub fn mime(&self) -> &str {
        &self.mime
    }

    /// Standard base64 (with padding) of the bytes.
    pub fn base64(&self) -> String {
        base64::engine::general_purpose::STANDARD.encode(&self.bytes)
    }

    /// `data:<mime>;base64,<data>` URL.
    pub fn data_url(&self) -> String {
        format!("data:{};base64,{}", self.mime, self.base64())
    }
}

impl std::fmt::Debug for ImageData {
    // Thousands of base64 bytes in a log line help nobody.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ImageData").field("mime", &self.mime).field("len_bytes", &self.bytes.len()).finish()
    }
}

/// The MIME type of PNG, JPEG, GIF and WebP bytes, from their magic number.
pub fn sniff_mime(bytes: &[u8]) -> Option<&'static str> {
    if bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
        Some("image/png")
    } else if bytes.starts_with(&[0xFF, 0xD8, 0xFF]) {
        Some("image/jpeg")
    } else if bytes.starts_with(b"GIF87a") || bytes.starts_with(b"GIF89a") {
        Some("image/gif")
    } else if bytes.len() >= 12 && &bytes[..4] == b"RIFF" && &bytes[8..12] == b"WEBP" {
        Some("image/webp")
    } else {
        None
    }
}

/// One numbered trajectory drawn on the image: the selector's view of a candidate, its number
/// and its goal distance (the planner's candidate, with its path, is `vltgs_candidates::Candidate`;
/// both are numbered by the same [`CandidateId`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OfferedCandidate {
    /// The number drawn next to the trajectory on the image.
    pub id: CandidateId,
    /// Distance from the trajectory's end to the goal, metres (lower is closer).
    pub goal_distance_m: f64,
}

/// One question to a selector: the annotated image, the candidates on it, the instruction.
#[derive(Debug, Clone, PartialEq)]
pub struct SelectionQuery {
    image: ImageData,
    candidates: Vec<OfferedCandidate>,
    instruction: String,
}

impl SelectionQuery {
    /// Builds a query. The instruction is the text sent to the model, usually
    /// [`crate::PromptTemplate::render`] of the candidates.
    ///
    /// # Errors
    /// [`VlmError::InvalidQuery`] when there is no candidate, an id repeats, a goal distance is
    /// not finite, or the instruction is blank.
    pub fn new(
        image: ImageData,
        candidates: Vec<OfferedCandidate>,
        instruction: impl Into<String>,
    ) -> Result<Self, VlmError> {
        let instruction = instruction.into();
        if candidates.is_empty() {
            return Err(VlmError::InvalidQuery { reason: "no candidate trajectories".into() });
        }
        let mut ids: Vec<CandidateId> = candidates.iter().map(|c| c.id).collect();
        ids.sort_unstable();
        if let Some(w) = ids.windows(2).find(|w| w[0] == w[1]) {
            return Err(VlmError::InvalidQuery { reason: format!("candidate id {} appears more than once", w[0]) });
        }
        if let Some(c) = candidates.iter().find(|c| !c.goal_distance_m.is_finite()) {
            return Err(VlmError::InvalidQuery {
                reason: format!("candidate {} has a non-finite goal distance {}", c.id, c.goal_distance_m),
            });
        }
        if instruction.trim().is_empty() {
            return Err(VlmError::InvalidQuery { reason: "instruction is blank".into() });
        }
        Ok(Self { image, candidates, instruction })
    }

    /// The annotated image.
    pub fn image(&self) -> &ImageData {
        &self.image
    }

    /// The candidates, in the order given.
    pub fn candidates(&self) -> &[OfferedCandidate] {
        &self.candidates
    }

    /// The candidate ids, ascending.
    pub fn ids(&self) -> Vec<CandidateId> {
        let mut ids: Vec<CandidateId> = self.candidates.iter().map(|c| c.id).collect();
        ids.sort_unstable();
        ids
    }

    /// Whether `id` is one of the candidates.
    pub fn contains(&self, id: CandidateId) -> bool {
        self.candidates.iter().any(|c| c.id == id)
    }

    /// The text sent to the model.
    pub fn instruction(&self) -> &str {
        &self.instruction
    }
}

/// A selector's choice. `id` is always one of the query's candidate ids.
#[derive(Debug, Clone, PartialEq)]
pub struct Selection {
    /// The chosen candidate id.
    pub id: CandidateId,
    /// The model's answer text as received (empty for offline selectors).
    pub raw_answer: String,
    /// Wall time from the start of the selection to the answer, retries included.
    pub latency: Duration,
    /// Who chose: `openai:gpt-4o`, `heuristic`, `vote(...)`, ...
    pub provider: String,
    /// The model's reasoning when it gave any (thinking blocks, `<think>` text), or a
    /// combinator's explanation (vote tally); `None` otherwise.
    pub reasoning: Option<String>,
    /// Tokens the server reported for the answering request (`None` offline or when the API
    /// did not say).
    pub usage: Option<TokenUsage>,
}

/// Tokens one request used, as the provider reported them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub struct TokenUsage {
    /// Prompt tokens, the image included.
    pub input: u64,
    /// Answer tokens, reasoning included where the API counts it there.
    pub output: u64,
}
