//! A whole selector from one TOML file: provider, prompt, timing.
//!
//! ```toml
//! [provider]
//! kind = "openai"                 # openai | ollama | anthropic | gemini
//! base_url = "http://localhost:8000/v1"   # optional: the kind's public endpoint
//! model = "Qwen/Qwen2.5-VL-7B-Instruct"
//! api_key_env = "OPENAI_API_KEY"  # optional; "" for none. Unset: the kind's usual variable,
//!                                 # and only for the kind's public endpoint (see api_key_for)
//! max_tokens = 300                # optional
//! temperature = 0.0               # optional: the server's default
//!
//! [prompt]                        # optional: the paper's prompt
//! template = "..."                # placeholders {ids} {count} {distances} {closest}
//! system = "..."
//!
//! [timing]                        # optional
//! request_timeout_s = 10.0
//! deadline_s = 15.0
//! max_attempts = 4
//! initial_backoff_s = 0.25
//! max_backoff_s = 4.0
//! ```

use std::time::Duration;

use serde::Deserialize;

use crate::provider::{ProviderConfig, ProviderKind};
use crate::retry::RetryPolicy;
use crate::{PromptTemplate, VlmError};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileToml {
    provider: ProviderToml,
    prompt: Option<toml::Table>,
    #[serde(default)]
    timing: TimingToml,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ProviderToml {
    kind: ProviderKind,
    base_url: Option<String>,
    model: String,
    api_key_env: Option<String>,
    max_tokens: Option<u32>,
    temperature: Option<f64>,
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct TimingToml {
    request_timeout_s: Option<f64>,
    deadline_s: Option<f64>,
    max_attempts: Option<u32>,
    initial_backoff_s: Option<f64>,
    max_backoff_s: Option<f64>,
}

/// Everything needed to build and run a selector, read from TOML.
#[derive(Debug, Clone, PartialEq)]
pub struct SelectorConfig {
    /// The provider (the key is read from the environment when [`SelectorConfig::from_toml_str`]
    /// runs).
    pub provider: ProviderConfig,
    /// The prompt; its system message is also in `provider.system`.
    pub prompt: PromptTemplate,
    /// Limit for one HTTP attempt.
    pub request_timeout: Duration,
    /// Overall limit for one selection, retries included.
    pub deadline: Duration,
    /// Retries.
    pub retry: RetryPolicy,
}

fn seconds(field: &str, value: Option<f64>, default: Duration) -> Result<Duration, VlmError> {
    match value {
        None => Ok(default),
        Some(s) if s.is_finite() && s > 0.0 => Duration::try_from_secs_f64(s)
            .map_err(|e| VlmError::InvalidConfig { field: field.into(), reason: e.to_string() }),
        Some(s) => Err(VlmError::InvalidConfig {
            field: field.into(),
            reason: format!("{s} is not a positive number of seconds"),
        }),
    }
}

impl SelectorConfig {
    /// Parses the TOML and reads the API key from its environment variable.
    ///
    /// # Errors
    /// [`VlmError::InvalidConfig`] for syntax errors, unknown keys and bad values;
    /// [`VlmError::MissingApiKey`] when the named variable is unset.
    pub fn from_toml_str(text: &str) -> Result<Self, VlmError> {
        let file: FileToml = toml::from_str(text)
            .map_err(|e| VlmError::InvalidConfig { field: "config".into(), reason: e.to_string() })?;
        let prompt = match file.prompt {
            Some(table) => PromptTemplate::from_toml_str(&table.to_string())?,
            None => PromptTemplate::default(),
        };
        let p = file.provider;
        let kind = p.kind;
        let provider = ProviderConfig {
            system: prompt.system().map(str::to_owned),
            max_tokens: p.max_tokens,
            temperature: p.temperature,
            ..ProviderConfig::for_endpoint(kind, p.model, p.base_url.as_deref(), p.api_key_env.as_deref())?
        };
        provider.validate()?;
        let t = file.timing;
        let defaults = RetryPolicy::default();
        let retry = RetryPolicy {
            max_attempts: t.max_attempts.unwrap_or(defaults.max_attempts).max(1),
            initial_backoff: seconds("timing.initial_backoff_s", t.initial_backoff_s, defaults.initial_backoff)?,
            max_backoff: seconds("timing.max_backoff_s", t.max_backoff_s, defaults.max_backoff)?,
        };
        Ok(Self {
            provider,
            prompt,
            request_timeout: seconds("timing.request_timeout_s", t.request_timeout_s, Duration::from_secs(10))?,
            deadline: seconds("timing.deadline_s", t.deadline_s, Duration::from_secs(15))?,
            retry,
        })
    }

    /// The HTTP selector this config describes.
    ///
    /// # Errors
    /// As [`crate::HttpSelector::new`].
    #[cfg(feature = "http")]
    pub fn build(&self) -> Result<crate::HttpSelector, VlmError> {
        crate::HttpSelector::new(
            self.provider.clone(),
            crate::HttpOptions {
                request_timeout: self.request_timeout,
                retry: self.retry,
                use_system_proxy: true,
                parse: crate::ParseMode::Strict,
            },
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_minimal_ollama_config_uses_defaults_and_needs_no_key() {
        let c = SelectorConfig::from_toml_str("[provider]\nkind = \"ollama\"\nmodel = \"qwen2.5vl:7b\"\n").unwrap();
        assert_eq!(c.provider.base_url, "http://localhost:11434");
        assert_eq!(c.provider.api_key, None);
        assert_eq!(c.prompt, PromptTemplate::default());
        assert_eq!(c.deadline, Duration::from_secs(15));
        assert_eq!(c.retry, RetryPolicy::default());
    }

    #[test]
    fn a_full_config() {
        let text = r#"
[provider]
kind = "gemini"
model = "gemini-2.5-flash"
api_key_env = ""
max_tokens = 50
temperature = 0.2
[prompt]
template = "Choose among {ids}. {'trajectory': []}"
system = "Be brief."
[timing]
request_timeout_s = 2.5
deadline_s = 5
max_attempts = 2
"#;
        let c = SelectorConfig::from_toml_str(text).unwrap();
        assert_eq!(c.provider.kind, ProviderKind::Gemini);
        assert_eq!(c.provider.system.as_deref(), Some("Be brief."));
        assert_eq!(c.provider.max_tokens, Some(50));
        assert_eq!(c.request_timeout, Duration::from_millis(2500));
        assert_eq!(c.deadline, Duration::from_secs(5));
        assert_eq!(c.retry.max_attempts, 2);
        assert!(c.prompt.template().starts_with("Choose among {ids}"));
    }

    #[test]
    fn bad_configs_name_the_problem() {
        let cases = [
            ("[provider]\nkind = \"bard\"\nmodel = \"m\"", "config"),
            ("[provider]\nkind = \"ollama\"\nmodel = \"m\"\nmodle = 1", "config"),
            ("[provider]\nkind = \"ollama\"\nmodel = \"m\"\n[timing]\ndeadline_s = -1", "timing.deadline_s"),
            ("[provider]\nkind = \"ollama\"\nmodel = \"m\"\nbase_url = \"localhost\"", "base_url"),
            ("[provider]\nkind = \"ollama\"\nmodel = \"m\"\n[prompt]\ntemplate = \"{idz}\"", "prompt.template"),
        ];
        for (text, field_expected) in cases {
            match SelectorConfig::from_toml_str(text) {
                Err(VlmError::InvalidConfig { field, .. }) => assert_eq!(field, field_expected, "{text}"),
                other => panic!("{text}: {other:?}"),
            }
        }
        let missing = "[provider]\nkind = \"anthropic\"\nmodel = \"m\"\napi_key_env = \"VLTGS_VLM_TEST_UNSET_KEY_VAR\"";
        assert_eq!(
            SelectorConfig::from_toml_str(missing),
            Err(VlmError::MissingApiKey { var: "VLTGS_VLM_TEST_UNSET_KEY_VAR".into() })
        );
    }
}
