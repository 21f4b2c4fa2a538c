//! The HTTP transport against mock servers on 127.0.0.1, for every provider: request shape,
//! success, retries, deadlines, timeouts, garbage, invalid ids, key hygiene.

use std::io::{Read, Write};
use std::net::TcpListener;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use base64::Engine as _;
use httpmock::prelude::*;
use serde_json::{Value, json};
use vltgs_vlm::{
    ApiKey, CandidateId, HttpOptions, HttpSelector, ImageData, OfferedCandidate, PAPER_PROMPT, ProviderConfig,
    ProviderKind, RetryPolicy, SelectionQuery, Selector, VlmError,
};

const KEY: &str = "sk-test-SECRET-0123456789";
const MODEL: &str = "test-model";
const PNG: &[u8] = b"\x89PNG\r\n\x1a\n pretend this is the annotated camera image";

fn fixture(name: &str) -> String {
    let path = format!("{}/fixtures/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// The recorded success body of each provider, and the id it names.
fn recorded_ok(kind: ProviderKind) -> (String, usize) {
    match kind {
        ProviderKind::OpenAi => (fixture("openai_ok.json"), 2),
        ProviderKind::Ollama => (fixture("ollama_ok.json"), 3),
        ProviderKind::Anthropic => (fixture("anthropic_ok.json"), 5),
        ProviderKind::Gemini => (fixture("gemini_ok.json"), 1),
    }
}

/// A minimal success body of `kind` whose answer text is `text`.
fn reply(kind: ProviderKind, text: &str) -> Value {
    match kind {
        ProviderKind::OpenAi => {
            json!({"choices": [{"index": 0, "message": {"role": "assistant", "content": text}, "finish_reason": "stop"}]})
        }
        ProviderKind::Ollama => {
            json!({"model": MODEL, "message": {"role": "assistant", "content": text}, "done": true})
        }
        ProviderKind::Anthropic => {
            json!({"type": "message", "role": "assistant", "content": [{"type": "text", "text": text}], "stop_reason": "end_turn"})
        }
        ProviderKind::Gemini => {
            json!({"candidates": [{"content": {"role": "model", "parts": [{"text": text}]}, "finishReason": "STOP"}]})
        }
    }
}

fn path(kind: ProviderKind) -> String {
    match kind {
        ProviderKind::OpenAi => "/v1/chat/completions".into(),
        ProviderKind::Ollama => "/api/chat".into(),
        ProviderKind::Anthropic => "/v1/messages".into(),
        ProviderKind::Gemini => format!("/v1beta/models/{MODEL}:generateContent"),
    }
}

fn base_url(kind: ProviderKind, server: &str) -> String {
    match kind {
        ProviderKind::OpenAi => format!("{server}/v1"),
        _ => server.to_owned(),
    }
}

fn selector(kind: ProviderKind, server: &str, timeout_ms: u64, attempts: u32) -> HttpSelector {
    let config =
        ProviderConfig::new(kind, MODEL).with_base_url(base_url(kind, server)).with_api_key(ApiKey::new(KEY).unwrap());
    let options = HttpOptions {
        request_timeout: Duration::from_millis(timeout_ms),
        retry: RetryPolicy {
            max_attempts: attempts,
            initial_backoff: Duration::from_millis(20),
            max_backoff: Duration::from_millis(100),
        },
        use_system_proxy: false,
        ..HttpOptions::default()
    };
    HttpSelector::new(config, options).unwrap()
}

fn query() -> SelectionQuery {
    let c = (1..=5u8)
        .map(|id| OfferedCandidate { id: CandidateId::new(id.into()), goal_distance_m: f64::from(id) })
        .collect();
    SelectionQuery::new(ImageData::new(PNG.to_vec(), "image/png").unwrap(), c, PAPER_PROMPT).unwrap()
}

/// The auth header each provider must send.
fn auth(kind: ProviderKind) -> (&'static str, String) {
    match kind {
        ProviderKind::OpenAi | ProviderKind::Ollama => ("authorization", format!("Bearer {KEY}")),
        ProviderKind::Anthropic => ("x-api-key", KEY.into()),
        ProviderKind::Gemini => ("x-goog-api-key", KEY.into()),
    }
}

/// The prompt and the image, decoded, as found in a request body of `kind`.
fn prompt_and_image(kind: ProviderKind, body: &Value) -> Option<(String, Vec<u8>)> {
    let b64 = |s: &str| base64::engine::general_purpose::STANDARD.decode(s).ok();
    match kind {
        ProviderKind::OpenAi => {
            let parts = body["messages"].as_array()?.last()?["content"].as_array()?.clone();
            let text = parts.iter().find(|p| p["type"] == "text")?["text"].as_str()?.to_owned();
            let url = parts.iter().find(|p| p["type"] == "image_url")?["image_url"]["url"].as_str()?.to_owned();
            Some((text, b64(url.strip_prefix("data:image/png;base64,")?)?))
        }
        ProviderKind::Ollama => {
            let m = body["messages"].as_array()?.last()?.clone();
            Some((m["content"].as_str()?.to_owned(), b64(m["images"][0].as_str()?)?))
        }
        ProviderKind::Anthropic => {
            let c = body["messages"][0]["content"].as_array()?.clone();
            let text = c.iter().find(|p| p["type"] == "text")?["text"].as_str()?.to_owned();
            let img = c.iter().find(|p| p["type"] == "image")?;
            (img["source"]["media_type"] == "image/png").then_some(())?;
            Some((text, b64(img["source"]["data"].as_str()?)?))
        }
        ProviderKind::Gemini => {
            let parts = body["contents"][0]["parts"].as_array()?.clone();
            let text = parts.iter().find_map(|p| p["text"].as_str())?.to_owned();
            let img = parts.iter().find_map(|p| p.get("inline_data"))?;
            (img["mime_type"] == "image/png").then_some(())?;
            Some((text, b64(img["data"].as_str()?)?))
        }
    }
}

#[test]
fn request_shape_and_success_for_every_provider() {
    for kind in ProviderKind::ALL {
        let server = MockServer::start();
        let (body, expected) = recorded_ok(kind);
        let (auth_name, auth_value) = auth(kind);
        let mock = server.mock(|when, then| {
            when.method(POST)
                .path(path(kind))
                .header("content-type", "application/json")
                .header(auth_name, auth_value.as_str())
                .is_true(move |req| {
                    let Ok(body) = serde_json::from_slice::<Value>(req.body_ref()) else {
                        return false;
                    };
                    let model_ok = kind == ProviderKind::Gemini || body["model"] == MODEL;
                    model_ok && prompt_and_image(kind, &body) == Some((PAPER_PROMPT.to_owned(), PNG.to_vec()))
                });
            then.status(200).header("content-type", "application/json").body(body);
        });
        let s = selector(kind, &server.base_url(), 2000, 1)
            .select_within(&query(), Duration::from_secs(5))
            .unwrap_or_else(|e| panic!("{kind}: {e}"));
        mock.assert();
        assert_eq!(s.id.index(), expected, "{kind}");
        assert_eq!(s.provider, format!("{kind}:{MODEL}"));
        assert!(s.raw_answer.contains("trajectory"), "{kind}: {}", s.raw_answer);
        assert!(s.latency > Duration::ZERO && s.latency < Duration::from_secs(5));
    }
}

#[test]
fn reasoning_is_returned_when_the_server_sends_it() {
    let server = MockServer::start();
    server.mock(|when, then| {
        when.method(POST).path("/v1/messages");
        then.status(200).body(fixture("anthropic_thinking.json"));
    });
    let s = selector(ProviderKind::Anthropic, &server.base_url(), 2000, 1)
        .select_within(&query(), Duration::from_secs(5))
        .unwrap();
    assert_eq!(s.id, CandidateId::new(2));
    assert_eq!(s.reasoning.as_deref(), Some("Trajectory 1 is shortest but crosses the flower bed."));
}

#[test]
fn a_429_then_success_is_retried_for_every_provider() {
    for kind in ProviderKind::ALL {
        let server = MockServer::start();
        let limited = server.mock(|when, then| {
            when.method(POST).path(path(kind));
            then.status(429).header("retry-after", "0").body(fixture("gemini_error_429.json"));
        });
        limited.up_to_n_times(1);
        let ok = server.mock(|when, then| {
            when.method(POST).path(path(kind));
            then.status(200).json_body(reply(kind, "{'trajectory': [4]}"));
        });
        let s = selector(kind, &server.base_url(), 2000, 3)
            .select_within(&query(), Duration::from_secs(5))
            .unwrap_or_else(|e| panic!("{kind}: {e}"));
        assert_eq!(s.id, CandidateId::new(4));
        limited.assert_calls(1);
        ok.assert_calls(1);
    }
}

#[test]
fn retry_after_is_honoured() {
    let server = MockServer::start();
    let limited = server.mock(|when, then| {
        when.method(POST).path("/api/chat");
        then.status(503).header("retry-after", "1");
    });
    limited.up_to_n_times(1);
    server.mock(|when, then| {
        when.method(POST).path("/api/chat");
        then.status(200).json_body(reply(ProviderKind::Ollama, "3"));
    });
    let t = Instant::now();
    let s = selector(ProviderKind::Ollama, &server.base_url(), 2000, 3)
        .select_within(&query(), Duration::from_secs(5))
        .unwrap();
    assert_eq!(s.id, CandidateId::new(3));
    // Our own backoff would have waited 20 ms; the server asked for 1 s.
    assert!(t.elapsed() >= Duration::from_millis(990), "{:?}", t.elapsed());
    // A Retry-After beyond the deadline gives up at once instead of sleeping through it.
    let server = MockServer::start();
    server.mock(|when, then| {
        when.method(POST).path("/api/chat");
        then.status(429).header("retry-after", "30");
    });
    let t = Instant::now();
    let e = selector(ProviderKind::Ollama, &server.base_url(), 2000, 5)
        .select_within(&query(), Duration::from_secs(2))
        .unwrap_err();
    assert!(matches!(e, VlmError::DeadlineExceeded { attempts: 1, .. }), "{e}");
    assert!(t.elapsed() < Duration::from_millis(500), "{:?}", t.elapsed());
}

#[test]
fn server_errors_until_the_deadline_give_an_error_for_every_provider() {
    for kind in ProviderKind::ALL {
        let server = MockServer::start();
        let failing = server.mock(|when, then| {
            when.method(POST).path(path(kind));
            then.status(500).body("{\"error\": {\"message\": \"internal\"}}");
        });
        let t = Instant::now();
        let e = selector(kind, &server.base_url(), 1000, 1000)
            .select_within(&query(), Duration::from_millis(400))
            .unwrap_err();
        let elapsed = t.elapsed();
        match &e {
            VlmError::DeadlineExceeded { attempts, last, .. } => {
                assert!(*attempts >= 2, "{kind}: {e}");
                assert!(last.contains("HTTP 500") && last.contains("internal"), "{kind}: {last}");
            }
            other => panic!("{kind}: {other:?}"),
        }
        assert!(failing.calls() >= 2);
        assert!(elapsed < Duration::from_millis(900), "{kind}: {elapsed:?}");
    }
}

#[test]
fn attempts_are_bounded_too() {
    let server = MockServer::start();
    let failing = server.mock(|when, then| {
        when.method(POST).path("/api/chat");
        then.status(502).body("bad gateway");
    });
    let e = selector(ProviderKind::Ollama, &server.base_url(), 1000, 3)
        .select_within(&query(), Duration::from_secs(10))
        .unwrap_err();
    assert!(matches!(&e, VlmError::Http { status: 502, message, .. } if message == "bad gateway"), "{e}");
    failing.assert_calls(3);
}

#[test]
fn an_answer_slower_than_the_timeout_is_an_error_for_every_provider() {
    for kind in ProviderKind::ALL {
        let server = MockServer::start();
        server.mock(|when, then| {
            when.method(POST).path(path(kind));
            then.status(200).delay(Duration::from_millis(1500)).json_body(reply(kind, "{'trajectory': [1]}"));
        });
        let t = Instant::now();
        let e = selector(kind, &server.base_url(), 150, 2).select_within(&query(), Duration::from_secs(3)).unwrap_err();
        let elapsed = t.elapsed();
        assert!(matches!(e, VlmError::Transport { timed_out: true, .. }), "{kind}: {e:?}");
        assert!(elapsed < Duration::from_millis(1000), "{kind}: {elapsed:?}");
    }
}

#[test]
fn the_deadline_cuts_a_slow_answer_short() {
    // A raw socket that accepts and never answers: only the deadline can end the wait.
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap();
    let hold = std::thread::spawn(move || {
        let (mut stream, _) = listener.accept().unwrap();
        let mut buf = [0u8; 1024];
        let _ = stream.read(&mut buf);
        std::thread::sleep(Duration::from_millis(1500));
        let _ = stream.write_all(b"HTTP/1.1 200 OK\r\ncontent-length: 0\r\n\r\n");
    });
    let t = Instant::now();
    let e = selector(ProviderKind::OpenAi, &format!("http://{addr}"), 10_000, 5)
        .select_within(&query(), Duration::from_millis(300))
        .unwrap_err();
    let elapsed = t.elapsed();
    assert!(elapsed >= Duration::from_millis(250) && elapsed < Duration::from_millis(1000), "{elapsed:?}");
    assert!(matches!(e, VlmError::Transport { timed_out: true, .. } | VlmError::DeadlineExceeded { .. }), "{e:?}");
    hold.join().unwrap();
}

#[test]
fn a_refused_connection_is_retried_then_reported() {
    let port = TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
    let e = selector(ProviderKind::Ollama, &format!("http://127.0.0.1:{port}"), 500, 3)
        .select_within(&query(), Duration::from_secs(3))
        .unwrap_err();
    assert!(matches!(e, VlmError::Transport { timed_out: false, .. }), "{e:?}");
}

#[test]
fn a_garbage_body_is_an_error_for_every_provider() {
    for kind in ProviderKind::ALL {
        let server = MockServer::start();
        server.mock(|when, then| {
            when.method(POST).path(path(kind));
            then.status(200).body("<html><body>It works!</body></html>");
        });
        let e =
            selector(kind, &server.base_url(), 1000, 3).select_within(&query(), Duration::from_secs(3)).unwrap_err();
        assert!(matches!(e, VlmError::MalformedResponse { .. }), "{kind}: {e:?}");
    }
}

#[test]
fn an_invalid_id_is_an_error_for_every_provider() {
    for kind in ProviderKind::ALL {
        for (text, is_invalid_id) in
            [("{'trajectory': [9]}", true), ("{'trajectory': []}", false), ("Trajectory 1 or 2", false)]
        {
            let server = MockServer::start();
            let m = server.mock(|when, then| {
                when.method(POST).path(path(kind));
                then.status(200).json_body(reply(kind, text));
            });
            let e = selector(kind, &server.base_url(), 1000, 3)
                .select_within(&query(), Duration::from_secs(3))
                .unwrap_err();
            if is_invalid_id {
                assert_eq!(e, VlmError::InvalidId { id: 9, valid: (1..=5).map(CandidateId::new).collect() }, "{kind}");
            } else {
                assert!(matches!(e, VlmError::Unparseable { .. }), "{kind} {text}: {e:?}");
            }
            m.assert_calls(1); // a readable answer is not retried
        }
    }
}

/// A `tracing` writer into a shared buffer.
#[derive(Clone, Default)]
struct Captured(Arc<Mutex<Vec<u8>>>);

impl Write for Captured {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.0.lock().unwrap().extend_from_slice(buf);
        Ok(buf.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

#[test]
fn the_key_never_appears_in_errors_logs_or_debug() {
    let logs = Captured::default();
    let writer = logs.clone();
    let subscriber =
        tracing_subscriber::fmt().with_max_level(tracing::Level::TRACE).with_writer(move || writer.clone()).finish();
    let mut seen = Vec::new();
    tracing::subscriber::with_default(subscriber, || {
        for kind in ProviderKind::ALL {
            let server = MockServer::start();
            // The server echoes the key, as a careless proxy might; then fails with 401.
            let echo = server.mock(|when, then| {
                when.method(POST).path(path(kind));
                then.status(500).body(format!("{{\"error\": {{\"message\": \"bad key {KEY}\"}}}}"));
            });
            echo.up_to_n_times(1);
            server.mock(|when, then| {
                when.method(POST).path(path(kind));
                then.status(401).body(fixture("openai_error_401.json"));
            });
            let sel = selector(kind, &server.base_url(), 1000, 3);
            seen.push(format!("{sel:?}"));
            let e = sel.select_within(&query(), Duration::from_secs(3)).unwrap_err();
            assert!(matches!(e, VlmError::Http { status: 401, .. }), "{kind}: {e:?}");
            seen.push(format!("{e}"));
            seen.push(format!("{e:?}"));
            // A model that repeats the key in an unreadable answer.
            let server = MockServer::start();
            server.mock(|when, then| {
                when.method(POST).path(path(kind));
                then.status(200).json_body(reply(kind, &format!("my key is {KEY}")));
            });
            let e = selector(kind, &server.base_url(), 1000, 1)
                .select_within(&query(), Duration::from_secs(3))
                .unwrap_err();
            seen.push(format!("{e} {e:?}"));
        }
    });
    let logs = String::from_utf8(logs.0.lock().unwrap().clone()).unwrap();
    assert!(logs.contains("retrying"), "the retry was logged: {logs}");
    assert!(!logs.contains(KEY), "key in logs:\n{logs}");
    for s in &seen {
        assert!(!s.contains(KEY), "key in {s}");
    }
    assert!(seen.iter().any(|s| s.contains("***")), "the scrubbed key is marked");
}

#[test]
fn a_400_is_not_retried() {
    let server = MockServer::start();
    let m = server.mock(|when, then| {
        when.method(POST).path("/v1/messages");
        then.status(400).body(
            r#"{"type":"error","error":{"type":"invalid_request_error","message":"max_tokens: field required"}}"#,
        );
    });
    let e = selector(ProviderKind::Anthropic, &server.base_url(), 1000, 5)
        .select_within(&query(), Duration::from_secs(3))
        .unwrap_err();
    assert_eq!(e.to_string(), "HTTP 400 from anthropic: max_tokens: field required");
    m.assert_calls(1);
}
