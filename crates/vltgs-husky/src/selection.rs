//! Building the selector a profile names.

use vltgs_vlm::{ApiKey, Heuristic, HttpOptions, HttpSelector, ProviderConfig, ProviderKind, Selector};

use crate::{HuskyError, SelectorProfile};

/// The selector of a profile: [`Heuristic`] for `heuristic`, else an [`HttpSelector`] for the
/// provider, model and base URL. The API key is read from the provider's usual variable
/// (`OPENAI_API_KEY`, `ANTHROPIC_API_KEY`, `GEMINI_API_KEY`) when it is set; local servers need none.
pub fn build_selector(profile: &SelectorProfile) -> Result<Box<dyn Selector>, HuskyError> {
    if profile.provider == "heuristic" {
        return Ok(Box::new(Heuristic));
    }
    let kind: ProviderKind = profile.provider.parse().map_err(|_| HuskyError::ProfileValue {
        key: "selector.provider",
        value: format!("{:?}", profile.provider),
        expected: "heuristic, openai, ollama, anthropic or gemini",
    })?;
    if profile.model.trim().is_empty() {
        return Err(HuskyError::ProfileValue {
            key: "selector.model",
            value: "\"\"".into(),
            expected: "a model name for a VLM provider",
        });
    }
    let mut config = ProviderConfig::new(kind, profile.model.clone());
    if !profile.base_url.is_empty() {
        config.base_url = profile.base_url.clone();
    }
    if let Some(var) = kind.default_api_key_env()
        && std::env::var_os(var).is_some()
    {
        config.api_key = Some(ApiKey::from_env(var)?);
    }
    Ok(Box::new(HttpSelector::new(config, HttpOptions::default())?))
}
