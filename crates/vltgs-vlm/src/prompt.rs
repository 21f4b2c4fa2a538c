//! The instruction sent with the image: the paper's prompt by default, templates from TOML.

use serde::Deserialize;

use crate::{OfferedCandidate, VlmError};

/// The paper's instruction ℓ (VL-TGS, Sec. III-C), verbatim.
///
/// The paper typesets it in a box with line breaks after "curbs." and "Pick only one."; the
/// text here joins those lines with single spaces, as the issue that specifies it does.
pub const PAPER_PROMPT: &str = "I am a wheeled robot that cannot go over high bumps. This is the image I am seeing right now. Pick one path that I should follow to navigate safely towards the goal, like what humans do. Remember that I must walk on pavements, avoid rough, bumpy terrains, and follow the rules. I cannot go over/under the curbs. The lowest number indicates the shortest path to the goal. Pick only one. Provide the answer in this form: {'trajectory': []}";

/// Said after the prompt when the image has a top-down panel of the candidates out of the
/// camera's view beside it (`vltgs_overlay::OverlayRenderer::render_with_inset`).
pub const INSET_NOTE: &str = "The square panel at the right of the image is a top view around me (I am the triangle at its centre, facing up; the grey lines are my camera's view): it shows the paths my camera cannot see, numbered after the others, and you may pick them too.";

/// The placeholders a template may use.
pub const PLACEHOLDERS: [&str; 4] = ["ids", "count", "distances", "closest"];

/// An instruction template and an optional system message.
///
/// Placeholders, replaced by [`PromptTemplate::render`]:
/// - `{ids}`: the candidate ids, ascending, comma-separated (`1, 2, 3`);
/// - `{count}`: how many candidates;
/// - `{distances}`: `id: distance m` pairs, ascending by id (`1: 10.2 m, 2: 11.0 m`);
/// - `{closest}`: the id with the lowest goal distance.
///
/// Any other `{word}` (lower-case letters and `_`) is a typo and rejected when the template is
/// made; other braces, such as the prompt's `{'trajectory': []}`, are plain text.
///
/// In TOML:
/// ```
/// let t = vltgs_vlm::PromptTemplate::from_toml_str(r#"
/// system = "You are a careful robot navigator."
/// template = "Candidates: {ids}. Answer as {'trajectory': [N]}."
/// "#).unwrap();
/// assert_eq!(t.system(), Some("You are a careful robot navigator."));
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PromptTemplate {
    template: String,
    system: Option<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PromptToml {
    template: Option<String>,
    system: Option<String>,
}

impl Default for PromptTemplate {
    /// The paper's prompt, no system message.
    fn default() -> Self {
        Self { template: PAPER_PROMPT.to_owned(), system: None }
    }
}

impl PromptTemplate {
    /// A template; `system`, when given, is sent as the provider's system message.
    ///
    /// # Errors
    /// [`VlmError::InvalidConfig`] for a blank template or an unknown `{placeholder}`.
    pub fn new(template: impl Into<String>, system: Option<String>) -> Result<Self, VlmError> {
        let template = template.into();
        if template.trim().is_empty() {
            return Err(VlmError::InvalidConfig {
                field: "prompt.template".into(),
                reason: "the template is blank".into(),
            });
        }
        if let Some(unknown) = placeholders(&template).find(|p| !PLACEHOLDERS.contains(p)) {
            return Err(VlmError::InvalidConfig {
                field: "prompt.template".into(),
                reason: format!(
                    "unknown placeholder {{{unknown}}} (known: {})",
                    PLACEHOLDERS.map(|p| format!("{{{p}}}")).join(", ")
                ),
            });
        }
        let system = system.filter(|s| !s.trim().is_empty());
        Ok(Self { template, system })
    }

    /// Reads `template` (default: the paper's prompt) and `system` (optional) from a TOML
    /// table such as the `[prompt]` section of a config file.
    ///
    /// # Errors
    /// [`VlmError::InvalidConfig`] for TOML errors, unknown keys and bad templates.
    pub fn from_toml_str(text: &str) -> Result<Self, VlmError> {
        let parsed: PromptToml = toml::from_str(text)
            .map_err(|e| VlmError::InvalidConfig { field: "prompt".into(), reason: e.message().to_owned() })?;
        Self::new(parsed.template.unwrap_or_else(|| PAPER_PROMPT.to_owned()), parsed.system)
    }

    /// The raw template text.
    pub fn template(&self) -> &str {
        &self.template
    }

    /// The system message, if any.
    pub fn system(&self) -> Option<&str> {
        self.system.as_deref()
    }

    /// The instruction for these candidates.
    ///
    /// ```
    /// use vltgs_vlm::{OfferedCandidate, CandidateId, PromptTemplate, PAPER_PROMPT};
    /// let c = [OfferedCandidate { id: CandidateId::new(2), goal_distance_m: 4.5 }, OfferedCandidate { id: CandidateId::new(1), goal_distance_m: 3.0 }];
    /// assert_eq!(PromptTemplate::default().render(&c), PAPER_PROMPT);
    /// let t = PromptTemplate::new("Pick one of {ids} ({count}); closest {closest}: {distances}", None).unwrap();
    /// assert_eq!(t.render(&c), "Pick one of 1, 2 (2); closest 1: 1: 3.0 m, 2: 4.5 m");
    /// ```
    pub fn render(&self, candidates: &[OfferedCandidate]) -> String {
        let mut sorted = candidates.to_vec();
        sorted.sort_by_key(|c| c.id);
        let ids = sorted.iter().map(|c| c.id.to_string()).collect::<Vec<_>>().join(", ");
        let distances =
            sorted.iter().map(|c| format!("{}: {:.1} m", c.id, c.goal_distance_m)).collect::<Vec<_>>().join(", ");
        let closest = crate::offline::closest(candidates).map(|c| c.id.to_string()).unwrap_or_default();
        let count = candidates.len().to_string();
        let mut out = String::with_capacity(self.template.len());
        let mut rest = self.template.as_str();
        while let Some(open) = rest.find('{') {
            out.push_str(&rest[..open]);
            let after = &rest[open + 1..];
            let name_len = after.find(|c: char| !(c.is_ascii_lowercase() || c == '_')).unwrap_or(after.len());
            let value =
                (name_len > 0 && after[name_len..].starts_with('}')).then(|| &after[..name_len]).and_then(|name| {
                    match name {
                        "ids" => Some(ids.as_str()),
                        "count" => Some(count.as_str()),
                        "distances" => Some(distances.as_str()),
                        "closest" => Some(closest.as_str()),
                        _ => None,
                    }
                });
            match value {
                Some(text) => {
                    out.push_str(text);
                    rest = &after[name_len + 1..];
                }
                None => {
                    out.push('{');
                    rest = after;
                }
            }
        }
        out.push_str(rest);
        out
    }
}

/// `{word}` placeholders of a template.
fn placeholders(template: &str) -> impl Iterator<Item = &str> {
    template.match_indices('{').filter_map(|(at, _)| {
        let after = &template[at + 1..];
        let len = after.find(|c: char| !(c.is_ascii_lowercase() || c == '_')).unwrap_or(after.len());
        (len > 0 && after[len..].starts_with('}')).then(|| &after[..len])
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::CandidateId;

    #[test]
    fn the_paper_prompt_is_the_default_and_renders_unchanged() {
        let t = PromptTemplate::default();
        assert_eq!(t.template(), PAPER_PROMPT);
        let c = [OfferedCandidate { id: CandidateId::new(1), goal_distance_m: 2.0 }];
        assert_eq!(t.render(&c), PAPER_PROMPT);
        assert!(PAPER_PROMPT.starts_with("I am a wheeled robot that cannot go over high bumps."));
        assert!(PAPER_PROMPT.ends_with("Provide the answer in this form: {'trajectory': []}"));
        assert!(PAPER_PROMPT.contains(
            "I cannot go over/under the curbs. The lowest number indicates the shortest path to the goal. Pick only one."
        ));
    }

    #[test]
    fn paper_prompt_matches_the_paper_source_when_present() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/paper");
        let Ok(dir) = std::fs::read_dir(path) else {
            println!("skipping: {path} is absent");
            return;
        };
        for entry in dir.flatten() {
            let Ok(text) = std::fs::read_to_string(entry.path()) else {
                continue;
            };
            let Some(start) = text.find("I am a wheeled robot") else {
                continue;
            };
            let end = text[start..].find("\\end{mybox}").map_or(text.len(), |e| start + e);
            // Undo the LaTeX: line breaks, escaped braces, `...' quotes.
            let flat = text[start..end].replace("\\\\", " ").replace("\\{", "{").replace("\\}", "}").replace('`', "'");
            let flat = flat.split_whitespace().collect::<Vec<_>>().join(" ");
            assert_eq!(flat, PAPER_PROMPT);
            return;
        }
        println!("skipping: no prompt found in {path}");
    }

    #[test]
    fn unknown_placeholders_and_blank_templates_are_rejected() {
        assert!(matches!(PromptTemplate::new("pick one of {idz}", None), Err(VlmError::InvalidConfig { .. })));
        assert!(PromptTemplate::new("  ", None).is_err());
        // Not placeholders: plain text.
        assert!(PromptTemplate::new("{'trajectory': []} {X} {} {a b}", None).is_ok());
    }

    #[test]
    fn render_keeps_non_placeholder_braces() {
        let t = PromptTemplate::new("{count} {'trajectory': []} {", None).unwrap();
        let c = [
            OfferedCandidate { id: CandidateId::new(3), goal_distance_m: 1.0 },
            OfferedCandidate { id: CandidateId::new(1), goal_distance_m: 2.0 },
        ];
        assert_eq!(t.render(&c), "2 {'trajectory': []} {");
    }

    #[test]
    fn toml_defaults_to_the_paper_and_rejects_unknown_keys() {
        let t = PromptTemplate::from_toml_str("system = \"be brief\"").unwrap();
        assert_eq!(t.template(), PAPER_PROMPT);
        assert_eq!(t.system(), Some("be brief"));
        assert!(PromptTemplate::from_toml_str("templat = \"x\"").is_err());
        assert!(PromptTemplate::from_toml_str("template = 3").is_err());
    }
}
