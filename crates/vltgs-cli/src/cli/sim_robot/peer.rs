//! A simulated Husky as a ROS 2 node (what `vltgs sim-robot` runs): a vltgs-sim world drives
//! under the `cmd_vel` it hears and publishes what a Husky would, on the profile's topics, so
//! that `vltgs run` can be tried (and tested) without a robot.
//!
//! Published: odometry at 50 Hz (the true pose: a perfect odometry; a Husky's EKF publishes at
//! 50 Hz), PointCloud2 scans and NavSatFix fixes at the LiDAR's 10 Hz, camera images at 5 Hz
//! between the scans (JPEG when the camera topic ends in `/compressed`), and the goal as a NavSatFix on [`vltgs_io::sim::GOAL_FIX_TOPIC`] once a
//! second. Stamps are the peer's own clock (time since the epoch).

use std::net::IpAddr;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use ros2_client::qos::{Durability, History, WhenFull};
use ros2_client::{Context, NodeName, NodeOptions, Publisher, QosProfile, Subscription};
use vltgs_core::{GeoFix, Point2, Twist2};
use vltgs_io::Compression;
use vltgs_io::msg::{CompressedImage, Header, Image, NavSatFix, Odometry, PointCloud2, Twist, TwistStamped};
use vltgs_sim::World;

use vltgs_husky::ros2::{advertise, participant_error, ros2_error, subscribe};
use vltgs_husky::sim::{DriveFailure, SimRobot};
use vltgs_husky::{HuskyError, Profile, Robot};

enum CameraPub {
    Compressed(Publisher<CompressedImage>),
    Raw(Publisher<Image>),
}

enum CommandSub {
    Plain(Subscription<Twist>),
    Stamped(Subscription<TwistStamped>),
}

/// How a [`SimPeer`] run ended.
#[derive(Debug, Clone, PartialEq)]
pub struct PeerReport {
    /// Distance from the robot's centre to the goal at the end, metres.
    pub distance_to_goal_m: f64,
    /// Distance driven, metres.
    pub driven_m: f64,
    /// Seconds from the first command to the end.
    pub seconds: f64,
    /// Commands received.
    pub commands: usize,
    /// What the simulator counted (collisions, leaving traversable ground, stuck).
    pub failures: Vec<DriveFailure>,
    /// The run ended with the robot stopped within the goal radius.
    pub arrived: bool,
}

/// A simulated robot on ROS 2: see the module docs.
pub struct SimPeer {
    _node: ros2_client::Node,
    robot: SimRobot,
    goal: Point2,
    goal_fix: GeoFix,
    odometry: Publisher<Odometry>,
    lidar: Publisher<PointCloud2>,
    camera: CameraPub,
    gps: Publisher<NavSatFix>,
    goal_pub: Publisher<NavSatFix>,
    command: CommandSub,
    jpeg_quality: u8,
}

impl std::fmt::Debug for SimPeer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SimPeer").field("goal", &self.goal).finish()
    }
}

impl SimPeer {
    /// The robot at `world`'s start pose on DDS domain `domain_id` (restricted to the
    /// interfaces `only_networks`, as [`vltgs_husky::ros2::Ros2Robot::connect`]); its goal is `goal` (world
    /// frame, metres).
    pub fn connect(
        profile: &Profile,
        world: World,
        goal: Point2,
        domain_id: u16,
        only_networks: Option<&[IpAddr]>,
    ) -> Result<Self, HuskyError> {
        let mut builder = rustdds::DomainParticipantBuilder::new(domain_id);
        if let Some(addrs) = only_networks {
            builder = builder.with_only_networks(addrs.iter().copied());
        }
        let participant = builder.build().map_err(|e| participant_error(domain_id, e))?;
        let context = Context::from_domain_participant(participant).map_err(|e| participant_error(domain_id, e))?;
        let name = NodeName::new("/", "vltgs_sim_robot").map_err(|e| ros2_error("node /vltgs_sim_robot", e))?;
        let mut node = context
            .new_node(name, NodeOptions::new().enable_rosout(false).start_parameter_services(false))
            .map_err(|e| ros2_error("node /vltgs_sim_robot", e))?;
        let topics = &profile.topics;
        let qos = |depth| {
            QosProfile::publisher_default()
                .reliability_reliable(WhenFull::DEFAULT)
                .durability(Durability::Volatile)
                .history(History::KeepLast { depth })
        };
        let odometry = advertise(&mut node, &topics.odometry, qos(10))?;
        let lidar = advertise(&mut node, &topics.lidar, qos(2))?;
        let camera = if topics.camera.ends_with("/compressed") {
            CameraPub::Compressed(advertise(&mut node, &topics.camera, qos(2))?)
        } else {
            CameraPub::Raw(advertise(&mut node, &topics.camera, qos(2))?)
        };
        let gps = advertise(&mut node, &topics.gps, qos(10))?;
        let goal_pub = advertise(&mut node, vltgs_io::sim::GOAL_FIX_TOPIC, qos(1))?;
        let command_qos = qos(10);
        let command = if topics.command_stamped {
            CommandSub::Stamped(subscribe(&mut node, &topics.command, command_qos)?)
        } else {
            CommandSub::Plain(subscribe(&mut node, &topics.command, command_qos)?)
        };
        let goal_fix = world.fix_of(&goal);
        Ok(SimPeer {
            _node: node,
            robot: SimRobot::new(world, profile.dwa.footprint, 1.0),
            goal,
            goal_fix,
            odometry,
            lidar,
            camera,
            gps,
            goal_pub,
            command,
            jpeg_quality: profile.camera.jpeg_quality,
        })
    }

    /// The goal as a fix (what is published on the goal topic).
    pub fn goal_fix(&self) -> GeoFix {
        self.goal_fix
    }

    /// The newest command waiting, if any; counts them.
    fn take_command(&mut self, count: &mut usize) -> Option<Twist2> {
        let mut newest = None;
        for _ in 0..100 {
            let got = match &self.command {
                CommandSub::Plain(s) => s.take().map(|m| m.map(|(t, _)| t.to_twist2())),
                CommandSub::Stamped(s) => s.take().map(|m| m.map(|(t, _)| t.twist.to_twist2())),
            };
            match got {
                Ok(Some(t)) if t.is_finite() => {
                    *count += 1;
                    newest = Some(t);
                }
                Ok(Some(_)) | Err(_) => {} // a bad command is ignored, as a base would
                Ok(None) => break,
            }
        }
        newest
    }

    /// Runs in real time for at most `max_time`, or until the robot has stood still (zero
    /// commands) within `goal_radius_m` of the goal for a second after being driven.
    pub fn run(&mut self, max_time: Duration, goal_radius_m: f64) -> Result<PeerReport, HuskyError> {
        let period = Duration::from_millis(20);
        let start = Instant::now();
        let epoch = SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_nanos() as u64);
        let stamp = |t: Duration| Header::new(epoch + t.as_nanos() as u64, "");
        let (mut commands, mut first_command, mut still_since) = (0, None::<Instant>, None::<Instant>);
        let mut last_scan = None;
        // Images between scans: rendering both in one cycle would delay the odometry.
        let (mut next_camera, mut next_goal) = (Duration::from_millis(50), Duration::ZERO);
        let mut k: u32 = 0;
        let arrived = loop {
            let deadline = start + period * k;
            if let Some(wait) = deadline.checked_duration_since(Instant::now()) {
                std::thread::sleep(wait);
            }
            let t = start.elapsed();
            if let Some(c) = self.take_command(&mut commands) {
                first_command.get_or_insert_with(Instant::now);
                self.robot.command(t.as_secs_f64(), c)?;
                still_since = if c == Twist2::ZERO { still_since.or(Some(Instant::now())) } else { None };
            }
            let sensed = self.robot.sense(t.as_secs_f64())?;
            let pose = sensed.odom_from_robot;
            let with_frame = |frame: &str| Header { frame_id: frame.to_string(), ..stamp(t) };
            let twist = self.robot.command_now();
            let odom = Odometry::from_planar(with_frame("odom"), "base_link", &pose, &twist);
            self.odometry.publish(odom).map_err(|e| ros2_error("odometry", format!("{e:?}")))?;
            if let Some(scan) =
                sensed.scan.filter(|s| !last_scan.as_ref().is_some_and(|l| std::sync::Arc::ptr_eq(l, s)))
            {
                last_scan = Some(scan.clone());
                let cloud = PointCloud2::from_cloud(&scan, with_frame("velodyne"));
                self.lidar.publish(cloud).map_err(|e| ros2_error("lidar", format!("{e:?}")))?;
                let fix = self.robot.world().fix_of(&pose.translation());
                self.gps
                    .publish(NavSatFix::from_geo_fix(&fix, with_frame("gps")))
                    .map_err(|e| ros2_error("gps", format!("{e:?}")))?;
            }
            if t >= next_camera {
                next_camera += Duration::from_millis(200);
                if let Some(rgb) = self.robot.camera_image()? {
                    let header = with_frame("camera_color_optical_frame");
                    match &self.camera {
                        CameraPub::Compressed(p) => {
                            let msg = CompressedImage::from_rgb(
                                &rgb,
                                header,
                                Compression::Jpeg { quality: self.jpeg_quality },
                            )?;
                            p.publish(msg).map_err(|e| ros2_error("camera", format!("{e:?}")))?;
                        }
                        CameraPub::Raw(p) => {
                            p.publish(Image::from_rgb(&rgb, header))
                                .map_err(|e| ros2_error("camera", format!("{e:?}")))?;
                        }
                    }
                }
            }
            if t >= next_goal {
                next_goal += Duration::from_secs(1);
                let msg = NavSatFix::from_geo_fix(&self.goal_fix, with_frame("gps"));
                self.goal_pub.publish(msg).map_err(|e| ros2_error("goal", format!("{e:?}")))?;
            }
            let near = (pose.translation() - self.goal).norm() <= goal_radius_m;
            if near && first_command.is_some() && still_since.is_some_and(|s| s.elapsed() >= Duration::from_secs(1)) {
                break true;
            }
            if t >= max_time {
                break false;
            }
            k += 1;
        };
        let pose = self.robot.pose();
        Ok(PeerReport {
            distance_to_goal_m: (pose.translation() - self.goal).norm(),
            driven_m: self.robot.distance(),
            seconds: first_command.map_or(0.0, |f| f.elapsed().as_secs_f64()),
            commands,
            failures: self.robot.failures().to_vec(),
            arrived,
        })
    }
}
