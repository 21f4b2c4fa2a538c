//! A live ROS 2 robot over pure-Rust DDS (`ros2-client` on RustDDS, no ROS install): the
//! profile's LiDAR, odometry, camera and GPS topics in, `cmd_vel` out.
//!
//! Messages are vltgs-io's CDR structs, so what arrives live decodes exactly as a recording
//! does, and frames are made by the same [`Synchroniser`] as in replay.
//!
//! Choices where ROS leaves room:
//! - Sensor topics are read best effort (as ROS's sensor-data QoS; a best-effort reader also
//!   matches reliable writers), keep-last; `cmd_vel` is written reliable, keep-last 10 (the
//!   ROS default), as `geometry_msgs/Twist` or `TwistStamped` per `topics.command_stamped`.
//! - The camera topic is read as `sensor_msgs/CompressedImage` when its name ends in
//!   `/compressed` (the Husky default), as `sensor_msgs/Image` otherwise.
//! - Odometry is decimated to 10 Hz for the generator's velocity history (the paper's 10
//!   samples at 10 Hz); [`Sensed::odom_from_robot`] is always the newest pose.
//! - Header stamps are on the robot's clock (wall or simulated). The loop's clock is tied to
//!   it once, at the first message: `loop time = stamp - (first stamp - now_s at its arrival)`.
//!   Messages with a zero stamp are stamped with their arrival time. `TwistStamped` commands
//!   are stamped on the robot's clock (the system clock before the first message).

use std::fmt;
use std::net::IpAddr;
use std::sync::Arc;

use ros2_client::qos::{Durability, History, WhenFull};
use ros2_client::{Context, MessageTypeName, Name, Node, NodeName, NodeOptions, Publisher, QosProfile, Subscription};
use serde::Serialize;
use serde::de::DeserializeOwned;
use vltgs_core::{PointCloud, Pose2, Twist2};
use vltgs_io::msg::{CompressedImage, Header, Image, NavSatFix, Odometry, PointCloud2, Twist, TwistStamped};
use vltgs_io::{CameraImage, Frame, OdomSample, RosMessage, SensorEvent, Stamped, SyncConfig, Synchroniser};

use crate::perception::SensorFrame;
use crate::profile::TopicProfile;
use crate::robot::{Robot, Sensed};
use crate::{HuskyError, Profile};

/// The frame `cmd_vel` is expressed in (REP-105 body frame), for `TwistStamped`.
pub const COMMAND_FRAME_ID: &str = "base_link";

/// Odometry samples closer than this are not added to the velocity history (10 Hz, with slack
/// for jitter).
const ODOM_HISTORY_PERIOD_NS: u64 = 95_000_000;

enum Camera {
    Compressed(Subscription<CompressedImage>),
    Raw(Subscription<Image>),
}

enum Command {
    Plain(Publisher<Twist>),
    Stamped(Publisher<TwistStamped>),
}

/// A ROS 2 robot as a [`Robot`]: see the module docs.
pub struct Ros2Robot {
    // Entities live as long as the node and its context.
    _node: Node,
    topics: TopicProfile,
    lidar: Subscription<PointCloud2>,
    odometry: Subscription<Odometry>,
    camera: Camera,
    gps: Subscription<NavSatFix>,
    command: Command,
    sync: Synchroniser,
    offset_ns: Option<i128>,
    last_history_odom_ns: Option<u64>,
    pose: Pose2,
    scan: Option<Arc<PointCloud>>,
    received: [usize; 4],
}

impl fmt::Debug for Ros2Robot {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Ros2Robot").field("topics", &self.topics).field("received", &self.received).finish()
    }
}

impl Ros2Robot {
    /// Joins DDS domain `domain_id` and subscribes/advertises the profile's topics.
    ///
    /// `only_networks` restricts discovery and traffic to the interfaces with these addresses
    /// (`Some(&[Ipv4Addr::LOCALHOST.into()])` keeps every packet on the machine); `None` uses
    /// every interface, as ROS 2 does.
    pub fn connect(profile: &Profile, domain_id: u16, only_networks: Option<&[IpAddr]>) -> Result<Self, HuskyError> {
        let mut builder = rustdds::DomainParticipantBuilder::new(domain_id);
        if let Some(addrs) = only_networks {
            builder = builder.with_only_networks(addrs.iter().copied());
        }
        let participant = builder.build().map_err(|e| participant_error(domain_id, e))?;
        let context = Context::from_domain_participant(participant).map_err(|e| participant_error(domain_id, e))?;
        Self::with_context(profile, &context)
    }

    /// As [`Ros2Robot::connect`], on a context the caller built.
    pub fn with_context(profile: &Profile, context: &Context) -> Result<Self, HuskyError> {
        let topics = profile.topics.clone();
        let name = NodeName::new("/", "vltgs").map_err(|e| ros2_error("node /vltgs", e))?;
        let mut node = context
            .new_node(name, NodeOptions::new().enable_rosout(false).start_parameter_services(false))
            .map_err(|e| ros2_error("node /vltgs", e))?;
        let sensors = |depth| {
            QosProfile::subscription_default()
                .reliability_best_effort()
                .durability(Durability::Volatile)
                .history(History::KeepLast { depth })
        };
        let lidar = subscribe(&mut node, &topics.lidar, sensors(5))?;
        let odometry = subscribe(&mut node, &topics.odometry, sensors(100))?;
        let camera = if topics.camera.ends_with("/compressed") {
            Camera::Compressed(subscribe(&mut node, &topics.camera, sensors(2))?)
        } else {
            Camera::Raw(subscribe(&mut node, &topics.camera, sensors(2))?)
        };
        let gps = subscribe(&mut node, &topics.gps, sensors(10))?;
        let command_qos = QosProfile::publisher_default()
            .reliability_reliable(WhenFull::DEFAULT)
            .durability(Durability::Volatile)
            .history(History::KeepLast { depth: 10 });
        let command = if topics.command_stamped {
            Command::Stamped(advertise(&mut node, &topics.command, command_qos)?)
        } else {
            Command::Plain(advertise(&mut node, &topics.command, command_qos)?)
        };
        Ok(Ros2Robot {
            _node: node,
            topics,
            lidar,
            odometry,
            camera,
            gps,
            command,
            sync: Synchroniser::new(SyncConfig::default()),
            offset_ns: None,
            last_history_odom_ns: None,
            pose: Pose2::IDENTITY,
            scan: None,
            received: [0; 4],
        })
    }

    /// Messages received so far on the LiDAR, odometry, camera and GPS topics.
    pub fn received(&self) -> [usize; 4] {
        self.received
    }

    /// The robot-clock stamp of a message, and that of "now", in ns.
    fn robot_ns(&mut self, stamp_ns: u64, now_s: f64) -> u64 {
        let now_ns = (now_s.max(0.0) * 1e9) as i128;
        let offset = *self.offset_ns.get_or_insert(if stamp_ns == 0 { 0 } else { stamp_ns as i128 - now_ns });
        match stamp_ns {
            0 => (now_ns + offset).max(0) as u64,
            ns => ns,
        }
    }

    fn loop_s(&self, robot_ns: u64) -> f64 {
        (robot_ns as i128 - self.offset_ns.unwrap_or(0)) as f64 * 1e-9
    }

    /// Drains every subscription into the synchroniser; returns the frames completed.
    fn drain(&mut self, now_s: f64) -> Result<Vec<Frame>, HuskyError> {
        let mut events = Vec::new();
        while let Some(msg) = take(&self.lidar, &self.topics.lidar)? {
            let t = self.robot_ns(msg.header.stamp.as_nanos(), now_s);
            let cloud = Arc::new(msg.to_cloud().map_err(|e| ros2_error(&self.topics.lidar, e))?);
            self.scan = Some(cloud.clone());
            self.received[0] += 1;
            events.push(SensorEvent::Scan(Stamped::new(t, cloud)));
        }
        while let Some(msg) = take(&self.odometry, &self.topics.odometry)? {
            let t = self.robot_ns(msg.header.stamp.as_nanos(), now_s);
            let sample = OdomSample {
                pose: msg.pose2().map_err(|e| ros2_error(&self.topics.odometry, e))?,
                twist: msg.twist2().map_err(|e| ros2_error(&self.topics.odometry, e))?,
            };
            self.pose = sample.pose;
            self.received[1] += 1;
            if self.last_history_odom_ns.is_none_or(|last| t >= last + ODOM_HISTORY_PERIOD_NS) {
                self.last_history_odom_ns = Some(t);
                events.push(SensorEvent::Odometry(Stamped::new(t, sample)));
            }
        }
        loop {
            let image = match &self.camera {
                Camera::Compressed(s) => {
                    take(s, &self.topics.camera)?.map(|m| (m.header.stamp.as_nanos(), CameraImage::Compressed(m)))
                }
                Camera::Raw(s) => {
                    take(s, &self.topics.camera)?.map(|m| (m.header.stamp.as_nanos(), CameraImage::Raw(m)))
                }
            };
            let Some((stamp, image)) = image else { break };
            let t = self.robot_ns(stamp, now_s);
            self.received[2] += 1;
            events.push(SensorEvent::Image(Stamped::new(t, Arc::new(image))));
        }
        while let Some(msg) = take(&self.gps, &self.topics.gps)? {
            let t = self.robot_ns(msg.header.stamp.as_nanos(), now_s);
            self.received[3] += 1;
            if let Some(fix) = msg.to_geo_fix().map_err(|e| ros2_error(&self.topics.gps, e))? {
                events.push(SensorEvent::Fix(Stamped::new(t, fix)));
            }
        }
        // The synchroniser wants arrival order by time; topics were drained one after another.
        events.sort_by_key(event_stamp);
        Ok(events.into_iter().flat_map(|e| self.sync.push(e)).collect())
    }

    fn sensor_frame(&self, f: Frame) -> Result<SensorFrame, HuskyError> {
        let image = match &f.image {
            Some(img) => Some(Arc::new(img.value.to_rgb().map_err(|e| ros2_error(&self.topics.camera, e))?)),
            None => None,
        };
        Ok(SensorFrame {
            stamp_s: self.loop_s(f.stamp_ns),
            scans: f.scans.iter().map(|s| s.value.clone()).collect(),
            velocities: f.velocities.iter().map(|v| v.value).collect(),
            odom_from_robot: f.pose.map_or(self.pose, |p| p.value),
            image,
            fix: f.fix.map(|x| x.value),
        })
    }
}

impl Robot for Ros2Robot {
    fn sense(&mut self, now_s: f64) -> Result<Sensed, HuskyError> {
        // A loop that falls behind gets the newest frame only; images are decoded for it alone.
        let frame = match self.drain(now_s)?.pop() {
            Some(f) => Some(self.sensor_frame(f)?),
            None => None,
        };
        Ok(Sensed { odom_from_robot: self.pose, scan: self.scan.clone(), frame, finished: false })
    }

    fn command(&mut self, now_s: f64, command: Twist2) -> Result<(), HuskyError> {
        let failed = |e: String| HuskyError::Ros2 { topic: self.topics.command.clone(), reason: e };
        match &self.command {
            Command::Plain(p) => p.publish(Twist::from_twist2(&command)).map_err(|e| failed(format!("{e:?}"))),
            Command::Stamped(p) => {
                // On the robot's clock once it is known, the system clock before.
                let stamp = match self.offset_ns {
                    Some(offset) => (now_s.max(0.0) * 1e9) as i128 + offset,
                    None => std::time::SystemTime::now()
                        .duration_since(std::time::UNIX_EPOCH)
                        .map_or(0, |d| d.as_nanos() as i128),
                };
                let header = Header::new(stamp.max(0) as u64, COMMAND_FRAME_ID);
                p.publish(TwistStamped::from_twist2(&command, header)).map_err(|e| failed(format!("{e:?}")))
            }
        }
    }
}

fn event_stamp(e: &SensorEvent) -> u64 {
    match e {
        SensorEvent::Scan(s) => s.stamp_ns,
        SensorEvent::Image(s) => s.stamp_ns,
        SensorEvent::Odometry(s) => s.stamp_ns,
        SensorEvent::Fix(s) => s.stamp_ns,
        SensorEvent::Command(s) => s.stamp_ns,
    }
}

/// `pkg/msg/Type` → the DDS type name ros2-client builds (`pkg::msg::dds_::Type_`).
pub fn message_type_name<M: RosMessage>() -> MessageTypeName {
    let mut parts = M::TYPE_NAME.split('/');
    let package = parts.next().unwrap_or_default();
    MessageTypeName::new(package, parts.next_back().unwrap_or_default())
}

fn topic_of<M: RosMessage>(node: &mut Node, topic: &str, qos: &QosProfile) -> Result<rustdds::Topic, HuskyError> {
    let name = Name::parse(topic).map_err(|e| ros2_error(topic, e))?;
    node.create_topic(&name, message_type_name::<M>(), qos).map_err(|e| ros2_error(topic, e))
}

fn subscribe<M>(node: &mut Node, topic: &str, qos: QosProfile) -> Result<Subscription<M>, HuskyError>
where
    M: RosMessage + DeserializeOwned + 'static,
{
    let t = topic_of::<M>(node, topic, &qos)?;
    node.create_subscription(&t, Some(qos)).map_err(|e| ros2_error(topic, e))
}

fn advertise<M: RosMessage + Serialize>(
    node: &mut Node,
    topic: &str,
    qos: QosProfile,
) -> Result<Publisher<M>, HuskyError> {
    let t = topic_of::<M>(node, topic, &qos)?;
    node.create_publisher(&t, Some(qos)).map_err(|e| ros2_error(topic, e))
}

fn take<M: DeserializeOwned + 'static>(sub: &Subscription<M>, topic: &str) -> Result<Option<M>, HuskyError> {
    sub.take().map(|m| m.map(|(msg, _info)| msg)).map_err(|e| ros2_error(topic, e))
}

fn ros2_error(topic: &str, e: impl fmt::Debug) -> HuskyError {
    HuskyError::Ros2 { topic: topic.to_string(), reason: format!("{e:?}") }
}

fn participant_error(domain_id: u16, e: impl fmt::Debug) -> HuskyError {
    HuskyError::Ros2 { topic: format!("participant (domain {domain_id})"), reason: format!("{e:?}") }
}
