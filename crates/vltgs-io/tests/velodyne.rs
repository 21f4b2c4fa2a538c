//! rosbag2 SQLite bags and Velodyne packets against real files (see shared/realdata/README.md):
//! TIER IV nebula's decoder test bags (VLP-16 dual return, VLP-32C strongest) and their
//! decoded ground-truth clouds, and raw VLP-16 / VLP-32 UDP captures.

mod common;

use common::realdata;
use vltgs_core::LidarPoint;
use vltgs_io::msg::VelodyneScan;
use vltgs_io::pcd::Pcd;
use vltgs_io::velodyne::{Decoder, Model, read_pcap, split_revolutions};
use vltgs_io::{Recording, SyncConfig, TopicMap};

const VLP16_BAG: &str = "tier4_nebula/vlp16/1673400471837873222";
const VLP16_PCD: &str = "tier4_nebula/vlp16/1673400472138016708.pcd";
const VLP32_BAG: &str = "tier4_nebula/vlp32/1713492677464078412";
const VLP32_PCD: &str = "tier4_nebula/vlp32/1713492677464078412.pcd";

fn scans(rec: &Recording) -> Vec<VelodyneScan> {
    let topic = rec.channels().unwrap()[0].topic.clone();
    rec.read_topic::<VelodyneScan>(&topic).unwrap().into_iter().map(|(_, m)| m).collect()
}

#[test]
fn db3_bags_open_as_directory_file_or_metadata() {
    let Some(dir) = realdata(VLP16_BAG) else { return };
    let db3 = dir.join("1673400471837873222_0.db3");
    for path in [dir.clone(), db3, dir.join("metadata.yaml")] {
        let rec = Recording::open(&path).unwrap();
        assert_eq!(rec.storage(), "sqlite3");
        let ch = rec.channels().unwrap();
        assert_eq!(ch.len(), 1);
        assert_eq!(
            (ch[0].topic.as_str(), ch[0].schema_name.as_str()),
            ("/velodyne_packets", "velodyne_msgs/msg/VelodyneScan")
        );
        assert_eq!(ch[0].message_count, 4);
        let s = scans(&rec);
        assert_eq!(s.iter().map(|m| m.packets.len()).collect::<Vec<_>>(), [151, 151, 151, 150]);
        assert!(s.iter().all(|m| m.header.frame_id == "velodyne"));
        // messages come in timestamp order, each packet a dual-return VLP-16 one
        let log: Vec<u64> = rec.messages().unwrap().map(|m| m.unwrap().log_time_ns()).collect();
        assert!(log.windows(2).all(|w| w[0] < w[1]) && log[0] == 1_673_400_471_837_873_222);
        assert!(s[0].packets.iter().all(|p| p.data[1204] == 0x39 && p.data[1205] == 0x22));
    }
    let Some(dir32) = realdata(VLP32_BAG) else { return };
    let rec = Recording::open(&dir32).unwrap();
    assert_eq!(rec.channels().unwrap()[0].message_count, 5);
    assert_eq!(rec.channels().unwrap()[0].topic, "/sensing/lidar/front/velodyne_packets");
}

/// Points with nebula's range limits (0.3 m < r < 300 m), in decode order.
fn in_nebula_range(points: &[LidarPoint]) -> Vec<LidarPoint> {
    points.iter().copied().filter(|p| p.range() > 0.3001 && p.range() < 300.0).collect()
}

/// Our points of every scan of a bag, one stream.
fn decoded(rec: &Recording) -> Vec<LidarPoint> {
    scans(rec).iter().flat_map(|s| in_nebula_range(s.to_cloud().unwrap().points())).collect()
}

fn truth_xyz(pcd: &Pcd) -> Vec<[f64; 3]> {
    let (x, y, z) = (pcd.field("x").unwrap(), pcd.field("y").unwrap(), pcd.field("z").unwrap());
    (0..x.len()).map(|i| [x[i], y[i], z[i]]).collect()
}

/// Point-by-point figures of a ground-truth cloud against our stream, walked in order from the
/// point nearest the first truth point.
#[derive(Debug)]
struct Match {
    start: usize,
    /// Largest range, height and position differences, metres; azimuth, degrees.
    max_range: f64,
    max_z: f64,
    max_azimuth_deg: f64,
    max_position: f64,
    within_1mm: usize,
}

fn walk(ours: &[LidarPoint], truth: &[[f64; 3]]) -> Match {
    let xyz = |p: &LidarPoint| [f64::from(p.x), f64::from(p.y), f64::from(p.z)];
    let dist =
        |a: [f64; 3], b: &[f64; 3]| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
    let start = (0..ours.len())
        .min_by(|&a, &b| dist(xyz(&ours[a]), &truth[0]).total_cmp(&dist(xyz(&ours[b]), &truth[0])))
        .unwrap();
    assert!(ours.len() >= start + truth.len(), "{} of ours from {start}, {} in the truth", ours.len(), truth.len());
    let mut m = Match { start, max_range: 0.0, max_z: 0.0, max_azimuth_deg: 0.0, max_position: 0.0, within_1mm: 0 };
    for (p, t) in ours[start..].iter().zip(truth) {
        let o = xyz(p);
        let r = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        let az = |v: [f64; 3]| v[1].atan2(v[0]).to_degrees();
        m.max_range = m.max_range.max((r(o) - r(*t)).abs());
        m.max_z = m.max_z.max((o[2] - t[2]).abs());
        m.max_azimuth_deg = m.max_azimuth_deg.max(((az(o) - az(*t) + 540.0) % 360.0 - 180.0).abs());
        let d = dist(o, t);
        m.max_position = m.max_position.max(d);
        m.within_1mm += usize::from(d < 1e-3);
    }
    m
}

/// nebula's own decoding of this bag (its test's ground truth) differs from the manual's in
/// azimuth only: it does not interpolate the last block of a packet, and gives the second
/// block of a dual-return pair the next pair's azimuth. So: ranges, heights, rings and
/// intensities point for point; azimuths within one block step (0.4° at 10 Hz).
#[test]
fn vlp16_matches_nebula_ground_truth() {
    let (Some(dir), Some(pcd)) = (realdata(VLP16_BAG), realdata(VLP16_PCD)) else { return };
    let rec = Recording::open(&dir).unwrap();
    let pcd = Pcd::read(&pcd).unwrap();
    let truth = truth_xyz(&pcd);
    let ours = decoded(&rec);
    let m = walk(&ours, &truth);
    println!("VLP-16: {} truth points, {} decoded, {m:?}", truth.len(), ours.len());
    assert_eq!(truth.len(), 14_831);
    assert!(m.max_range < 5e-5 && m.max_z < 5e-5, "{m:?}");
    assert!(m.max_azimuth_deg < 0.41, "{m:?}");
    assert!(m.within_1mm >= 12_500, "{m:?}");
    let (ring, intensity) = (pcd.field("channel").unwrap(), pcd.field("intensity").unwrap());
    for (i, p) in ours[m.start..m.start + truth.len()].iter().enumerate() {
        assert_eq!(p.ring, Some(ring[i] as u16), "point {i}");
        assert_eq!(f64::from(p.intensity), intensity[i], "point {i}");
    }
}

/// The VLP-32C's ground truth is the first message's 76 packets. nebula interpolates each
/// laser's azimuth by its index, where the manual fires lasers in pairs (§8.1): azimuths differ
/// by up to 15.5 firings' rotation (0.13° at 10 Hz). Its last packet holds the jump from the end
/// of the sensor's field-of-view setting (90°) to its start (270°), across which nebula
/// interpolates too: that packet is left out of the comparison.
#[test]
fn vlp32c_matches_nebula_ground_truth() {
    let (Some(dir), Some(pcd)) = (realdata(VLP32_BAG), realdata(VLP32_PCD)) else { return };
    let rec = Recording::open(&dir).unwrap();
    let truth = truth_xyz(&Pcd::read(&pcd).unwrap());
    let first = scans(&rec).swap_remove(0);
    let all_but_last = VelodyneScan { packets: first.packets[..first.packets.len() - 1].to_vec(), ..first.clone() };
    let n = in_nebula_range(all_but_last.to_cloud().unwrap().points()).len();
    let ours = decoded(&rec);
    let m = walk(&ours, &truth[..n]);
    println!("VLP-32C: {} truth points, {n} compared, {} decoded, {m:?}", truth.len(), ours.len());
    assert_eq!((truth.len(), m.start), (26_216, 0));
    assert!(m.max_range < 5e-5 && m.max_z < 5e-5, "{m:?}");
    assert!(m.max_azimuth_deg < 0.15, "{m:?}");
}

/// A recording whose LiDAR topic carries packets gives frames as a PointCloud2 one does: one
/// scan per VelodyneScan message, stamped by its header, with rings and times.
#[test]
fn packet_bags_give_frames() {
    let Some(dir) = realdata(VLP16_BAG) else { return };
    let rec = Recording::open(&dir).unwrap();
    let frames: Vec<_> =
        rec.frames(&TopicMap::husky(), SyncConfig::default()).unwrap().collect::<Result<_, _>>().unwrap();
    let headers: Vec<u64> = scans(&rec).iter().map(|s| s.header.stamp.as_nanos()).collect();
    assert_eq!(frames.len(), 2);
    for (i, f) in frames.iter().enumerate() {
        assert_eq!(f.scans.iter().map(|s| s.stamp_ns).collect::<Vec<_>>(), headers[i..i + 3]);
        assert!(f.velocities.is_empty() && f.odom_from_robot.is_none() && f.image.is_none());
        for s in &f.scans {
            let pts = s.value.points();
            assert!(pts.len() > 14_000, "{}", pts.len());
            assert!(pts.iter().all(|p| p.ring.is_some_and(|r| r < 16)));
            // one revolution at 10 Hz: times within the message's 0.1 s of packets
            assert!(
                pts.iter().all(|p| (0.0..0.101).contains(&p.time)),
                "{:?}",
                pts.iter().map(|p| p.time).fold(0.0, f32::max)
            );
        }
    }
}

/// The captures' factory bytes read 0x21 (the HDL-32E code), so the model is named. Their
/// packets cut into revolutions at the 0° crossing; every ring is seen and the lowest beams
/// hit the ground below the sensor.
#[test]
fn pcap_captures_decode_into_revolutions() {
    for (file, model, expected) in [
        ("velodyne_pcap/velodyne_vlp16.pcap", Model::Vlp16, [(23, 5_602), (61, 13_977)]),
        ("velodyne_pcap/velodyne_vlp32.pcap", Model::Vlp32c, [(59, 20_067), (32, 10_529)]),
    ] {
        let Some(path) = realdata(file) else { return };
        let packets = read_pcap(&path).unwrap();
        assert!(packets.iter().all(|p| p.destination_port == 2368 && p.data[1205] == 0x21));
        assert!(packets.windows(2).all(|w| w[0].stamp_ns < w[1].stamp_ns));
        let stream: Vec<(u64, &[u8])> = packets.iter().map(|p| (p.stamp_ns, p.data.as_slice())).collect();
        assert!(split_revolutions(&stream, &Decoder::auto()).unwrap_err().to_string().contains("0x21"));
        let scans = split_revolutions(&stream, &Decoder::with_model(model)).unwrap();
        let got: Vec<(usize, usize)> = scans.iter().map(|s| (s.packets, s.cloud.len())).collect();
        assert_eq!(got, expected, "{file}");
        let lasers = model.lasers().len();
        let pts = scans[1].cloud.points();
        for ring in 0..lasers as u16 {
            assert!(pts.iter().any(|p| p.ring == Some(ring)), "{file}: ring {ring}");
        }
        let low: Vec<f32> = pts.iter().filter(|p| p.ring == Some(0)).map(|p| p.z).collect();
        let below = low.iter().filter(|z| **z < 0.0).count();
        assert!(below * 10 > low.len() * 9, "{file}: {below} of {} lowest-beam returns below the sensor", low.len());
    }
    let Some(path) = realdata("tier4_nebula/vlp16/1673400472138016708.pcd") else { return };
    assert!(read_pcap(&path).unwrap_err().to_string().contains("not a pcap"));
}
