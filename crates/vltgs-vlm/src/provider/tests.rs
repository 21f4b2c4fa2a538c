//! Request shapes and recorded responses, per provider.

use base64::Engine as _;
use serde_json::Value;

use super::*;
use crate::{CandidateId, ImageData, OfferedCandidate, PAPER_PROMPT, SelectionQuery};

const PNG: &[u8] = b"\x89PNG\r\n\x1a\n fake png body";
const KEY: &str = "sk-test-SECRET-0123456789";

macro_rules! fixture {
    ($name:literal) => {
        include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/fixtures/", $name)).as_bytes()
    };
}

fn query() -> SelectionQuery {
    let c = (1..=3u8)
        .map(|id| OfferedCandidate { id: CandidateId::new(id.into()), goal_distance_m: f64::from(id) })
        .collect();
    SelectionQuery::new(ImageData::sniff(PNG.to_vec()).unwrap(), c, PAPER_PROMPT).unwrap()
}

fn config(kind: ProviderKind, base: &str) -> ProviderConfig {
    let mut c = ProviderConfig::new(kind, "some-model").with_base_url(base);
    c.api_key = Some(ApiKey::new(KEY).unwrap());
    c.system = Some("You are a navigator.".into());
    c.max_tokens = Some(100);
    c.temperature = Some(0.0);
    c
}

fn header<'a>(r: &'a HttpRequest, name: &str) -> Option<&'a str> {
    r.headers.iter().find(|h| h.name == name).map(Header::value)
}

fn decode(b64: &str) -> Vec<u8> {
    base64::engine::general_purpose::STANDARD.decode(b64).unwrap()
}

#[test]
fn openai_request_shape() {
    let r = build_request(&config(ProviderKind::OpenAi, "https://h:8000/v1/"), &query()).unwrap();
    assert_eq!(r.url, "https://h:8000/v1/chat/completions");
    assert_eq!(header(&r, "authorization"), Some(&*format!("Bearer {KEY}")));
    let b = &r.body;
    assert_eq!(b["model"], "some-model");
    assert_eq!(b["max_tokens"], 100);
    assert_eq!(b["temperature"], 0.0);
    assert_eq!(b["messages"][0]["role"], "system");
    assert_eq!(b["messages"][0]["content"], "You are a navigator.");
    let parts = &b["messages"][1]["content"];
    assert_eq!(parts[0]["type"], "text");
    assert_eq!(parts[0]["text"], PAPER_PROMPT);
    assert_eq!(parts[1]["type"], "image_url");
    let url = parts[1]["image_url"]["url"].as_str().unwrap();
    let data = url.strip_prefix("data:image/png;base64,").unwrap();
    assert_eq!(decode(data), PNG);
    // The full endpoint is not doubled.
    let r = build_request(&config(ProviderKind::OpenAi, "http://127.0.0.1/v1/chat/completions"), &query()).unwrap();
    assert_eq!(r.url, "http://127.0.0.1/v1/chat/completions");
}

#[test]
fn openai_without_options_sends_only_what_is_needed() {
    let c = ProviderConfig::new(ProviderKind::OpenAi, "m").with_base_url("http://h/v1");
    let r = build_request(&c, &query()).unwrap();
    assert!(r.headers.is_empty());
    let obj = r.body.as_object().unwrap();
    assert!(!obj.contains_key("max_tokens") && !obj.contains_key("temperature"));
    assert_eq!(r.body["messages"][0]["role"], "user");
}

#[test]
fn ollama_request_shape() {
    let r = build_request(&config(ProviderKind::Ollama, "http://localhost:11434"), &query()).unwrap();
    assert_eq!(r.url, "http://localhost:11434/api/chat");
    let b = &r.body;
    assert_eq!(b["stream"], false);
    assert_eq!(b["options"]["num_predict"], 100);
    assert_eq!(b["options"]["temperature"], 0.0);
    assert_eq!(b["messages"][0]["role"], "system");
    let user = &b["messages"][1];
    assert_eq!(user["content"], PAPER_PROMPT);
    assert_eq!(decode(user["images"][0].as_str().unwrap()), PNG);
    let r = build_request(&config(ProviderKind::Ollama, "http://localhost:11434/api"), &query()).unwrap();
    assert_eq!(r.url, "http://localhost:11434/api/chat");
}

#[test]
fn anthropic_request_shape() {
    let r = build_request(&config(ProviderKind::Anthropic, "https://api.anthropic.com"), &query()).unwrap();
    assert_eq!(r.url, "https://api.anthropic.com/v1/messages");
    assert_eq!(header(&r, "x-api-key"), Some(KEY));
    assert_eq!(header(&r, "anthropic-version"), Some("2023-06-01"));
    let b = &r.body;
    assert_eq!(b["max_tokens"], 100);
    assert_eq!(b["system"], "You are a navigator.");
    let content = &b["messages"][0]["content"];
    assert_eq!(content[0]["type"], "image");
    assert_eq!(content[0]["source"]["type"], "base64");
    assert_eq!(content[0]["source"]["media_type"], "image/png");
    assert_eq!(decode(content[0]["source"]["data"].as_str().unwrap()), PNG);
    assert_eq!(content[1]["text"], PAPER_PROMPT);
    // max_tokens is required by the API: a default is sent.
    let c = ProviderConfig::new(ProviderKind::Anthropic, "m").with_base_url("http://h/v1");
    let r = build_request(&c, &query()).unwrap();
    assert_eq!(r.url, "http://h/v1/messages");
    assert_eq!(r.body["max_tokens"], anthropic::DEFAULT_MAX_TOKENS);
}

#[test]
fn anthropic_refuses_image_types_it_cannot_take() {
    let image = ImageData::new(vec![1u8, 2, 3], "image/bmp").unwrap();
    let q = SelectionQuery::new(image, query().candidates().to_vec(), "x").unwrap();
    let c = ProviderConfig::new(ProviderKind::Anthropic, "m");
    assert!(matches!(build_request(&c, &q), Err(VlmError::InvalidQuery { .. })));
}

#[test]
fn gemini_request_shape_and_key_not_in_url() {
    let mut c = config(ProviderKind::Gemini, "https://generativelanguage.googleapis.com");
    c.model = "models/gemini-2.5-flash".into();
    let r = build_request(&c, &query()).unwrap();
    assert_eq!(r.url, "https://generativelanguage.googleapis.com/v1beta/models/gemini-2.5-flash:generateContent");
    assert!(!r.url.contains(KEY));
    assert_eq!(header(&r, "x-goog-api-key"), Some(KEY));
    let b = &r.body;
    let parts = &b["contents"][0]["parts"];
    assert_eq!(parts[0]["text"], PAPER_PROMPT);
    assert_eq!(parts[1]["inline_data"]["mime_type"], "image/png");
    assert_eq!(decode(parts[1]["inline_data"]["data"].as_str().unwrap()), PNG);
    assert_eq!(b["systemInstruction"]["parts"][0]["text"], "You are a navigator.");
    assert_eq!(b["generationConfig"]["maxOutputTokens"], 100);
    // A model name that would break the URL path is refused.
    c.model = "gemini/../x?key=1".into();
    assert!(matches!(build_request(&c, &query()), Err(VlmError::InvalidConfig { .. })));
}

#[test]
fn invalid_configs_are_refused() {
    let mut c = ProviderConfig::new(ProviderKind::OpenAi, "m").with_base_url("ftp://x");
    assert!(build_request(&c, &query()).is_err());
    c.base_url = "http://h".into();
    c.model = " ".into();
    assert!(build_request(&c, &query()).is_err());
    c.model = "m".into();
    c.temperature = Some(f64::NAN);
    assert!(build_request(&c, &query()).is_err());
    c.temperature = None;
    c.max_tokens = Some(0);
    assert!(build_request(&c, &query()).is_err());
}

#[test]
fn recorded_openai_responses() {
    let r = parse_response(ProviderKind::OpenAi, fixture!("openai_ok.json")).unwrap();
    assert!(r.text.ends_with("{'trajectory': [2]}"));
    assert_eq!(r.reasoning, None);
    let r = parse_response(ProviderKind::OpenAi, fixture!("openai_vllm_reasoning.json")).unwrap();
    assert!(r.text.contains("\"trajectory\": [4]"));
    assert_eq!(r.reasoning.as_deref(), Some("Path 1 crosses grass. Path 3 goes over the curb."));
    assert!(matches!(
        parse_response(ProviderKind::OpenAi, fixture!("openai_refusal.json")),
        Err(VlmError::NoAnswer { .. })
    ));
    let parts = br#"{"choices":[{"message":{"content":[{"type":"text","text":"3"}]}}]}"#;
    assert_eq!(parse_response(ProviderKind::OpenAi, parts).unwrap().text, "3");
}

#[test]
fn recorded_ollama_responses() {
    let r = parse_response(ProviderKind::Ollama, fixture!("ollama_ok.json")).unwrap();
    assert_eq!(r.text, "{\"trajectory\": 3}");
    let r = parse_response(ProviderKind::Ollama, fixture!("ollama_thinking.json")).unwrap();
    assert_eq!(r.text, "{'trajectory': [1]}");
    assert!(r.reasoning.unwrap().contains("shortest path"));
    let empty = br#"{"message":{"role":"assistant","content":""},"done":true,"done_reason":"length"}"#;
    assert!(matches!(
        parse_response(ProviderKind::Ollama, empty),
        Err(VlmError::NoAnswer { reason, .. }) if reason.contains("length")
    ));
}

#[test]
fn recorded_anthropic_responses() {
    let r = parse_response(ProviderKind::Anthropic, fixture!("anthropic_ok.json")).unwrap();
    assert!(r.text.ends_with("{'trajectory': [5]}"));
    let r = parse_response(ProviderKind::Anthropic, fixture!("anthropic_thinking.json")).unwrap();
    assert_eq!(r.text, "{'trajectory': [2]}");
    assert_eq!(r.reasoning.as_deref(), Some("Trajectory 1 is shortest but crosses the flower bed."));
    let refusal = br#"{"type":"message","content":[{"type":"text","text":"No."}],"stop_reason":"refusal"}"#;
    assert!(matches!(parse_response(ProviderKind::Anthropic, refusal), Err(VlmError::NoAnswer { .. })));
}

#[test]
fn recorded_gemini_responses() {
    let r = parse_response(ProviderKind::Gemini, fixture!("gemini_ok.json")).unwrap();
    assert_eq!(r.text, "{'trajectory': [1]}");
    let r = parse_response(ProviderKind::Gemini, fixture!("gemini_thought.json")).unwrap();
    assert_eq!(r.text, "{\"trajectory\": [3]}");
    assert_eq!(r.reasoning.as_deref(), Some("Checking each numbered path against the curb."));
    assert!(matches!(
        parse_response(ProviderKind::Gemini, fixture!("gemini_blocked.json")),
        Err(VlmError::NoAnswer { reason, .. }) if reason.contains("SAFETY")
    ));
    let no_text = br#"{"candidates":[{"content":{"parts":[]},"finishReason":"MAX_TOKENS"}]}"#;
    assert!(matches!(
        parse_response(ProviderKind::Gemini, no_text),
        Err(VlmError::NoAnswer { reason, .. }) if reason.contains("MAX_TOKENS")
    ));
}

#[test]
fn garbage_bodies_are_malformed_for_every_provider() {
    for kind in ProviderKind::ALL {
        for body in [&b"<html>502 Bad Gateway</html>"[..], b"", b"{}", b"[1,2]", b"{\"choices\": 3}"] {
            assert!(
                matches!(parse_response(kind, body), Err(VlmError::MalformedResponse { .. })),
                "{kind} {:?}",
                String::from_utf8_lossy(body)
            );
        }
        // Another provider's error object, delivered with a 200, is reported.
        match parse_response(kind, fixture!("gemini_error_429.json")) {
            Err(VlmError::MalformedResponse { reason, .. }) => {
                assert!(reason.contains("Resource has been exhausted"), "{reason}")
            }
            other => panic!("{kind}: {other:?}"),
        }
    }
}

#[test]
fn error_bodies_give_the_message_without_the_key() {
    let key = ApiKey::new(KEY).unwrap();
    let m = error_body_message(fixture!("openai_error_401.json"), Some(&key));
    assert!(m.starts_with("Incorrect API key provided: ***"), "{m}");
    assert!(!m.contains(KEY));
    assert_eq!(error_body_message(fixture!("anthropic_error_overloaded.json"), None), "Overloaded");
    assert_eq!(
        error_body_message(fixture!("gemini_error_429.json"), None),
        "Resource has been exhausted (e.g. check quota)."
    );
    assert_eq!(error_body_message(br#"{"error":"model 'x' not found"}"#, None), "model 'x' not found");
    assert_eq!(error_body_message(b"", None), "(empty body)");
    assert_eq!(error_body_message(b"upstream timeout", None), "upstream timeout");
}

#[test]
fn keys_never_show_in_debug() {
    for kind in ProviderKind::ALL {
        let c = config(kind, "http://127.0.0.1:1");
        assert!(!format!("{c:?}").contains(KEY), "{kind} config");
        let r = build_request(&c, &query()).unwrap();
        let dbg = format!("{r:?}");
        assert!(!dbg.contains(KEY), "{kind} request: {dbg}");
        assert!(!dbg.contains(&query().image().base64()), "the image is not dumped");
    }
    assert_eq!(format!("{:?}", ApiKey::new(KEY).unwrap()), "ApiKey(***)");
}

#[test]
fn api_keys_from_the_environment_name_the_variable_only() {
    let var = "VLTGS_VLM_TEST_SURELY_UNSET_VAR";
    match ApiKey::from_env(var) {
        Err(e @ VlmError::MissingApiKey { .. }) => assert!(e.to_string().contains(var)),
        other => panic!("{other:?}"),
    }
    assert!(ApiKey::new("has space").is_err());
    assert!(ApiKey::new("").is_err());
}

#[test]
fn provider_kinds_parse_and_print() {
    for kind in ProviderKind::ALL {
        assert_eq!(kind.as_str().parse::<ProviderKind>().unwrap(), kind);
    }
    assert_eq!("OpenAI".parse::<ProviderKind>().unwrap(), ProviderKind::OpenAi);
    assert!("bard".parse::<ProviderKind>().is_err());
    let v: Value = serde_json::json!("openai");
    assert_eq!(serde_json::from_value::<ProviderKind>(v).unwrap(), ProviderKind::OpenAi);
}

#[test]
fn a_key_travels_only_over_https_or_to_this_machine() {
    let key = || ApiKey::new(KEY).unwrap();
    for url in [
        "https://api.openai.com/v1",
        "http://localhost:8000/v1",
        "http://vllm.localhost/v1",
        "http://127.0.0.1:11434",
        "http://127.8.9.10",
        "http://[::1]:8000/v1",
        "http://user@localhost:8000",
        // as the request's parser reads them: hex and short IPv4, a trailing dot, upper case
        "http://0x7f.1:9/v1",
        "http://localhost.:8000/v1",
        "http://LOCALHOST:8000/v1",
        "http://[0:0:0:0:0:0:0:1]/v1",
    ] {
        let c = ProviderConfig::new(ProviderKind::OpenAi, "m").with_base_url(url).with_api_key(key());
        assert!(c.validate().is_ok(), "{url}");
    }
    for url in [
        "http://10.0.0.7:8000/v1",
        "http://api.openai.com/v1",
        "http://localhost.evil.com/v1",
        "http://127.0.0.1.nip.io",
        "http://localhost@evil.com/v1",
        "http://[::2]/v1",
        // issue 34: a backslash ends the host for the WHATWG parser that sends the request,
        // so this goes to example.invalid; the hand-made host rule read 127.0.0.1
        "http://example.invalid\\@127.0.0.1:9/v1",
        "http://example.invalid\\.localhost/v1",
        "http://evil.com#@127.0.0.1/v1",
        "http://evil.com?@127.0.0.1/v1",
        "http://127.0.0.1%2eevil.com/v1",
    ] {
        let c = ProviderConfig::new(ProviderKind::OpenAi, "m").with_base_url(url).with_api_key(key());
        match c.validate() {
            Err(VlmError::InvalidConfig { field, reason }) => {
                assert_eq!(field, "base_url", "{url}");
                assert!(reason.contains("only over https://"), "{url}: {reason}");
            }
            other => panic!("{url}: {other:?}"),
        }
        // Without a key, plain http anywhere is the user's business.
        assert!(ProviderConfig::new(ProviderKind::OpenAi, "m").with_base_url(url).validate().is_ok(), "{url}");
    }
}

#[test]
fn an_environment_key_goes_only_to_the_default_endpoint_unless_named() {
    for kind in ProviderKind::ALL {
        // Whatever OPENAI_API_KEY & co. hold on this machine, a custom server gets none of it.
        assert_eq!(api_key_for(kind, "http://10.0.0.7:8000/v1", None), Ok(None), "{kind}");
        assert_eq!(api_key_for(kind, "http://10.0.0.7:8000/v1", Some("")), Ok(None), "{kind}");
        assert_eq!(
            api_key_for(kind, kind.default_base_url(), Some("VLTGS_VLM_TEST_SURELY_UNSET_VAR")),
            Err(VlmError::MissingApiKey { var: "VLTGS_VLM_TEST_SURELY_UNSET_VAR".into() })
        );
    }
    // A named variable is used for any URL (HOME is set wherever tests run, and key-shaped).
    if std::env::var("HOME").is_ok_and(|h| ApiKey::new(h).is_ok()) {
        assert!(api_key_for(ProviderKind::OpenAi, "http://localhost:8000/v1", Some("HOME")).unwrap().is_some());
    }
    // Ollama has no usual variable: never a key unless named.
    assert_eq!(api_key_for(ProviderKind::Ollama, ProviderKind::Ollama.default_base_url(), None), Ok(None));
}

#[test]
fn an_answer_cut_off_at_the_token_limit_is_an_error_for_every_provider() {
    let cases: [(ProviderKind, &[u8]); 4] = [
        (
            ProviderKind::OpenAi,
            br#"{"choices":[{"message":{"role":"assistant","content":"{'trajectory': [2"},"finish_reason":"length"}]}"#,
        ),
        (
            ProviderKind::Ollama,
            br#"{"message":{"role":"assistant","content":"Trajectory 2 is"},"done":true,"done_reason":"length"}"#,
        ),
        (
            ProviderKind::Anthropic,
            br#"{"content":[{"type":"text","text":"{'trajectory': [2]} because tra"}],"stop_reason":"max_tokens"}"#,
        ),
        (
            ProviderKind::Gemini,
            br#"{"candidates":[{"content":{"parts":[{"text":"{'trajectory': [3]"}]},"finishReason":"MAX_TOKENS"}]}"#,
        ),
    ];
    for (kind, body) in cases {
        match parse_response(kind, body) {
            Err(VlmError::Truncated { provider, answer, .. }) => {
                assert_eq!(provider, kind.as_str());
                assert!(answer.contains("rajectory"), "{kind}: {answer}");
            }
            other => panic!("{kind}: {other:?}"),
        }
    }
}

#[test]
fn token_counts_are_read_where_each_api_reports_them() {
    let cases: [(ProviderKind, &[u8]); 4] = [
        (
            ProviderKind::OpenAi,
            br#"{"choices":[{"message":{"content":"[1]"},"finish_reason":"stop"}],"usage":{"prompt_tokens":812,"completion_tokens":7}}"#,
        ),
        (ProviderKind::Ollama, br#"{"message":{"content":"[1]"},"done":true,"prompt_eval_count":812,"eval_count":7}"#),
        (
            ProviderKind::Anthropic,
            br#"{"content":[{"type":"text","text":"[1]"}],"stop_reason":"end_turn","usage":{"input_tokens":812,"output_tokens":7}}"#,
        ),
        (
            ProviderKind::Gemini,
            br#"{"candidates":[{"content":{"parts":[{"text":"[1]"}]},"finishReason":"STOP"}],"usageMetadata":{"promptTokenCount":812,"candidatesTokenCount":7}}"#,
        ),
    ];
    for (kind, body) in cases {
        let reply = parse_response(kind, body).unwrap();
        assert_eq!(reply.usage, Some(crate::TokenUsage { input: 812, output: 7 }), "{kind}");
    }
    let bare = parse_response(ProviderKind::OpenAi, br#"{"choices":[{"message":{"content":"[1]"}}]}"#).unwrap();
    assert_eq!(bare.usage, None);
}

proptest::proptest! {
    /// For any URL string (built from the pieces that confuse hand-made parsers): when the rule
    /// lets a key travel over plain http, the host the request's parser (reqwest sends with
    /// `url::Url`) connects to is this machine.
    #[test]
    fn the_host_the_rule_approves_is_the_host_the_request_goes_to(
        parts in proptest::collection::vec(proptest::sample::select(vec![
            "127.0.0.1", "localhost", "[::1]", "evil.com", "example.invalid", "@", ":", "/", "\\", "%2e",
            "%40", ".", "#", "?", "9", "0x7f", "user", "[", "]", "\t", " ", "LOCALHOST", "xn--",
        ]), 1..8),
        scheme in proptest::sample::select(vec!["http://", "HTTP://", "http:/", "http:\\\\", "https://"]),
    ) {
        let url = format!("{scheme}{}", parts.concat());
        let config = ProviderConfig::new(ProviderKind::OpenAi, "m").with_base_url(url.clone()).with_api_key(ApiKey::new(KEY).unwrap());
        if config.validate().is_ok() {
            let parsed = url::Url::parse(url.trim()).expect("an approved URL parses");
            if parsed.scheme() == "http" {
                let loopback = match parsed.host() {
                    Some(url::Host::Domain(d)) => {
                        let d = d.trim_end_matches('.').to_ascii_lowercase();
                        d == "localhost" || d.ends_with(".localhost")
                    }
                    Some(url::Host::Ipv4(ip)) => ip.is_loopback(),
                    Some(url::Host::Ipv6(ip)) => ip.is_loopback(),
                    None => false,
                };
                proptest::prop_assert!(loopback, "{url:?} approved, goes to {:?}", parsed.host());
            }
        }
    }
}
