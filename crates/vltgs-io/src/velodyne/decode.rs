//! One data packet → points.

use vltgs_core::LidarPoint;

use super::{BLOCKS, FIRING_SEQUENCE_US, FIRING_US, Model, Packet, ReturnMode, WHAT};
use crate::{IoError, Result};

/// The widest azimuth step between two firing sequences taken as rotation, hundredths of a
/// degree. At the fastest spin (1200 rpm) a VLP-16 block spans 0.8°; a wider step is the sensor
/// jumping over the azimuths its field-of-view setting leaves out, not rotation to interpolate.
const MAX_GAP_CENTIDEG: u16 = 150;

/// Decodes data packets, with the model from each packet's product id or a fixed one.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Decoder {
    model: Option<Model>,
}

impl Decoder {
    /// Takes each packet's model from its product-id byte (an unsupported id is an error).
    pub fn auto() -> Self {
        Self { model: None }
    }

    /// Decodes every packet as `model`, whatever its product-id byte says (some firmware and
    /// some captures carry a wrong one).
    pub fn with_model(model: Model) -> Self {
        Self { model: Some(model) }
    }

    /// The model used for `packet`.
    pub fn model_of(&self, packet: &Packet<'_>) -> Result<Model> {
        match self.model {
            Some(m) => Ok(m),
            None => Model::from_product_id(packet.product_id()).ok_or_else(|| {
                IoError::invalid(
                    WHAT,
                    format!(
                        "product id {:#04x} is not a supported model (0x22 VLP-16, 0x28 VLP-32C); \
                         if the sensor is one of them, name the model",
                        packet.product_id()
                    ),
                )
            }),
        }
    }

    /// Appends the returns of one packet to `out`. `time_s` is the packet's time relative to the
    /// scan's stamp, seconds; each point's time adds its firing's offset in the packet.
    pub fn decode(&self, bytes: &[u8], time_s: f64, out: &mut Vec<LidarPoint>) -> Result<()> {
        let packet = Packet::parse(bytes)?;
        let model = self.model_of(&packet)?;
        decode_packet(&packet, model, time_s, out);
        Ok(())
    }
}

/// Per-model firing layout of a data block.
struct Layout {
    /// Time one block covers, µs.
    block_us: f64,
    /// Laser id and firing offset from the block's first firing (µs) of record `k`.
    firing: fn(usize) -> (usize, f64),
}

fn layout(model: Model) -> Layout {
    match model {
        // two firing sequences of the 16 lasers, one after the other (manual §9.4)
        Model::Vlp16 => Layout {
            block_us: 2.0 * FIRING_SEQUENCE_US,
            firing: |k| (k % 16, (k / 16) as f64 * FIRING_SEQUENCE_US + (k % 16) as f64 * FIRING_US),
        },
        // one sequence, lasers 2i and 2i+1 fire together
        Model::Vlp32c => Layout { block_us: FIRING_SEQUENCE_US, firing: |k| (k, (k / 2) as f64 * FIRING_US) },
    }
}

fn decode_packet(packet: &Packet<'_>, model: Model, time_s: f64, out: &mut Vec<LidarPoint>) {
    let lasers = model.lasers();
    let resolution = model.distance_resolution_m();
    let Layout { block_us, firing } = layout(model);
    let dual = packet.return_mode() == ReturnMode::Dual;
    // in dual mode blocks 2i and 2i+1 hold two returns of the same firings
    let step = if dual { 2 } else { 1 };
    let records = if model == Model::Vlp16 { 32 } else { lasers.len() };
    let mut gap = 0u16;
    for b in 0..BLOCKS {
        let azimuth = packet.azimuth(b);
        if let Some(next) = (b + step < BLOCKS).then(|| packet.azimuth(b + step)) {
            let g = ((36_000 + u32::from(next) - u32::from(azimuth)) % 36_000) as u16;
            // the last block(s) keep the step before them: the rotation speed barely changes
            if g <= MAX_GAP_CENTIDEG {
                gap = g;
            }
        }
        let block_start_us = (b / step) as f64 * block_us;
        for k in 0..records {
            let (raw, reflectivity) = packet.record(b, k);
            if raw == 0 || (dual && b % 2 == 1 && packet.record(b - 1, k).0 == raw) {
                continue;
            }
            let (laser_id, offset_us) = firing(k);
            let laser = &lasers[laser_id];
            let azimuth_deg =
                f64::from(azimuth) * 0.01 + f64::from(gap) * 0.01 * offset_us / block_us + laser.azimuth_offset_deg;
            let (sin_a, cos_a) = azimuth_deg.to_radians().sin_cos();
            let (sin_e, cos_e) = laser.elevation_deg.to_radians().sin_cos();
            let r = f64::from(raw) * resolution;
            out.push(LidarPoint {
                x: (r * cos_e * cos_a) as f32,
                y: (-r * cos_e * sin_a) as f32,
                z: (r * sin_e) as f32,
                intensity: f32::from(reflectivity),
                ring: Some(laser.ring),
                time: (time_s + (block_start_us + offset_us) * 1e-6) as f32,
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::velodyne::{BLOCK_BYTES, PACKET_BYTES};

    /// A packet with every block at `azimuth0 + b * step` (dual: pairs share an azimuth) and
    /// every record at `raw` except where `f` says otherwise.
    fn packet(model: Model, mode: u8, azimuth0: u16, step: u16, f: impl Fn(usize, usize) -> u16) -> Vec<u8> {
        let mut d = vec![0u8; PACKET_BYTES];
        for b in 0..BLOCKS {
            let at = b * BLOCK_BYTES;
            d[at] = 0xFF;
            d[at + 1] = 0xEE;
            let idx = if mode == 0x39 { b / 2 } else { b } as u16;
            d[at + 2..at + 4].copy_from_slice(&((azimuth0 + idx * step) % 36_000).to_le_bytes());
            for k in 0..32 {
                d[at + 4 + 3 * k..at + 6 + 3 * k].copy_from_slice(&f(b, k).to_le_bytes());
                d[at + 6 + 3 * k] = k as u8;
            }
        }
        d[1204] = mode;
        d[1205] = model.product_id();
        d
    }

    #[test]
    fn vlp16_geometry_ring_and_time() {
        // 5 m everywhere, blocks 0.4 degrees apart starting at azimuth 90 degrees
        let bytes = packet(Model::Vlp16, 0x37, 9_000, 40, |_, _| 2_500);
        let mut pts = Vec::new();
        Decoder::auto().decode(&bytes, 0.5, &mut pts).unwrap();
        assert_eq!(pts.len(), 12 * 32);
        // block 0, laser 0: -15 degrees, azimuth 90 (clockwise) = to the right = -y
        let p = pts[0];
        assert!((p.range() - 5.0).abs() < 1e-5);
        assert!(p.x.abs() < 1e-5 && (p.y + 5.0 * 15f32.to_radians().cos()).abs() < 1e-5, "{p:?}");
        assert!((p.z + 5.0 * 15f32.to_radians().sin()).abs() < 1e-5);
        assert_eq!(p.ring, Some(0));
        assert_eq!(p.time, 0.5);
        // record 17 = second sequence, laser 1 (+1 degree, ring 8): 55.296 + 2.304 us later, and
        // the azimuth moved by that share of the 0.4-degree block step
        let q = pts[17];
        assert_eq!(q.ring, Some(8));
        assert!((f64::from(q.time) - (0.5 + 57.6e-6)).abs() < 1e-7);
        let az = f64::from(-q.y).atan2(f64::from(q.x)).to_degrees();
        assert!((az - (90.0 + 0.4 * 57.6 / 110.592)).abs() < 1e-4, "{az}");
        // the last block keeps the step before it, and starts 11 blocks later
        let last = pts[11 * 32];
        assert!((f64::from(last.time) - (0.5 + 11.0 * 110.592e-6)).abs() < 1e-7);
    }

    #[test]
    fn vlp32c_pairs_fire_together_with_their_offsets() {
        let bytes = packet(Model::Vlp32c, 0x37, 0, 20, |_, _| 2_500);
        let mut pts = Vec::new();
        Decoder::auto().decode(&bytes, 0.0, &mut pts).unwrap();
        assert_eq!(pts.len(), 12 * 32);
        // 4 mm steps: 2500 = 10 m
        assert!((pts[0].range() - 10.0).abs() < 1e-4);
        // lasers 0 and 1 fire together; laser 1 has azimuth offset -4.2 degrees
        assert_eq!(pts[0].time, pts[1].time);
        assert!((f64::from(pts[2].time) - 2.304e-6).abs() < 1e-9);
        let az = |p: &LidarPoint| f64::from(-p.y).atan2(f64::from(p.x)).to_degrees();
        assert!((az(&pts[0]) - 1.4).abs() < 1e-4, "{}", az(&pts[0]));
        assert!((az(&pts[1]) + 4.2).abs() < 1e-4, "{}", az(&pts[1]));
        assert_eq!(pts[0].ring, Some(0));
        assert_eq!(pts[29].ring, Some(31));
    }

    #[test]
    fn dual_return_drops_repeated_second_returns() {
        // odd blocks repeat the even block's distance except for record 3
        let bytes = packet(Model::Vlp16, 0x39, 100, 40, |b, k| if b % 2 == 1 && k == 3 { 3_000 } else { 2_000 });
        let mut pts = Vec::new();
        Decoder::auto().decode(&bytes, 0.0, &mut pts).unwrap();
        assert_eq!(pts.len(), 6 * 32 + 6);
        // the two returns of a pair share the firing time
        assert_eq!(pts[3].time, pts[32].time);
        // no returns at all: nothing
        let empty = packet(Model::Vlp16, 0x38, 0, 40, |_, _| 0);
        pts.clear();
        Decoder::auto().decode(&empty, 0.0, &mut pts).unwrap();
        assert!(pts.is_empty());
    }

    #[test]
    fn bad_packets_are_named_errors() {
        let good = packet(Model::Vlp16, 0x37, 0, 40, |_, _| 1);
        let mut pts = Vec::new();
        let err = |bytes: &[u8], d: Decoder| d.decode(bytes, 0.0, &mut Vec::new()).unwrap_err().to_string();
        assert!(err(&good[..512], Decoder::auto()).contains("512 bytes"));
        let mut bad = good.clone();
        bad[300] = 0;
        assert!(err(&bad, Decoder::auto()).contains("block 3"));
        let mut bad = good.clone();
        bad[1204] = 0;
        assert!(err(&bad, Decoder::auto()).contains("return-mode"));
        let mut hdl = good.clone();
        hdl[1205] = 0x21;
        assert!(err(&hdl, Decoder::auto()).contains("0x21"));
        Decoder::with_model(Model::Vlp16).decode(&hdl, 0.0, &mut pts).unwrap();
        assert_eq!(pts.len(), 12 * 32);
        let mut bad = good;
        bad[2..4].copy_from_slice(&36_000u16.to_le_bytes());
        assert!(err(&bad, Decoder::auto()).contains("azimuth"));
    }
}
