//! Trajectory selection for vltgs: the second stage of VL-TGS.
//!
//! A vision-language model looks at the camera image with the candidate trajectories drawn and
//! numbered on it, and names one. This crate asks it, with the paper's prompt by default, over
//! OpenAI-compatible Chat Completions (OpenAI, vLLM, Ollama's `/v1`, llama.cpp, LM Studio),
//! Ollama's native API, Anthropic Messages or Gemini `generateContent`; reads the answer
//! robustly; and never lets an id through that is not a candidate. Offline selectors
//! ([`Heuristic`], [`Oracle`]) and combinators ([`Fallback`], [`Vote`]) share the same
//! [`Selector`] trait, and [`AsyncSelection`] runs any of them off the control loop.
//!
//! ```
//! use std::time::Duration;
//! use vltgs_vlm::{Candidate, CandidateId, Heuristic, ImageData, PromptTemplate, SelectionQuery, Selector};
//!
//! let image = ImageData::sniff(b"\x89PNG\r\n\x1a\n...".to_vec()).unwrap();
//! assert_eq!(image.mime(), "image/png");
//! let candidates = vec![
//!     Candidate { id: CandidateId::new(0), goal_distance_m: 3.2 },
//!     Candidate { id: CandidateId::new(1), goal_distance_m: 4.8 },
//! ];
//! let prompt = PromptTemplate::default().render(&candidates); // the paper's instruction
//! let query = SelectionQuery::new(image, candidates, prompt).unwrap();
//! let selection = Heuristic.select_within(&query, Duration::from_secs(1)).unwrap();
//! assert_eq!(selection.id, CandidateId::new(0));
//!
//! // What a model answers is read by documented rules; only candidate ids come out.
//! let answer = vltgs_vlm::parse_answer("Sure: {'trajectory': [1]}", &query.ids()).unwrap();
//! assert_eq!(answer.id, CandidateId::new(1));
//! assert!(vltgs_vlm::parse_answer("{'trajectory': [7]}", &query.ids()).is_err());
//! ```
//!
//! With the `http` feature (on by default), [`HttpSelector`] asks a real model:
//!
//! ```no_run
//! # use std::time::Duration;
//! # use vltgs_vlm::*;
//! # #[cfg(not(feature = "http"))] fn main() {}
//! # #[cfg(feature = "http")]
//! # fn main() -> Result<(), VlmError> {
//! let config = ProviderConfig::new(ProviderKind::OpenAi, "gpt-4o")
//!     .with_api_key(ApiKey::from_env("OPENAI_API_KEY")?);
//! let vlm = HttpSelector::new(config, HttpOptions::default())?;
//! // A 20 Hz loop never waits for it: it polls the worker each tick.
//! let mut worker = AsyncSelection::spawn(Fallback::new(vlm).capped(Duration::from_secs(6)).then(Heuristic));
//! # let jpeg = std::fs::read("overlay.jpg").expect("the annotated camera image");
//! # let candidates = vec![Candidate { id: CandidateId::new(0), goal_distance_m: 3.2 }, Candidate { id: CandidateId::new(1), goal_distance_m: 4.8 }];
//! # let prompt = PromptTemplate::default().render(&candidates);
//! let query = SelectionQuery::new(ImageData::new(jpeg, "image/jpeg")?, candidates, prompt)?;
//! worker.submit(query, Duration::from_secs(8))?;
//! loop {
//!     if let Some(result) = worker.poll() { println!("{:?}", result?.id); break; }
//!     std::thread::sleep(Duration::from_millis(50)); // the control loop's own work
//! }
//! # Ok(()) }
//! ```
//!
//! # What the client promises
//! - **Keys go only where they were meant.** An [`ApiKey`] never prints. A config with a key
//!   validates only for `https://` or for `http://` to a loopback address (`localhost`,
//!   `127.0.0.0/8`, `[::1]`), the host read by the parser that sends the request (the WHATWG
//!   `url` crate reqwest uses: a backslash, user info, percent-encoding or a hex IPv4 is read
//!   the same by the rule and the request; [`provider::is_loopback_url`]). A request to this
//!   machine never goes through a proxy (`HTTP_PROXY` and its kin are bypassed for loopback
//!   base URLs), so no proxy sees a key sent over plain http. [`api_key_for`] attaches an environment key (`OPENAI_API_KEY`...)
//!   only for the provider's public endpoint, or when its variable is named. Redirects are never
//!   followed, so no key header reaches a second host. Keys are scrubbed from every error and log.
//! - **Deadlines hold.** Every attempt, retry wait and `Retry-After` is capped by the selection's
//!   deadline; sums of instants and waits are checked ([`deadline_after`]), so a huge
//!   `Retry-After`, budget or timeout ends an attempt instead of panicking.
//! - **Answers are read strictly on the robot.** [`parse_answer`] ([`ParseMode::Strict`], the
//!   default of [`HttpOptions`]) reads the paper's `{'trajectory': [n]}` in the spellings models
//!   produce and nothing else; [`ParseMode::Lenient`] also reads prose. Negated mentions ("avoid
//!   trajectory 2") never yield an id, an answer cut off at the token limit is
//!   [`VlmError::Truncated`], and only ids of the query ever come out.
//! - **Bounded input.** Response bodies over [`MAX_RESPONSE_BYTES`] (4 MiB) are refused.
//! - **Ids start at 0.** Candidates are numbered from 0 everywhere, as the overlay draws them:
//!   every id is a [`CandidateId`] (vltgs-core's one candidate number, re-exported here).
//!
//! # Features
//! - `http` (default): [`HttpSelector`], the blocking reqwest + rustls (ring) transport.
//!   Without it the crate does no I/O at all.

mod combine;
mod config;
mod error;
#[cfg(feature = "http")]
mod http;
mod offline;
mod parse;
mod prompt;
pub mod provider;
mod query;
mod retry;
mod selector;

pub use combine::{Fallback, Vote, majority};
pub use config::SelectorConfig;
pub use error::VlmError;
#[cfg(feature = "http")]
pub use http::{HttpOptions, HttpSelector, MAX_RESPONSE_BYTES, install_crypto_provider};
pub use offline::{Heuristic, Oracle, closest};
pub use parse::{ParseMode, ParseRule, ParsedAnswer, parse_answer, parse_answer_with, split_thinking};
pub use prompt::{PAPER_PROMPT, PLACEHOLDERS, PromptTemplate};
pub use provider::{ApiKey, ProviderConfig, ProviderKind, api_key_for};
pub use query::{Candidate, ImageData, Selection, SelectionQuery, TokenUsage, sniff_mime};
pub use retry::{RetryPolicy, is_retryable_status, parse_http_date, retry_after};
pub use selector::{AsyncSelection, Selector, deadline_after};
pub use vltgs_core::CandidateId;
