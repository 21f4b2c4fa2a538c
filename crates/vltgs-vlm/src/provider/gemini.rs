//! Google Gemini `generateContent`.
//!
//! `POST {base_url}/v1beta/models/{model}:generateContent` (or `{base_url}/models/...` when the
//! base already ends in `/v1beta` or `/v1`). The key goes in the `x-goog-api-key` header, never
//! in the URL, so URLs in errors and logs hold no secret. The user content holds a text part
//! and an `inline_data` part (`mime_type`, base64 `data`); `systemInstruction` and
//! `generationConfig` (`temperature`, `maxOutputTokens`) are set when configured. The answer
//! is the text parts of `candidates[0].content`; parts flagged `thought: true` are reasoning;
//! a `promptFeedback.blockReason` or a candidate without text (finish reason `SAFETY`, ...) is
//! [`crate::VlmError::NoAnswer`].

use serde_json::{Value, json};

use super::{
    Header, HttpRequest, ProviderConfig, ProviderKind, ProviderReply, join_nonempty, malformed, no_answer, truncated,
};
use crate::{SelectionQuery, VlmError};

const KIND: ProviderKind = ProviderKind::Gemini;

/// The request for `query` (the config is assumed validated: the model is URL-safe).
pub fn build_request(config: &ProviderConfig, query: &SelectionQuery) -> HttpRequest {
    let base = config.base();
    let model = config.model.trim().trim_start_matches("models/");
    let url = if base.ends_with("/v1beta") || base.ends_with("/v1") {
        format!("{base}/models/{model}:generateContent")
    } else {
        format!("{base}/v1beta/models/{model}:generateContent")
    };
    let mut body = json!({
        "contents": [{
            "role": "user",
            "parts": [
                {"text": query.instruction()},
                {"inline_data": {"mime_type": query.image().mime(), "data": query.image().base64()}},
            ],
        }],
    });
    if let Some(system) = &config.system {
        body["systemInstruction"] = json!({"parts": [{"text": system}]});
    }
    let mut generation = serde_json::Map::new();
    if let Some(t) = config.temperature {
        generation.insert("temperature".into(), json!(t));
    }
    if let Some(n) = config.max_tokens {
        generation.insert("maxOutputTokens".into(), json!(n));
    }
    if !generation.is_empty() {
        body["generationConfig"] = Value::Object(generation);
    }
    let mut headers = Vec::new();
    if let Some(key) = &config.api_key {
        headers.push(Header::secret("x-goog-api-key", key.expose()));
    }
    HttpRequest { url, headers, body }
}

/// Reads a `generateContent` response.
///
/// # Errors
/// [`VlmError::MalformedResponse`] without candidates; [`VlmError::NoAnswer`] for blocked
/// prompts and candidates without text.
pub fn parse_response(v: &Value) -> Result<ProviderReply, VlmError> {
    if let Some(block) = v.get("promptFeedback").and_then(|f| f.get("blockReason")).and_then(Value::as_str) {
        return Err(no_answer(KIND, format!("prompt blocked ({block})")));
    }
    let candidate = v.get("candidates").and_then(|c| c.get(0)).ok_or_else(|| malformed(KIND, "no candidates[0]"))?;
    let parts = candidate
        .get("content")
        .and_then(|c| c.get("parts"))
        .and_then(Value::as_array)
        .map(Vec::as_slice)
        .unwrap_or_default();
    let is_thought = |p: &&Value| p.get("thought").and_then(Value::as_bool) == Some(true);
    let texts = |thought: bool| {
        join_nonempty(
            parts
                .iter()
                .filter(|p| is_thought(p) == thought)
                .filter_map(|p| p.get("text").and_then(Value::as_str))
                .collect::<Vec<_>>(),
        )
    };
    let finish = candidate.get("finishReason").and_then(Value::as_str);
    match texts(false) {
        Some(text) if finish == Some("MAX_TOKENS") => Err(truncated(KIND, "finishReason MAX_TOKENS", &text)),
        Some(text) => Ok(ProviderReply {
            text,
            reasoning: texts(true),
            usage: super::usage_at(v.get("usageMetadata"), "promptTokenCount", "candidatesTokenCount"),
        }),
        None => Err(no_answer(KIND, format!("no text (finishReason {})", finish.unwrap_or("unknown")))),
    }
}
