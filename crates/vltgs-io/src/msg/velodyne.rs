//! `velodyne_msgs`: raw Velodyne UDP payloads as the ROS drivers (ros-drivers/velodyne, TIER IV
//! nebula) record them. Decode them with [`crate::velodyne`].

use serde::{Deserialize, Serialize};
use serde_big_array::BigArray;

use super::{Header, Time, ros_message};

/// Bytes of a data packet's UDP payload, the size of `VelodynePacket::data` (re-exported as
/// `velodyne::PACKET_BYTES`, where packets are decoded).
pub(crate) const PACKET_BYTES: usize = 1206;
/// `velodyne_msgs/msg/VelodynePacket`: one 1206-byte data packet and when it was received.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct VelodynePacket {
    /// Receive (or GPS-derived) time of the packet.
    pub stamp: Time,
    /// The UDP payload (a fixed-size array on the wire: no length prefix).
    #[serde(with = "BigArray")]
    pub data: [u8; PACKET_BYTES],
}
ros_message!(VelodynePacket, "velodyne_msgs/msg/VelodynePacket", "builtin_interfaces/Time stamp\nuint8[1206] data\n");

impl Default for VelodynePacket {
    fn default() -> Self {
        Self { stamp: Time::default(), data: [0; PACKET_BYTES] }
    }
}

/// `velodyne_msgs/msg/VelodyneScan`: the packets of one revolution (or of the sensor's field of
/// view when it is limited), in arrival order.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct VelodyneScan {
    /// Stamp and sensor frame.
    pub header: Header,
    /// The packets.
    pub packets: Vec<VelodynePacket>,
}
ros_message!(VelodyneScan, "velodyne_msgs/msg/VelodyneScan", "std_msgs/Header header\nVelodynePacket[] packets\n");
