//! `[selector]`: who answers the selection, its time limits, and who falls back.

use serde::{Deserialize, Serialize};

use super::SelectorProvider;

/// Which selector answers, and its time limits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SelectorProfile {
    /// `heuristic` (offline, shortest to goal) or a `vltgs_vlm::ProviderKind` name
    /// (`openai`, `ollama`, `anthropic`, `gemini`).
    pub provider: SelectorProvider,
    /// Model name (VLM providers only).
    pub model: String,
    /// Base URL (empty: the provider's public endpoint).
    pub base_url: String,
    /// Environment variable with the API key (`""`: none). Unset: the provider's usual variable,
    /// for its public endpoint only.
    pub api_key_env: Option<String>,
    /// Overall limit of one selection, retries included, seconds. An answer not back by then
    /// is late: the current path is kept.
    pub deadline_s: f64,
    /// Answers about a frame older than this are dropped, seconds.
    pub max_answer_age_s: f64,
    /// Who decides when the selector's answer is late or fails and nothing is tracked yet:
    /// `learned` (the walkable-ground model's pick, the default) or `heuristic` (shortest to
    /// the goal).
    pub fallback: SelectorFallback,
    /// The walkable-ground model's weight file (`vltgs walkable-train`'s `walkable.bpk`) for the
    /// learned selector and fallback; empty: the weights shipped in `vltgs-walkable`.
    pub walkable_weights: String,
    /// Shows the selector the candidates that are out of the camera's view too, top-down in a
    /// panel beside the image and numbered after those in view ([`crate::Offer::Inset`]);
    /// off: only those in view are offered ([`crate::Offer::InView`]). On by default (with
    /// `inset_when_goal_hidden`) since 24 December: in closed loop it brings the robot round
    /// corners the camera cannot see (docs/BENCHMARK.md, "Out of view: an inset").
    pub inset: bool,
    /// With `inset`: draw the panel (and offer what it shows) only for frames whose goal lies
    /// outside the camera's horizontal field of view ([`crate::Offer::InsetWhenGoalHidden`]);
    /// on by default (drawn always, the panel cost interventions where the goal was in view).
    pub inset_when_goal_hidden: bool,
}

/// What `selector.fallback` names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SelectorFallback {
    /// The walkable-ground model's pick ([`vltgs_walkable::LearnedSelector`]).
    #[default]
    Learned,
    /// The candidate that ends closest to the goal.
    Heuristic,
}

impl Default for SelectorProfile {
    fn default() -> Self {
        SelectorProfile {
            provider: SelectorProvider::Heuristic,
            model: String::new(),
            base_url: String::new(),
            api_key_env: None,
            deadline_s: 8.0,
            max_answer_age_s: 10.0,
            fallback: SelectorFallback::Learned,
            walkable_weights: String::new(),
            inset: true,
            inset_when_goal_hidden: true,
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::Profile;

    #[test]
    fn the_selector_fallback_and_the_learned_provider_parse() {
        let p = Profile::from_toml_str("[selector]\nprovider = \"learned\"\nfallback = \"heuristic\"\n").unwrap();
        assert_eq!(p.selector.provider, crate::SelectorProvider::Learned);
        assert_eq!(p.selector.fallback, crate::SelectorFallback::Heuristic);
        assert_eq!(Profile::husky().selector.fallback, crate::SelectorFallback::Learned);
        let e = Profile::from_toml_str("[selector]\nfallback = \"coin\"\n").unwrap_err().to_string();
        assert!(e.contains("fallback"), "{e}");
        // the learned provider needs the camera: build it with the profile, not its section
        assert!(crate::build_selector(&p.selector).is_err());
        let setup = crate::selector_setup(&p).unwrap();
        assert_eq!(setup.selector.name(), "learned");
        assert!(setup.learned.is_some());
    }

    #[test]
    fn the_husky_offers_the_inset_only_while_the_goal_is_out_of_view() {
        assert_eq!(crate::Offer::for_profile(&Profile::husky()), crate::Offer::InsetWhenGoalHidden);
        let p = Profile::from_toml_str("[selector]\ninset_when_goal_hidden = false\n").unwrap();
        assert_eq!(crate::Offer::for_profile(&p), crate::Offer::Inset);
        let p = Profile::from_toml_str("[selector]\ninset = false\n").unwrap();
        assert_eq!(crate::Offer::for_profile(&p), crate::Offer::InView);
    }
}
