//! A live ROS 2 robot over pure-Rust DDS (`ros2-client` on RustDDS, no ROS install): the
//! profile's LiDAR, odometry, camera and GPS topics in, `cmd_vel` out.
//!
//! Messages are vltgs-io's CDR structs, so what arrives live decodes exactly as a recording
//! does, and frames are made by the same [`vltgs_io::Synchroniser`] as in replay.
//!
//! Choices where ROS leaves room:
//! - Sensor topics are read best effort (as ROS's sensor-data QoS; a best-effort reader also
//!   matches reliable writers), keep-last; `cmd_vel` is written reliable, keep-last 10 (the
//!   ROS default), as `geometry_msgs/Twist` or `TwistStamped` per `topics.command_stamped`.
//! - The camera topic is read as `sensor_msgs/CompressedImage` when its name ends in
//!   `/compressed` (the Husky default), as `sensor_msgs/Image` otherwise.
//! - Odometry is decimated to 10 Hz for the generator's velocity history (the paper's 10
//!   samples at 10 Hz); [`Sensed::odom_from_robot`] is always the newest pose.
//! - Clocks, arrival times and dropped messages are [`LiveInputs`]'s: a message that does not
//!   decode (or a failed `take`) is dropped and counted, never fatal.
//! - The subscriptions live on an ingest thread that takes what DDS received every 5 ms and
//!   converts it there (PointCloud2 → cloud, the synchroniser, the frame's image decode), so
//!   the 20 Hz control thread only copies a snapshot (`try_lock`: it never waits; a busy cycle
//!   reuses the last pose and scan). Nothing is taken before the first `sense`, which tells
//!   the loop's clock: the first cycle sees no data and brakes. `TwistStamped` commands
//!   are stamped on the robot's clock (the system clock before the first message).
//! - `cmd_vel` is written on a thread of its own through a latest-value slot
//!   ([`crate::latest::LatestWriter`]): a reliable write blocks while a matched reader's window
//!   is full, and the 20 Hz thread never waits on it; the next write is always the newest
//!   command, so a stop is never queued behind older ones. A failed write does not end the
//!   run: the next `sense` reports it as a dropped message on the command topic. Only a last
//!   stop that cannot be written is an error of [`Robot::stop`].
//! - On every exit the loop calls [`Robot::stop`]: a zero twist is published every 50 ms for
//!   the profile's `watchdog.stop_repeat_s`, since a best-effort subscriber may miss one.
//!
//! Networking: [`Ros2Robot::connect`] with `only_networks = None` joins DDS on every interface,
//! as ROS 2 does. RustDDS's network filter (`Some(addresses)`) restricts discovery multicast
//! and the locators the participant advertises, not which unicast sockets accept packets:
//! on a shared network, use SROS2 or a firewall as well.

use std::fmt;
use std::net::IpAddr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, OnceLock};
use std::time::{Duration, Instant};

use ros2_client::qos::{Durability, History, WhenFull};
use ros2_client::{Context, MessageTypeName, Name, Node, NodeName, NodeOptions, Publisher, QosProfile, Subscription};
use serde::Serialize;
use serde::de::DeserializeOwned;
use vltgs_core::{GeoFix, Twist2};
use vltgs_io::msg::{CompressedImage, Header, Image, NavSatFix, Odometry, PointCloud2, Twist, TwistStamped};
use vltgs_io::{CameraImage, RosMessage};

use crate::latest::LatestWriter;
use crate::live::LiveInputs;
use crate::profile::TopicProfile;
use crate::robot::{Dropped, Robot, Sensed};
use crate::{HuskyError, Profile};

/// The frame `cmd_vel` is expressed in (REP-105 body frame), for `TwistStamped`.
pub const COMMAND_FRAME_ID: &str = "base_link";

enum Camera {
    Compressed(Subscription<CompressedImage>),
    Raw(Subscription<Image>),
}

enum Command {
    Plain(Publisher<Twist>),
    Stamped(Publisher<TwistStamped>),
}

/// One `cmd_vel` message, made on the control thread, written by the command writer thread.
enum Outgoing {
    Plain(Twist),
    Stamped(TwistStamped),
}

/// The sensor subscriptions, owned by the ingest thread.
struct Subscriptions {
    topics: TopicProfile,
    lidar: Subscription<PointCloud2>,
    odometry: Subscription<Odometry>,
    camera: Camera,
    gps: Subscription<NavSatFix>,
}

/// What the ingest thread and the control thread share.
struct Shared {
    inputs: Mutex<LiveInputs>,
    /// The loop's time 0, learnt at the first `sense` (`Instant::now() - now_s`).
    origin: OnceLock<Instant>,
    quit: AtomicBool,
}

/// Failed `cmd_vel` writes held for the next `sense` at most.
const MAX_FAILED_WRITES_HELD: usize = 64;

/// How often the ingest thread takes what DDS received.
const INGEST_PERIOD: Duration = Duration::from_millis(5);

/// A ROS 2 robot as a [`Robot`]: see the module docs.
pub struct Ros2Robot {
    // Entities live as long as the node and its context.
    node: Node,
    topics: TopicProfile,
    command: CommandWrites<Outgoing>,
    stamped: bool,
    shared: Arc<Shared>,
    ingest: Option<std::thread::JoinHandle<()>>,
    /// The last snapshot, for a `sense` that finds the ingest thread busy.
    last: Sensed,
    /// The robot's clock at the loop's time 0, ns, once known (for `TwistStamped`).
    robot_offset_ns: Option<i128>,
    stop: Option<Arc<AtomicBool>>,
}

impl fmt::Debug for Ros2Robot {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Ros2Robot").field("topics", &self.topics).field("received", &self.received()).finish()
    }
}

impl Drop for Ros2Robot {
    fn drop(&mut self) {
        self.shared.quit.store(true, Ordering::SeqCst);
        if let Some(t) = self.ingest.take() {
            let _ = t.join();
        }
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
        let publisher = if topics.command_stamped {
            Command::Stamped(advertise(&mut node, &topics.command, command_qos)?)
        } else {
            Command::Plain(advertise(&mut node, &topics.command, command_qos)?)
        };
        // Writes happen on a thread of their own: a reliable write blocks while a reader's
        // window is full, and the 20 Hz thread must not (the newest command, the stop last,
        // is what gets written next).
        let writer = LatestWriter::spawn("cmd-vel", move |msg: Outgoing| match (&publisher, msg) {
            (Command::Plain(p), Outgoing::Plain(m)) => p.publish(m).map_err(|e| format!("{e:?}")),
            (Command::Stamped(p), Outgoing::Stamped(m)) => p.publish(m).map_err(|e| format!("{e:?}")),
            _ => Err("a command of the other message type".to_string()),
        })?;
        let command = CommandWrites::new(writer, &topics.command);
        let subs = Subscriptions { topics: topics.clone(), lidar, odometry, camera, gps };
        let shared = Arc::new(Shared {
            inputs: Mutex::new(LiveInputs::new(&topics)),
            origin: OnceLock::new(),
            quit: AtomicBool::new(false),
        });
        let ingest = {
            let shared = shared.clone();
            std::thread::Builder::new()
                .name("vltgs-husky-ros2-ingest".into())
                .spawn(move || ingest(&subs, &shared))
                .map_err(|e| HuskyError::file("ROS 2 ingest thread", e))?
        };
        Ok(Ros2Robot {
            node,
            stamped: topics.command_stamped,
            topics,
            command,
            shared,
            ingest: Some(ingest),
            last: Sensed::default(),
            robot_offset_ns: None,
            stop: None,
        })
    }

    /// Reports [`Sensed::stop_requested`] once `flag` is set (a Ctrl-C handler, an e-stop).
    pub fn with_stop_flag(mut self, flag: Arc<AtomicBool>) -> Self {
        self.stop = Some(flag);
        self
    }

    /// Waits up to `timeout` for a fix on `topic` (`sensor_msgs/NavSatFix`, as a goal
    /// publisher sends it), reading the other topics meanwhile.
    pub fn wait_for_goal(&mut self, topic: &str, timeout: Duration) -> Result<GeoFix, HuskyError> {
        let qos = QosProfile::subscription_default()
            .reliability_reliable(WhenFull::DEFAULT)
            .durability(Durability::Volatile)
            .history(History::KeepLast { depth: 1 });
        let sub: Subscription<NavSatFix> = subscribe(&mut self.node, topic, qos)?;
        let start = Instant::now();
        while start.elapsed() < timeout {
            match sub.take() {
                Ok(Some((msg, _))) => match msg.to_geo_fix() {
                    Ok(Some(fix)) => return Ok(fix),
                    Ok(None) => {}
                    Err(e) => self.inputs().drop_message(topic, e),
                },
                Ok(None) => std::thread::sleep(Duration::from_millis(20)),
                Err(e) => self.inputs().drop_message(topic, format!("{e:?}")),
            }
            if self.stop.as_ref().is_some_and(|s| s.load(Ordering::SeqCst)) {
                break;
            }
        }
        Err(HuskyError::Goal(format!("no fix on {topic} within {:.0} s", timeout.as_secs_f64())))
    }

    /// Valid messages received so far on the LiDAR, odometry, camera and GPS topics.
    pub fn received(&self) -> [usize; 4] {
        self.inputs().received()
    }

    fn inputs(&self) -> std::sync::MutexGuard<'_, LiveInputs> {
        // A panic on the ingest thread poisons the lock; the inputs are still consistent (each
        // message is taken whole), so the loop reads on and the watchdogs see what stopped.
        self.shared.inputs.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
    }
}

/// The ingest thread: takes what DDS received, converts and decodes it off the control thread,
/// until the robot is dropped. Nothing is taken before the loop's clock is known.
fn ingest(subs: &Subscriptions, shared: &Shared) {
    while !shared.quit.load(Ordering::SeqCst) {
        if let Some(origin) = shared.origin.get() {
            let now_s = origin.elapsed().as_secs_f64();
            let mut inputs = shared.inputs.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
            let t = &subs.topics;
            drain_one(&subs.lidar, &t.lidar, &mut inputs, |i, m| i.lidar(&m, now_s));
            drain_one(&subs.odometry, &t.odometry, &mut inputs, |i, m| i.odometry(&m, now_s));
            match &subs.camera {
                Camera::Compressed(s) => drain_one(s, &t.camera, &mut inputs, |i, m| {
                    i.camera(m.header.stamp.as_nanos(), CameraImage::Compressed(m), now_s)
                }),
                Camera::Raw(s) => drain_one(s, &t.camera, &mut inputs, |i, m| {
                    i.camera(m.header.stamp.as_nanos(), CameraImage::Raw(m), now_s)
                }),
            }
            drain_one(&subs.gps, &t.gps, &mut inputs, |i, m| i.gps(&m, now_s));
            inputs.advance();
        }
        std::thread::sleep(INGEST_PERIOD);
    }
}

/// At most this many messages are taken from one subscription per ingest cycle, so that a
/// flood (or a take that keeps failing) cannot hold the inputs.
const MAX_TAKES_PER_TICK: usize = 200;

/// Takes the messages waiting on `sub` into `inputs` with `take_into`; a message that does not
/// deserialise is dropped and counted on `topic`.
fn drain_one<M: DeserializeOwned + 'static>(
    sub: &Subscription<M>,
    topic: &str,
    inputs: &mut LiveInputs,
    mut take_into: impl FnMut(&mut LiveInputs, M),
) {
    for _ in 0..MAX_TAKES_PER_TICK {
        match sub.take() {
            Ok(Some((msg, _info))) => take_into(inputs, msg),
            Ok(None) => break,
            Err(e) => inputs.drop_message(topic, format!("{e:?}")),
        }
    }
}

impl Robot for Ros2Robot {
    fn sense(&mut self, now_s: f64) -> Result<Sensed, HuskyError> {
        // The loop's clock, for the ingest thread's arrival stamps.
        self.shared.origin.get_or_init(|| {
            Instant::now().checked_sub(Duration::from_secs_f64(now_s.max(0.0))).unwrap_or_else(Instant::now)
        });
        // Never wait for the ingest thread: when it holds the inputs, this cycle gets the last
        // pose and scan again, and the frame waits for the next.
        let mut take = |inputs: &mut LiveInputs| {
            self.robot_offset_ns = inputs.robot_now_ns(0.0);
            inputs.take_sensed()
        };
        let mut sensed = match self.shared.inputs.try_lock() {
            Ok(mut inputs) => take(&mut inputs),
            Err(std::sync::TryLockError::Poisoned(p)) => take(&mut p.into_inner()),
            Err(std::sync::TryLockError::WouldBlock) => {
                Sensed { frame: None, dropped: Vec::new(), ..self.last.clone() }
            }
        };
        self.last = Sensed { frame: None, dropped: Vec::new(), ..sensed.clone() };
        sensed.dropped.append(&mut self.command.failed);
        sensed.stop_requested = self.stop.as_ref().is_some_and(|s| s.load(Ordering::SeqCst));
        Ok(sensed)
    }

    fn command(&mut self, now_s: f64, command: Twist2) -> Result<(), HuskyError> {
        let msg = if self.stamped {
            // On the robot's clock once it is known, the system clock before.
            let stamp =
                self.robot_offset_ns.map(|offset| (now_s.max(0.0) * 1e9) as i128 + offset).unwrap_or_else(|| {
                    std::time::SystemTime::now()
                        .duration_since(std::time::UNIX_EPOCH)
                        .map_or(0, |d| d.as_nanos() as i128)
                });
            Outgoing::Stamped(TwistStamped::from_twist2(&command, Header::new(stamp.max(0) as u64, COMMAND_FRAME_ID)))
        } else {
            Outgoing::Plain(Twist::from_twist2(&command))
        };
        // Never waits on DDS, never ends the run ([`CommandWrites::put`]).
        self.command.put(msg);
        Ok(())
    }

    fn stop(&mut self, now_s: f64, repeat_s: f64) -> Result<(), HuskyError> {
        // Best-effort subscribers may miss one message: repeat the stop every 50 ms. Each
        // goes through the writer's slot, so a stalled reader delays it but no older command
        // can follow it.
        self.command(now_s, Twist2::ZERO)?;
        let start = std::time::Instant::now();
        let repeat = std::time::Duration::from_secs_f64(repeat_s.clamp(0.0, 10.0));
        while start.elapsed() < repeat {
            std::thread::sleep(std::time::Duration::from_millis(50));
            self.command(now_s + start.elapsed().as_secs_f64(), Twist2::ZERO)?;
        }
        self.command.finish_stop(std::time::Duration::from_millis(300))
    }
}

/// The command writer thread and what its failed writes become: `cmd_vel` goes out through a
/// latest-value slot ([`LatestWriter`]), and a write that failed (a reader that does not
/// acknowledge, a full window) does not end the run: the next command replaces it, and the
/// failure is reported by the next `sense` as a dropped message on the command topic. Only a
/// last stop that cannot be written is an error.
struct CommandWrites<T: Send + 'static> {
    writer: LatestWriter<T>,
    topic: String,
    /// Failed writes since the last `sense`, at most [`MAX_FAILED_WRITES_HELD`] (a caller
    /// that never senses does not grow it without bound).
    failed: Vec<Dropped>,
}

impl<T: Send + 'static> CommandWrites<T> {
    fn new(writer: LatestWriter<T>, topic: &str) -> Self {
        CommandWrites { writer, topic: topic.to_string(), failed: Vec::new() }
    }

    /// Hands `msg` to the writer; never waits, never fails.
    fn put(&mut self, msg: T) {
        if let Err(reason) = self.writer.put(msg)
            && self.failed.len() < MAX_FAILED_WRITES_HELD
        {
            self.failed.push(Dropped { topic: self.topic.clone(), reason });
        }
    }

    /// After the last stop was put: waits up to `timeout` for it to leave (a blocked write
    /// gives up after 100 ms). Earlier failed writes do not matter once it is out; a last stop
    /// that is not out, or failed, is an error.
    fn finish_stop(&self, timeout: Duration) -> Result<(), HuskyError> {
        let flushed = self.writer.flush(timeout);
        let topic = self.topic.clone();
        match (flushed, self.writer.take_error()) {
            (true, None) => Ok(()),
            (true, Some(reason)) => Err(HuskyError::Ros2 { topic, reason: format!("the last stop failed: {reason}") }),
            (false, _) => Err(HuskyError::Ros2 {
                topic,
                reason: format!(
                    "the last stop was still being written {} ms on (a reader that does not acknowledge)",
                    timeout.as_millis()
                ),
            }),
        }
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

/// A subscription to `topic` with `qos`, its type named as ROS 2 names it (what a node of ours
/// on the same DDS domain uses: `vltgs sim-robot`'s simulated Husky is one).
pub fn subscribe<M>(node: &mut Node, topic: &str, qos: QosProfile) -> Result<Subscription<M>, HuskyError>
where
    M: RosMessage + DeserializeOwned + 'static,
{
    let t = topic_of::<M>(node, topic, &qos)?;
    node.create_subscription(&t, Some(qos)).map_err(|e| ros2_error(topic, e))
}

/// A publisher on `topic` with `qos`, its type named as ROS 2 names it.
pub fn advertise<M: RosMessage + Serialize>(
    node: &mut Node,
    topic: &str,
    qos: QosProfile,
) -> Result<Publisher<M>, HuskyError> {
    let t = topic_of::<M>(node, topic, &qos)?;
    node.create_publisher(&t, Some(qos)).map_err(|e| ros2_error(topic, e))
}

/// The error of a failed DDS call on `topic` (or any other entity named so).
pub fn ros2_error(topic: &str, e: impl fmt::Debug) -> HuskyError {
    HuskyError::Ros2 { topic: topic.to_string(), reason: format!("{e:?}") }
}

/// The error of a DDS participant that could not be created on `domain_id`.
pub fn participant_error(domain_id: u16, e: impl fmt::Debug) -> HuskyError {
    HuskyError::Ros2 { topic: format!("participant (domain {domain_id})"), reason: format!("{e:?}") }
}

#[cfg(test)]
mod command_tests {
    use super::*;
    use std::sync::atomic::AtomicUsize;

    #[test]
    fn failed_writes_are_reported_not_fatal_and_only_a_failed_last_stop_is_an_error() {
        // Every write fails until `heal` is set.
        let heal = Arc::new(AtomicBool::new(false));
        let written = Arc::new(AtomicUsize::new(0));
        let (h, w) = (heal.clone(), written.clone());
        let writer = LatestWriter::spawn("test-cmd", move |_: u32| {
            if h.load(Ordering::SeqCst) {
                w.fetch_add(1, Ordering::SeqCst);
                Ok(())
            } else {
                Err("reader window full".to_string())
            }
        })
        .unwrap();
        let mut c = CommandWrites::new(writer, "/cmd_vel");
        for k in 0..200 {
            c.put(k);
            std::thread::sleep(Duration::from_millis(1));
        }
        assert!(!c.failed.is_empty() && c.failed.len() <= MAX_FAILED_WRITES_HELD, "{}", c.failed.len());
        assert!(c.failed.iter().all(|d| d.topic == "/cmd_vel" && d.reason.contains("window full")));
        // A last stop that fails is an error naming the topic.
        c.put(0);
        let e = c.finish_stop(Duration::from_millis(300)).unwrap_err().to_string();
        assert!(e.contains("/cmd_vel") && e.contains("last stop failed"), "{e}");
        // Once the reader recovers, the stop goes out and earlier failures do not matter.
        heal.store(true, Ordering::SeqCst);
        c.failed.clear();
        c.put(0);
        c.finish_stop(Duration::from_millis(300)).unwrap();
        assert!(written.load(Ordering::SeqCst) >= 1);
    }

    #[test]
    fn a_stop_still_being_written_is_an_error() {
        let writer = LatestWriter::spawn("test-cmd", |_: u32| {
            std::thread::sleep(Duration::from_millis(400));
            Ok(())
        })
        .unwrap();
        let mut c = CommandWrites::new(writer, "/cmd_vel");
        c.put(0);
        let e = c.finish_stop(Duration::from_millis(50)).unwrap_err().to_string();
        assert!(e.contains("still being written 50 ms on"), "{e}");
    }
}
