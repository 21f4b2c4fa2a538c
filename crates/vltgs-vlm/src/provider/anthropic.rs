//! Anthropic Messages API.
//!
//! `POST {base_url}/v1/messages` (or `{base_url}/messages` when the base ends in `/v1`), with
//! `x-api-key` and `anthropic-version: 2023-06-01`. The user message holds an `image` block
//! (`source: {type: base64, media_type, data}`, JPEG/PNG/GIF/WebP only) followed by the text;
//! `max_tokens` is required by the API and defaults to 1024. The answer is the `text` blocks of
//! `content`; `thinking` blocks are kept as reasoning; `stop_reason: refusal` or no text is
//! [`crate::VlmError::NoAnswer`].

use serde_json::{Value, json};

use super::{
    Header, HttpRequest, ProviderConfig, ProviderKind, ProviderReply, join_nonempty, malformed, no_answer, truncated,
};
use crate::{SelectionQuery, VlmError};

const KIND: ProviderKind = ProviderKind::Anthropic;

/// The API version header sent.
pub const API_VERSION: &str = "2023-06-01";

/// Output token limit when the config sets none (the API requires one).
pub const DEFAULT_MAX_TOKENS: u32 = 1024;

const MEDIA_TYPES: [&str; 4] = ["image/jpeg", "image/png", "image/gif", "image/webp"];

/// The request for `query` (the config is assumed validated).
///
/// # Errors
/// [`VlmError::InvalidQuery`] for an image type the API does not take.
pub fn build_request(config: &ProviderConfig, query: &SelectionQuery) -> Result<HttpRequest, VlmError> {
    let mime = query.image().mime();
    if !MEDIA_TYPES.contains(&mime) {
        return Err(VlmError::InvalidQuery {
            reason: format!("Anthropic takes JPEG, PNG, GIF or WebP images, not {mime}"),
        });
    }
    let base = config.base();
    let url = if base.ends_with("/v1/messages") {
        base.to_owned()
    } else if base.ends_with("/v1") {
        format!("{base}/messages")
    } else {
        format!("{base}/v1/messages")
    };
    let mut body = json!({
        "model": config.model,
        "max_tokens": config.max_tokens.unwrap_or(DEFAULT_MAX_TOKENS),
        "messages": [{
            "role": "user",
            "content": [
                {"type": "image", "source": {"type": "base64", "media_type": mime, "data": query.image().base64()}},
                {"type": "text", "text": query.instruction()},
            ],
        }],
    });
    if let Some(system) = &config.system {
        body["system"] = json!(system);
    }
    if let Some(t) = config.temperature {
        // The Messages API takes 0..=1.
        body["temperature"] = json!(t.min(1.0));
    }
    let mut headers = vec![Header::plain("anthropic-version", API_VERSION)];
    if let Some(key) = &config.api_key {
        headers.push(Header::secret("x-api-key", key.expose()));
    }
    Ok(HttpRequest { url, headers, body })
}

/// Reads a Messages response.
///
/// # Errors
/// [`VlmError::MalformedResponse`] without a `content` array; [`VlmError::NoAnswer`] for a
/// refusal or no text.
pub fn parse_response(v: &Value) -> Result<ProviderReply, VlmError> {
    let blocks = v.get("content").and_then(Value::as_array).ok_or_else(|| malformed(KIND, "no content array"))?;
    let of_type = |t: &str, field: &str| {
        join_nonempty(
            blocks
                .iter()
                .filter(|b| b.get("type").and_then(Value::as_str) == Some(t))
                .filter_map(|b| b.get(field).and_then(Value::as_str))
                .collect::<Vec<_>>(),
        )
    };
    let stop = v.get("stop_reason").and_then(Value::as_str).unwrap_or("unknown");
    match of_type("text", "text") {
        Some(text) if stop == "max_tokens" => Err(truncated(KIND, "stop_reason max_tokens", &text)),
        Some(text) if stop != "refusal" => Ok(ProviderReply {
            text,
            reasoning: of_type("thinking", "thinking"),
            usage: super::usage_at(v.get("usage"), "input_tokens", "output_tokens"),
        }),
        _ => Err(no_answer(KIND, format!("no text (stop_reason {stop})"))),
    }
}
