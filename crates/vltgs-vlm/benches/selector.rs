//! Costs around the model call: reading answers, building requests (base64 of the image),
//! reading responses, and one loopback round trip through the HTTP transport.
//!
//! `cargo bench -p vltgs-vlm -- --warm-up-time 1 --measurement-time 2`, 2-core dev machine,
//! December 2026 (medians): parse_answer 0.53 µs (prompt form), 2.6 µs (300 B of prose and a
//! fence), 3.6 µs (5 kB thinking block); build_request with a 100 kB image 67–93 µs (base64);
//! parse_response 2.2 µs; a loopback round trip to httpmock 0.45 ms. All negligible next to
//! the 2–4 s the paper measured for GPT-4V.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use vltgs_vlm::provider::{build_request, parse_response};
use vltgs_vlm::{
    CandidateId, HttpOptions, HttpSelector, ImageData, OfferedCandidate, PAPER_PROMPT, ProviderConfig, ProviderKind,
    RetryPolicy, SelectionQuery, Selector, parse_answer,
};

const IDS: [CandidateId; 8] = [
    CandidateId::new(1),
    CandidateId::new(2),
    CandidateId::new(3),
    CandidateId::new(4),
    CandidateId::new(5),
    CandidateId::new(6),
    CandidateId::new(7),
    CandidateId::new(8),
];

fn query(image_bytes: usize) -> SelectionQuery {
    let mut bytes = vec![0u8; image_bytes];
    bytes[..3].copy_from_slice(&[0xFF, 0xD8, 0xFF]);
    let c = IDS.iter().map(|&id| OfferedCandidate { id, goal_distance_m: id.index() as f64 }).collect();
    SelectionQuery::new(ImageData::new(bytes, "image/jpeg").unwrap(), c, PAPER_PROMPT).unwrap()
}

fn answers(c: &mut Criterion) {
    let mut g = c.benchmark_group("parse_answer");
    g.bench_function("prompt_form", |b| b.iter(|| parse_answer(black_box("{'trajectory': [3]}"), &IDS)));
    let prose = "Looking at the image, trajectory 1 crosses the grass and trajectory 4 goes over the curb. \
                 Trajectory 3 stays on the pavement and follows the crosswalk, like a pedestrian would.\n\n\
                 ```json\n{\"trajectory\": [3]}\n```";
    g.bench_function("prose_and_fence_300B", |b| b.iter(|| parse_answer(black_box(prose), &IDS)));
    let long = format!("<think>{}</think>{{'trajectory': [2]}}", "path 1 or path 5 maybe. ".repeat(200));
    g.bench_function("thinking_5kB", |b| b.iter(|| parse_answer(black_box(&long), &IDS)));
    g.finish();
}

fn requests(c: &mut Criterion) {
    // A 960x600 JPEG of a street scene is ~100 kB.
    let q = query(100_000);
    let mut g = c.benchmark_group("build_request_100kB_image");
    for kind in ProviderKind::ALL {
        let config = ProviderConfig::new(kind, "m");
        g.bench_function(kind.as_str(), |b| b.iter(|| build_request(&config, black_box(&q)).unwrap()));
    }
    g.finish();
    let body = include_bytes!("../fixtures/openai_ok.json");
    c.bench_function("parse_response/openai_fixture", |b| {
        b.iter(|| parse_response(ProviderKind::OpenAi, black_box(body)).unwrap())
    });
}

fn loopback(c: &mut Criterion) {
    let server = httpmock::MockServer::start();
    server.mock(|when, then| {
        when.method(httpmock::Method::POST).path("/v1/chat/completions");
        then.status(200).body(include_str!("../fixtures/openai_ok.json"));
    });
    let config = ProviderConfig::new(ProviderKind::OpenAi, "m").with_base_url(server.url("/v1"));
    let options = HttpOptions {
        request_timeout: Duration::from_secs(5),
        retry: RetryPolicy::none(),
        use_system_proxy: false,
        ..HttpOptions::default()
    };
    let selector = HttpSelector::new(config, options).unwrap();
    let q = query(100_000);
    let mut g = c.benchmark_group("http_loopback");
    g.sample_size(30);
    g.bench_function("openai_100kB_image", |b| b.iter(|| selector.select_within(&q, Duration::from_secs(5)).unwrap()));
    g.finish();
}

criterion_group!(benches, answers, requests, loopback);
criterion_main!(benches);
