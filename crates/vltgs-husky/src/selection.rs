//! Building the selector a profile names.

use vltgs_vlm::{Heuristic, Selector};
#[cfg(feature = "http")]
use vltgs_vlm::{HttpOptions, HttpSelector, ProviderConfig};

use crate::{HuskyError, SelectorProfile, SelectorProvider};

/// The selector of a profile: [`Heuristic`] for `heuristic`, else an `HttpSelector` for the
/// provider, model and base URL, reading answers by the strict rules. The API key comes from
/// `selector.api_key_env` when the profile names one, else from the provider's usual variable
/// (`OPENAI_API_KEY`...) only when the base URL is the provider's public endpoint
/// ([`vltgs_vlm::api_key_for`]): a self-hosted server never gets a cloud key by accident.
/// Without the `http` feature a VLM provider is refused, naming the setting.
pub fn build_selector(profile: &SelectorProfile) -> Result<Box<dyn Selector>, HuskyError> {
    let kind = match profile.provider {
        SelectorProvider::Heuristic => return Ok(Box::new(Heuristic)),
        SelectorProvider::Vlm(kind) => kind,
    };
    if profile.model.trim().is_empty() {
        return Err(HuskyError::ProfileValue {
            key: "selector.model",
            value: "\"\"".into(),
            expected: "a model name for a VLM provider",
        });
    }
    #[cfg(feature = "http")]
    {
        let base_url = (!profile.base_url.is_empty()).then_some(profile.base_url.as_str());
        let config =
            ProviderConfig::for_endpoint(kind, profile.model.clone(), base_url, profile.api_key_env.as_deref())?;
        Ok(Box::new(HttpSelector::new(config, HttpOptions::default())?))
    }
    #[cfg(not(feature = "http"))]
    {
        let _ = kind;
        Err(HuskyError::ProfileValue {
            key: "selector.provider",
            value: format!("{:?}", profile.provider),
            expected: "heuristic (this build of vltgs-husky has no `http` feature)",
        })
    }
}
