//! Ollama's native chat API.
//!
//! `POST {base_url}/api/chat` with `stream: false`; the image goes in the message's `images`
//! array as plain base64 (no `data:` prefix). Sampling settings go in `options`
//! (`temperature`, `num_predict`). The answer is `message.content`; `message.thinking`
//! (thinking models) is kept as reasoning. Ollama needs no key; when one is configured (a
//! proxy in front of Ollama) it is sent as `Authorization: Bearer`.

use serde_json::{Value, json};

use super::{
    Header, HttpRequest, ProviderConfig, ProviderKind, ProviderReply, join_nonempty, malformed, no_answer, truncated,
};
use crate::{SelectionQuery, VlmError};

const KIND: ProviderKind = ProviderKind::Ollama;

/// The request for `query` (the config is assumed validated).
pub fn build_request(config: &ProviderConfig, query: &SelectionQuery) -> HttpRequest {
    let base = config.base();
    let url = if base.ends_with("/api/chat") {
        base.to_owned()
    } else {
        format!("{}/api/chat", base.trim_end_matches("/api"))
    };
    let mut messages = Vec::new();
    if let Some(system) = &config.system {
        messages.push(json!({"role": "system", "content": system}));
    }
    messages.push(json!({
        "role": "user",
        "content": query.instruction(),
        "images": [query.image().base64()],
    }));
    let mut options = serde_json::Map::new();
    if let Some(t) = config.temperature {
        options.insert("temperature".into(), json!(t));
    }
    if let Some(n) = config.max_tokens {
        options.insert("num_predict".into(), json!(n));
    }
    let mut body = json!({"model": config.model, "messages": messages, "stream": false});
    if !options.is_empty() {
        body["options"] = Value::Object(options);
    }
    let mut headers = Vec::new();
    if let Some(key) = &config.api_key {
        headers.push(Header::secret("authorization", format!("Bearer {}", key.expose())));
    }
    HttpRequest { url, headers, body }
}

/// Reads an `/api/chat` response.
///
/// # Errors
/// [`VlmError::MalformedResponse`] without `message.content`; [`VlmError::NoAnswer`] when it
/// is empty.
pub fn parse_response(v: &Value) -> Result<ProviderReply, VlmError> {
    let message = v.get("message").ok_or_else(|| malformed(KIND, "no message"))?;
    let text =
        message.get("content").and_then(Value::as_str).ok_or_else(|| malformed(KIND, "no message.content string"))?;
    let reasoning = message.get("thinking").and_then(Value::as_str).and_then(|r| join_nonempty([r]));
    if text.trim().is_empty() {
        let reason = v.get("done_reason").and_then(Value::as_str).unwrap_or("unknown");
        return Err(no_answer(KIND, format!("empty content (done_reason {reason})")));
    }
    if v.get("done_reason").and_then(Value::as_str) == Some("length") {
        return Err(truncated(KIND, "done_reason length", text));
    }
    let usage = super::usage_at(Some(v), "prompt_eval_count", "eval_count");
    Ok(ProviderReply { text: text.to_owned(), reasoning, usage })
}
