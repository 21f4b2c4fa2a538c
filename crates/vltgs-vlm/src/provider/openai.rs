//! OpenAI Chat Completions, as also served by vLLM, Ollama (`/v1`), llama.cpp server and
//! LM Studio.
//!
//! `POST {base_url}/chat/completions` (the suffix is not added twice), `Authorization: Bearer
//! <key>` when there is a key. The user message holds a text part with the instruction and an
//! `image_url` part whose URL is the image as a base64 `data:` URL, the form every
//! OpenAI-compatible server accepts. The answer is `choices[0].message.content` (a string, or
//! an array of text parts on some servers); `reasoning_content` (vLLM, DeepSeek) or `reasoning`
//! is kept as reasoning; a `refusal` or empty content is [`crate::VlmError::NoAnswer`].

use serde_json::{Value, json};

use super::{
    Header, HttpRequest, ProviderConfig, ProviderKind, ProviderReply, join_nonempty, malformed, no_answer, truncated,
};
use crate::{SelectionQuery, VlmError};

const KIND: ProviderKind = ProviderKind::OpenAi;

/// The request for `query` (the config is assumed validated).
pub fn build_request(config: &ProviderConfig, query: &SelectionQuery) -> HttpRequest {
    let base = config.base();
    let url = if base.ends_with("/chat/completions") { base.to_owned() } else { format!("{base}/chat/completions") };
    let mut messages = Vec::new();
    if let Some(system) = &config.system {
        messages.push(json!({"role": "system", "content": system}));
    }
    messages.push(json!({
        "role": "user",
        "content": [
            {"type": "text", "text": query.instruction()},
            {"type": "image_url", "image_url": {"url": query.image().data_url()}},
        ],
    }));
    let mut body = json!({"model": config.model, "messages": messages, "stream": false});
    if let Some(n) = config.max_tokens {
        body["max_tokens"] = json!(n);
    }
    if let Some(t) = config.temperature {
        body["temperature"] = json!(t);
    }
    let mut headers = Vec::new();
    if let Some(key) = &config.api_key {
        headers.push(Header::secret("authorization", format!("Bearer {}", key.expose())));
    }
    HttpRequest { url, headers, body }
}

/// Reads a Chat Completions response.
///
/// # Errors
/// [`VlmError::MalformedResponse`] without `choices[0].message`; [`VlmError::NoAnswer`] for a
/// refusal or empty content.
pub fn parse_response(v: &Value) -> Result<ProviderReply, VlmError> {
    let choice = v.get("choices").and_then(|c| c.get(0)).ok_or_else(|| malformed(KIND, "no choices[0]"))?;
    let message = choice.get("message").ok_or_else(|| malformed(KIND, "no choices[0].message"))?;
    if let Some(refusal) = message.get("refusal").and_then(Value::as_str)
        && !refusal.trim().is_empty()
    {
        return Err(no_answer(KIND, format!("refusal: {refusal}")));
    }
    let text = match message.get("content") {
        Some(Value::String(s)) => s.clone(),
        Some(Value::Array(parts)) => {
            parts.iter().filter_map(|p| p.get("text").and_then(Value::as_str)).collect::<Vec<_>>().join("\n")
        }
        Some(Value::Null) | None => String::new(),
        Some(other) => return Err(malformed(KIND, format!("content is {other}"))),
    };
    let reasoning = ["reasoning_content", "reasoning"]
        .iter()
        .find_map(|k| message.get(*k).and_then(Value::as_str))
        .and_then(|r| join_nonempty([r]));
    if text.trim().is_empty() {
        let finish = choice.get("finish_reason").and_then(Value::as_str).unwrap_or("unknown");
        return Err(no_answer(KIND, format!("empty content (finish_reason {finish})")));
    }
    if choice.get("finish_reason").and_then(Value::as_str) == Some("length") {
        return Err(truncated(KIND, "finish_reason length", &text));
    }
    let usage = super::usage_at(v.get("usage"), "prompt_tokens", "completion_tokens");
    Ok(ProviderReply { text, reasoning, usage })
}
