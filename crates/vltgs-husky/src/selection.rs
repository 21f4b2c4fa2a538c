//! Building the selector a profile names.

use vltgs_vlm::{Heuristic, Selector};
#[cfg(feature = "http")]
use vltgs_vlm::{HttpOptions, HttpSelector, ProviderConfig};

use std::sync::Arc;

use vltgs_walkable::{LearnedSelector, WalkableModel};

use crate::{HuskyError, Profile, SelectorFallback, SelectorProfile, SelectorProvider};

/// What answers the selection and what falls back when it is late: the selector for the loop,
/// and the learned selector that [`crate::Perception::with_learned`] scores every prepared frame
/// with (the same instance, so the selector answers from those scores).
pub struct SelectorSetup {
    /// The selector the loop asks.
    pub selector: Box<dyn Selector>,
    /// The walkable-ground scorer for the perception: the selector itself for `learned`, the
    /// fallback for a VLM with `selector.fallback = "learned"`, `None` otherwise.
    pub learned: Option<LearnedSelector>,
}

impl std::fmt::Debug for SelectorSetup {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SelectorSetup")
            .field("selector", &self.selector.name())
            .field("learned", &self.learned.is_some())
            .finish()
    }
}

/// The learned selector for the profile's camera, with `selector.walkable_weights` (the shipped
/// weights when it is empty).
pub fn learned_selector(profile: &Profile) -> Result<LearnedSelector, HuskyError> {
    let weights = profile.selector.walkable_weights.trim();
    let model = if weights.is_empty() { WalkableModel::embedded()? } else { WalkableModel::load(weights)? };
    Ok(LearnedSelector::new(Arc::new(model), profile.camera_model()?))
}

/// The selector a profile names ([`build_selector`]) and, where it needs one, the learned
/// scorer to hand to the perception: for `provider = "learned"` both are one
/// [`LearnedSelector`]; for a VLM the learned selector is the fallback unless
/// `selector.fallback = "heuristic"`.
pub fn selector_setup(profile: &Profile) -> Result<SelectorSetup, HuskyError> {
    match profile.selector.provider {
        SelectorProvider::Learned => {
            let learned = learned_selector(profile)?;
            Ok(SelectorSetup { selector: Box::new(learned.clone()), learned: Some(learned) })
        }
        SelectorProvider::Vlm(_) if profile.selector.fallback == SelectorFallback::Learned => Ok(SelectorSetup {
            selector: build_selector(&profile.selector)?,
            learned: Some(learned_selector(profile)?),
        }),
        _ => Ok(SelectorSetup { selector: build_selector(&profile.selector)?, learned: None }),
    }
}

/// The selector of a profile: [`Heuristic`] for `heuristic`, else an `HttpSelector` for the
/// provider, model and base URL, reading answers by the strict rules. The API key comes from
/// `selector.api_key_env` when the profile names one, else from the provider's usual variable
/// (`OPENAI_API_KEY`...) only when the base URL is the provider's public endpoint
/// ([`vltgs_vlm::api_key_for`]): a self-hosted server never gets a cloud key by accident.
/// Without the `http` feature a VLM provider is refused, naming the setting.
pub fn build_selector(profile: &SelectorProfile) -> Result<Box<dyn Selector>, HuskyError> {
    let kind = match profile.provider {
        SelectorProvider::Heuristic => return Ok(Box::new(Heuristic)),
        SelectorProvider::Learned => {
            return Err(HuskyError::ProfileValue {
                key: "selector.provider",
                value: "\"learned\"".into(),
                expected: "a selector built with the camera: vltgs_husky::selector_setup(&profile)",
            });
        }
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
