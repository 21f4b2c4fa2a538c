//! `vltgs demo`: the README's main command, offline and against a fake VLM on 127.0.0.1.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpListener;
use std::process::{Command, Output};
use std::sync::{Arc, Mutex};

const SCENARIOS: [&str; 4] = ["flower_bed", "curb", "crosswalk", "corner"];

fn vltgs(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vltgs")).args(args).output().expect("the vltgs binary runs")
}

fn check_outputs(out: &std::path::Path) -> String {
    for s in SCENARIOS {
        for (file, magic) in [("camera.png", &b"\x89PNG"[..]), ("topdown.png", b"\x89PNG"), ("sent.jpg", b"\xff\xd8")] {
            let p = out.join(s).join(file);
            let bytes = std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            assert!(bytes.starts_with(magic), "{} is not a {file}", p.display());
        }
        let img = image::open(out.join(s).join("topdown.png")).unwrap();
        assert!(img.width() >= 200 && img.height() >= 200);
    }
    let summary = std::fs::read_to_string(out.join("summary.md")).unwrap();
    for s in SCENARIOS {
        assert!(summary.contains(s), "{summary}");
    }
    summary
}

#[test]
fn demo_offline_writes_pictures_and_a_summary_for_the_four_scenes() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("demo");
    let o = vltgs(&["demo", "--out", out.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{stdout}\n{}", String::from_utf8_lossy(&o.stderr));
    assert!(stdout.contains("heuristic (offline"), "{stdout}");
    assert!(stdout.contains(&out.join("summary.md").display().to_string()), "{stdout}");
    let summary = check_outputs(&out);
    assert!(summary.contains("oracle's pick"), "{summary}");
    // One table row per scenario, each with a traversability percentage and a Fréchet distance.
    let rows: Vec<&str> =
        summary.lines().filter(|l| SCENARIOS.iter().any(|s| l.starts_with(&format!("| {s}")))).collect();
    assert_eq!(rows.len(), 4, "{summary}");
    assert!(rows.iter().all(|r| r.contains('%') && r.contains(" m |")), "{summary}");
}

/// An OpenAI-compatible server that always picks trajectory 0 and records request bodies.
fn fake_vlm() -> (String, Arc<Mutex<Vec<String>>>) {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let url = format!("http://{}/v1", listener.local_addr().unwrap());
    let seen = Arc::new(Mutex::new(Vec::new()));
    let log = Arc::clone(&seen);
    std::thread::spawn(move || {
        for stream in listener.incoming() {
            let Ok(mut stream) = stream else { continue };
            let mut reader = BufReader::new(stream.try_clone().unwrap());
            let mut len = 0usize;
            loop {
                let mut line = String::new();
                if reader.read_line(&mut line).unwrap_or(0) == 0 || line == "\r\n" {
                    break;
                }
                if let Some(v) = line.to_ascii_lowercase().strip_prefix("content-length:") {
                    len = v.trim().parse().unwrap_or(0);
                }
            }
            let mut body = vec![0; len];
            if reader.read_exact(&mut body).is_err() {
                continue;
            }
            log.lock().unwrap().push(String::from_utf8_lossy(&body).into_owned());
            let answer = r#"{"id":"x","object":"chat.completion","choices":[{"index":0,"message":{"role":"assistant","content":"{'trajectory': [0]}"},"finish_reason":"stop"}]}"#;
            let _ = write!(
                stream,
                "HTTP/1.1 200 OK\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{answer}",
                answer.len()
            );
        }
    });
    (url, seen)
}

#[test]
fn demo_asks_a_vlm_when_given_one() {
    let (url, seen) = fake_vlm();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("demo");
    let o = vltgs(&["demo", "--out", out.to_str().unwrap(), "--vlm-base-url", &url, "--vlm-model", "test-vlm"]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{stdout}\n{}", String::from_utf8_lossy(&o.stderr));
    check_outputs(&out);
    let bodies = seen.lock().unwrap();
    assert_eq!(bodies.len(), 4, "one request per scene");
    for b in bodies.iter() {
        assert!(
            b.contains("test-vlm") && b.contains("data:image/jpeg;base64,") && b.contains("trajectory"),
            "{b:.300}"
        );
    }
    assert!(stdout.contains("{'trajectory': [0]}"), "{stdout}");
}
