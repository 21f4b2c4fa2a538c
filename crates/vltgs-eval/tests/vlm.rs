//! The VLM selector end to end against a mock OpenAI-compatible server on 127.0.0.1: the
//! numbered overlay (JPEG) and the right prompt go out, the answer picks the path.

use std::sync::Arc;
use std::time::Duration;

use httpmock::prelude::*;
use serde_json::{Value, json};
use vltgs_cvae::Generator;
use vltgs_eval::{
    BenchConfig, CONVOI_PROMPT, ConvoiCells, CvaePooled, MethodSpec, Protocol, RandomStraight, SelectorKind, VlmSetup,
    run_benchmark,
};
use vltgs_sim::{ScenarioKind, WorldConfig};
use vltgs_vlm::{HttpOptions, HttpSelector, PAPER_PROMPT, PromptTemplate, ProviderConfig, ProviderKind, RetryPolicy};

fn setup(server: &MockServer) -> VlmSetup {
    let config =
        ProviderConfig::new(ProviderKind::OpenAi, "test-model").with_base_url(format!("{}/v1", server.base_url()));
    let options = HttpOptions {
        request_timeout: Duration::from_secs(5),
        retry: RetryPolicy { max_attempts: 1, ..RetryPolicy::default() },
        use_system_proxy: false,
        ..HttpOptions::default()
    };
    VlmSetup {
        selector: Arc::new(HttpSelector::new(config, options).unwrap()),
        prompt: PromptTemplate::default(),
        deadline: Duration::from_secs(10),
    }
}

fn text_and_image(body: &Value) -> Option<(String, String)> {
    let parts = body["messages"].as_array()?.last()?["content"].as_array()?.clone();
    let text = parts.iter().find(|p| p["type"] == "text")?["text"].as_str()?.to_owned();
    let url = parts.iter().find(|p| p["type"] == "image_url")?["image_url"]["url"].as_str()?.to_owned();
    Some((text, url))
}

#[test]
fn a_vlm_sees_the_annotated_image_and_its_answer_is_the_choice() {
    let server = MockServer::start();
    let vlm = setup(&server);
    let asks = |needle: &'static str| {
        move |req: &HttpMockRequest| {
            serde_json::from_slice::<Value>(req.body_ref())
                .ok()
                .and_then(|b| text_and_image(&b))
                .is_some_and(|(text, url)| text.contains(needle) && url.starts_with("data:image/jpeg;base64,"))
        }
    };
    assert!(PAPER_PROMPT.contains("The lowest number indicates the shortest path"));
    assert!(CONVOI_PROMPT.contains("The numbered points mark") && !PAPER_PROMPT.contains("numbered points"));
    let reply = |text: &str| json!({"choices": [{"index": 0, "message": {"role": "assistant", "content": text}}]});
    let lines = server.mock(|when, then| {
        when.method(POST).path("/v1/chat/completions").is_true(asks("The lowest number indicates the shortest path"));
        then.status(200).json_body(reply("{'trajectory': [0]}"));
    });
    let marks = server.mock(|when, then| {
        when.method(POST).path("/v1/chat/completions").is_true(asks("The numbered points mark"));
        then.status(200).json_body(reply("{'trajectory': [0, 1]}"));
    });
    let protocol = Protocol { scenarios: vec![ScenarioKind::Crosswalk], frames: 1, scenes: 1, ..Protocol::default() };
    let methods = vec![
        MethodSpec::new("random / vlm", RandomStraight::default(), SelectorKind::Vlm),
        MethodSpec::new("random / heuristic", RandomStraight::default(), SelectorKind::Heuristic),
        MethodSpec::new("cells / vlm", ConvoiCells::default(), SelectorKind::Vlm),
        MethodSpec::new("VL-TGS / vlm", CvaePooled::default(), SelectorKind::Vlm),
    ];
    let cfg = BenchConfig {
        protocol,
        methods,
        selector: SelectorKind::Vlm,
        vlm_model: Some("test-model".into()),
        figure_frame: 0,
        world: WorldConfig::default(),
        clearance: None,
        learned: None,
    };
    let cvae = Generator::embedded().unwrap();
    let report = run_benchmark(&cfg, &cvae, Some(&vlm), &|_, _| {}).unwrap();
    lines.assert_calls(2); // the random lines and VL-TGS
    marks.assert_calls(1);
    let record = |m: &str| report.records.iter().find(|r| r.method == m).unwrap().clone();
    // "[0]" names line candidate 0, which is also the heuristic's (goal order) choice
    assert_eq!(record("random / vlm").score, record("random / heuristic").score, "{:?}", record("random / vlm"));
    assert!(record("VL-TGS / vlm").score.is_some());
    // for marks, both named marks are driven through: a two-segment path
    let cells = record("cells / vlm");
    assert!(cells.score.is_some(), "{cells:?}");
    let fig = &report.figures[0];
    let (_, path) = fig.chosen.iter().find(|(n, _)| n == "cells / vlm").unwrap();
    assert_eq!(path.as_ref().unwrap().len(), 2);
}

#[test]
fn a_vlm_that_does_not_answer_counts_as_a_stop_and_a_fallback() {
    let server = MockServer::start();
    let vlm = setup(&server);
    let reply = json!({"choices": [{"index": 0, "message": {"role": "assistant", "content": "I cannot tell."}}]});
    let mock = server.mock(|when, then| {
        when.method(POST).path("/v1/chat/completions");
        then.status(200).json_body(reply);
    });
    let protocol = Protocol { scenarios: vec![ScenarioKind::Curb], frames: 1, scenes: 1, ..Protocol::default() };
    let name = vltgs_eval::row_name("VL-TGS", &SelectorKind::Vlm.label(Some("test-model")));
    assert_eq!(name, "VL-TGS (vlm: test-model)");
    let methods = vec![
        MethodSpec::new(name.clone(), CvaePooled::default(), SelectorKind::Vlm),
        MethodSpec::new("VL-TGS (heuristic)", CvaePooled::default(), SelectorKind::Heuristic),
    ];
    let cfg = BenchConfig {
        protocol: Protocol { reps: 2, ..protocol },
        methods,
        selector: SelectorKind::Vlm,
        vlm_model: Some("test-model".into()),
        figure_frame: 0,
        world: WorldConfig::default(),
        clearance: None,
        learned: None,
    };
    let cvae = Generator::embedded().unwrap();
    let report = run_benchmark(&cfg, &cvae, Some(&vlm), &|_, _| {}).unwrap();
    mock.assert_calls(2); // asked once per repetition
    let c = report.cell(&name, "curb").unwrap();
    assert_eq!((c.frames, c.answered, c.failures, c.fallbacks), (2, 0, 2, 2), "{c:?}");
    assert_eq!(c.failures_by_cause.get("unparseable"), Some(&2));
    // counted as stopping: nothing traversable, Fréchet distance of the reference's first 10 m
    assert_eq!((c.traversability_pct.mean, c.traversability_pct.n), (0.0, 2));
    assert!(c.frechet_m.mean > 5.0 && c.frechet_m.mean <= vltgs_eval::STOP_HORIZON_M + 1e-9, "{c:?}");
    assert_eq!(c.answered_traversability_pct.n, 0);
    let h = report.cell("VL-TGS (heuristic)", "curb").unwrap();
    assert_eq!((h.frames, h.answered), (2, 2));
    let md = vltgs_eval::markdown_table(&report);
    assert!(md.contains("0/2 (unparseable 2; 2 fallbacks)"), "{md}");
}
