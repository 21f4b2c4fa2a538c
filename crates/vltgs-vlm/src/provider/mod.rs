//! Sans-io protocol code: building a provider's HTTP request and reading its response are pure
//! functions of data, tested on recorded JSON. The transport (`HttpSelector`, feature `http`) only
//! moves bytes.

pub mod anthropic;
pub mod gemini;
pub mod ollama;
pub mod openai;

use std::fmt;
use std::str::FromStr;

use serde_json::Value;

use crate::error::truncate;
use crate::{SelectionQuery, VlmError};

/// The wire protocols spoken.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ProviderKind {
    /// OpenAI Chat Completions (`POST {base}/chat/completions`): OpenAI, vLLM, Ollama's `/v1`,
    /// llama.cpp server, LM Studio.
    #[serde(rename = "openai")]
    OpenAi,
    /// Ollama's native `POST {base}/api/chat`.
    Ollama,
    /// Anthropic Messages (`POST {base}/v1/messages`).
    Anthropic,
    /// Google Gemini `POST {base}/v1beta/models/{model}:generateContent`.
    Gemini,
}

impl ProviderKind {
    /// All kinds.
    pub const ALL: [ProviderKind; 4] = [Self::OpenAi, Self::Ollama, Self::Anthropic, Self::Gemini];

    /// Lower-case name: `openai`, `ollama`, `anthropic`, `gemini`.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::OpenAi => "openai",
            Self::Ollama => "ollama",
            Self::Anthropic => "anthropic",
            Self::Gemini => "gemini",
        }
    }

    /// The public endpoint's base URL.
    pub fn default_base_url(self) -> &'static str {
        match self {
            Self::OpenAi => "https://api.openai.com/v1",
            Self::Ollama => "http://localhost:11434",
            Self::Anthropic => "https://api.anthropic.com",
            Self::Gemini => "https://generativelanguage.googleapis.com",
        }
    }

    /// The conventional environment variable holding the key (`None` for Ollama).
    pub fn default_api_key_env(self) -> Option<&'static str> {
        match self {
            Self::OpenAi => Some("OPENAI_API_KEY"),
            Self::Ollama => None,
            Self::Anthropic => Some("ANTHROPIC_API_KEY"),
            Self::Gemini => Some("GEMINI_API_KEY"),
        }
    }
}

impl fmt::Display for ProviderKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for ProviderKind {
    type Err = VlmError;
    fn from_str(s: &str) -> Result<Self, VlmError> {
        Self::ALL.into_iter().find(|k| k.as_str().eq_ignore_ascii_case(s.trim())).ok_or_else(|| {
            VlmError::InvalidConfig {
                field: "provider".into(),
                reason: format!("unknown provider {s:?} (expected openai, ollama, anthropic or gemini)"),
            }
        })
    }
}

/// An API key. It cannot be printed: `Debug` shows `ApiKey(***)` and there is no `Display`.
#[derive(Clone, PartialEq, Eq)]
pub struct ApiKey(String);

impl ApiKey {
    /// Wraps a key.
    ///
    /// # Errors
    /// [`VlmError::InvalidConfig`] when the key is blank or holds characters that cannot go in
    /// an HTTP header (the message does not show the key).
    pub fn new(key: impl Into<String>) -> Result<Self, VlmError> {
        let key = key.into().trim().to_owned();
        if key.is_empty() || !key.chars().all(|c| c.is_ascii_graphic()) {
            return Err(VlmError::InvalidConfig {
                field: "api_key".into(),
                reason: "the key is blank or holds characters not allowed in an HTTP header".into(),
            });
        }
        Ok(Self(key))
    }

    /// Reads the key from the environment variable `var`.
    ///
    /// # Errors
    /// [`VlmError::MissingApiKey`] naming the variable (never its value).
    pub fn from_env(var: &str) -> Result<Self, VlmError> {
        let value = std::env::var(var).map_err(|_| VlmError::MissingApiKey { var: var.into() })?;
        Self::new(value).map_err(|_| VlmError::InvalidConfig {
            field: var.into(),
            reason: "the environment variable holds a blank or malformed key".into(),
        })
    }

    /// The key itself, for the header that carries it.
    pub fn expose(&self) -> &str {
        &self.0
    }

    /// `text` with every occurrence of the key replaced by `***`.
    pub fn scrub(&self, text: &str) -> String {
        text.replace(&self.0, "***")
    }
}

impl fmt::Debug for ApiKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("ApiKey(***)")
    }
}

/// Whether `url` is `http(s)://` to this machine: `localhost` (or a name under `.localhost`,
/// with or without the root's trailing dot), `127.0.0.0/8` or `[::1]`. The host is read by the
/// WHATWG parser that reqwest sends the request with (the `url` crate), so a backslash, user
/// info, percent-encoding, IDNA or an IPv4 spelled in hex is read here as it is there.
pub fn is_loopback_url(url: &str) -> bool {
    let Ok(parsed) = url::Url::parse(url.trim()) else { return false };
    if !matches!(parsed.scheme(), "http" | "https") {
        return false;
    }
    match parsed.host() {
        Some(url::Host::Domain(d)) => {
            let d = d.strip_suffix('.').unwrap_or(d).to_ascii_lowercase();
            d == "localhost" || d.ends_with(".localhost")
        }
        Some(url::Host::Ipv4(ip)) => ip.is_loopback(),
        Some(url::Host::Ipv6(ip)) => ip.is_loopback(),
        None => false,
    }
}

/// Whether a key may be sent to `url`: https anywhere, http only to this machine (as the
/// request's parser reads the URL).
fn key_may_travel_to(url: &str) -> bool {
    match url::Url::parse(url.trim()) {
        Ok(parsed) if parsed.scheme() == "https" => parsed.host().is_some(),
        Ok(parsed) if parsed.scheme() == "http" => is_loopback_url(url),
        _ => false,
    }
}

/// The key for a `kind` endpoint at `base_url`, by the rule that keeps a cloud key at home:
///
/// - `explicit_var` names a variable: its key (it must be set); `Some("")` means no key;
/// - no variable named: the kind's usual variable (`OPENAI_API_KEY`...) when `base_url` is the
///   kind's public endpoint and the variable is set, else no key. A self-hosted server at
///   another URL never receives the environment's cloud key unless it is named.
///
/// # Errors
/// [`VlmError::MissingApiKey`] when the named variable is unset; [`VlmError::InvalidConfig`]
/// when it holds a malformed key.
///
/// ```
/// use vltgs_vlm::{ProviderKind, provider::api_key_for};
/// // A vLLM server on the LAN gets no key unless one is named.
/// assert_eq!(api_key_for(ProviderKind::OpenAi, "http://10.0.0.7:8000/v1", None).unwrap(), None);
/// assert!(api_key_for(ProviderKind::OpenAi, "http://10.0.0.7:8000/v1", Some("VLTGS_DOC_UNSET")).is_err());
/// ```
pub fn api_key_for(kind: ProviderKind, base_url: &str, explicit_var: Option<&str>) -> Result<Option<ApiKey>, VlmError> {
    match explicit_var.map(str::trim) {
        Some("") => Ok(None),
        Some(var) => ApiKey::from_env(var).map(Some),
        None => {
            let default = base_url.trim().trim_end_matches('/') == kind.default_base_url();
            match kind.default_api_key_env() {
                Some(var) if default && std::env::var_os(var).is_some() => ApiKey::from_env(var).map(Some),
                _ => Ok(None),
            }
        }
    }
}

/// `text` scrubbed of `key` when there is one.
pub(crate) fn scrub(key: Option<&ApiKey>, text: &str) -> String {
    key.map_or_else(|| text.to_owned(), |k| k.scrub(text))
}

/// What a provider needs to build a request.
#[derive(Debug, Clone, PartialEq)]
pub struct ProviderConfig {
    /// The protocol.
    pub kind: ProviderKind,
    /// Base URL, e.g. `https://api.openai.com/v1` or `http://localhost:11434` (see each
    /// protocol module for what is appended).
    pub base_url: String,
    /// Model name, e.g. `gpt-4o`, `qwen2.5vl:7b`, `claude-sonnet-4-5`, `gemini-2.5-flash`.
    pub model: String,
    /// The key, when the endpoint needs one.
    pub api_key: Option<ApiKey>,
    /// System message (the prompt template's `system`).
    pub system: Option<String>,
    /// Output token limit. Anthropic requires one and gets 1024 when this is `None`; the
    /// others then use the server's default.
    pub max_tokens: Option<u32>,
    /// Sampling temperature; `None` leaves the server's default (some models accept no other).
    pub temperature: Option<f64>,
}

impl ProviderConfig {
    /// A config with the kind's default base URL, no key, no limits.
    pub fn new(kind: ProviderKind, model: impl Into<String>) -> Self {
        Self {
            kind,
            base_url: kind.default_base_url().to_owned(),
            model: model.into(),
            api_key: None,
            system: None,
            max_tokens: None,
            temperature: None,
        }
    }

    /// A config for `kind` and `model` at `base_url` (the kind's public endpoint when `None`),
    /// carrying the key that [`api_key_for`] allows there for `api_key_env`.
    ///
    /// # Errors
    /// As [`api_key_for`].
    pub fn for_endpoint(
        kind: ProviderKind,
        model: impl Into<String>,
        base_url: Option<&str>,
        api_key_env: Option<&str>,
    ) -> Result<Self, VlmError> {
        let mut config = Self::new(kind, model);
        if let Some(url) = base_url {
            config.base_url = url.to_owned();
        }
        config.api_key = api_key_for(kind, &config.base_url, api_key_env)?;
        Ok(config)
    }

    /// Sets the base URL.
    pub fn with_base_url(mut self, url: impl Into<String>) -> Self {
        self.base_url = url.into();
        self
    }

    /// Sets the key.
    pub fn with_api_key(mut self, key: ApiKey) -> Self {
        self.api_key = Some(key);
        self
    }

    /// Checks the URL, model and numbers.
    ///
    /// # Errors
    /// [`VlmError::InvalidConfig`] naming the field.
    pub fn validate(&self) -> Result<(), VlmError> {
        let bad = |field: &str, reason: String| Err(VlmError::InvalidConfig { field: field.into(), reason });
        let url = self.base_url.trim();
        if !(url.starts_with("http://") || url.starts_with("https://")) || url.len() <= "https://".len() {
            return bad(
                "base_url",
                format!("{:?} is not an http:// or https:// URL", scrub(self.api_key.as_ref(), url)),
            );
        }
        if self.api_key.is_some() && !key_may_travel_to(url) {
            return bad(
                "base_url",
                format!(
                    "{:?}: an API key is sent only over https:// or over http:// to a loopback address \
                     (localhost, 127.0.0.0/8, [::1]); use https or drop the key",
                    scrub(self.api_key.as_ref(), url)
                ),
            );
        }
        if self.model.trim().is_empty() {
            return bad("model", "the model name is blank".into());
        }
        if self.kind == ProviderKind::Gemini
            && !self.model.trim_start_matches("models/").chars().all(|c| c.is_ascii_alphanumeric() || "-._".contains(c))
        {
            return bad("model", format!("{:?} cannot go in a Gemini URL path", self.model));
        }
        if self.max_tokens == Some(0) {
            return bad("max_tokens", "must be at least 1".into());
        }
        if let Some(t) = self.temperature
            && !(t.is_finite() && (0.0..=2.0).contains(&t))
        {
            return bad("temperature", format!("{t} is outside 0..=2"));
        }
        Ok(())
    }

    /// `base_url` without trailing slashes.
    pub(crate) fn base(&self) -> &str {
        self.base_url.trim().trim_end_matches('/')
    }

    /// `kind:model`, for logs and [`crate::Selection::provider`].
    pub fn label(&self) -> String {
        format!("{}:{}", self.kind, self.model)
    }
}

/// An HTTP header to send. Secret values are hidden from `Debug`.
#[derive(Clone, PartialEq, Eq)]
pub struct Header {
    /// Header name, lower case.
    pub name: String,
    value: String,
    /// Whether the value is a credential.
    pub secret: bool,
}

impl Header {
    fn plain(name: &str, value: impl Into<String>) -> Self {
        Self { name: name.into(), value: value.into(), secret: false }
    }

    fn secret(name: &str, value: impl Into<String>) -> Self {
        Self { name: name.into(), value: value.into(), secret: true }
    }

    /// The value to put on the wire.
    pub fn value(&self) -> &str {
        &self.value
    }
}

impl fmt::Debug for Header {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let value = if self.secret { "***" } else { &self.value };
        write!(f, "{}: {}", self.name, value)
    }
}

/// A request to send: always a `POST` of a JSON body.
#[derive(Clone, PartialEq)]
pub struct HttpRequest {
    /// Full URL.
    pub url: String,
    /// Headers besides `content-type: application/json`.
    pub headers: Vec<Header>,
    /// The JSON body.
    pub body: Value,
}

impl fmt::Debug for HttpRequest {
    // The body holds the base64 image: show its size, not its content.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("HttpRequest")
            .field("url", &self.url)
            .field("headers", &self.headers)
            .field("body_len", &self.body.to_string().len())
            .finish()
    }
}

/// What the model said.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ProviderReply {
    /// The answer text (text parts joined).
    pub text: String,
    /// Reasoning the server returned separately (thinking blocks, `reasoning_content`).
    pub reasoning: Option<String>,
    /// The request's token counts, when the response carries them.
    pub usage: Option<crate::TokenUsage>,
}

/// Token counts at `input` and `output` of `v` (two non-negative integers), else `None`.
pub(crate) fn usage_at(v: Option<&Value>, input: &str, output: &str) -> Option<crate::TokenUsage> {
    let v = v?;
    Some(crate::TokenUsage { input: v.get(input)?.as_u64()?, output: v.get(output)?.as_u64()? })
}

/// Builds the request for `query` with `config`'s protocol.
///
/// # Errors
/// [`VlmError::InvalidConfig`] when the config does not validate; [`VlmError::InvalidQuery`]
/// when the image type is one the protocol cannot carry.
pub fn build_request(config: &ProviderConfig, query: &SelectionQuery) -> Result<HttpRequest, VlmError> {
    config.validate()?;
    match config.kind {
        ProviderKind::OpenAi => Ok(openai::build_request(config, query)),
        ProviderKind::Ollama => Ok(ollama::build_request(config, query)),
        ProviderKind::Anthropic => anthropic::build_request(config, query),
        ProviderKind::Gemini => Ok(gemini::build_request(config, query)),
    }
}

/// Reads a success (2xx) response body of `kind`.
///
/// # Errors
/// [`VlmError::MalformedResponse`] for bodies that are not the protocol's JSON;
/// [`VlmError::NoAnswer`] for refusals, safety blocks and empty answers.
pub fn parse_response(kind: ProviderKind, body: &[u8]) -> Result<ProviderReply, VlmError> {
    let value: Value = serde_json::from_slice(body).map_err(|e| VlmError::MalformedResponse {
        provider: kind.to_string(),
        reason: format!("not JSON ({e}): {:?}", truncate(&String::from_utf8_lossy(body), 120)),
    })?;
    let reply = match kind {
        ProviderKind::OpenAi => openai::parse_response(&value),
        ProviderKind::Ollama => ollama::parse_response(&value),
        ProviderKind::Anthropic => anthropic::parse_response(&value),
        ProviderKind::Gemini => gemini::parse_response(&value),
    };
    reply.map_err(|e| match e {
        // A 200 that carries an error object: say what the server said.
        VlmError::MalformedResponse { provider, reason } => match error_message(&value) {
            Some(msg) => VlmError::MalformedResponse {
                provider,
                reason: format!("{reason}; server said: {}", truncate(&msg, 200)),
            },
            None => VlmError::MalformedResponse { provider, reason },
        },
        other => other,
    })
}

/// The human-readable message of an error body (`{"error": {"message": ...}}`,
/// `{"error": "..."}`, `{"message": ...}`), or the body itself, truncated; never contains `key`.
pub fn error_body_message(body: &[u8], key: Option<&ApiKey>) -> String {
    let message = serde_json::from_slice::<Value>(body)
        .ok()
        .and_then(|v| error_message(&v))
        .unwrap_or_else(|| String::from_utf8_lossy(body).trim().to_owned());
    let message = if message.is_empty() { "(empty body)".to_owned() } else { message };
    truncate(&scrub(key, &message), 300)
}

fn error_message(v: &Value) -> Option<String> {
    match v.get("error") {
        Some(Value::String(s)) => Some(s.clone()),
        Some(e) => e
            .get("message")
            .and_then(Value::as_str)
            .map(str::to_owned)
            .or_else(|| Some(e.to_string()).filter(|s| s != "null")),
        None => v.get("message").and_then(Value::as_str).map(str::to_owned),
    }
}

pub(crate) fn malformed(kind: ProviderKind, reason: impl Into<String>) -> VlmError {
    VlmError::MalformedResponse { provider: kind.to_string(), reason: reason.into() }
}

pub(crate) fn no_answer(kind: ProviderKind, reason: impl Into<String>) -> VlmError {
    VlmError::NoAnswer { provider: kind.to_string(), reason: reason.into() }
}

/// An answer the output token limit cut off: whatever id it seems to name, the model had not
/// finished saying it.
pub(crate) fn truncated(kind: ProviderKind, reason: &str, text: &str) -> VlmError {
    VlmError::Truncated { provider: kind.to_string(), reason: reason.into(), answer: truncate(text, 200) }
}

/// Joins non-empty pieces with newlines; `None` when nothing is left.
pub(crate) fn join_nonempty<'a>(pieces: impl IntoIterator<Item = &'a str>) -> Option<String> {
    let joined = pieces.into_iter().map(str::trim).filter(|s| !s.is_empty()).collect::<Vec<_>>().join("\n");
    (!joined.is_empty()).then_some(joined)
}

#[cfg(test)]
mod tests;
