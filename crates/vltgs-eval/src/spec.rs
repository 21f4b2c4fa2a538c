//! What a benchmark run is made of: its methods (a generator and a selector under a row
//! name), its settings and what a figure needs. Apart from the harness (`bench`) so that the
//! summary reads these without depending on the harness that uses the summary.

use std::sync::Arc;

use vltgs_candidates::ClearanceConfig;
use vltgs_core::Path2;
use vltgs_sim::WorldConfig;

use crate::methods::{CandidateGenerator, CandidateSet, ConstantFan, CvaePooled, CvaeSingle, RandomStraight};
use crate::select::SelectorKind;
use crate::{ConvoiCells, EvalFrame, Protocol};

/// One method: a generator and a selector under a name.
#[derive(Clone)]
pub struct MethodSpec {
    /// The row name, naming its selector (`MTG (heuristic)`, `VL-TGS (oracle)`, ...).
    pub name: String,
    /// The candidate generator.
    pub generator: Arc<dyn CandidateGenerator>,
    /// The selector.
    pub selector: SelectorKind,
    /// Offer the selector only the candidates in the camera's view, as the live loop does
    /// ([`crate::offered`]); set for every generator whose Input has an image.
    pub in_view: bool,
}

impl std::fmt::Debug for MethodSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} ({} + {})", self.name, self.generator.name(), self.selector.as_str())
    }
}

impl MethodSpec {
    /// A method; candidates are offered in view when the generator's Input has an image.
    pub fn new(name: impl Into<String>, generator: impl CandidateGenerator + 'static, selector: SelectorKind) -> Self {
        let in_view = generator.input().contains('I');
        MethodSpec { name: name.into(), generator: Arc::new(generator), selector, in_view }
    }
}

/// A row's name: the method and who chose, `"VL-TGS (oracle)"`.
pub fn row_name(method: &str, selector_label: &str) -> String {
    format!("{method} ({selector_label})")
}

/// Table I's rows — `MTG (heuristic)` and PIVOT, CoNVOI, VL-TGS with `selector` — then the
/// generator ablation's rows with `selector` (the constant fan, and random lines when
/// `pivot_rounds` > 1, else the PIVOT row is them), then the selector ablation's VL-TGS rows
/// with each other selector (heuristic, oracle, and the VLM when `vlm_model` names one).
pub fn paper_methods(selector: SelectorKind, pivot_rounds: usize, vlm_model: Option<&str>) -> Vec<MethodSpec> {
    let s = selector.label(vlm_model);
    let mut m = vec![
        MethodSpec::new(row_name("MTG", "heuristic"), CvaeSingle, SelectorKind::Heuristic),
        MethodSpec::new(
            row_name("PIVOT", &s),
            RandomStraight { rounds: pivot_rounds.max(1), ..RandomStraight::default() },
            selector,
        ),
        MethodSpec::new(row_name("CoNVOI", &s), ConvoiCells::default(), selector),
        MethodSpec::new(row_name("VL-TGS", &s), CvaePooled::default(), selector),
        MethodSpec::new(row_name("constant fan", &s), ConstantFan::default(), selector),
    ];
    if pivot_rounds > 1 {
        m.push(MethodSpec::new(row_name("random lines", &s), RandomStraight::default(), selector));
    }
    let mut others = vec![SelectorKind::Heuristic, SelectorKind::Oracle];
    if vlm_model.is_some() {
        others.push(SelectorKind::Vlm);
    }
    for o in others.into_iter().filter(|&o| o != selector) {
        m.push(MethodSpec::new(row_name("VL-TGS", &o.label(vlm_model)), CvaePooled::default(), o));
    }
    m
}

/// What a figure needs of one frame.
#[derive(Debug, Clone)]
pub struct FigureData {
    /// The frame (scene 0, repetition 0, frame [`BenchConfig::figure_frame`]).
    pub frame: EvalFrame,
    /// Each method's chosen path, in method order (`None` when it failed).
    pub chosen: Vec<(String, Option<Path2>)>,
    /// The main VL-TGS row's candidates, those offered, and its choice (the paper's bottom
    /// row), when present.
    pub vltgs: Option<(CandidateSet, Vec<usize>, Option<usize>)>,
}

/// A benchmark run's settings.
#[derive(Debug, Clone)]
pub struct BenchConfig {
    /// Scenes, frames and repetitions.
    pub protocol: Protocol,
    /// The methods (e.g. [`paper_methods`]).
    pub methods: Vec<MethodSpec>,
    /// The selector of the main image rows (for the report's tables and comparisons).
    pub selector: SelectorKind,
    /// The VLM's model name, for row labels (`vlm: MODEL`).
    pub vlm_model: Option<String>,
    /// The frame of scene 0 drawn in each scenario's figure.
    pub figure_frame: usize,
    /// The simulator's settings.
    pub world: WorldConfig,
    /// The LiDAR clearance step run on every CVAE generation (`bench-nav --clearance`, the
    /// profile's `candidates.lidar_clearance`); `None` (the default of both) scores the
    /// network's paths as they come.
    pub clearance: Option<ClearanceConfig>,
    /// The walkable-ground model of the learned rows ([`SelectorKind::Learned`]); `None`: the
    /// weights shipped in `vltgs-walkable`, loaded when a row needs them.
    pub learned: Option<std::sync::Arc<vltgs_walkable::WalkableModel>>,
}
