//! Algorithm 1 up to the selector: generator → candidate pool → dedup/order/number → overlay →
//! selection query. Synchronous and deterministic; the runners decide on which thread it runs.

use std::sync::Arc;
use std::time::{Duration, Instant};

use image::RgbImage;
use vltgs_candidates::{CandidateBuffer, ClearanceConfig, ShortlistConfig, keep_clear};
use vltgs_core::{CandidateId, GeoFix, LocalTangentPlane, Path2, Point2, PointCloud, Pose2, Twist2};
use vltgs_cvae::Generator;
use vltgs_dwa::{Footprint, LidarFilter, ObstacleField, ObstacleMemory};
use vltgs_overlay::{CameraModel, InViewOverlay, InsetStyle, Overlay, OverlayRenderer, encode_jpeg};
use vltgs_vlm::{ImageData, PromptTemplate, SelectionQuery};
use vltgs_walkable::LearnedSelector;

use crate::{HuskyError, Profile};

mod prepared;
mod walkable;

pub use prepared::Prepared;
pub use walkable::{PlacedView, WALKABLE_MAX_AGE_S};

/// What the loop sees at one LiDAR frame.
#[derive(Debug, Clone)]
pub struct SensorFrame {
    /// Time of the newest scan, seconds on the source's clock.
    pub stamp_s: f64,
    /// The last scans, oldest first, each in the LiDAR frame.
    pub scans: Vec<Arc<PointCloud>>,
    /// The last velocity samples at 10 Hz, oldest first.
    pub velocities: Vec<Twist2>,
    /// The robot's odometry pose at `stamp_s`.
    pub odom_from_robot: Pose2,
    /// The camera image nearest in time, if any.
    pub image: Option<Arc<RgbImage>>,
    /// When that image was taken, seconds on the same clock as `stamp_s`.
    pub image_stamp_s: Option<f64>,
    /// The robot's GNSS fix, if any.
    pub fix: Option<GeoFix>,
}

/// Where the robot should go.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Goal {
    /// A point in the odometry frame, metres.
    Odom(Point2),
    /// A GNSS fix, placed through a local tangent plane at the robot's first fix.
    Gps(GeoFix),
}

/// Places a [`Goal`] in the current robot frame.
///
/// A GPS goal goes fix → ENU metres on a tangent plane at the first robot fix → robot frame,
/// with the robot's heading taken from odometry. That assumes the odometry frame's x axis
/// points east (REP-105 with an ENU-aligned `odom`, as robot_localization's
/// `navsat_transform` publishes it, and as vltgs-sim's world frame is).
#[derive(Debug, Clone)]
pub struct GoalResolver {
    goal: Goal,
    plane: Option<LocalTangentPlane>,
}

impl GoalResolver {
    /// A resolver for `goal`.
    pub fn new(goal: Goal) -> Self {
        GoalResolver { goal, plane: None }
    }

    /// The goal.
    pub fn goal(&self) -> Goal {
        self.goal
    }

    /// The goal in the robot frame of `frame`, metres.
    pub fn in_robot_frame(&mut self, frame: &SensorFrame) -> Result<Point2, HuskyError> {
        match self.goal {
            Goal::Odom(p) => Ok(frame.odom_from_robot.inverse().transform_point(&p)),
            Goal::Gps(goal) => {
                let fix = frame.fix.ok_or_else(|| {
                    HuskyError::Goal("a GPS goal needs the robot's own fix (none received yet)".into())
                })?;
                let plane = self.plane.get_or_insert_with(|| LocalTangentPlane::new(fix));
                let e = plane.to_enu(&fix);
                let enu_from_robot = Pose2::new(e.east, e.north, frame.odom_from_robot.theta);
                Ok(plane.to_robot(&goal, &enu_from_robot))
            }
        }
    }
}

/// What proposes the K candidate paths of one frame: the MTG network
/// ([`vltgs_cvae::Generator`]), or anything else with the same inputs (a constant fan for an
/// ablation, a stand-in in tests).
pub trait TrajectoryGenerator: Send + Sync + std::fmt::Debug {
    /// How many scans (oldest first) and 10 Hz velocity samples one generation reads.
    fn inputs(&self) -> (usize, usize);
    /// The paths for `scans` (LiDAR frame) and `velocities`, robot frame, origin excluded.
    fn generate(&self, scans: &[PointCloud], velocities: &[Twist2]) -> Result<Vec<Path2>, HuskyError>;
}

impl TrajectoryGenerator for Generator {
    fn inputs(&self) -> (usize, usize) {
        (self.config().scans, self.config().velocity_samples)
    }
    fn generate(&self, scans: &[PointCloud], velocities: &[Twist2]) -> Result<Vec<Path2>, HuskyError> {
        Ok(Generator::generate(self, scans, velocities)?)
    }
}

/// Which candidates a selector is offered.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Offer {
    /// Those in the camera's view, numbered 0..m as drawn: what an image-based selector (a
    /// VLM) can see on the camera image, and what the live loop offers with `[selector]
    /// inset = false` (the paper's offer; the Husky profile's default is
    /// [`Offer::InsetWhenGoalHidden`]).
    #[default]
    InView,
    /// Every pooled candidate, numbered 0..n in goal order, in view or not: for selectors that
    /// do not look at the image (MTG's shortest-to-goal rule). Out-of-view numbers are not on
    /// the image, so do not use this with a VLM.
    All,
    /// Every pooled candidate, each drawn where a VLM can see it: those in view on the camera
    /// image, numbered 0..m, the others top-down in a panel beside it, numbered m..n
    /// ([`vltgs_overlay::OverlayRenderer::render_with_inset`]); the prompt says so
    /// ([`vltgs_vlm::INSET_NOTE`]). The profile's `selector.inset`.
    Inset,
    /// [`Offer::Inset`] for a frame whose goal lies outside the camera's horizontal field of
    /// view (where the way to it may be a turn the camera cannot see), else [`Offer::InView`].
    /// The profile's `selector.inset` with `selector.inset_when_goal_hidden`.
    InsetWhenGoalHidden,
}

impl Offer {
    /// What `profile` offers a selector that reads the image: [`Offer::Inset`] when
    /// `selector.inset` is on ([`Offer::InsetWhenGoalHidden`] with
    /// `selector.inset_when_goal_hidden`), else [`Offer::InView`].
    pub fn for_profile(profile: &Profile) -> Offer {
        match (profile.selector.inset, profile.selector.inset_when_goal_hidden) {
            (false, _) => Offer::InView,
            (true, false) => Offer::Inset,
            (true, true) => Offer::InsetWhenGoalHidden,
        }
    }
}

/// The generator, the candidate pool and the overlay renderer.
#[derive(Debug)]
pub struct Perception {
    offer: Offer,
    generator: Arc<dyn TrajectoryGenerator>,
    camera_max_age_s: f64,
    buffer: CandidateBuffer,
    shortlist: ShortlistConfig,
    renderer: OverlayRenderer,
    prompt: PromptTemplate,
    jpeg_quality: u8,
    max_width: u32,
    last_generated: Vec<Path2>,
    last_generate_time: Duration,
    pool_period_s: f64,
    last_push_s: Option<f64>,
    clearance: Option<ClearanceConfig>,
    /// The DWA's obstacle rule (height band, mount) and footprint, for the fields of
    /// [`Generation::field`].
    obstacles: (LidarFilter, Footprint),
    /// Obstacles of recent scans near the robot (`[planner] memory_s`), added to each field.
    memory: Option<ObstacleMemory>,
    /// Scores every prepared frame's offer with the walkable-ground model.
    learned: Option<LearnedSelector>,
    /// The newest frame's walkable-ground mask: made when a frame comes with a camera image
    /// (in `generate` or `prepare`, which takes `&self`, hence the lock), read by the
    /// generations after it until it is [`WALKABLE_MAX_AGE_S`] old.
    last_walkable: std::sync::Mutex<Option<PlacedView>>,
}

/// One frame's generation: the paths and the obstacles of the newest scan they were checked
/// against.
#[derive(Debug, Clone)]
pub struct Generation {
    /// The frame's stamp, seconds.
    pub stamp_s: f64,
    /// Odometry at the frame: the paths and the field are in this robot frame.
    pub odom_from_robot: Pose2,
    /// The generator's paths (after the clearance step when it is on), robot frame.
    pub paths: Vec<Path2>,
    /// The obstacles of the newest scan by the DWA's rule, robot frame, 16 m around.
    pub field: Arc<ObstacleField>,
    /// Generator time (and clearance step, and the walkable-ground model when it is on).
    pub generate_time: Duration,
    /// The newest walkable-ground mask (this frame's when it has a camera image, else one at
    /// most [`WALKABLE_MAX_AGE_S`] old), when the perception has a learned scorer
    /// ([`Perception::with_learned`]): the planner's semantic term (`[planner]
    /// walkable_weight`).
    pub walkable: Option<PlacedView>,
}

/// Half the side of each generation's obstacle square, metres: past the 12 m reach of a
/// generated path plus its clearance.
const CLEARANCE_HALF_EXTENT_M: f64 = 16.0;

impl Perception {
    /// The perception of `profile` with `generator` (shared: it is read-only) and the prompt.
    pub fn new(
        generator: Arc<dyn TrajectoryGenerator>,
        profile: &Profile,
        prompt: PromptTemplate,
    ) -> Result<Self, HuskyError> {
        let renderer =
            OverlayRenderer::new(profile.camera_model()?).with_max_width(profile.camera.overlay_max_width)?;
        Perception {
            offer: Offer::for_profile(profile),
            generator,
            camera_max_age_s: profile.watchdog.camera_max_age_s,
            buffer: CandidateBuffer::new(profile.buffer_config())?,
            shortlist: profile.shortlist_config(),
            renderer,
            prompt,
            jpeg_quality: profile.camera.jpeg_quality,
            max_width: profile.camera.overlay_max_width,
            last_generated: Vec::new(),
            last_generate_time: Duration::ZERO,
            pool_period_s: profile.candidates.pool_period_s,
            last_push_s: None,
            clearance: None,
            obstacles: (profile.dwa_config().lidar, profile.dwa_config().footprint),
            memory: (profile.planner.memory_s > 0.0)
                .then(|| ObstacleMemory::new(profile.planner.memory_s, profile.planner.memory_radius_m, 0.1)),
            learned: None,
            last_walkable: std::sync::Mutex::new(None),
        }
        .with_clearance(profile.clearance_config(), profile)
    }

    /// Runs the LiDAR clearance step `config` on each generation (`Perception::new` takes the
    /// profile's `candidates.lidar_clearance` settings, off by default; `None` pools the
    /// network's paths as they come), with the obstacle rule of the profile's DWA (height
    /// band, mount).
    pub fn with_clearance(mut self, config: Option<ClearanceConfig>, profile: &Profile) -> Result<Self, HuskyError> {
        if let Some(c) = &config {
            c.validate()?;
        }
        let dwa = profile.dwa_config();
        self.obstacles = (dwa.lidar, dwa.footprint);
        self.clearance = config;
        Ok(self)
    }

    /// Offers `offer`'s candidates to the selector (default [`Offer::InView`]).
    pub fn with_offer(mut self, offer: Offer) -> Self {
        self.offer = offer;
        self
    }

    /// The same perception drawing with `camera` instead of the profile's (e.g. the camera
    /// mount of a recording's TF, [`crate::extrinsics::Extrinsics::camera_model`]).
    pub fn with_camera(mut self, camera: CameraModel) -> Result<Self, HuskyError> {
        self.renderer =
            OverlayRenderer::new(camera).with_style(self.renderer.style().clone())?.with_max_width(self.max_width)?;
        Ok(self)
    }

    /// The generator.
    pub fn generator(&self) -> &dyn TrajectoryGenerator {
        self.generator.as_ref()
    }

    /// Forgets pooled candidates (after a jump in odometry, or between unrelated recordings).
    pub fn reset(&mut self) {
        self.buffer.clear();
        self.last_push_s = None;
        *self.last_walkable.lock().unwrap_or_else(std::sync::PoisonError::into_inner) = None;
        if let Some(m) = &mut self.memory {
            m.clear();
        }
    }

    /// Whether a frame stamped `stamp_s` should be generated on and pooled although no
    /// selection cycle starts: the profile's `candidates.pool_period_s` has passed since the
    /// last generation (never with the default `0`, Algorithm 1's once per cycle).
    pub fn pool_due(&self, stamp_s: f64) -> bool {
        self.pool_period_s > 0.0 && self.last_push_s.is_some_and(|t| stamp_s - t >= self.pool_period_s - 1e-9)
    }

    /// Runs the generator on the frame and keeps its paths clear of the newest scan's
    /// obstacles (when the clearance step is on); gives the paths with the obstacle field of
    /// the newest scan, for the fast planner. Nothing is pooled ([`Perception::pool`]).
    pub fn generate(&mut self, frame: &SensorFrame) -> Result<Generation, HuskyError> {
        let (n_scans, n_velocities) = self.generator.inputs();
        if frame.scans.len() < n_scans || frame.velocities.len() < n_velocities {
            return Err(HuskyError::Recording {
                what: format!("frame at {:.3} s", frame.stamp_s),
                reason: format!(
                    "{} scans and {} velocities, the generator needs {} and {}",
                    frame.scans.len(),
                    frame.velocities.len(),
                    n_scans,
                    n_velocities
                ),
            });
        }
        let scans: Vec<PointCloud> =
            frame.scans[frame.scans.len() - n_scans..].iter().map(|s| s.as_ref().clone()).collect();
        let velocities = &frame.velocities[frame.velocities.len() - n_velocities..];
        let start = Instant::now();
        let mut paths = self.generator.generate(&scans, velocities)?;
        let mut field = ObstacleField::new(CLEARANCE_HALF_EXTENT_M, 0.1)?;
        if let Some(newest) = scans.last() {
            field.rebuild_from_cloud(newest, &self.obstacles.0, &self.obstacles.1);
        }
        if let Some(memory) = &mut self.memory {
            // What the newest scan no longer sees near the robot (a curb under its lowest beam).
            memory.insert(frame.stamp_s, frame.odom_from_robot, field.points());
            let footprint = self.obstacles.1;
            let near: Vec<Point2> = memory
                .near(frame.stamp_s, frame.odom_from_robot)
                .into_iter()
                .filter(|p| !footprint.contains(p.x, p.y, 0.05))
                .collect();
            if !near.is_empty() {
                let mut all = field.points().to_vec();
                all.extend(near);
                field.rebuild_from_points(&all);
            }
        }
        if let Some(c) = &self.clearance {
            paths = keep_clear(&paths, |p| field.interpolated_distance_at(p.x, p.y), c)?.paths;
        }
        let walkable = self.walkable_for(frame)?;
        self.last_generate_time = start.elapsed();
        Ok(Generation {
            stamp_s: frame.stamp_s,
            odom_from_robot: frame.odom_from_robot,
            paths,
            field: Arc::new(field),
            generate_time: self.last_generate_time,
            walkable,
        })
    }

    /// Pools `generation` (Algorithm 1's candidate buffer).
    pub fn pool(&mut self, generation: &Generation) -> Result<(), HuskyError> {
        self.buffer.push(generation.stamp_s, generation.odom_from_robot, generation.paths.clone())?;
        self.last_push_s = Some(generation.stamp_s);
        self.last_generated = generation.paths.clone();
        self.last_generate_time = generation.generate_time;
        Ok(())
    }

    /// [`Perception::generate`] and [`Perception::pool`] in one; gives the pooled paths (robot
    /// frame).
    pub fn push(&mut self, frame: &SensorFrame) -> Result<&[Path2], HuskyError> {
        let generation = self.generate(frame)?;
        self.pool(&generation)?;
        Ok(&self.last_generated)
    }

    /// Pools, shortlists and draws the candidates for the frame last pushed, and builds the
    /// selector's query. Without a camera image the paths are drawn on a grey frame (a VLM then
    /// sees only the lines: say so to it, or use a recording with images).
    pub fn prepare(&self, frame: &SensorFrame, goal: Point2) -> Result<Prepared, HuskyError> {
        let start = Instant::now();
        let pool = self.buffer.candidates(frame.stamp_s, &frame.odom_from_robot)?;
        let candidates = pool.shortlist(goal, &self.shortlist)?;
        let paths: Vec<Path2> = candidates.iter().map(|c| c.path.clone()).collect();
        let half_fov = 0.5 * self.renderer.camera().intrinsics().hfov();
        let inset = match self.offer {
            Offer::Inset => true,
            Offer::InsetWhenGoalHidden => goal.y.atan2(goal.x).abs() > half_fov,
            Offer::InView | Offer::All => false,
        };
        let image = frame.image.as_deref();
        let (overlay, shown) = if inset {
            let InViewOverlay { overlay, shown } = self.with_renderer(image, |r, image| {
                Ok(r.render_with_inset(image, &paths, None, &InsetStyle::default())?)
            })?;
            (overlay, shown)
        } else if self.offer == Offer::All {
            (self.draw(image, &paths, None)?, (0..paths.len()).collect())
        } else {
            let InViewOverlay { overlay, shown } = self.draw_in_view(image, &paths, None)?;
            (overlay, shown)
        };
        let jpeg = encode_jpeg(&overlay.image, self.jpeg_quality)?;
        // The selector sees 0..m without gaps; `shown` maps its answer back to the pool.
        let query_candidates: Vec<vltgs_vlm::OfferedCandidate> = shown
            .iter()
            .enumerate()
            .map(|(j, &k)| vltgs_vlm::OfferedCandidate {
                id: CandidateId::new(j),
                goal_distance_m: candidates[k].goal_distance,
            })
            .collect();
        let mut instruction = self.prompt.render(&query_candidates);
        if inset {
            instruction.push(' ');
            instruction.push_str(vltgs_vlm::INSET_NOTE);
        }
        let data = ImageData::new(jpeg.bytes.clone(), jpeg.mime)?;
        let query = SelectionQuery::new(data, query_candidates, instruction)?;
        // this frame's own mask (made in `generate` when the frame had its image then)
        let view = match frame.image {
            Some(_) => self.walkable_for(frame)?.filter(|v| v.stamp_s == frame.stamp_s),
            None => None,
        };
        let learned = match (&self.learned, &view) {
            (Some(learned), Some(PlacedView { view, .. })) => {
                let offered: Vec<(CandidateId, &Path2)> =
                    shown.iter().enumerate().map(|(j, &k)| (CandidateId::new(j), &candidates[k].path)).collect();
                learned.score_query(&query, view, &offered)
            }
            _ => Vec::new(),
        };
        Ok(Prepared {
            stamp_s: frame.stamp_s,
            odom_from_robot: frame.odom_from_robot,
            goal,
            generated: self.last_generated.clone(),
            candidates,
            overlay,
            shown,
            jpeg,
            query,
            camera_image: frame.image.is_some(),
            image_age_s: frame.image.as_ref().and(frame.image_stamp_s).map(|t| (frame.stamp_s - t).max(0.0)),
            camera_max_age_s: self.camera_max_age_s,
            pooled_stamps: self.buffer.stamps(),
            generate_time: self.last_generate_time,
            prepare_time: start.elapsed(),
            learned,
        })
    }

    /// Draws `paths` (robot frame) on `image` (grey when `None`), `selected` in the selection
    /// colour, at the size sent to the selector. An image of another size than the profile's
    /// camera is taken as the same lens at that size.
    pub fn draw(
        &self,
        image: Option<&RgbImage>,
        paths: &[Path2],
        selected: Option<usize>,
    ) -> Result<Overlay, HuskyError> {
        self.with_renderer(image, |renderer, image| Ok(renderer.render(image, paths, selected)?))
    }

    /// [`Perception::draw`] of only the paths in view, numbered without gaps
    /// ([`OverlayRenderer::render_in_view`]): what the selector is shown.
    pub fn draw_in_view(
        &self,
        image: Option<&RgbImage>,
        paths: &[Path2],
        selected: Option<usize>,
    ) -> Result<InViewOverlay, HuskyError> {
        self.with_renderer(image, |renderer, image| Ok(renderer.render_in_view(image, paths, selected)?))
    }

    /// Runs `draw` with the renderer for `image`'s size (grey frame when `None`).
    fn with_renderer<T>(
        &self,
        image: Option<&RgbImage>,
        draw: impl FnOnce(&OverlayRenderer, &RgbImage) -> Result<T, HuskyError>,
    ) -> Result<T, HuskyError> {
        let intr = *self.renderer.camera().intrinsics();
        let grey;
        let image: &RgbImage = match image {
            Some(img) => img,
            None => {
                grey = RgbImage::from_pixel(intr.width, intr.height, image::Rgb([128, 128, 128]));
                &grey
            }
        };
        if image.dimensions() == (intr.width, intr.height) {
            return draw(&self.renderer, image);
        }
        let camera = self.renderer.camera().resized(image.width(), image.height())?;
        let renderer =
            OverlayRenderer::new(camera).with_style(self.renderer.style().clone())?.with_max_width(self.max_width)?;
        draw(&renderer, image)
    }
}
