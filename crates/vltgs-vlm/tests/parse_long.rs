//! The long property runs (`--ignored`; `.ci/run` runs them with a time cap): the answer parser
//! in both modes and every provider's response decoder under 200,000 cases per property.
//!
//! ```sh
//! cargo test -p vltgs-vlm --test parse_long -- --ignored
//! ```

use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};
use serde_json::{Value, json};
use vltgs_vlm::provider::parse_response;
use vltgs_vlm::{CandidateId, ParseMode, ProviderKind, VlmError, parse_answer_with};

const CASES: u32 = 200_000;

fn runner() -> TestRunner {
    // Failures persist nowhere: the seed is fixed so a run is reproducible, and shrinking reports
    // the smallest failing input.
    TestRunner::new_with_rng(
        Config { cases: CASES, failure_persistence: None, ..Config::default() },
        proptest::test_runner::TestRng::deterministic_rng(proptest::test_runner::RngAlgorithm::ChaCha),
    )
}

/// Text that looks like model answers: keys, quotes, brackets, numbers, negations, fences.
fn answer_like() -> impl Strategy<Value = String> {
    let piece = prop_oneof![
        Just("trajectory".to_owned()),
        Just("Trajectory".to_owned()),
        Just("path".to_owned()),
        Just("not ".to_owned()),
        Just("avoid ".to_owned()),
        Just("n't ".to_owned()),
        Just("no. ".to_owned()),
        Just("```json\n".to_owned()),
        Just("```".to_owned()),
        Just("<think>".to_owned()),
        Just("</think>".to_owned()),
        Just("{'trajectory': [".to_owned()),
        Just("]}".to_owned()),
        "[0-9]{1,3}",
        "-?[0-9]{1,25}(\\.[0-9]{1,3})?",
        "[\\[\\]{}'\"`:=#,.;!?*\\- \\n]",
        "[a-zA-Z ]{0,8}",
        "\\PC{0,4}",
    ];
    proptest::collection::vec(piece, 0..24).prop_map(|v| v.concat())
}

#[test]
#[ignore = "long: 200k cases per property"]
fn the_parser_never_panics_and_only_names_candidates() {
    let mut runner = runner();
    let strategy = (prop_oneof![answer_like(), "\\PC{0,200}"], proptest::collection::vec(0usize..12, 0..8));
    runner
        .run(&strategy, |(text, ids)| {
            let ids: Vec<CandidateId> = ids.into_iter().map(CandidateId::new).collect();
            let strict = parse_answer_with(&text, &ids, ParseMode::Strict);
            let lenient = parse_answer_with(&text, &ids, ParseMode::Lenient);
            for a in [&strict, &lenient].into_iter().flatten() {
                prop_assert!(ids.contains(&a.id), "{text:?} -> {} not in {ids:?}", a.id);
            }
            // Strict is a subset of lenient: whatever strict reads, lenient reads the same.
            if let Ok(a) = &strict {
                prop_assert_eq!(lenient.as_ref().map(|b| b.id).ok(), Some(a.id), "{:?}", text);
            }
            Ok(())
        })
        .unwrap();
}

/// JSON shaped like the four providers' responses, with holes and wrong types.
fn response_like() -> impl Strategy<Value = Value> {
    let leaf = prop_oneof![
        Just(Value::Null),
        any::<bool>().prop_map(Value::from),
        any::<i64>().prop_map(Value::from),
        answer_like().prop_map(Value::from),
        prop_oneof![
            Just("stop"),
            Just("length"),
            Just("max_tokens"),
            Just("MAX_TOKENS"),
            Just("refusal"),
            Just("SAFETY")
        ]
        .prop_map(Value::from),
    ];
    let value = leaf.prop_recursive(3, 24, 4, |inner| {
        prop_oneof![
            proptest::collection::vec(inner.clone(), 0..3).prop_map(Value::from),
            proptest::collection::btree_map(
                prop_oneof![
                    Just("text"),
                    Just("content"),
                    Just("type"),
                    Just("thought"),
                    Just("parts"),
                    Just("refusal"),
                    Just("reasoning_content")
                ]
                .prop_map(str::to_owned),
                inner,
                0..3
            )
            .prop_map(|m| Value::Object(m.into_iter().collect())),
        ]
    });
    (value.clone(), value.clone(), value, 0usize..4).prop_map(|(content, finish, extra, shape)| match shape {
        0 => json!({"choices": [{"message": {"role": "assistant", "content": content}, "finish_reason": finish}], "x": extra}),
        1 => json!({"message": {"role": "assistant", "content": content, "thinking": extra}, "done": true, "done_reason": finish}),
        2 => json!({"content": [{"type": "text", "text": content}, extra], "stop_reason": finish}),
        _ => json!({"candidates": [{"content": {"parts": [{"text": content}, extra]}, "finishReason": finish}]}),
    })
}

#[test]
#[ignore = "long: 200k cases per property"]
fn every_provider_decoder_never_panics() {
    let mut runner = runner();
    let strategy = prop_oneof![
        response_like().prop_map(|v| v.to_string().into_bytes()),
        proptest::collection::vec(any::<u8>(), 0..200),
    ];
    runner
        .run(&strategy, |body| {
            for kind in ProviderKind::ALL {
                match parse_response(kind, &body) {
                    Ok(reply) => prop_assert!(!reply.text.trim().is_empty(), "{kind}: an empty answer passed"),
                    Err(
                        VlmError::MalformedResponse { .. } | VlmError::NoAnswer { .. } | VlmError::Truncated { .. },
                    ) => {}
                    Err(other) => prop_assert!(false, "{kind}: unexpected error kind {other:?}"),
                }
            }
            Ok(())
        })
        .unwrap();
}
