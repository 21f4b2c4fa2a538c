//! The blocking HTTP transport: [`HttpSelector`] sends what [`crate::provider`] builds.
//!
//! reqwest's blocking client with rustls and the ring crypto provider (no OpenSSL, no C build).
//! Each attempt gets `min(request_timeout, time left to the deadline)`; 429, 5xx and connection
//! errors are retried with exponential backoff or the server's `Retry-After`, but never past the
//! deadline: a wait that would end after it gives up at once, however large (every sum of an
//! instant and a wait is checked, so no value a server or a profile sends can overflow). Other
//! statuses (400, 401, 404...) fail at once. A well-formed answer that names no valid id is not
//! retried: asking the same model again is a policy for [`crate::Vote`] or [`crate::Fallback`]
//! to decide.
//!
//! Redirects are never followed: a 3xx is an error naming the status, so a key header cannot
//! follow a redirect to another host or down to plain http. Response bodies over
//! [`MAX_RESPONSE_BYTES`] are refused without being read further.

use std::io::Read;
use std::sync::Once;
use std::thread;
use std::time::{Duration, Instant, SystemTime};

use crate::parse::{ParseMode, parse_answer_with};
use crate::provider::{self, ProviderConfig, scrub};
use crate::retry::{RetryPolicy, is_retryable_status, retry_after};
use crate::{Selection, SelectionQuery, Selector, VlmError};

static CRYPTO: Once = Once::new();

/// Installs ring as rustls' process-wide crypto provider, once. Harmless when the
/// application installed one before.
pub fn install_crypto_provider() {
    CRYPTO.call_once(|| {
        // Err means a provider is already installed: keep it. rustls 0.23.48 deprecates ring's
        // provider for lacking post-quantum key exchange; the alternative, aws-lc-rs, is a C
        // build the project avoids. Classical X25519/ECDHE is what the provider APIs offer today.
        #[allow(deprecated)]
        let _ = rustls::crypto::ring::default_provider().install_default();
    });
}

/// The largest response body read (4 MiB): a selection answer is a few kB; anything bigger is
/// a misdirected request or a hostile server, refused before it fills memory.
pub const MAX_RESPONSE_BYTES: u64 = 4 << 20;

/// Transport settings.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct HttpOptions {
    /// Limit for one attempt, connection to last byte.
    pub request_timeout: Duration,
    /// Retries.
    pub retry: RetryPolicy,
    /// Whether to honour `HTTP(S)_PROXY` and the system proxy settings.
    pub use_system_proxy: bool,
    /// How answers are read ([`ParseMode::Strict`] unless a person is watching).
    pub parse: ParseMode,
}

impl Default for HttpOptions {
    /// 10 s per attempt, the default retry policy, system proxies honoured, strict answers.
    fn default() -> Self {
        Self {
            request_timeout: Duration::from_secs(10),
            retry: RetryPolicy::default(),
            use_system_proxy: true,
            parse: ParseMode::Strict,
        }
    }
}

/// A [`Selector`] that asks a vision-language model over HTTP.
///
/// `Debug` shows the provider, model and URL, never the key.
pub struct HttpSelector {
    config: ProviderConfig,
    options: HttpOptions,
    client: reqwest::blocking::Client,
}

impl std::fmt::Debug for HttpSelector {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("HttpSelector")
            .field("config", &self.config)
            .field("options", &self.options)
            .finish_non_exhaustive()
    }
}

/// What one attempt ended with.
enum Attempt {
    Done(Result<Selection, VlmError>),
    Retry { error: VlmError, wait: Option<Duration> },
}

impl HttpSelector {
    /// A selector for `config`.
    ///
    /// # Errors
    /// [`VlmError::InvalidConfig`] when the config does not validate, the timeout is zero, or
    /// the HTTP client cannot be built.
    pub fn new(config: ProviderConfig, options: HttpOptions) -> Result<Self, VlmError> {
        config.validate()?;
        if options.request_timeout.is_zero() || options.retry.max_attempts == 0 {
            return Err(VlmError::InvalidConfig {
                field: "request_timeout / max_attempts".into(),
                reason: "must be positive".into(),
            });
        }
        install_crypto_provider();
        let mut builder = reqwest::blocking::Client::builder()
            .user_agent(concat!("vltgs-vlm/", env!("CARGO_PKG_VERSION")))
            // Per-attempt timeouts are set on each request; this only bounds a stuck connect
            // (capped: a profile's "forever" must not reach the timer as an overflowing value).
            .connect_timeout(options.request_timeout.min(Duration::from_secs(86_400)))
            .timeout(None)
            // A redirect would carry the key headers to wherever the server points.
            .redirect(reqwest::redirect::Policy::none());
        // A request to this machine never goes through a proxy: a proxy on the way would read
        // the key (sent in clear over http://) and nothing on loopback needs one.
        if !options.use_system_proxy || provider::is_loopback_url(&config.base_url) {
            builder = builder.no_proxy();
        }
        let client = builder.build().map_err(|e| VlmError::InvalidConfig {
            field: "http client".into(),
            reason: scrub(config.api_key.as_ref(), &e.to_string()),
        })?;
        Ok(Self { config, options, client })
    }

    /// The provider config.
    pub fn config(&self) -> &ProviderConfig {
        &self.config
    }

    fn attempt(&self, query: &SelectionQuery, timeout: Duration, start: Instant) -> Attempt {
        let kind = self.config.kind;
        let key = self.config.api_key.as_ref();
        let request = match provider::build_request(&self.config, query) {
            Ok(r) => r,
            Err(e) => return Attempt::Done(Err(e)),
        };
        let mut builder = self
            .client
            .post(&request.url)
            .timeout(timeout)
            .header("content-type", "application/json")
            .body(request.body.to_string());
        for h in &request.headers {
            builder = builder.header(h.name.as_str(), h.value());
        }
        let response = match builder.send() {
            Ok(r) => r,
            Err(e) => {
                return Attempt::Retry { error: transport_error(kind, key, &e), wait: None };
            }
        };
        let status = response.status().as_u16();
        let header = |name: &str| response.headers().get(name).and_then(|v| v.to_str().ok()).map(str::to_owned);
        let wait =
            retry_after(header("retry-after").as_deref(), header("retry-after-ms").as_deref(), SystemTime::now());
        if (300..400).contains(&status) {
            let to = header("location").map(|l| format!(" to {}", scrub(key, &l))).unwrap_or_default();
            return Attempt::Done(Err(VlmError::Http {
                provider: kind.to_string(),
                status,
                message: format!("redirect{to} not followed (set base_url to the final address)"),
            }));
        }
        let body = match read_body(response) {
            Ok(b) => b,
            Err(BodyError::TooLarge(len)) => {
                return Attempt::Done(Err(VlmError::MalformedResponse {
                    provider: kind.to_string(),
                    reason: format!("response body of {len} bytes refused (limit {MAX_RESPONSE_BYTES})"),
                }));
            }
            Err(BodyError::Io(e)) => {
                let error = VlmError::Transport {
                    provider: kind.to_string(),
                    message: scrub(key, &format!("reading the response: {e}")),
                    timed_out: e.kind() == std::io::ErrorKind::TimedOut,
                };
                return Attempt::Retry { error, wait: None };
            }
        };
        if !(200..300).contains(&status) {
            let error = VlmError::Http {
                provider: kind.to_string(),
                status,
                message: provider::error_body_message(&body, key),
            };
            return if is_retryable_status(status) {
                Attempt::Retry { error, wait }
            } else {
                Attempt::Done(Err(error))
            };
        }
        let result = provider::parse_response(kind, &body).and_then(|reply| {
            let parsed = parse_answer_with(&reply.text, &query.ids(), self.options.parse)?;
            let reasoning = [reply.reasoning, parsed.thinking].into_iter().flatten().collect::<Vec<_>>();
            Ok(Selection {
                id: parsed.id,
                raw_answer: reply.text,
                latency: start.elapsed(),
                provider: self.config.label(),
                usage: reply.usage,
                reasoning: (!reasoning.is_empty()).then(|| reasoning.join("\n")),
            })
        });
        Attempt::Done(result.map_err(|e| scrub_error(e, key)))
    }
}

impl Selector for HttpSelector {
    fn name(&self) -> String {
        self.config.label()
    }

    fn select(&self, query: &SelectionQuery, deadline: Instant) -> Result<Selection, VlmError> {
        let start = Instant::now();
        let label = self.config.label();
        let mut attempts = 0u32;
        let mut last: Option<VlmError> = None;
        let give_up = |attempts: u32, last: Option<VlmError>| VlmError::DeadlineExceeded {
            elapsed: start.elapsed(),
            attempts,
            last: last.map_or_else(|| "none".to_owned(), |e| e.to_string()),
        };
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            if left < Duration::from_millis(1) {
                return Err(give_up(attempts, last));
            }
            attempts += 1;
            let timeout = self.options.request_timeout.min(left);
            tracing::debug!(provider = %label, attempt = attempts, ?timeout, "sending selection request");
            let (error, wait) = match self.attempt(query, timeout, start) {
                Attempt::Done(result) => {
                    if let Err(e) = &result {
                        tracing::warn!(provider = %label, attempt = attempts, "selection failed: {e}");
                    }
                    return result;
                }
                Attempt::Retry { error, wait } => (error, wait),
            };
            if attempts >= self.options.retry.max_attempts {
                tracing::warn!(provider = %label, attempts, "giving up: {error}");
                return Err(error);
            }
            let wait = wait.unwrap_or_else(|| self.options.retry.backoff(attempts));
            // `None`: the wait is beyond what an Instant can hold, so beyond any deadline.
            if Instant::now().checked_add(wait).is_none_or(|end| end >= deadline) {
                tracing::warn!(provider = %label, attempts, ?wait, "no time left to retry: {error}");
                return Err(give_up(attempts, Some(error)));
            }
            tracing::info!(provider = %label, attempt = attempts, ?wait, "retrying after: {error}");
            last = Some(error);
            thread::sleep(wait);
        }
    }
}

enum BodyError {
    TooLarge(u64),
    Io(std::io::Error),
}

/// The body, at most [`MAX_RESPONSE_BYTES`]: a declared length over it is refused before
/// reading, an undeclared one is read only up to one byte past it.
fn read_body(response: reqwest::blocking::Response) -> Result<Vec<u8>, BodyError> {
    if let Some(len) = response.content_length()
        && len > MAX_RESPONSE_BYTES
    {
        return Err(BodyError::TooLarge(len));
    }
    let mut body = Vec::new();
    response.take(MAX_RESPONSE_BYTES + 1).read_to_end(&mut body).map_err(BodyError::Io)?;
    if body.len() as u64 > MAX_RESPONSE_BYTES {
        return Err(BodyError::TooLarge(body.len() as u64));
    }
    Ok(body)
}

fn transport_error(kind: provider::ProviderKind, key: Option<&provider::ApiKey>, e: &reqwest::Error) -> VlmError {
    // reqwest's Display omits the cause ("error sending request"); walk the chain.
    let mut message = e.to_string();
    let mut source = std::error::Error::source(e);
    while let Some(s) = source {
        message.push_str(": ");
        message.push_str(&s.to_string());
        source = s.source();
    }
    VlmError::Transport { provider: kind.to_string(), message: scrub(key, &message), timed_out: e.is_timeout() }
}

/// Model answers are echoed in errors; a model could echo a key it saw. Scrub them.
fn scrub_error(e: VlmError, key: Option<&provider::ApiKey>) -> VlmError {
    match e {
        VlmError::Unparseable { reason, answer } => VlmError::Unparseable { reason, answer: scrub(key, &answer) },
        VlmError::MalformedResponse { provider, reason } => {
            VlmError::MalformedResponse { provider, reason: scrub(key, &reason) }
        }
        VlmError::NoAnswer { provider, reason } => VlmError::NoAnswer { provider, reason: scrub(key, &reason) },
        VlmError::Truncated { provider, reason, answer } => {
            VlmError::Truncated { provider, reason, answer: scrub(key, &answer) }
        }
        other => other,
    }
}
