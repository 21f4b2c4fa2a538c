//! What the client promises about keys, redirects, deadlines, body sizes and answers, against
//! loopback servers: each test here failed on the client before these promises were made.

use std::time::{Duration, Instant};

use httpmock::prelude::*;
use serde_json::json;
use vltgs_vlm::{
    ApiKey, CandidateId, HttpOptions, HttpSelector, ImageData, MAX_RESPONSE_BYTES, OfferedCandidate, PAPER_PROMPT,
    ParseMode, ProviderConfig, ProviderKind, RetryPolicy, SelectionQuery, Selector, VlmError,
};

const KEY: &str = "sk-test-SECRET-hardening-42";

fn path(kind: ProviderKind) -> &'static str {
    match kind {
        ProviderKind::OpenAi => "/v1/chat/completions",
        ProviderKind::Ollama => "/api/chat",
        ProviderKind::Anthropic => "/v1/messages",
        ProviderKind::Gemini => "/v1beta/models/m:generateContent",
    }
}

fn base(kind: ProviderKind, server: &MockServer) -> String {
    match kind {
        ProviderKind::OpenAi => format!("{}/v1", server.base_url()),
        _ => server.base_url(),
    }
}

fn selector(kind: ProviderKind, server: &MockServer, parse: ParseMode) -> HttpSelector {
    let config =
        ProviderConfig::new(kind, "m").with_base_url(base(kind, server)).with_api_key(ApiKey::new(KEY).unwrap());
    let options = HttpOptions {
        request_timeout: Duration::from_secs(2),
        retry: RetryPolicy {
            max_attempts: 3,
            initial_backoff: Duration::from_millis(10),
            max_backoff: Duration::from_millis(20),
        },
        use_system_proxy: false,
        parse,
    };
    HttpSelector::new(config, options).unwrap()
}

fn query() -> SelectionQuery {
    let c = (0..4u8)
        .map(|id| OfferedCandidate { id: CandidateId::new(id.into()), goal_distance_m: f64::from(id) + 1.0 })
        .collect();
    SelectionQuery::new(ImageData::new(b"\x89PNG\r\n\x1a\n image".to_vec(), "image/png").unwrap(), c, PAPER_PROMPT)
        .unwrap()
}

fn openai_reply(text: &str, finish: &str) -> serde_json::Value {
    json!({"choices": [{"message": {"role": "assistant", "content": text}, "finish_reason": finish}]})
}

#[test]
fn a_redirect_is_not_followed_and_no_key_reaches_its_target() {
    for kind in ProviderKind::ALL {
        let target = MockServer::start();
        let anything = target.mock(|when, then| {
            when.any_request();
            then.status(200).json_body(openai_reply("{'trajectory': [1]}", "stop"));
        });
        let origin = MockServer::start();
        let location = format!("{}{}", target.base_url(), path(kind));
        for status in [301, 302, 307, 308] {
            let mut redirect = origin.mock(|when, then| {
                when.method(POST).path(path(kind));
                then.status(status).header("location", location.as_str());
            });
            let e =
                selector(kind, &origin, ParseMode::Strict).select_within(&query(), Duration::from_secs(3)).unwrap_err();
            match &e {
                VlmError::Http { status: s, message, .. } => {
                    assert_eq!(*s, status, "{kind}");
                    assert!(message.contains("not followed"), "{kind}: {message}");
                }
                other => panic!("{kind} {status}: {other:?}"),
            }
            redirect.assert_calls(1); // not retried either
            redirect.delete();
        }
        anything.assert_calls(0);
    }
}

#[test]
fn a_key_is_refused_for_plain_http_to_another_host() {
    let config = ProviderConfig::new(ProviderKind::Anthropic, "m")
        .with_base_url("http://192.0.2.10:8000")
        .with_api_key(ApiKey::new(KEY).unwrap());
    match HttpSelector::new(config, HttpOptions::default()) {
        Err(VlmError::InvalidConfig { field, reason }) => {
            assert_eq!(field, "base_url");
            assert!(reason.contains("only over https://") && !reason.contains(KEY), "{reason}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn huge_waits_and_budgets_end_the_attempt_instead_of_overflowing() {
    let server = MockServer::start();
    server.mock(|when, then| {
        when.method(POST).path("/api/chat");
        then.status(429).header("retry-after", "18446744073709551615");
    });
    let t = Instant::now();
    let e = selector(ProviderKind::Ollama, &server, ParseMode::Strict)
        .select_within(&query(), Duration::from_secs(3))
        .unwrap_err();
    assert!(matches!(e, VlmError::DeadlineExceeded { attempts: 1, .. }), "{e}");
    assert!(t.elapsed() < Duration::from_secs(1), "{:?}", t.elapsed());

    // A budget and a timeout of "forever" work as very long ones.
    let server = MockServer::start();
    server.mock(|when, then| {
        when.method(POST).path("/api/chat");
        then.status(200).json_body(json!({"message": {"role": "assistant", "content": "[2]"}, "done": true}));
    });
    let config = ProviderConfig::new(ProviderKind::Ollama, "m").with_base_url(server.base_url());
    let options = HttpOptions { request_timeout: Duration::MAX, use_system_proxy: false, ..HttpOptions::default() };
    let s = HttpSelector::new(config, options).unwrap().select_within(&query(), Duration::MAX).unwrap();
    assert_eq!(s.id, CandidateId::new(2));
}

#[test]
fn a_body_over_the_limit_is_refused() {
    let server = MockServer::start();
    let huge = format!("{{\"pad\": \"{}\"}}", "x".repeat(MAX_RESPONSE_BYTES as usize));
    let m = server.mock(|when, then| {
        when.method(POST).path("/v1/chat/completions");
        then.status(200).body(huge.as_str());
    });
    let e = selector(ProviderKind::OpenAi, &server, ParseMode::Strict)
        .select_within(&query(), Duration::from_secs(5))
        .unwrap_err();
    match e {
        VlmError::MalformedResponse { reason, .. } => assert!(reason.contains("refused"), "{reason}"),
        other => panic!("{other:?}"),
    }
    m.assert_calls(1);
}

#[test]
fn prose_needs_the_lenient_mode_and_a_cut_off_answer_is_never_read() {
    let server = MockServer::start();
    server.mock(|when, then| {
        when.method(POST).path("/v1/chat/completions");
        then.status(200).json_body(openai_reply("I would take trajectory 2.", "stop"));
    });
    let strict = selector(ProviderKind::OpenAi, &server, ParseMode::Strict);
    assert!(matches!(strict.select_within(&query(), Duration::from_secs(3)), Err(VlmError::Unparseable { .. })));
    let lenient = selector(ProviderKind::OpenAi, &server, ParseMode::Lenient);
    assert_eq!(lenient.select_within(&query(), Duration::from_secs(3)).unwrap().id, CandidateId::new(2));

    let server = MockServer::start();
    let m = server.mock(|when, then| {
        when.method(POST).path("/v1/chat/completions");
        then.status(200).json_body(openai_reply("{'trajectory': [3", "length"));
    });
    for mode in [ParseMode::Strict, ParseMode::Lenient] {
        let e =
            selector(ProviderKind::OpenAi, &server, mode).select_within(&query(), Duration::from_secs(3)).unwrap_err();
        assert!(matches!(e, VlmError::Truncated { .. }), "{mode:?}: {e:?}");
    }
    m.assert_calls(2); // once per mode: a truncated answer is not retried
}
