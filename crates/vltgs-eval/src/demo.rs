//! `vltgs demo`: the whole pipeline on the four scenario scenes, with pictures and a score table.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Duration;

use vltgs_core::{CandidateId, Path2, Point2};
use vltgs_metrics::{PathScore, oracle_pick, score_path};
use vltgs_sim::{MapLayer, render_map_layers};
use vltgs_vlm::{Selection, Selector};

use vltgs_husky::{Goal, GoalResolver, Outcome, Perception, Prepared, ReplayRobot, Robot, resolve};
use vltgs_io::sim::scene::SceneTruth;
use vltgs_io::{Recording, TopicMap};

use crate::EvalError;

/// A scenario scene of `fixtures/scenes/` read back ([`vltgs_io::sim::scene`]): its frames as
/// a replay, and its ground truth (for the demo's scoring only; the selector never sees it).
#[derive(Debug)]
pub struct Scene {
    /// `"<scenario> seed <n>"`, or the file name when the topic is missing.
    pub name: String,
    /// The frames.
    pub replay: ReplayRobot,
    /// The goal's fix.
    pub goal_fix: vltgs_core::GeoFix,
    /// Semantic ground truth in the first frame's robot frame.
    pub semantic_map: vltgs_core::GridMap,
    /// The human-like reference path in the first frame's robot frame.
    pub reference_path: Path2,
}

impl Scene {
    /// Reads a scene file.
    pub fn open(path: impl AsRef<Path>) -> Result<Self, EvalError> {
        let path = path.as_ref();
        let source = path.display().to_string();
        let rec = Recording::open(path)?;
        let replay = ReplayRobot::from_recording(&rec, &TopicMap::husky(), &source)?;
        let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or(source);
        let truth = SceneTruth::read(&rec, &stem)?;
        Ok(Scene {
            name: truth.name,
            replay,
            goal_fix: truth.goal_fix,
            semantic_map: truth.semantic_map,
            reference_path: truth.reference_path,
        })
    }
}

/// One scenario of the demo.
#[derive(Debug, Clone)]
pub struct DemoScenario {
    /// The scene's name (`"curb seed 0"`).
    pub name: String,
    /// What the selector saw.
    pub prepared: Prepared,
    /// The selector's name.
    pub selector: String,
    /// Its answer, or why there was none.
    pub answer: Result<Selection, String>,
    /// The number (as drawn and offered) the demo tracks: the answer, or the heuristic's when
    /// the answer failed.
    pub chosen: Option<CandidateId>,
    /// Whether `chosen` is a fallback.
    pub fallback: bool,
    /// The ground-truth oracle's pick among the numbers drawn (never shown to the selector).
    pub oracle: Option<CandidateId>,
    /// Every pooled candidate's score ([`vltgs_metrics::score_path`], the benchmark's), in
    /// pool order (drawn or not).
    pub scores: Vec<PathScore>,
    /// The reference path's own traversability (1 unless the map and path disagree).
    pub reference_traversability: f64,
    /// Files written.
    pub files: Vec<PathBuf>,
}

impl DemoScenario {
    /// The score of the candidate drawn as number `number`.
    pub fn score(&self, number: Option<CandidateId>) -> Option<&PathScore> {
        self.scores.get(self.prepared.candidate(number?)?.id.index())
    }
}

/// Colours of the top-down picture.
const CANDIDATE: [u8; 3] = [120, 150, 230];
const CHOSEN: [u8; 3] = [20, 60, 255];
const ORACLE: [u8; 3] = [20, 200, 60];
const REFERENCE: [u8; 3] = [230, 30, 30];

fn with_origin(path: &Path2) -> Vec<Point2> {
    let mut pts = vec![Point2::origin()];
    pts.extend_from_slice(path.points());
    pts
}

fn save_png(img: &image::RgbImage, path: &Path) -> Result<(), EvalError> {
    img.save(path).map_err(|e| EvalError::Output { path: path.to_path_buf(), reason: e.to_string() })
}

/// Runs one scene: the first frame through generator, pool, overlay and `selector`; scores every
/// candidate; writes `camera.png` (the selection highlighted), `sent.jpg` (exactly what the
/// selector saw) and `topdown.png` into `out` (created).
pub fn run_scene(
    scene: &mut Scene,
    perception: &mut Perception,
    selector: &dyn Selector,
    budget: Duration,
    out: &Path,
) -> Result<DemoScenario, EvalError> {
    std::fs::create_dir_all(out).map_err(|e| EvalError::Output { path: out.to_path_buf(), reason: e.to_string() })?;
    perception.reset();
    let frame = scene
        .replay
        .sense(f64::INFINITY)?
        .frame
        .ok_or_else(|| vltgs_husky::HuskyError::Recording { what: scene.name.clone(), reason: "no frame".into() })?;
    let goal = GoalResolver::new(Goal::Gps(scene.goal_fix)).in_robot_frame(&frame)?;
    perception.push(&frame)?;
    let prepared = perception.prepare(&frame, goal)?;
    let result = match prepared.unaskable() {
        Some(why) => Err(why),
        None => selector.select_within(&prepared.query, budget),
    };
    let outcome = resolve(&prepared, &result, Duration::ZERO, Duration::MAX, false);
    let (chosen, fallback) = match &outcome {
        Outcome::Applied(c) => (Some(c.id), false),
        Outcome::Fallback { choice, .. } => (Some(choice.id), true),
        Outcome::Kept { .. } => (None, false),
    };
    let scores = prepared
        .candidates
        .iter()
        .map(|c| score_path(&c.path, &scene.reference_path, &scene.semantic_map))
        .collect::<Result<Vec<_>, _>>()?;
    // The benchmark's oracle, over what the selector was offered, under the numbers it was
    // offered as.
    let offered: Vec<Path2> = prepared.shown.iter().map(|&k| prepared.candidates[k].path.clone()).collect();
    let oracle_id = oracle_pick(&offered, &scene.reference_path, &scene.semantic_map)?.map(CandidateId::new);
    let reference_traversability = vltgs_metrics::traversability(&scene.reference_path, &scene.semantic_map)?;

    let mut files = Vec::new();
    let paths: Vec<Path2> = prepared.candidates.iter().map(|c| c.path.clone()).collect();
    let selected_index = chosen.and_then(|id| prepared.shown.get(id.index()).copied());
    // Numbered as in sent.jpg, the selection highlighted.
    let camera = perception.draw_in_view(frame.image.as_deref(), &paths, selected_index)?;
    let p = out.join("camera.png");
    save_png(&camera.overlay.image, &p)?;
    files.push(p);
    let p = out.join("sent.jpg");
    std::fs::write(&p, &prepared.jpeg.bytes)
        .map_err(|e| EvalError::Output { path: p.clone(), reason: e.to_string() })?;
    files.push(p);

    let mut layers: Vec<MapLayer> = Vec::new();
    for (i, c) in prepared.candidates.iter().enumerate() {
        let label = (i == 0).then(|| "candidates".to_string());
        layers.push(MapLayer { points: with_origin(&c.path), colour: CANDIDATE, width_px: 2.0, label });
    }
    layers.push(MapLayer::new(with_origin(&scene.reference_path), REFERENCE, 3.0, "reference"));
    if let Some((id, c)) = oracle_id.and_then(|id| prepared.candidate(id).map(|c| (id, c))) {
        layers.push(MapLayer::new(with_origin(&c.path), ORACLE, 4.0, format!("oracle #{id}")));
    }
    if let Some((id, c)) = chosen.and_then(|id| prepared.candidate(id).map(|c| (id, c))) {
        let who = if fallback { "fallback" } else { "selected" };
        layers.push(MapLayer::new(with_origin(&c.path), CHOSEN, 4.0, format!("{who} #{id}")));
    }
    let top = render_map_layers(&scene.semantic_map, &layers, Some(goal), 2);
    let p = out.join("topdown.png");
    save_png(&top, &p)?;
    files.push(p);

    Ok(DemoScenario {
        name: scene.name.clone(),
        prepared,
        selector: selector.name(),
        answer: result.map_err(|e| e.to_string()),
        chosen,
        fallback,
        oracle: oracle_id,
        scores,
        reference_traversability,
        files,
    })
}

/// `#number traversability Fréchet` of the candidate drawn as `number`.
fn cell(r: &DemoScenario, number: Option<CandidateId>) -> String {
    match (number, r.score(number)) {
        (Some(n), Some(s)) => format!("#{n:<2} {:>5.0} % {:>6.2} m", 100.0 * s.traversability, s.frechet_m),
        _ => format!("{:<20}", "-"),
    }
}

/// The summary table (Markdown) of a demo run.
pub fn summary_table(results: &[DemoScenario]) -> String {
    let mut t = String::new();
    let selector = results.first().map_or("-", |r| r.selector.as_str());
    let _ = writeln!(
        t,
        "Selector: {selector}. Oracle: ground truth (traversability, then Fréchet; vltgs_metrics::oracle_pick, as in bench-nav), never shown to the selector."
    );
    let _ = writeln!(
        t,
        "Each cell: candidate, traversability on the semantic map, Fréchet to the reference over the same arc length.\n"
    );
    let _ =
        writeln!(t, "| scenario | candidates (in view) | selector's pick | oracle's pick | best Fréchet | generator |");
    let _ = writeln!(t, "|---|---|---|---|---|---|");
    for r in results {
        let best = r.scores.iter().map(|s| s.frechet_m).fold(f64::INFINITY, f64::min);
        let pick = if r.fallback { format!("{} (fallback)", cell(r, r.chosen)) } else { cell(r, r.chosen) };
        let _ = writeln!(
            t,
            "| {} | {} ({}) | {} | {} | {:.2} m | {:.0} ms |",
            r.name,
            r.prepared.candidates.len(),
            r.prepared.overlay.visible_numbers().len(),
            pick,
            cell(r, r.oracle),
            best,
            r.prepared.generate_time.as_secs_f64() * 1e3
        );
    }
    t
}
