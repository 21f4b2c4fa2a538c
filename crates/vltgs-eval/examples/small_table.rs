//! A small Table I on a built-in case: two frames of one flower-bed and one curb scene, the
//! shipped MTG network pooled as VL-TGS (Algorithm 1) against the generator ablation's constant
//! fan, each with the shortest-to-goal heuristic and with the ground-truth oracle (the ceiling
//! of selection, named as such). Prints the table and says whether VL-TGS beat the constant
//! answer, the trivial baseline every learned output must beat.
//!
//! Run: `cargo run --release -p vltgs-eval --example small_table` (a debug build takes about a
//! minute for the network's forward passes).

use vltgs_eval::{BenchConfig, ConstantFan, CvaePooled, MethodSpec, Protocol, SelectorKind, run_benchmark};
use vltgs_sim::{ScenarioKind, WorldConfig};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let scenarios = vec![ScenarioKind::FlowerBed, ScenarioKind::Curb];
    let config = BenchConfig {
        protocol: Protocol { scenarios: scenarios.clone(), frames: 2, scenes: 1, ..Protocol::default() },
        methods: vec![
            MethodSpec::new("VL-TGS (heuristic)", CvaePooled::default(), SelectorKind::Heuristic),
            MethodSpec::new("constant fan (heuristic)", ConstantFan::default(), SelectorKind::Heuristic),
            MethodSpec::new("VL-TGS (oracle: ground truth)", CvaePooled::default(), SelectorKind::Oracle),
            MethodSpec::new("constant fan (oracle: ground truth)", ConstantFan::default(), SelectorKind::Oracle),
        ],
        selector: SelectorKind::Heuristic,
        vlm_model: None,
        figure_frame: 0,
        world: WorldConfig::default(),
        clearance: None,
        learned: None,
    };
    // The weights ship inside vltgs-cvae: nothing is read from disk or the network.
    let cvae = vltgs_cvae::Generator::embedded()?;
    let report = run_benchmark(&config, &cvae, None, &|done, total| eprintln!("frame {done}/{total}"))?;
    println!("{}", vltgs_eval::markdown_table(&report));
    for kind in &scenarios {
        let scenario = kind.name();
        for selector in ["heuristic", "oracle: ground truth"] {
            let cell = |method: &str| report.cell(&format!("{method} ({selector})"), scenario);
            if let (Some(v), Some(fan)) = (cell("VL-TGS"), cell("constant fan")) {
                println!(
                    "{scenario}, {selector}: VL-TGS {:.0} % traversable against the constant fan's {:.0} %",
                    v.traversability_pct.mean, fan.traversability_pct.mean
                );
            }
        }
    }
    Ok(())
}
