//! A stream of packets → scans (one revolution each).

use vltgs_core::PointCloud;

use super::{Decoder, Packet};
use crate::Result;

/// One revolution of a stream of packets.
#[derive(Debug, Clone, PartialEq)]
pub struct Scan {
    /// The first packet's time, nanoseconds since the epoch; point times are relative to it.
    pub stamp_ns: u64,
    /// Packets in the scan.
    pub packets: usize,
    /// The points.
    pub cloud: PointCloud,
}

/// Cuts a stream of `(stamp_ns, payload)` data packets into revolutions: a scan ends before the
/// packet whose first azimuth is below the previous packet's (the 0° crossing), as the ROS
/// drivers group whole packets. Points keep the ring, and times relative to their scan's first
/// packet. A scan that is not a whole revolution (the first and last of a capture) is kept.
pub fn split_revolutions(packets: &[(u64, &[u8])], decoder: &Decoder) -> Result<Vec<Scan>> {
    let mut scans = Vec::new();
    let mut points = Vec::new();
    let mut start: Option<(u64, usize)> = None;
    let mut previous_azimuth = None;
    for (i, &(stamp_ns, bytes)) in packets.iter().enumerate() {
        let packet = Packet::parse(bytes)?;
        let azimuth = packet.azimuth(0);
        if previous_azimuth.is_some_and(|p| azimuth < p)
            && let Some((t0, first)) = start.take()
        {
            scans.push(Scan { stamp_ns: t0, packets: i - first, cloud: PointCloud::new(std::mem::take(&mut points)) });
        }
        previous_azimuth = Some(azimuth);
        let (t0, _) = *start.get_or_insert((stamp_ns, i));
        let dt = (stamp_ns as f64 - t0 as f64) * 1e-9;
        decoder.decode(bytes, dt, &mut points)?;
    }
    if let Some((t0, first)) = start {
        scans.push(Scan { stamp_ns: t0, packets: packets.len() - first, cloud: PointCloud::new(points) });
    }
    Ok(scans)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::velodyne::{BLOCKS, Model, PACKET_BYTES};

    fn packet(azimuth0: u16) -> Vec<u8> {
        let mut d = vec![0u8; PACKET_BYTES];
        for b in 0..BLOCKS {
            d[b * 100] = 0xFF;
            d[b * 100 + 1] = 0xEE;
            let a = (azimuth0 as usize + b * 40) % 36_000;
            d[b * 100 + 2..b * 100 + 4].copy_from_slice(&(a as u16).to_le_bytes());
            d[b * 100 + 4] = 100; // one return per block, 0.2 m
        }
        d[1204] = 0x37;
        d[1205] = Model::Vlp16.product_id();
        d
    }

    #[test]
    fn cuts_at_the_zero_crossing() {
        // packets every 4.8 degrees from 300 degrees: 13 to the crossing, then 75 per turn
        let bytes: Vec<Vec<u8>> = (0..100u64).map(|i| packet(((30_000 + i * 480) % 36_000) as u16)).collect();
        let stream: Vec<(u64, &[u8])> =
            bytes.iter().enumerate().map(|(i, b)| (1_000 + i as u64 * 1_000_000, b.as_slice())).collect();
        let scans = split_revolutions(&stream, &Decoder::auto()).unwrap();
        assert_eq!(scans.iter().map(|s| s.packets).collect::<Vec<_>>(), [13, 75, 12]);
        assert_eq!(scans[1].stamp_ns, 1_000 + 13 * 1_000_000);
        assert_eq!(scans[1].cloud.len(), 75 * 12);
        // times restart at each scan
        assert_eq!(scans[1].cloud.points()[0].time, 0.0);
        // the last return: packet 74 of the scan, block 11
        let last = f64::from(scans[1].cloud.points().last().unwrap().time);
        assert!((last - (0.074 + 11.0 * 110.592e-6)).abs() < 1e-6, "{last}");
        assert!(split_revolutions(&[], &Decoder::auto()).unwrap().is_empty());
    }
}
