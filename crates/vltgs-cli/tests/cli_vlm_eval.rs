//! `vltgs vlm-eval` on the shipped small set: the offline rows, a scripted model on a loopback
//! server (fenced JSON, prose, a refusal, a 429, a slow answer, an invalid id), resuming, and
//! the set's determinism.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use vltgs_core::CandidateId;
use vltgs_eval::vlm_eval::SetFrame;

fn fixture_set() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/vlm-eval")
}

fn read_frames(dir: &Path) -> Vec<SetFrame> {
    std::fs::read_to_string(dir.join("frames.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

fn vltgs(args: &[&str]) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_vltgs"));
    cmd.arg("vlm-eval").args(args);
    for var in ["HTTP_PROXY", "HTTPS_PROXY", "ALL_PROXY", "http_proxy", "https_proxy", "all_proxy", "OPENAI_API_KEY"] {
        cmd.env_remove(var);
    }
    cmd.output().unwrap()
}

/// Answers request `i` with `script[i]` (the last repeats): (status, body, delay).
fn serve(script: Vec<(u16, String, u64)>) -> (String, Arc<Mutex<usize>>) {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap();
    let count = Arc::new(Mutex::new(0));
    let seen = Arc::clone(&count);
    std::thread::spawn(move || {
        for stream in listener.incoming() {
            let Ok(stream) = stream else { continue };
            let i = {
                let mut n = seen.lock().unwrap();
                *n += 1;
                *n - 1
            };
            let (status, body, delay) = script[i.min(script.len() - 1)].clone();
            let _ = answer(stream, status, &body, delay);
        }
    });
    (format!("http://{addr}/v1"), count)
}

fn answer(stream: TcpStream, status: u16, body: &str, delay_ms: u64) -> Option<()> {
    let mut reader = BufReader::new(stream.try_clone().ok()?);
    let mut len = 0usize;
    loop {
        let mut line = String::new();
        reader.read_line(&mut line).ok()?;
        let line = line.trim_end().to_ascii_lowercase();
        if line.is_empty() {
            break;
        }
        if let Some(v) = line.strip_prefix("content-length:") {
            len = v.trim().parse().ok()?;
        }
    }
    let mut buf = vec![0u8; len];
    reader.read_exact(&mut buf).ok()?;
    std::thread::sleep(Duration::from_millis(delay_ms));
    let extra = if status == 429 { "retry-after: 0\r\n" } else { "" };
    let reply = format!(
        "HTTP/1.1 {status} X\r\ncontent-type: application/json\r\n{extra}content-length: {}\r\nconnection: close\r\n\r\n{body}",
        body.len()
    );
    let mut stream = stream;
    stream.write_all(reply.as_bytes()).ok()
}

fn said(text: &str) -> String {
    serde_json::json!({
        "choices": [{"message": {"role": "assistant", "content": text}, "finish_reason": "stop"}],
        "usage": {"prompt_tokens": 800, "completion_tokens": 12},
    })
    .to_string()
}

#[test]
fn offline_rows_floor_and_ceiling() {
    let out = tempfile::tempdir().unwrap();
    let o = vltgs(&["run", "--set", fixture_set().to_str().unwrap(), "--out", out.path().to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.path().join("report.json")).unwrap()).unwrap();
    let rows = report["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 4);
    let frames = read_frames(&fixture_set());
    let heuristic_right =
        frames.iter().filter(|f| f.best.contains(&CandidateId::new(0))).count() as f64 / frames.len() as f64;
    assert_eq!(rows[0]["selector"], "heuristic");
    assert!((rows[0]["accuracy_all"].as_f64().unwrap() - heuristic_right).abs() < 1e-12);
    // the learned selector reads each frame's camera image (re-rendered from its scene) and must
    // beat the shortest-to-goal rule on the shipped set
    assert_eq!(rows[1]["selector"], "learned");
    let learned = rows[1]["accuracy_all"].as_f64().unwrap();
    assert!(learned >= heuristic_right + 0.15, "learned {learned} vs heuristic {heuristic_right}");
    assert_eq!(rows[2]["accuracy_all"], 1.0, "the oracle is the ceiling");
    let random = rows[3]["accuracy_all"].as_f64().unwrap();
    assert!(random < 1.0, "{random}");
    assert!(
        std::fs::read_to_string(out.path().join("report.md")).unwrap().contains("| oracle (ground truth) | 100.0 % |")
    );
}

#[test]
fn a_scripted_model_is_scored_figure_by_figure_and_resumes() {
    let set = fixture_set();
    let frames = read_frames(&set);
    assert_eq!(frames.len(), 20);
    let wrong_of = |f: &SetFrame| f.candidates.iter().map(|c| c.id).find(|id| !f.best.contains(id));
    let script = vec![
        (200, said(&format!("```json\n{{\"trajectory\": [{}]}}\n```", frames[0].best[0])), 0),
        (200, said(&format!("I would take trajectory {} because it stays on the path.", frames[1].best[0])), 0),
        (200, serde_json::json!({"choices": [{"message": {"role": "assistant", "content": null, "refusal": "I can't help with that."}}]}).to_string(), 0),
        (429, "{\"error\": {\"message\": \"slow down\"}}".to_string(), 0),
        (200, said(&format!("{{'trajectory': [{}]}}", wrong_of(&frames[3]).unwrap_or(frames[3].best[0]))), 0),
        (200, said("{'trajectory': [99]}"), 400),
        (200, said("{'trajectory': [0]}"), 0),
    ];
    let (url, requests) = serve(script);
    let out = tempfile::tempdir().unwrap();
    let args = [
        "run",
        "--set",
        set.to_str().unwrap(),
        "--out",
        out.path().to_str().unwrap(),
        "--provider",
        "openai",
        "--base-url",
        &url,
        "--model",
        "scripted",
        "--concurrency",
        "1",
        "--deadline-s",
        "5",
    ];
    let o = vltgs(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(*requests.lock().unwrap(), 21, "20 frames and one retry after the 429");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.path().join("report.json")).unwrap()).unwrap();
    let row = &report["rows"][4];
    assert_eq!(row["selector"], "openai:scripted");
    // What each frame got: f0 best, f1 prose (out of format), f2 refusal (error), f3 a wrong
    // candidate after the retry, f4 an invalid id, f5.. candidate 0.
    let chosen: Vec<Option<CandidateId>> = frames
        .iter()
        .enumerate()
        .map(|(i, f)| match i {
            0 => Some(f.best[0]),
            1 | 2 | 4 => None,
            3 => Some(wrong_of(f).unwrap_or(f.best[0])),
            _ => Some(CandidateId::new(0)),
        })
        .collect();
    let right = frames.iter().zip(&chosen).filter(|(f, c)| c.is_some_and(|c| f.best.contains(&c))).count();
    let matter: Vec<usize> = (0..20).filter(|&i| frames[i].matters).collect();
    let right_matter = matter.iter().filter(|&&i| chosen[i].is_some_and(|c| frames[i].best.contains(&c))).count();
    let close = |key: &str, want: f64| {
        let got = row[key].as_f64().unwrap_or(f64::NAN);
        assert!((got - want).abs() < 1e-9, "{key}: {got} vs {want}");
    };
    close("accuracy_all", right as f64 / 20.0);
    close("accuracy_matters", right_matter as f64 / matter.len() as f64);
    let answered: Vec<(usize, CandidateId)> =
        chosen.iter().enumerate().filter_map(|(i, c)| c.map(|c| (i, c))).collect();
    let mean_of = |pick: &dyn Fn(&SetFrame, CandidateId) -> f64| {
        answered.iter().map(|&(i, c)| pick(&frames[i], c)).sum::<f64>() / answered.len() as f64
    };
    close("mean_traversability", mean_of(&|f, c| f.candidate(c).unwrap().traversability));
    close("mean_frechet_m", mean_of(&|f, c| f.candidate(c).unwrap().frechet_m));
    close("heuristic_traversability", mean_of(&|f, _| f.candidate(CandidateId::new(0)).unwrap().traversability));
    assert_eq!(row["answered"], 17);
    assert_eq!(
        (row["out_of_format"].as_u64(), row["errors"].as_u64(), row["invalid_ids"].as_u64()),
        (Some(1), Some(1), Some(1))
    );
    assert_eq!(row["tokens_per_answer"], serde_json::json!([800.0, 12.0]));
    assert_eq!(row["answers_with_tokens"], 17);
    let latency = row["latency_ms"].as_array().unwrap();
    assert!(latency[2].as_f64().unwrap() >= 400.0, "the slow answer is the max: {latency:?}");
    assert!(out.path().join("wrong.png").exists());
    // A rerun asks only the three frames without a valid answer; they now get candidate 0.
    let o = vltgs(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(*requests.lock().unwrap(), 24);
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.path().join("report.json")).unwrap()).unwrap();
    assert_eq!(report["rows"][4]["answered"], 20);
}

#[test]
fn the_set_regenerates_and_matches_the_shipped_fixture() {
    let a = tempfile::tempdir().unwrap();
    let b = tempfile::tempdir().unwrap();
    for dir in [&a, &b] {
        let o = vltgs(&["make", "--small", "--out", dir.path().to_str().unwrap()]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let files = |d: &Path| {
        let mut v: Vec<PathBuf> =
            std::fs::read_dir(d.join("images")).unwrap().map(|e| e.unwrap().path()).collect::<Vec<_>>();
        v.push(d.join("frames.jsonl"));
        v.push(d.join("set.json"));
        v.sort();
        v
    };
    let (fa, fb) = (files(a.path()), files(b.path()));
    assert_eq!(fa.len(), 22);
    for (x, y) in fa.iter().zip(&fb) {
        assert_eq!(std::fs::read(x).unwrap(), std::fs::read(y).unwrap(), "{} differs between two runs", x.display());
    }
    // The shipped fixture is this set. The network computes in f32, and another CPU (other SIMD
    // widths in the matrix kernels) rounds it differently: a waypoint 10 m out moves by an f32
    // ulp or two (~1e-6 m; 1.3e-6 m in Fréchet measured between an Intel and an AMD host), so
    // distances compare to 1e-4 m. Traversability, the selector's best answers and the candidate
    // counts must match exactly.
    let (fresh, shipped) = (read_frames(a.path()), read_frames(&fixture_set()));
    assert_eq!(fresh.len(), shipped.len());
    for (x, y) in fresh.iter().zip(&shipped) {
        assert_eq!((&x.id, &x.best, x.matters, x.candidates.len()), (&y.id, &y.best, y.matters, y.candidates.len()));
        for (p, q) in x.candidates.iter().zip(&y.candidates) {
            assert!(
                (p.traversability - q.traversability).abs() < 1e-9 && (p.frechet_m - q.frechet_m).abs() < 1e-4,
                "{}",
                x.id
            );
        }
    }
}

#[test]
fn bad_inputs_are_named() {
    let o = vltgs(&["run", "--set", "/nonexistent/set"]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("/nonexistent/set/set.json"));
    let dir = tempfile::tempdir().unwrap();
    let o = vltgs(&["make", "--small", "--jpeg-quality", "0", "--out", dir.path().to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("JPEG quality"), "{}", String::from_utf8_lossy(&o.stderr));
}
