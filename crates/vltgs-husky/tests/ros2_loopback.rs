//! A fake Husky and `Ros2Robot` as two DDS participants in one process, on loopback only and
//! on private domain ids: the fake robot publishes odometry and small PointCloud2 scans on its
//! own clock and listens on `cmd_vel`; the loop's side must see the scans and odometry as
//! frames and its commands must arrive as the profile's message type.
#![cfg(feature = "ros2")]

mod common;
use common::ros2::{LOOPBACK, node, publisher, subscription};

use std::thread;
use std::time::{Duration, Instant};

use ros2_client::{Node, Publisher, Subscription};
use serde::de::DeserializeOwned;
use vltgs_core::{LidarPoint, PointCloud, Pose2, Twist2};
use vltgs_husky::ros2::{COMMAND_FRAME_ID, Ros2Robot};
use vltgs_husky::{Profile, Robot, SensorFrame};
use vltgs_io::msg::{Header, Odometry, PointCloud2, Twist, TwistStamped};

/// The fake robot's clock starts far from the loop's (a robot up for ~11 days).
const ROBOT_T0_NS: u64 = 1_000_000_000_000_000;
const DEADLINE: Duration = Duration::from_secs(15);
const PERIOD: Duration = Duration::from_millis(50);

/// A 4-point scan whose first point encodes its index, so scans can be told apart.
fn scan(i: usize) -> PointCloud {
    let x = 2.0 + i as f32;
    PointCloud::new(vec![
        LidarPoint::xyz(x, 0.0, 0.1),
        LidarPoint::xyz(0.0, 3.0, 0.2),
        LidarPoint::xyz(-4.0, 0.0, 0.3),
        LidarPoint::xyz(0.0, -5.0, 0.4),
    ])
}

fn pose(k: usize) -> Pose2 {
    Pose2::new(0.025 * k as f64, 0.0, 0.001 * k as f64)
}

const DRIVEN: Twist2 = Twist2 { v: 0.5, omega: 0.02 };
const COMMAND: Twist2 = Twist2 { v: 0.3, omega: -0.2 };

/// Runs the fake robot at 20 Hz (odometry every tick, a scan every other) and the loop's side
/// until `received` returns a command and a frame has arrived; returns the frame, the last
/// pose published, and what `received` returned.
fn exchange<C>(
    domain: u16,
    profile: &Profile,
    mut received: impl FnMut() -> Option<C>,
    mut fake: Node,
) -> (SensorFrame, Pose2, C, Ros2Robot)
where
    C: std::fmt::Debug,
{
    let odom: Publisher<Odometry> = publisher(&mut fake, &profile.topics.odometry, true);
    let lidar: Publisher<PointCloud2> = publisher(&mut fake, &profile.topics.lidar, false);
    let mut robot = Ros2Robot::connect(profile, domain, Some(&LOOPBACK)).unwrap();
    let start = Instant::now();
    let (mut frame, mut command, mut last_pose) = (None, None, Pose2::IDENTITY);
    let mut k = 0;
    while frame.is_none() || command.is_none() {
        assert!(
            start.elapsed() < DEADLINE,
            "no frame or command within {DEADLINE:?}: received {:?} (lidar, odometry, camera, gps), frame {}, command {command:?}",
            robot.received(),
            frame.is_some(),
        );
        let t = ROBOT_T0_NS + k as u64 * PERIOD.as_nanos() as u64;
        last_pose = pose(k);
        odom.publish(Odometry::from_planar(Header::new(t, "odom"), "base_link", &last_pose, &DRIVEN)).unwrap();
        if k % 2 == 0 {
            lidar.publish(PointCloud2::from_cloud(&scan(k / 2), Header::new(t, "velodyne"))).unwrap();
        }
        thread::sleep(Duration::from_millis(5));
        let now_s = start.elapsed().as_secs_f64();
        let sensed = robot.sense(now_s).unwrap();
        if sensed.frame.is_some() {
            frame = sensed.frame;
        }
        robot.command(now_s, COMMAND).unwrap();
        // Commands before the first frame are drained; the one kept was sent after the
        // robot's clock was known.
        let newest = received();
        if frame.is_some() && command.is_none() {
            command = newest;
        }
        k += 1;
        thread::sleep(PERIOD.saturating_sub(Duration::from_millis(5)));
    }
    (frame.unwrap(), last_pose, command.unwrap(), robot)
}

fn check_frame(frame: &SensorFrame, robot: &mut Ros2Robot, last_pose: Pose2) {
    assert_eq!(frame.scans.len(), 3, "the generator's three scans");
    // Consecutive scans, in order, with their points intact.
    let first: Vec<f32> = frame.scans.iter().map(|s| s.points()[0].x).collect();
    assert_eq!(first[1] - first[0], 1.0, "consecutive scans, oldest first: {first:?}");
    assert_eq!(first[2] - first[1], 1.0, "consecutive scans, oldest first: {first:?}");
    let i = (first[0] - 2.0) as usize;
    let sent = scan(i);
    assert_eq!(frame.scans[0].len(), 4);
    for (got, want) in frame.scans[0].points().iter().zip(sent.points()) {
        assert_eq!((got.x, got.y, got.z), (want.x, want.y, want.z));
    }
    assert!(!frame.velocities.is_empty() && frame.velocities.len() <= 10, "{:?}", frame.velocities);
    for v in &frame.velocities {
        assert!((v.v - DRIVEN.v).abs() < 1e-9 && (v.omega - DRIVEN.omega).abs() < 1e-9, "{v:?}");
    }
    // The frame's pose is the odometry at its newest scan (scan j published with pose 2j), or
    // the tick before when the 10 Hz decimation of the 20 Hz odometry kept odd ticks.
    let k = 2 * (i + 2);
    let p = frame.odom_from_robot;
    let near = |want: Pose2| (p.x - want.x).abs() < 1e-9 && (p.theta - want.theta).abs() < 1e-9;
    assert!(near(pose(k)) || near(pose(k - 1)), "{p:?} vs {:?}", pose(k));
    // The robot's clock is mapped onto the loop's: the frame is stamped in this run's seconds.
    assert!(frame.stamp_s > -1.0 && frame.stamp_s < DEADLINE.as_secs_f64(), "stamp {} s", frame.stamp_s);
    // And `sense` keeps reporting the newest odometry.
    let sensed = robot.sense(DEADLINE.as_secs_f64()).unwrap();
    assert!(sensed.odom_from_robot.x >= last_pose.x - 0.2 && sensed.odom_from_robot.x <= last_pose.x + 1e-9);
    assert!(sensed.scan.is_some() && !sensed.finished);
}

/// The newest message waiting, draining the others.
fn newest<M: DeserializeOwned + 'static>(sub: &Subscription<M>) -> Option<M> {
    let mut last = None;
    while let Some((m, _)) = sub.take().unwrap() {
        last = Some(m);
    }
    last
}

#[test]
fn twist_commands_and_frames_over_loopback() {
    let domain = 87;
    let profile = Profile::default();
    assert!(!profile.topics.command_stamped);
    let mut fake = node(domain, "fake_husky");
    let cmd: Subscription<Twist> = subscription(&mut fake, &profile.topics.command);
    let (frame, last_pose, twist, mut robot) = exchange(domain, &profile, || newest(&cmd), fake);
    assert_eq!(twist.to_twist2(), COMMAND);
    check_frame(&frame, &mut robot, last_pose);
}

#[test]
fn twist_stamped_commands_over_loopback() {
    let domain = 88;
    let profile =
        Profile::from_toml_str("[topics]\ncommand_stamped = true\ncommand = \"/a200_0000/cmd_vel\"\n").unwrap();
    let mut fake = node(domain, "fake_husky");
    let cmd: Subscription<TwistStamped> = subscription(&mut fake, &profile.topics.command);
    let (frame, _, stamped, _robot) = exchange(domain, &profile, || newest(&cmd), fake);
    assert_eq!(stamped.twist.to_twist2(), COMMAND);
    assert_eq!(stamped.header.frame_id, COMMAND_FRAME_ID);
    // Stamped on the robot's clock, not the loop's.
    let t = stamped.header.stamp.as_nanos();
    assert!(t > ROBOT_T0_NS - 2_000_000_000 && t < ROBOT_T0_NS + DEADLINE.as_nanos() as u64 * 2, "stamp {t}");
    assert_eq!(frame.scans.len(), 3);
}

#[test]
fn a_topic_ros_cannot_name_is_an_error_naming_it() {
    let profile = Profile::from_toml_str("[topics]\nlidar = \"/velodyne points\"\n").unwrap();
    let err = Ros2Robot::connect(&profile, 89, Some(&LOOPBACK)).unwrap_err();
    assert!(matches!(&err, vltgs_husky::HuskyError::Ros2 { topic, .. } if topic == "/velodyne points"), "{err}");
    assert!(err.to_string().contains("/velodyne points"), "{err}");
}
