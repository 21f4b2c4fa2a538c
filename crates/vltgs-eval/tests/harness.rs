//! The harness end to end on a few frames (quick), and the oracle's ceiling property.

use std::collections::HashMap;

use vltgs_cvae::Generator;
use vltgs_eval::{
    BenchConfig, CandidateGenerator, ConstantFan, ConvoiCells, CvaeOutputs, CvaePooled, GroundTruth, MethodSpec,
    OdometryModel, Protocol, RandomStraight, SelectorKind, Selectors, choose, lidar_obstacles, markdown_table, offered,
    paper_methods, render_figure, run_benchmark, scene_frame,
};
use vltgs_sim::{ScenarioKind, WorldConfig};

fn config(protocol: Protocol, methods: Vec<MethodSpec>, selector: SelectorKind) -> BenchConfig {
    BenchConfig {
        protocol,
        methods,
        selector,
        vlm_model: None,
        figure_frame: 0,
        world: WorldConfig::default(),
        clearance: None,
        learned: None,
    }
}

#[test]
fn one_frame_per_scenario_gives_every_cell_a_table_and_figures() {
    let cvae = Generator::embedded().unwrap();
    let protocol = Protocol { frames: 1, scenes: 1, first_seed: 11, ..Protocol::default() };
    let cfg = config(protocol, paper_methods(SelectorKind::Heuristic, 3, None), SelectorKind::Heuristic);
    let calls = std::sync::atomic::AtomicUsize::new(0);
    let report = run_benchmark(&cfg, &cvae, None, &|done, total| {
        assert!(done <= total && total == 4);
        calls.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    })
    .unwrap();
    assert_eq!(calls.into_inner(), 4);
    let names: Vec<&str> = report.methods.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "MTG (heuristic)",
            "PIVOT (heuristic)",
            "CoNVOI (heuristic)",
            "VL-TGS (heuristic)",
            "constant fan (heuristic)",
            "random lines (heuristic)",
            "VL-TGS (oracle)"
        ]
    );
    // only the oracle row reads the ground truth, and it says so
    for m in &report.methods {
        assert_eq!(m.uses_ground_truth, m.name.contains("oracle"), "{m:?}");
    }
    assert_eq!(report.cells.len(), names.len() * 4);
    for c in &report.cells {
        assert_eq!((c.frames, c.answered + c.failures), (1, 1), "{c:?}");
        assert!((0.0..=100.0).contains(&c.traversability_pct.mean), "{c:?}");
        assert!(c.frechet_m.mean >= 0.0 && c.traversability_pct.std == 0.0);
        assert!(c.offered_mean <= c.candidates_mean, "{c:?}");
    }
    // the random generators always offer 10 lines, in view by construction; the fan 5
    for c in report.cells.iter().filter(|c| c.method.starts_with("PIVOT") || c.method.starts_with("random")) {
        assert_eq!((c.answered, c.candidates_mean), (1, 10.0));
    }
    for c in report.cells.iter().filter(|c| c.method.starts_with("constant fan")) {
        assert_eq!(c.candidates_mean, 5.0);
    }
    assert_eq!(report.main_rows, names[..4]);
    assert_eq!(
        report.generator_ablation,
        ["VL-TGS (heuristic)", "constant fan (heuristic)", "random lines (heuristic)"]
    );
    assert_eq!(report.selector_ablation, ["VL-TGS (heuristic)", "VL-TGS (oracle)"]);
    // improvements only between rows with the same selector
    assert!(report.improvement("VL-TGS (oracle)", "MTG (heuristic)").is_none());
    assert!(
        report.improvements.iter().all(|i| i.selector == SelectorKind::Heuristic && i.ours == "VL-TGS (heuristic)")
    );
    assert!(report.improvements.iter().any(|i| i.baseline == "constant fan (heuristic)"));
    let md = markdown_table(&report);
    for needle in [
        "| Traversability (%) ↑ | MTG (heuristic) | L |",
        "Flower bed",
        "Corner",
        "Frames answered",
        "answered frames only",
        "in the camera's view",
        "Ablation: generator",
        "Ablation: selector",
        "only over rows with the same selector: heuristic",
    ] {
        assert!(md.contains(needle), "{needle} missing from\n{md}");
    }
    let json = serde_json::to_value(&report).unwrap();
    assert_eq!(json["records"].as_array().unwrap().len(), names.len() * 4);
    assert_eq!(report.figures.len(), 4);
    for fig in &report.figures {
        assert_eq!(fig.chosen.len(), names.len());
        let img = render_figure(fig).unwrap();
        // top-down 30 m x 30 m at 2 px per 0.1 m cell, camera 640 px, VL-TGS overlay 640 px, 8 px gaps
        assert_eq!((img.width(), img.height()), (600 + 640 + 640 + 24, 600));
    }
}

#[test]
fn with_the_same_candidates_the_oracle_is_never_worse_than_the_heuristic() {
    let cvae = Generator::embedded().unwrap();
    let protocol = Protocol { frames: 3, scenes: 2, first_seed: 101, ..Protocol::default() };
    let mut methods = Vec::new();
    for s in [SelectorKind::Heuristic, SelectorKind::Oracle] {
        methods.push(MethodSpec::new(format!("pooled/{}", s.as_str()), CvaePooled::default(), s));
        methods.push(MethodSpec::new(format!("random/{}", s.as_str()), RandomStraight::default(), s));
        methods.push(MethodSpec::new(format!("cells/{}", s.as_str()), ConvoiCells::default(), s));
        methods.push(MethodSpec::new(format!("fan/{}", s.as_str()), ConstantFan::default(), s));
    }
    let report = run_benchmark(&config(protocol, methods, SelectorKind::Heuristic), &cvae, None, &|_, _| {}).unwrap();
    let by_key: HashMap<(String, &str, u64, usize), &vltgs_eval::FrameRecord> =
        report.records.iter().map(|r| ((r.method.clone(), r.scenario, r.seed, r.frame), r)).collect();
    let mut compared = 0;
    let mut strictly_better = 0;
    for r in report.records.iter().filter(|r| r.method.ends_with("/heuristic")) {
        let generator = r.method.split('/').next().unwrap();
        let o = by_key[&(format!("{generator}/oracle"), r.scenario, r.seed, r.frame)];
        assert_eq!((r.candidates, r.offered), (o.candidates, o.offered), "same candidates for {r:?} and {o:?}");
        // the generated set holds the offered one: its ceiling is never lower
        for x in [r, o] {
            if let Some(offered) = x.best_candidate_traversability {
                assert!(x.best_generated_traversability.unwrap() >= offered, "{x:?}");
            }
        }
        let (Some(h), Some(os)) = (r.score, o.score) else {
            assert_eq!(r.score.is_none(), o.score.is_none());
            continue;
        };
        assert!(os.traversability >= h.traversability, "oracle {os:?} worse than heuristic {h:?} on {r:?}");
        compared += 1;
        strictly_better += usize::from(os.traversability > h.traversability);
    }
    assert!(compared >= 80, "{compared}");
    // random straight lines cut across flower beds and roads: the ceiling must show somewhere
    assert!(strictly_better > 0);
}

#[test]
fn generators_propose_what_their_docs_say() {
    let world = vltgs_sim::generate(ScenarioKind::FlowerBed, 5, &WorldConfig::default()).unwrap();
    let path = vltgs_core::Path2::new(world.reference_path_world(&world.start_pose().translation()).unwrap()).unwrap();
    let frame = scene_frame(&world, &path, 0, 1.0, 0.8, &OdometryModel::default()).unwrap();
    let obs = frame.observation();
    let truth = GroundTruth { semantic_map: &frame.frame.semantic_map, reference_path: &frame.frame.reference_path };
    let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(1);
    let half = 0.5 * frame.frame.camera.model.intrinsics().hfov();

    let pivot = RandomStraight { rounds: 3, ..RandomStraight::default() };
    let set = pivot.propose(&obs, &CvaeOutputs::default(), &mut rng).unwrap();
    assert_eq!(set.len(), 10);
    let ends: Vec<f64> = set.paths.iter().map(|p| vltgs_eval::goal_distance(p, &frame.frame.goal)).collect();
    assert!(ends.windows(2).all(|w| w[0] <= w[1]), "numbered in goal order");
    for p in &set.paths {
        let end = p.last().unwrap();
        assert!((5.0 - 1e-9..=15.0 + 1e-9).contains(&end.coords.norm()));
        assert!(end.y.atan2(end.x).abs() <= half);
        assert_eq!(p.len(), 16);
    }
    // PIVOT's refit: new candidates around the chosen one, twice, then done
    let all: Vec<usize> = (0..set.len()).collect();
    assert_eq!(offered(&obs, &set, true).unwrap(), all, "every PIVOT line is in view");
    let chosen = choose(SelectorKind::Heuristic, &obs, &set, &all, &truth, Selectors::default()).unwrap();
    let spread = |s: &vltgs_eval::CandidateSet, c: &vltgs_core::Path2| {
        s.paths.iter().map(|p| (p.last().unwrap() - c.last().unwrap()).norm()).sum::<f64>() / s.len() as f64
    };
    let r1 = pivot.refine(&obs, &chosen.path, 0, &mut rng).unwrap().unwrap();
    assert!(spread(&r1, &chosen.path) < spread(&set, &chosen.path));
    assert!(pivot.refine(&obs, &chosen.path, 1, &mut rng).is_some());
    assert!(pivot.refine(&obs, &chosen.path, 2, &mut rng).is_none());

    let convoi = ConvoiCells::default();
    let set = convoi.propose(&obs, &CvaeOutputs::default(), &mut rng).unwrap();
    assert!(!set.marks.is_empty());
    assert_eq!(set.sequences.len(), set.len());
    // marks keep clear of what the LiDAR shows as obstacles
    let field = lidar_obstacles(&obs).unwrap();
    assert!(!field.points().is_empty(), "the flower bed scene has obstacles in range");
    for m in &set.marks {
        assert!(field.distance_at(m.x, m.y) > convoi.clearance_m);
    }
    for (s, p) in set.sequences.iter().zip(&set.paths) {
        assert!(s.len() <= 2 && p.len() == s.len());
        assert!(p.points().windows(2).all(|w| w[0].coords.norm() < w[1].coords.norm()));
        // the sequence names the marks the path passes
        assert!(s.iter().zip(p.points()).all(|(&m, q)| set.marks[m] == *q));
    }
    let goal = frame.frame.goal;
    let ends: Vec<f64> = set.paths.iter().map(|p| vltgs_eval::goal_distance(p, &goal)).collect();
    assert!(ends.windows(2).all(|w| w[0] <= w[1]), "numbered in goal order");
    let marks: Vec<f64> = set.marks.iter().map(|m| (m - goal).norm()).collect();
    assert!(marks.windows(2).all(|w| w[0] <= w[1]), "marks numbered in goal order");

    // pooling t = 2: the previous generation's paths are offered too (before dedup)
    let cvae = Generator::embedded().unwrap();
    let outputs = CvaeOutputs::of(&obs, &cvae, None).unwrap();
    let pooled = CvaePooled::default().propose(&obs, &outputs, &mut rng).unwrap();
    let alone = CvaePooled {
        buffer: vltgs_candidates::BufferConfig { generations: 1, ..Default::default() },
        ..Default::default()
    }
    .propose(&obs, &outputs, &mut rng)
    .unwrap();
    assert!(!pooled.is_empty() && pooled.len() >= alone.len() && pooled.len() <= 10);
    let goal = frame.frame.goal;
    let d: Vec<f64> = pooled.paths.iter().map(|p| vltgs_eval::goal_distance(p, &goal)).collect();
    assert!(d.windows(2).all(|w| w[0] <= w[1]), "numbered in goal order: {d:?}");
}

#[test]
fn the_vlm_selector_without_a_vlm_and_training_seeds_are_refused() {
    let cvae = Generator::random(vltgs_cvae::MtgConfig::tiny(), 0).unwrap();
    let p = Protocol { frames: 1, scenes: 1, ..Protocol::default() };
    let cfg =
        config(p.clone(), vec![MethodSpec::new("x", RandomStraight::default(), SelectorKind::Vlm)], SelectorKind::Vlm);
    assert!(matches!(run_benchmark(&cfg, &cvae, None, &|_, _| {}), Err(vltgs_eval::EvalError::NoVlm)));
    let p = Protocol { first_seed: 1_000_000, ..p };
    let cfg = config(
        p,
        vec![MethodSpec::new("x", RandomStraight::default(), SelectorKind::Heuristic)],
        SelectorKind::Heuristic,
    );
    assert!(matches!(run_benchmark(&cfg, &cvae, None, &|_, _| {}), Err(vltgs_eval::EvalError::TrainingSeed { .. })));
}

#[test]
fn learned_rows_read_the_image_and_pick_a_walkable_candidate() {
    // Table I with the walkable-ground model as the image rows' selector (the shipped weights)
    let cvae = Generator::embedded().unwrap();
    let protocol = Protocol {
        frames: 2,
        scenes: 1,
        first_seed: 11,
        scenarios: vec![ScenarioKind::Curb, ScenarioKind::FlowerBed],
        ..Protocol::default()
    };
    let cfg = config(protocol, paper_methods(SelectorKind::Learned, 1, None), SelectorKind::Learned);
    let report = run_benchmark(&cfg, &cvae, None, &|_, _| {}).unwrap();
    let names: Vec<&str> = report.methods.iter().map(|m| m.name.as_str()).collect();
    assert!(names.contains(&"VL-TGS (learned)") && names.contains(&"VL-TGS (heuristic)"), "{names:?}");
    let trav = |name: &str| {
        let cells: Vec<f64> =
            report.cells.iter().filter(|c| c.method == name).map(|c| c.traversability_pct.mean).collect();
        cells.iter().sum::<f64>() / cells.len() as f64
    };
    let (learned, heuristic) = (trav("VL-TGS (learned)"), trav("VL-TGS (heuristic)"));
    println!("traversability: learned {learned:.1} %, heuristic {heuristic:.1} %");
    // the learned rows read no ground truth
    assert!(report.methods.iter().filter(|m| m.name.contains("learned")).all(|m| !m.uses_ground_truth));
    assert!(learned >= heuristic + 15.0, "learned {learned:.1} % vs heuristic {heuristic:.1} %");
}
