//! The selection stage without a network, on a built-in case: the paper's prompt for three
//! numbered candidates, the Chat Completions request a server would receive, a recorded reply
//! (`fixtures/openai_ok.json`) read down to a candidate id, and the offline selectors.
//!
//! Needs no `http` feature:
//! `cargo run -p vltgs-vlm --no-default-features --example offline_select`

use std::time::Duration;

use vltgs_vlm::provider::{build_request, parse_response};
use vltgs_vlm::{
    CandidateId, Fallback, Heuristic, ImageData, OfferedCandidate, Oracle, ParseMode, PromptTemplate, ProviderConfig,
    ProviderKind, SelectionQuery, Selector, VlmError, Vote, parse_answer, parse_answer_with,
};

fn main() -> Result<(), VlmError> {
    // Three candidates as the overlay numbers them: 0 ends closest to the goal.
    let candidates: Vec<OfferedCandidate> = [6.1, 7.4, 9.0]
        .iter()
        .enumerate()
        .map(|(i, &d)| OfferedCandidate { id: CandidateId::new(i), goal_distance_m: d })
        .collect();
    let prompt = PromptTemplate::default().render(&candidates);
    println!("the paper's prompt:\n  {prompt}");
    let own = PromptTemplate::new("Pick one of {ids}; goal distances {distances}. Answer {'trajectory': [n]}.", None)?;
    println!("a template of our own:\n  {}", own.render(&candidates));

    // Only the PNG signature: enough for the request to carry and the selectors to ignore.
    // A robot sends the JPEG that vltgs-overlay encodes.
    let image = ImageData::sniff(b"\x89PNG\r\n\x1a\n".to_vec())?;
    let query = SelectionQuery::new(image, candidates, prompt)?;

    // The request, built without sending it (sans-io): what a transport would POST.
    let config = ProviderConfig::new(ProviderKind::OpenAi, "gpt-4o");
    let request = build_request(&config, &query)?;
    println!("\n{}: POST {} ({} bytes of JSON)", config.label(), request.url, request.body.to_string().len());

    // A reply as the server sends it, read down to a candidate id by the strict rules.
    let reply = parse_response(ProviderKind::OpenAi, include_bytes!("../fixtures/openai_ok.json"))?;
    let answer = parse_answer(&reply.text, &query.ids())?;
    println!("the model said {:?}\n  -> candidate {} ({:?} rule)", reply.text, answer.id, answer.rule);
    for text in ["{'trajectory': [2]}", "{'trajectory': [7]}", "I would take trajectory 1.", "Avoid trajectory 2"] {
        let strict = parse_answer(text, &query.ids()).map(|a| a.id);
        let lenient = parse_answer_with(text, &query.ids(), ParseMode::Lenient).map(|a| a.id);
        println!("  {text:28} strict: {:16} lenient: {}", show(&strict), show(&lenient));
    }

    // Offline selectors share the `Selector` trait with the HTTP one.
    let budget = Duration::from_secs(1);
    let oracle = Oracle::new([(CandidateId::new(0), 0.4), (CandidateId::new(1), 0.9), (CandidateId::new(2), 0.7)]);
    let chain = Fallback::new(Oracle::default()).then(Heuristic); // no scores: the oracle fails
    let vote = Vote::new(vec![Box::new(Heuristic), Box::new(oracle), Box::new(Heuristic)]);
    for selector in [&Heuristic as &dyn Selector, &chain, &vote] {
        let s = selector.select_within(&query, budget)?;
        println!("{:36} picks {} ({})", selector.name(), s.id, s.reasoning.unwrap_or_default());
    }
    Ok(())
}

/// An id, or why there is none, short.
fn show(result: &Result<CandidateId, VlmError>) -> String {
    match result {
        Ok(id) => id.to_string(),
        Err(VlmError::InvalidId { .. }) => "not a candidate".into(),
        Err(_) => "no answer".into(),
    }
}
