//! The pieces a robot wires together, over HTTP to mock servers on 127.0.0.1: a worker the
//! control loop polls, a fallback to the heuristic, a vote across providers.

use std::time::{Duration, Instant};

use httpmock::prelude::*;
use serde_json::json;
use vltgs_vlm::{
    AsyncSelection, CandidateId, Fallback, Heuristic, HttpOptions, HttpSelector, ImageData, OfferedCandidate,
    PromptTemplate, ProviderConfig, ProviderKind, RetryPolicy, SelectionQuery, Selector, Vote,
};

fn ollama(server: &MockServer, timeout_ms: u64) -> HttpSelector {
    let config = ProviderConfig::new(ProviderKind::Ollama, "m").with_base_url(server.base_url());
    let options = HttpOptions {
        request_timeout: Duration::from_millis(timeout_ms),
        retry: RetryPolicy {
            max_attempts: 10,
            initial_backoff: Duration::from_millis(20),
            max_backoff: Duration::from_millis(50),
        },
        use_system_proxy: false,
        ..HttpOptions::default()
    };
    HttpSelector::new(config, options).unwrap()
}

fn answering(text: &str, delay_ms: u64) -> MockServer {
    let server = MockServer::start();
    let body = json!({"model": "m", "message": {"role": "assistant", "content": text}, "done": true});
    server.mock(|when, then| {
        when.method(POST).path("/api/chat");
        then.status(200).delay(Duration::from_millis(delay_ms)).json_body(body);
    });
    server
}

fn query() -> SelectionQuery {
    let candidates: Vec<OfferedCandidate> = [(1, 6.0), (2, 4.0), (3, 9.0)]
        .iter()
        .map(|&(id, d)| OfferedCandidate { id: CandidateId::new(id), goal_distance_m: d })
        .collect();
    let prompt = PromptTemplate::default().render(&candidates);
    SelectionQuery::new(ImageData::new(b"\xFF\xD8\xFF fake jpeg".to_vec(), "image/jpeg").unwrap(), candidates, prompt)
        .unwrap()
}

#[test]
fn a_20_hz_loop_keeps_ticking_while_the_model_thinks() {
    let server = answering("{'trajectory': [3]}", 400);
    let mut worker = AsyncSelection::spawn(ollama(&server, 2000));
    worker.submit(query(), Duration::from_secs(3)).unwrap();
    let start = Instant::now();
    let mut ticks = 0u32;
    let mut worst_poll = Duration::ZERO;
    let selection = loop {
        let t = Instant::now();
        let polled = worker.poll();
        worst_poll = worst_poll.max(t.elapsed());
        if let Some(result) = polled {
            break result.unwrap();
        }
        ticks += 1;
        assert!(start.elapsed() < Duration::from_secs(3), "no answer");
        std::thread::sleep(Duration::from_millis(50));
    };
    assert_eq!(selection.id, CandidateId::new(3));
    assert!(ticks >= 5, "the loop ran {ticks} ticks while waiting");
    assert!(worst_poll < Duration::from_millis(5), "a poll took {worst_poll:?}");
}

#[test]
fn a_failing_model_falls_back_to_the_heuristic_within_the_deadline() {
    let server = MockServer::start();
    server.mock(|when, then| {
        when.method(POST).path("/api/chat");
        then.status(503);
    });
    let chain = Fallback::new(ollama(&server, 1000)).capped(Duration::from_millis(300)).then(Heuristic);
    let t = Instant::now();
    let s = chain.select_within(&query(), Duration::from_secs(2)).unwrap();
    assert_eq!(s.id, CandidateId::new(2), "the heuristic's pick: lowest goal distance");
    assert_eq!(s.provider, "heuristic");
    assert!(s.reasoning.unwrap().contains("HTTP 503"));
    assert!(t.elapsed() < Duration::from_millis(800), "{:?}", t.elapsed());
}

#[test]
fn a_vote_across_three_servers_runs_them_in_parallel() {
    let a = answering("{'trajectory': [1]}", 300);
    let b = answering("```json\n{\"trajectory\": [3]}\n```", 300);
    let c = answering("{\"trajectory\": 3}", 300);
    let vote = Vote::new(vec![Box::new(ollama(&a, 2000)), Box::new(ollama(&b, 2000)), Box::new(ollama(&c, 2000))]);
    let t = Instant::now();
    let s = vote.select_within(&query(), Duration::from_secs(3)).unwrap();
    assert_eq!(s.id, CandidateId::new(3));
    assert!(s.reasoning.unwrap().starts_with("2 of 3 valid vote(s) for 3"));
    assert!(t.elapsed() < Duration::from_millis(800), "sequential would be ≥ 900 ms: {:?}", t.elapsed());
}
