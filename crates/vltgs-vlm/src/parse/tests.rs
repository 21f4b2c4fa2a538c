//! The parser's rules, one test per rule, and property tests.
use super::*;

const IDS: [CandidateId; 6] = [
    CandidateId::new(0),
    CandidateId::new(1),
    CandidateId::new(2),
    CandidateId::new(3),
    CandidateId::new(4),
    CandidateId::new(5),
];

/// The lenient rules (a superset of the strict ones).
fn id(text: &str) -> Result<usize, VlmError> {
    parse_answer_with(text, &IDS, ParseMode::Lenient).map(|a| a.id.index())
}

fn strict(text: &str) -> Result<usize, VlmError> {
    parse_answer(text, &IDS).map(|a| a.id.index())
}

fn rule(text: &str) -> ParseRule {
    parse_answer_with(text, &IDS, ParseMode::Lenient).unwrap().rule
}

#[test]
fn the_prompt_form_with_either_quote() {
    assert_eq!(id("{'trajectory': [3]}"), Ok(3));
    assert_eq!(id("{\"trajectory\": [3]}"), Ok(3));
    assert_eq!(id("{`trajectory`: [3]}"), Ok(3));
    assert_eq!(id("{‘trajectory’: [3]}"), Ok(3));
    assert_eq!(id("{trajectory: [ 3 ]}"), Ok(3));
    assert_eq!(rule("{'trajectory': [3]}"), ParseRule::Keyed);
}

#[test]
fn scalar_and_quoted_values() {
    assert_eq!(id("{\"trajectory\": 3}"), Ok(3));
    assert_eq!(id("{\"trajectory\": \"4\"}"), Ok(4));
    assert_eq!(id("{'trajectory': ['2']}"), Ok(2));
    assert_eq!(id("{\"trajectory\": [3.0]}"), Ok(3));
    assert_eq!(id("trajectory = 5"), Ok(5));
    assert_eq!(id("{'trajectory': [#2]}"), Ok(2));
}

#[test]
fn fenced_code_and_prose_around_json() {
    let fenced = "```json\n{\n  \"trajectory\": [2]\n}\n```";
    assert_eq!(id(fenced), Ok(2));
    let prose = "Looking at the image, path 1 crosses the grass and 3 hits the curb. \
                 The safest is the second one.\n\n{'trajectory': [2]}\n\nHope this helps!";
    assert_eq!(id(prose), Ok(2), "the keyed answer wins over numbers in prose");
}

#[test]
fn the_same_answer_repeated_is_one_answer() {
    assert_eq!(id("{'trajectory': [3, 3]}"), Ok(3));
    assert_eq!(id("{'trajectory': [3]} ... so: {'trajectory': [3]}"), Ok(3));
}

#[test]
fn named_trajectory_phrases() {
    assert_eq!(id("Trajectory 3"), Ok(3));
    assert_eq!(id("I would pick trajectory #4, it stays on the pavement."), Ok(4));
    assert_eq!(id("Path no. 2 is best"), Ok(2));
    assert_eq!(id("Option 1."), Ok(1));
    assert_eq!(id("trajectory number 5"), Ok(5));
    assert_eq!(rule("Trajectory 3"), ParseRule::Named);
    // One number named, others in prose: the named one counts.
    assert_eq!(id("Trajectory 3, about 12 m long"), Ok(3));
}

#[test]
fn a_lone_number() {
    assert_eq!(id("3"), Ok(3));
    assert_eq!(id("  [5]\n"), Ok(5));
    assert_eq!(id("**2**"), Ok(2));
    assert_eq!(id("The best one is 4."), Ok(4));
    assert_eq!(id("As GPT4 I choose 2"), Ok(2), "digits inside a word do not count");
    assert_eq!(rule("3"), ParseRule::Bare);
    assert_eq!(rule("The best one is 4."), ParseRule::LoneNumber);
}

#[test]
fn several_numbers_are_ambiguous() {
    for text in [
        "{'trajectory': [1, 3]}",
        "{'trajectory': [1]} or maybe {'trajectory': [2]}",
        "Trajectory 1 hits the curb, so trajectory 2",
        "Trajectory 1 or 2",
        "trajectories 2, 3 and 4",
        "path #1 / #3",
        "1 or 2",
        "Either 2 or 3 would work.",
    ] {
        match id(text) {
            Err(VlmError::Unparseable { reason, .. }) => {
                assert!(reason.contains("ambiguous"), "{text}: {reason}")
            }
            other => panic!("{text}: expected ambiguous, got {other:?}"),
        }
    }
}

#[test]
fn out_of_range_and_non_integer_ids() {
    assert_eq!(id("{'trajectory': [7]}"), Err(VlmError::InvalidId { id: 7, valid: IDS.to_vec() }));
    assert_eq!(strict("{'trajectory': [7]}"), Err(VlmError::InvalidId { id: 7, valid: IDS.to_vec() }));
    assert_eq!(id("{'trajectory': [0]}"), Ok(0));
    assert!(matches!(id("{'trajectory': [6]}"), Err(VlmError::InvalidId { id: 6, .. })));
    assert!(matches!(id("trajectory: -1"), Err(VlmError::InvalidId { id: -1, .. })));
    assert!(matches!(id("{'trajectory': [2.5]}"), Err(VlmError::Unparseable { .. })));
    assert!(matches!(id("{'trajectory': [99999999999999999999999]}"), Err(VlmError::Unparseable { .. })));
    assert!(matches!(id("trajectory 4294967297"), Err(VlmError::InvalidId { .. })));
}

#[test]
fn empty_and_garbage_answers() {
    for text in [
        "{'trajectory': []}",
        "{'trajectory': [ ]}",
        "{'trajectory': [left]}",
        "{'trajectory': [3",
        "",
        "I cannot help with that.",
        "```json\n{}\n```",
    ] {
        assert!(matches!(id(text), Err(VlmError::Unparseable { .. })), "{text:?} -> {:?}", id(text));
    }
}

#[test]
fn strict_mode_takes_the_keyed_form_in_real_spellings() {
    for (text, want) in [
        ("{'trajectory': [3]}", 3),
        ("{\"trajectory\": [3]}", 3),
        ("```json\n{\"trajectory\": [0]}\n```", 0),
        ("```\n{'trajectory': [2]}\n```", 2),
        ("{'trajectory': 4}", 4),
        ("{\"trajectory\": \"1\"}", 1),
        ("Based on the image, trajectory 1 crosses the grass.\n{'trajectory': [2]}", 2),
        ("3", 3),
        ("[3]", 3),
        (" **[3]** ", 3),
        ("`2`.", 2),
        ("```\n[5]\n```", 5),
    ] {
        assert_eq!(strict(text), Ok(want), "{text:?}");
    }
    assert_eq!(parse_answer("[3]", &IDS).unwrap().rule, ParseRule::Bare);
}

#[test]
fn strict_mode_refuses_prose() {
    for text in ["Trajectory 3", "I would pick path #2.", "The best one is 4.", "3 or 4", "[3, 4]", ""] {
        assert!(matches!(strict(text), Err(VlmError::Unparseable { .. })), "{text:?} -> {:?}", strict(text));
    }
}

#[test]
fn negation_never_yields_an_id() {
    for text in [
        "Avoid trajectory 2",
        "Do not take trajectory 3",
        "I wouldn't choose 4",
        "Never option 1",
        "all 3 paths hit the curb",
        "Everything except path 2 crosses the grass",
        "Not {'trajectory': [3]}",
        "I would avoid the grass; none of them, not even 2",
        "The paths are 2 m apart",
        "It is 40 % grass",
    ] {
        assert!(id(text).is_err(), "{text:?} -> {:?}", id(text));
    }
    assert!(strict("Do not pick {'trajectory': [3]}").is_err());
}

#[test]
fn a_negated_mention_beside_a_positive_one() {
    assert_eq!(id("Avoid trajectory 2; take trajectory 3"), Ok(3));
    assert_eq!(id("Don't take trajectory 1, take trajectory 4"), Ok(4));
    assert_eq!(id("Not trajectory 1 but trajectory 3"), Ok(3));
    assert_eq!(id("Trajectory 2, not 3"), Ok(2));
    assert_eq!(id("Path no. 2 stays on the pavement"), Ok(2), "the no. of a numbering is no negation");
    assert_eq!(strict("Trajectory 1 does not stay on the pavement.\n{'trajectory': [2]}"), Ok(2));
}

#[test]
fn a_key_without_a_number_is_not_an_answer() {
    assert_eq!(id("Trajectory: the left one. Answer: 2"), Ok(2));
}

#[test]
fn thinking_blocks_are_set_aside() {
    let text = "<think>Trajectory 1 hits the curb; trajectory 5 is long.</think>\n{'trajectory': [2]}";
    let a = parse_answer(text, &IDS).unwrap();
    assert_eq!(a.id, CandidateId::new(2), "strict mode reads past the thinking too");
    assert_eq!(a.thinking.as_deref(), Some("Trajectory 1 hits the curb; trajectory 5 is long."));
    // Ran out of tokens while thinking: nothing visible.
    assert!(parse_answer_with("<THINK>maybe trajectory 3", &IDS, ParseMode::Lenient).is_err());
}

#[test]
fn the_error_carries_the_answer_truncated() {
    let long = "x".repeat(1000);
    match id(&long) {
        Err(VlmError::Unparseable { answer, .. }) => assert!(answer.chars().count() <= 201),
        other => panic!("{other:?}"),
    }
}

mod prop {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn never_panics_and_only_returns_valid_ids(text in "\\PC*", ids in proptest::collection::vec(0usize..20, 0..6)) {
            let ids: Vec<CandidateId> = ids.into_iter().map(CandidateId::new).collect();
            for mode in [ParseMode::Strict, ParseMode::Lenient] {
                if let Ok(a) = parse_answer_with(&text, &ids, mode) {
                    prop_assert!(ids.contains(&a.id));
                }
            }
        }

        #[test]
        fn never_panics_on_answer_like_text(text in "[\\[\\]{}'\"`:=#,.\\- 0-9a-zT<>/]{0,40}|(trajectory|path|<think>|</think>|[0-9]|\\[|\\]|'|:| )*") {
            let _ = parse_answer(&text, &IDS);
            let _ = parse_answer_with(&text, &IDS, ParseMode::Lenient);
        }

        #[test]
        fn the_prompt_form_survives_digit_free_prose(
            before in "[a-zA-Z ,!\\n]{0,60}", after in "[a-zA-Z ,!\\n]{0,60}", pick in 0usize..=5,
        ) {
            // Unless the prose right before it negates it.
            let text = format!("{before}\n{{'trajectory': [{pick}]}}{after}");
            prop_assert_eq!(strict(&text), Ok(pick));
            prop_assert_eq!(id(&text), Ok(pick));
        }
    }
}
