//! `std_msgs` scalars and `nav_msgs`' occupancy grid: what vltgs-husky's decision log and
//! scene fixtures write (outcomes, counts, class maps), laid out field for field as their
//! `.msg` files so that Foxglove decodes them.

use serde::{Deserialize, Serialize};
use vltgs_core::{ClassTable, GridMap, Pose2};

use super::{Header, Point, Pose, Quaternion, Time, ros_message};
use crate::IoError;

/// `std_msgs/msg/String`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct StringMsg {
    /// The text.
    pub data: String,
}
ros_message!(StringMsg, "std_msgs/msg/String", "string data\n");

/// `std_msgs/msg/Int32`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Int32Msg {
    /// The value.
    pub data: i32,
}
ros_message!(Int32Msg, "std_msgs/msg/Int32", "int32 data\n");

/// `std_msgs/msg/Float64`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Float64Msg {
    /// The value.
    pub data: f64,
}
ros_message!(Float64Msg, "std_msgs/msg/Float64", "float64 data\n");

/// `nav_msgs/msg/MapMetaData`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct MapMetaData {
    /// When the map was loaded.
    pub map_load_time: Time,
    /// Cell size, metres.
    pub resolution: f32,
    /// Cells along x.
    pub width: u32,
    /// Cells along y.
    pub height: u32,
    /// Pose of cell (0, 0)'s corner in the header's frame.
    pub origin: Pose,
}
ros_message!(
    MapMetaData,
    "nav_msgs/msg/MapMetaData",
    "builtin_interfaces/Time map_load_time\nfloat32 resolution\nuint32 width\nuint32 height\ngeometry_msgs/Pose origin\n"
);

/// `nav_msgs/msg/OccupancyGrid`. The scene fixtures store `vltgs_core::SemanticClass` ids in
/// `data` (not occupancy probabilities): Foxglove draws them as a grey-level map.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct OccupancyGrid {
    /// Stamp and frame.
    pub header: Header,
    /// Size and placement.
    pub info: MapMetaData,
    /// Row-major cells (`iy * width + ix`).
    pub data: Vec<i8>,
}
ros_message!(OccupancyGrid, "nav_msgs/msg/OccupancyGrid", "std_msgs/Header header\nMapMetaData info\nint8[] data\n");

impl OccupancyGrid {
    /// A class-id map as a grid message.
    pub fn from_class_map(map: &GridMap, header: Header) -> Self {
        let o = map.frame_from_grid();
        OccupancyGrid {
            info: MapMetaData {
                map_load_time: header.stamp,
                resolution: map.resolution() as f32,
                width: map.width() as u32,
                height: map.height() as u32,
                origin: Pose { position: Point { x: o.x, y: o.y, z: 0.0 }, orientation: Quaternion::from_yaw(o.theta) },
            },
            header,
            data: map.cells().iter().map(|&c| c as i8).collect(),
        }
    }

    /// The class-id map back, with `classes` deciding traversability.
    pub fn to_class_map(&self, classes: ClassTable) -> Result<GridMap, IoError> {
        let p = &self.info.origin;
        let origin = Pose2::new(p.position.x, p.position.y, p.orientation.yaw());
        let cells = self.data.iter().map(|&c| c as u8).collect();
        Ok(GridMap::from_cells(
            f64::from(self.info.resolution),
            origin,
            self.info.width as usize,
            self.info.height as usize,
            cells,
            classes,
        )?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn class_map_round_trips_through_cdr() {
        let mut map = GridMap::filled(0.1, Pose2::new(-1.0, -2.0, 0.0), 30, 20, 1, ClassTable::semantic()).unwrap();
        map.set(3, 4, 5);
        let msg = OccupancyGrid::from_class_map(&map, Header::new(7, "base_link"));
        let back: OccupancyGrid = crate::decode(&crate::encode(&msg).unwrap()).unwrap();
        let m2 = back.to_class_map(ClassTable::semantic()).unwrap();
        assert_eq!(m2.cells(), map.cells());
        assert_eq!(m2.frame_from_grid(), map.frame_from_grid());
        assert!((m2.resolution() - 0.1).abs() < 1e-7);
    }
}
