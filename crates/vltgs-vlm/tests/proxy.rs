//! A key never travels through a proxy: with `HTTP_PROXY` (and its kin) set, a request with a
//! key to a loopback server goes straight to it. The request runs in a child process of this
//! test binary, started with the proxy variables set (the workspace forbids `unsafe`, which
//! `std::env::set_var` now needs).

use std::io::Read;
use std::net::TcpListener;
use std::process::Command;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use httpmock::prelude::*;
use serde_json::json;
use vltgs_vlm::{
    ApiKey, CandidateId, HttpOptions, HttpSelector, ImageData, OfferedCandidate, PAPER_PROMPT, ProviderConfig,
    ProviderKind, RetryPolicy, SelectionQuery, Selector,
};

const KEY: &str = "sk-test-SECRET-proxy-7";
const CHILD_VAR: &str = "VLTGS_PROXY_TEST_CHILD";

#[test]
fn a_loopback_request_with_a_key_bypasses_a_configured_proxy() {
    // The "proxy": counts connections and whether the key came through it.
    let proxy = TcpListener::bind("127.0.0.1:0").unwrap();
    let proxy_url = format!("http://{}", proxy.local_addr().unwrap());
    let seen = Arc::new(AtomicUsize::new(0));
    let got_key = Arc::new(AtomicUsize::new(0));
    {
        let (seen, got_key) = (seen.clone(), got_key.clone());
        std::thread::spawn(move || {
            for mut stream in proxy.incoming().flatten() {
                seen.fetch_add(1, Ordering::SeqCst);
                stream.set_read_timeout(Some(Duration::from_millis(500))).ok();
                let mut buf = vec![0u8; 1 << 16];
                let n = stream.read(&mut buf).unwrap_or(0);
                if String::from_utf8_lossy(&buf[..n]).contains(KEY) {
                    got_key.fetch_add(1, Ordering::SeqCst);
                }
            }
        });
    }
    let mut child = Command::new(std::env::current_exe().unwrap());
    child.args(["--exact", "child_sends_one_request_with_a_key", "--ignored", "--nocapture"]).env(CHILD_VAR, "1");
    for var in ["HTTP_PROXY", "http_proxy", "HTTPS_PROXY", "https_proxy", "ALL_PROXY", "all_proxy"] {
        child.env(var, &proxy_url);
    }
    for var in ["NO_PROXY", "no_proxy"] {
        child.env_remove(var);
    }
    let out = child.output().unwrap();
    let log = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    std::thread::sleep(Duration::from_millis(100));
    assert_eq!(got_key.load(Ordering::SeqCst), 0, "the proxy received the key:\n{log}");
    assert_eq!(seen.load(Ordering::SeqCst), 0, "the request went through the proxy:\n{log}");
    assert!(out.status.success() && log.contains("1 passed"), "{log}");
}

/// Run by the test above in a child process; on its own it does nothing.
#[test]
#[ignore = "started by a_loopback_request_with_a_key_bypasses_a_configured_proxy"]
fn child_sends_one_request_with_a_key() {
    if std::env::var(CHILD_VAR).is_err() {
        return;
    }
    let server = MockServer::start();
    let mock = server.mock(|when, then| {
        when.method(POST).path("/v1/chat/completions").header("authorization", format!("Bearer {KEY}"));
        then.status(200).json_body(json!({"choices": [{"message": {"role": "assistant",
            "content": "{'trajectory': [1]}"}, "finish_reason": "stop"}]}));
    });
    let config = ProviderConfig::new(ProviderKind::OpenAi, "m")
        .with_base_url(format!("{}/v1", server.base_url()))
        .with_api_key(ApiKey::new(KEY).unwrap());
    let options = HttpOptions {
        request_timeout: Duration::from_secs(2),
        retry: RetryPolicy {
            max_attempts: 1,
            initial_backoff: Duration::from_millis(10),
            max_backoff: Duration::from_millis(10),
        },
        use_system_proxy: true,
        ..HttpOptions::default()
    };
    let selector = HttpSelector::new(config, options).unwrap();
    let candidates = (0..3u8)
        .map(|i| OfferedCandidate { id: CandidateId::new(i.into()), goal_distance_m: 1.0 + f64::from(i) })
        .collect();
    let image = ImageData::new(b"\x89PNG\r\n\x1a\n x".to_vec(), "image/png").unwrap();
    let query = SelectionQuery::new(image, candidates, PAPER_PROMPT).unwrap();
    let answer = selector.select(&query, Instant::now() + Duration::from_secs(3)).unwrap();
    assert_eq!(answer.id, CandidateId::new(1));
    mock.assert();
}
