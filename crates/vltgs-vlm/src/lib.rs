#![doc = include_str!("../README.md")]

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
pub use prompt::{INSET_NOTE, PAPER_PROMPT, PLACEHOLDERS, PromptTemplate};
pub use provider::{ApiKey, ProviderConfig, ProviderKind, api_key_for};
pub use query::{ImageData, OfferedCandidate, Selection, SelectionQuery, TokenUsage, sniff_mime};
pub use retry::{RetryPolicy, is_retryable_status, parse_http_date, retry_after};
pub use selector::{AsyncSelection, Selector, deadline_after};
pub use vltgs_core::CandidateId;
