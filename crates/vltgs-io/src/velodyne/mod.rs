//! Velodyne VLP-16 and VLP-32C data packets → [`PointCloud`]s with ring and time per point,
//! from `velodyne_msgs/msg/VelodyneScan` messages of a recording or from pcap captures.
//!
//! A data packet is the 1206-byte UDP payload (port 2368 by default): 12 blocks of 100 bytes
//! (flag `0xFFEE`, azimuth in 0.01°, 32 records of distance `u16` and reflectivity `u8`), a
//! 4-byte timestamp (µs past the hour), the return-mode byte (0x37 strongest, 0x38 last, 0x39
//! dual) and the product id (0x22 VLP-16 / Puck LITE, 0x28 VLP-32C). Layout, laser tables and
//! firing timing are those of Velodyne's user manuals ([`Model::lasers`]).
//!
//! Points are in the ROS sensor frame the Velodyne drivers use (REP-103, x forward along the
//! sensor's 0° azimuth, y left, z up): with range `r`, elevation `ω` and azimuth `α` (clockwise
//! seen from above, as the sensor counts it), `x = r cos ω cos α`, `y = -r cos ω sin α`,
//! `z = r sin ω` (the manual's `X = r cos ω sin α, Y = r cos ω cos α` turned into x = Y, y = -X).
//! Each point's azimuth is the block's azimuth plus the laser's offset plus the rotation since
//! the block's first firing, interpolated over the azimuth gap to the next firing sequence
//! (manual §9.5); its time is the packet's time plus the firing's offset in the packet (§9.4).
//! Records with distance 0 (no return) are dropped, and so is the second return of a dual-return
//! pair when it repeats the first. No range limits are applied: consumers choose theirs.

mod calib;
mod decode;
#[cfg(feature = "pcap")]
mod pcap;
mod scan;

pub use calib::Laser;
pub use decode::Decoder;
#[cfg(feature = "pcap")]
pub use pcap::{PcapPacket, read_pcap};
pub use scan::{Scan, split_revolutions};

use vltgs_core::PointCloud;

use crate::{IoError, Result};

/// Bytes of a data packet's UDP payload.
pub const PACKET_BYTES: usize = crate::msg::VELODYNE_PACKET_BYTES;
/// Data blocks per packet.
pub const BLOCKS: usize = 12;
/// Bytes of one data block.
const BLOCK_BYTES: usize = 100;
/// The flag opening every data block (bytes `FF EE`).
const BLOCK_FLAG: [u8; 2] = [0xFF, 0xEE];
/// Duration of one firing sequence of every laser, µs (both models, manual §8.1).
const FIRING_SEQUENCE_US: f64 = 55.296;
/// Time between two consecutive firings within a sequence, µs.
const FIRING_US: f64 = 2.304;

const WHAT: &str = "Velodyne data packet";

/// A supported sensor model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Model {
    /// VLP-16 (also the Puck LITE): 16 lasers, two firing sequences per block, 2 mm distance steps.
    Vlp16,
    /// VLP-32C: 32 lasers fired in pairs, one firing sequence per block, 4 mm distance steps.
    Vlp32c,
}

impl Model {
    /// The model a packet's product-id byte names (`None` for others, e.g. 0x21 HDL-32E).
    pub fn from_product_id(id: u8) -> Option<Self> {
        match id {
            0x22 => Some(Self::Vlp16),
            0x28 => Some(Self::Vlp32c),
            _ => None,
        }
    }

    /// The product-id byte the model writes.
    pub fn product_id(self) -> u8 {
        match self {
            Self::Vlp16 => 0x22,
            Self::Vlp32c => 0x28,
        }
    }

    /// The model's name as Velodyne writes it.
    pub fn name(self) -> &'static str {
        match self {
            Self::Vlp16 => "VLP-16",
            Self::Vlp32c => "VLP-32C",
        }
    }

    /// The lasers by laser id (their order in a firing sequence of a data block).
    pub fn lasers(self) -> &'static [Laser] {
        match self {
            Self::Vlp16 => &calib::VLP16,
            Self::Vlp32c => &calib::VLP32C,
        }
    }

    /// Metres per unit of a record's distance (manual §9.3.1.3).
    pub fn distance_resolution_m(self) -> f64 {
        match self {
            Self::Vlp16 => 0.002,
            Self::Vlp32c => 0.004,
        }
    }
}

/// How a packet's blocks hold returns (the return-mode byte).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ReturnMode {
    /// 0x37: the strongest return of each firing.
    Strongest,
    /// 0x38: the last return of each firing.
    Last,
    /// 0x39: blocks in pairs on one azimuth, the last return then the strongest (or the second
    /// strongest when the strongest is the last).
    Dual,
}

impl ReturnMode {
    fn from_byte(b: u8) -> Option<Self> {
        match b {
            0x37 => Some(Self::Strongest),
            0x38 => Some(Self::Last),
            0x39 => Some(Self::Dual),
            _ => None,
        }
    }
}

/// A checked view of one data packet.
#[derive(Debug, Clone, Copy)]
pub struct Packet<'a> {
    data: &'a [u8; PACKET_BYTES],
    return_mode: ReturnMode,
}

impl<'a> Packet<'a> {
    /// Checks the length, every block's flag and azimuth, and the return-mode byte.
    pub fn parse(bytes: &'a [u8]) -> Result<Self> {
        let data: &[u8; PACKET_BYTES] = bytes.try_into().map_err(|_| {
            IoError::invalid(WHAT, format!("{} bytes, expected {PACKET_BYTES} (a position packet is 512)", bytes.len()))
        })?;
        for b in 0..BLOCKS {
            let flag = &data[b * BLOCK_BYTES..b * BLOCK_BYTES + 2];
            if flag != BLOCK_FLAG {
                return Err(IoError::invalid(
                    WHAT,
                    format!("block {b} starts with {:02X} {:02X}, expected FF EE", flag[0], flag[1]),
                ));
            }
        }
        let packet = Self { data, return_mode: ReturnMode::Strongest };
        if let Some(b) = (0..BLOCKS).find(|&b| packet.azimuth(b) >= 36_000) {
            return Err(IoError::invalid(WHAT, format!("block {b} azimuth {} is not below 36000", packet.azimuth(b))));
        }
        let byte = data[PACKET_BYTES - 2];
        let return_mode = ReturnMode::from_byte(byte).ok_or_else(|| {
            IoError::invalid(WHAT, format!("return-mode byte {byte:#04x} is none of 0x37, 0x38, 0x39"))
        })?;
        Ok(Self { return_mode, ..packet })
    }

    /// The return mode.
    pub fn return_mode(&self) -> ReturnMode {
        self.return_mode
    }

    /// The product-id byte.
    pub fn product_id(&self) -> u8 {
        self.data[PACKET_BYTES - 1]
    }

    /// The sensor's timestamp of the packet's first firing, µs past the hour.
    pub fn timestamp_us(&self) -> u32 {
        u32::from_le_bytes([self.data[1200], self.data[1201], self.data[1202], self.data[1203]])
    }

    /// Azimuth of block `b` (0..12), hundredths of a degree (0..36000).
    pub fn azimuth(&self, b: usize) -> u16 {
        let at = b * BLOCK_BYTES + 2;
        u16::from_le_bytes([self.data[at], self.data[at + 1]])
    }

    /// Record `k` (0..32) of block `b`: raw distance and reflectivity.
    fn record(&self, b: usize, k: usize) -> (u16, u8) {
        let at = b * BLOCK_BYTES + 4 + 3 * k;
        (u16::from_le_bytes([self.data[at], self.data[at + 1]]), self.data[at + 2])
    }
}

/// Decodes one `velodyne_msgs/msg/VelodyneScan` into a cloud whose point times are relative to
/// the header stamp (the first packet's stamp when the header's is zero).
impl crate::msg::VelodyneScan {
    /// The points of every packet, with the model from each packet's product id.
    pub fn to_cloud(&self) -> Result<PointCloud> {
        self.to_cloud_with(&Decoder::default())
    }

    /// The points of every packet, decoded by `decoder`.
    pub fn to_cloud_with(&self, decoder: &Decoder) -> Result<PointCloud> {
        let stamp = match self.header.stamp.as_nanos() {
            0 => self.packets.first().map_or(0, |p| p.stamp.as_nanos()),
            ns => ns,
        };
        let mut points = Vec::with_capacity(self.packets.len() * BLOCKS * 32);
        for p in &self.packets {
            let dt = (p.stamp.as_nanos() as f64 - stamp as f64) * 1e-9;
            decoder.decode(&p.data, dt, &mut points)?;
        }
        Ok(PointCloud::new(points))
    }
}
