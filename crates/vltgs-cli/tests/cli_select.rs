//! `vltgs select` against a tiny HTTP server on 127.0.0.1 started by the test.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{TcpListener, TcpStream};
use std::path::PathBuf;
use std::process::{Command, Output};
use std::sync::{Arc, Mutex};

const KEY: &str = "sk-cli-test-SECRET-42";
const PNG: &[u8] = b"\x89PNG\r\n\x1a\n not really decoded by anyone";

/// One request as the server saw it.
#[derive(Debug, Clone)]
struct Seen {
    request_line: String,
    headers: Vec<(String, String)>,
    body: String,
}

/// Answers every request with the next of `responses` (the last one repeats) and records it.
fn serve(responses: Vec<(u16, String)>) -> (String, Arc<Mutex<Vec<Seen>>>) {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap();
    let seen = Arc::new(Mutex::new(Vec::new()));
    let log = Arc::clone(&seen);
    std::thread::spawn(move || {
        for (i, stream) in listener.incoming().enumerate() {
            let Ok(stream) = stream else { continue };
            let (status, body) = responses[i.min(responses.len() - 1)].clone();
            handle(stream, status, &body, &log);
        }
    });
    (format!("http://{addr}"), seen)
}

/// Reads one request, records it, then answers: recorded before the client can see the answer,
/// so a test that checks the log after the command exits never races the server thread.
fn handle(stream: TcpStream, status: u16, body: &str, log: &Mutex<Vec<Seen>>) -> Option<()> {
    let mut reader = BufReader::new(stream.try_clone().ok()?);
    let mut request_line = String::new();
    reader.read_line(&mut request_line).ok()?;
    let mut headers = Vec::new();
    loop {
        let mut line = String::new();
        reader.read_line(&mut line).ok()?;
        let line = line.trim_end();
        if line.is_empty() {
            break;
        }
        let (k, v) = line.split_once(':')?;
        headers.push((k.trim().to_ascii_lowercase(), v.trim().to_owned()));
    }
    let len: usize = headers.iter().find(|(k, _)| k == "content-length").and_then(|(_, v)| v.parse().ok()).unwrap_or(0);
    let mut buf = vec![0u8; len];
    reader.read_exact(&mut buf).ok()?;
    let mut stream = stream;
    let reply = format!(
        "HTTP/1.1 {status} X\r\ncontent-type: application/json\r\ncontent-length: {}\r\nconnection: close\r\n\r\n{body}",
        body.len()
    );
    log.lock().ok()?.push(Seen {
        request_line: request_line.trim_end().to_owned(),
        headers,
        body: String::from_utf8_lossy(&buf).into_owned(),
    });
    stream.write_all(reply.as_bytes()).ok()
}

fn openai_reply(text: &str) -> String {
    serde_json::json!({"choices": [{"index": 0, "message": {"role": "assistant", "content": text}, "finish_reason": "stop"}]}).to_string()
}

fn image_file(dir: &tempfile::TempDir) -> PathBuf {
    let path = dir.path().join("annotated.png");
    std::fs::write(&path, PNG).unwrap();
    path
}

fn vltgs(args: &[&str]) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_vltgs"));
    cmd.arg("select").args(args).env("VLTGS_CLI_TEST_KEY", KEY);
    // Nothing may leave the machine: no proxy between us and 127.0.0.1.
    for var in ["HTTP_PROXY", "HTTPS_PROXY", "ALL_PROXY", "http_proxy", "https_proxy", "all_proxy"] {
        cmd.env_remove(var);
    }
    cmd.output().unwrap()
}

#[test]
fn prints_the_chosen_id_and_sends_the_paper_prompt_with_the_image() {
    let (url, seen) = serve(vec![(200, openai_reply("Trajectory 2 keeps to the sidewalk. {'trajectory': [2]}"))]);
    let dir = tempfile::tempdir().unwrap();
    let image = image_file(&dir);
    let out = vltgs(&[
        "--image",
        image.to_str().unwrap(),
        "--candidates",
        "3",
        "--provider",
        "openai",
        "--base-url",
        &format!("{url}/v1"),
        "--model",
        "test-model",
        "--api-key-env",
        "VLTGS_CLI_TEST_KEY",
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "stderr: {}", String::from_utf8_lossy(&out.stderr));
    assert!(stdout.starts_with("trajectory 2 ("), "{stdout}");
    assert!(stdout.contains(" ms, openai:test-model)"), "{stdout}");
    let seen = seen.lock().unwrap();
    assert_eq!(seen.len(), 1);
    let req = &seen[0];
    assert_eq!(req.request_line, "POST /v1/chat/completions HTTP/1.1");
    assert!(req.headers.contains(&("authorization".into(), format!("Bearer {KEY}"))));
    let body: serde_json::Value = serde_json::from_str(&req.body).unwrap();
    assert_eq!(body["model"], "test-model");
    assert_eq!(body["messages"][0]["content"][0]["text"], vltgs_vlm::PAPER_PROMPT);
    let data_url = body["messages"][0]["content"][1]["image_url"]["url"].as_str().unwrap();
    assert!(data_url.starts_with("data:image/png;base64,"));
}

#[test]
fn json_output_is_one_object() {
    let (url, _) = serve(vec![(
        200,
        serde_json::json!({"model": "m", "message": {"role": "assistant", "content": "{\"trajectory\": 3}"}, "done": true}).to_string(),
    )]);
    let dir = tempfile::tempdir().unwrap();
    let image = image_file(&dir);
    let out = vltgs(&[
        "--image",
        image.to_str().unwrap(),
        "--candidates",
        "4",
        "--provider",
        "ollama",
        "--base-url",
        &url,
        "--model",
        "qwen2.5vl:7b",
        "--json",
    ]);
    assert!(out.status.success(), "stderr: {}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert_eq!(stdout.trim().lines().count(), 1, "{stdout}");
    let v: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
    assert_eq!(v["id"], 3);
    assert_eq!(v["provider"], "ollama");
    assert_eq!(v["model"], "qwen2.5vl:7b");
    assert_eq!(v["raw_answer"], "{\"trajectory\": 3}");
    let latency = v["latency_ms"].as_f64().unwrap();
    assert!(latency > 0.0 && latency < 10_000.0, "{latency}");
}

#[test]
fn an_invalid_choice_exits_non_zero_with_a_clear_message() {
    let (url, _) = serve(vec![(200, openai_reply("{'trajectory': [7]}"))]);
    let dir = tempfile::tempdir().unwrap();
    let image = image_file(&dir);
    let out = vltgs(&[
        "--image",
        image.to_str().unwrap(),
        "--candidates",
        "3",
        "--provider",
        "openai",
        "--base-url",
        &format!("{url}/v1"),
        "--model",
        "m",
        "--api-key-env",
        "VLTGS_CLI_TEST_KEY",
        "--json",
    ]);
    assert!(!out.status.success());
    assert!(out.stdout.is_empty(), "nothing on stdout when there is no choice");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("no valid trajectory choice came back"), "{stderr}");
    assert!(stderr.contains("trajectory 7, which is not a candidate"), "{stderr}");
    assert!(!stderr.contains(KEY));
}

#[test]
fn server_errors_until_the_deadline_exit_non_zero_without_the_key() {
    let echo = format!("{{\"error\": {{\"code\": 503, \"message\": \"overloaded, key {KEY}\"}}}}");
    let (url, seen) = serve(vec![(503, echo)]);
    let dir = tempfile::tempdir().unwrap();
    let image = image_file(&dir);
    let start = std::time::Instant::now();
    let out = vltgs(&[
        "--image",
        image.to_str().unwrap(),
        "--candidates",
        "3",
        "--provider",
        "gemini",
        "--base-url",
        &url,
        "--model",
        "gemini-test",
        "--api-key-env",
        "VLTGS_CLI_TEST_KEY",
        "--deadline-s",
        "0.6",
        "--timeout-s",
        "0.5",
    ]);
    assert!(!out.status.success());
    assert!(start.elapsed() < std::time::Duration::from_secs(5));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("HTTP 503"), "{stderr}");
    assert!(!stderr.contains(KEY), "{stderr}");
    let seen = seen.lock().unwrap();
    assert!(seen.len() >= 2, "retried: {}", seen.len());
    assert!(seen[0].request_line.starts_with("POST /v1beta/models/gemini-test:generateContent "));
    assert!(seen[0].headers.contains(&("x-goog-api-key".into(), KEY.into())));
}

#[test]
fn bad_inputs_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let image = image_file(&dir);
    let text = dir.path().join("notes.txt");
    std::fs::write(&text, "hello").unwrap();
    let base = ["--candidates", "3", "--provider", "anthropic", "--model", "m", "--base-url", "http://127.0.0.1:9"];
    let cases: [(Vec<&str>, &str); 4] = [
        (vec!["--image", text.to_str().unwrap()], "is not a PNG, JPEG, GIF or WebP image"),
        (vec!["--image", "/nonexistent/x.png"], "cannot read image"),
        (vec!["--image", image.to_str().unwrap(), "--api-key-env", "VLTGS_CLI_SURELY_UNSET"], "VLTGS_CLI_SURELY_UNSET"),
        (vec!["--image", image.to_str().unwrap(), "--distances", "1,2"], "--distances has 2 values for 3 candidates"),
    ];
    for (extra, expected) in cases {
        let mut args: Vec<&str> = base.to_vec();
        args.extend(extra);
        let out = vltgs(&args);
        assert!(!out.status.success());
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
    }
    let out = vltgs(&["--image", image.to_str().unwrap(), "--candidates", "3", "--provider", "bard", "--model", "m"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown provider"));
}

#[test]
fn a_prompt_file_replaces_the_paper_prompt() {
    let reply = serde_json::json!({"type": "message", "content": [{"type": "text", "text": "{'trajectory': [1]}"}], "stop_reason": "end_turn"});
    let (url, seen) = serve(vec![(200, reply.to_string())]);
    let dir = tempfile::tempdir().unwrap();
    let image = image_file(&dir);
    let prompt = dir.path().join("prompt.toml");
    std::fs::write(
        &prompt,
        "system = \"You steer a Husky.\"\ntemplate = \"Closest is {closest}; pick one of {ids}: {distances}\"\n",
    )
    .unwrap();
    let out = vltgs(&[
        "--image",
        image.to_str().unwrap(),
        "--candidates",
        "2",
        "--distances",
        "7.5,3.25",
        "--provider",
        "anthropic",
        "--base-url",
        &url,
        "--model",
        "claude-test",
        "--api-key-env",
        "VLTGS_CLI_TEST_KEY",
        "--prompt",
        prompt.to_str().unwrap(),
        "--max-tokens",
        "64",
    ]);
    assert!(out.status.success(), "stderr: {}", String::from_utf8_lossy(&out.stderr));
    let seen = seen.lock().unwrap();
    let req = &seen[0];
    assert!(req.headers.contains(&("x-api-key".into(), KEY.into())));
    let body: serde_json::Value = serde_json::from_str(&req.body).unwrap();
    assert_eq!(body["system"], "You steer a Husky.");
    assert_eq!(body["max_tokens"], 64);
    assert_eq!(body["messages"][0]["content"][1]["text"], "Closest is 1; pick one of 0, 1: 0: 7.5 m, 1: 3.2 m");
}

fn openai_args<'a>(image: &'a str, url: &'a str, candidates: &'a str) -> Vec<&'a str> {
    vec!["--image", image, "--candidates", candidates, "--provider", "openai", "--base-url", url, "--model", "m"]
}

#[test]
fn candidate_zero_can_be_chosen_and_n_is_not_an_id() {
    let dir = tempfile::tempdir().unwrap();
    let image = image_file(&dir);
    let (url, seen) =
        serve(vec![(200, openai_reply("{'trajectory': [0]}")), (200, openai_reply("{'trajectory': [3]}"))]);
    let url = format!("{url}/v1");
    let out = vltgs(&openai_args(image.to_str().unwrap(), &url, "3"));
    assert!(out.status.success(), "stderr: {}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stdout).starts_with("trajectory 0 ("));
    let out = vltgs(&openai_args(image.to_str().unwrap(), &url, "3"));
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("valid: [0, 1, 2]"));
    let body: serde_json::Value = serde_json::from_str(&seen.lock().unwrap()[0].body).unwrap();
    let prompt = body["messages"][0]["content"][0]["text"].as_str().unwrap().to_owned();
    assert_eq!(prompt, vltgs_vlm::PAPER_PROMPT);
}

#[test]
fn the_numbers_drawn_are_the_ids_select_offers() {
    use vltgs_overlay::{CameraModel, GroundProjection, OverlayRenderer};
    // Five goal-ordered candidates; 1 and 3 are behind the robot, out of the camera's view.
    let path = |pts: &[(f64, f64)]| vltgs_core::Path2::from_xy(pts).unwrap();
    let candidates = vec![
        path(&[(2.0, 0.0), (6.0, 0.2)]),
        path(&[(-2.0, 0.0), (-6.0, 0.5)]),
        path(&[(2.0, 0.5), (6.0, 2.0)]),
        path(&[(-2.0, -0.5), (-6.0, -1.0)]),
        path(&[(2.0, -0.5), (6.0, -2.0)]),
    ];
    let renderer = OverlayRenderer::new(CameraModel::d435i_on_husky())
        .with_projection(GroundProjection { include_origin: false, ..GroundProjection::default() })
        .unwrap();
    let frame = image::RgbImage::from_pixel(1280, 720, image::Rgb([100, 100, 100]));
    let drawn = renderer.render_in_view(&frame, &candidates, None).unwrap();
    assert_eq!(drawn.shown, vec![0, 2, 4]);
    assert_eq!(drawn.overlay.visible_numbers(), vec![0, 1, 2], "no gaps");
    let dir = tempfile::tempdir().unwrap();
    let image = dir.path().join("overlay.png");
    drawn.overlay.image.save(&image).unwrap();
    // The scripted model answers the highest number it sees.
    let highest = drawn.shown.len() - 1;
    let (url, seen) = serve(vec![(200, openai_reply(&format!("{{'trajectory': [{highest}]}}")))]);
    let count = drawn.shown.len().to_string();
    let out = vltgs(&[&openai_args(image.to_str().unwrap(), &format!("{url}/v1"), &count)[..], &["--json"]].concat());
    assert!(out.status.success(), "stderr: {}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["id"], highest);
    assert_eq!(
        drawn.candidate(vltgs_core::CandidateId::new(highest)),
        Some(4),
        "the answer maps back to the last candidate in view"
    );
    let body: serde_json::Value = serde_json::from_str(&seen.lock().unwrap()[0].body).unwrap();
    let sent = body["messages"][0]["content"][1]["image_url"]["url"].as_str().unwrap();
    assert!(sent.starts_with("data:image/png;base64,"), "the drawn overlay went out");
}

#[test]
fn prose_answers_need_lenient() {
    let dir = tempfile::tempdir().unwrap();
    let image = image_file(&dir);
    let (url, _) = serve(vec![(200, openai_reply("I would take trajectory 1, it stays on the sidewalk."))]);
    let url = format!("{url}/v1");
    let out = vltgs(&openai_args(image.to_str().unwrap(), &url, "3"));
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("strict rules"), "{}", String::from_utf8_lossy(&out.stderr));
    let out = vltgs(&[&openai_args(image.to_str().unwrap(), &url, "3")[..], &["--lenient"]].concat());
    assert!(out.status.success(), "stderr: {}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stdout).starts_with("trajectory 1 ("));
}

#[test]
fn an_environment_key_is_not_sent_to_a_custom_server() {
    let dir = tempfile::tempdir().unwrap();
    let image = image_file(&dir);
    let (url, seen) = serve(vec![(200, openai_reply("{'trajectory': [1]}"))]);
    let out = Command::new(env!("CARGO_BIN_EXE_vltgs"))
        .arg("select")
        .args(openai_args(image.to_str().unwrap(), &format!("{url}/v1"), "3"))
        .env("OPENAI_API_KEY", KEY)
        .env_remove("HTTP_PROXY")
        .env_remove("http_proxy")
        .env_remove("ALL_PROXY")
        .env_remove("all_proxy")
        .output()
        .unwrap();
    assert!(out.status.success(), "stderr: {}", String::from_utf8_lossy(&out.stderr));
    let seen = seen.lock().unwrap();
    assert!(seen[0].headers.iter().all(|(k, _)| k != "authorization"), "{:?}", seen[0].headers);
    // Named, it goes; but never in clear text to another host.
    let out = vltgs(
        &[
            &openai_args(image.to_str().unwrap(), "http://192.0.2.10:8000/v1", "3")[..],
            &["--api-key-env", "VLTGS_CLI_TEST_KEY"],
        ]
        .concat(),
    );
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("only over https://"), "{stderr}");
    assert!(!stderr.contains(KEY));
}
