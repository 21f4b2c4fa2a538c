//! Who answers the selection: the offline heuristic or a VLM protocol, as one typed choice
//! (written `heuristic`, `openai`, `ollama`, `anthropic` or `gemini` in a profile).

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};
use vltgs_vlm::ProviderKind;

use crate::HuskyError;

/// What `selector.provider` names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub enum SelectorProvider {
    /// Offline: the candidate that ends closest to the goal ([`vltgs_vlm::Heuristic`]).
    #[default]
    Heuristic,
    /// Offline: the candidate whose ground footprint the walkable-ground model finds most
    /// walkable ([`vltgs_walkable::LearnedSelector`], the shipped weights).
    Learned,
    /// A VLM over HTTP with this API protocol.
    Vlm(ProviderKind),
}

impl SelectorProvider {
    /// Every spelling accepted, for error messages.
    pub const EXPECTED: &'static str = "heuristic, learned, openai, ollama, anthropic or gemini";

    /// The profile's spelling.
    pub fn as_str(&self) -> &'static str {
        match self {
            SelectorProvider::Heuristic => "heuristic",
            SelectorProvider::Learned => "learned",
            SelectorProvider::Vlm(kind) => kind.as_str(),
        }
    }

    /// Whether no VLM is asked (the heuristic or the learned selector).
    pub fn is_offline(&self) -> bool {
        matches!(self, SelectorProvider::Heuristic | SelectorProvider::Learned)
    }
}

impl fmt::Display for SelectorProvider {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for SelectorProvider {
    type Err = HuskyError;
    fn from_str(s: &str) -> Result<Self, HuskyError> {
        if s.trim().eq_ignore_ascii_case("heuristic") {
            return Ok(SelectorProvider::Heuristic);
        }
        if s.trim().eq_ignore_ascii_case("learned") {
            return Ok(SelectorProvider::Learned);
        }
        s.parse::<ProviderKind>().map(SelectorProvider::Vlm).map_err(|_| HuskyError::ProfileValue {
            key: "selector.provider",
            value: format!("{s:?}"),
            expected: Self::EXPECTED,
        })
    }
}

impl TryFrom<String> for SelectorProvider {
    type Error = HuskyError;
    fn try_from(s: String) -> Result<Self, HuskyError> {
        s.parse()
    }
}

impl From<SelectorProvider> for String {
    fn from(p: SelectorProvider) -> String {
        p.as_str().to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_spelling_round_trips_and_a_bad_one_names_the_key() {
        for s in ["heuristic", "learned", "openai", "ollama", "anthropic", "gemini"] {
            let p: SelectorProvider = s.parse().unwrap();
            assert_eq!(p.to_string(), s);
            assert_eq!(p.is_offline(), s == "heuristic" || s == "learned");
        }
        assert_eq!(" Heuristic ".parse::<SelectorProvider>().unwrap(), SelectorProvider::Heuristic);
        let e = "magic".parse::<SelectorProvider>().unwrap_err().to_string();
        assert!(e.contains("selector.provider") && e.contains("magic") && e.contains("gemini"), "{e}");
    }
}
