//! Laser tables of the supported sensors, from Velodyne's user manuals (VLP-16 rev. E table 9-1,
//! VLP-32C rev. C tables 9-2 and 9-6). They agree with the factory calibration files that
//! VeloView, ros-drivers/velodyne (`VLP16db.yaml`, `VeloView-VLP-32C.yaml`) and TIER IV nebula
//! ship, where an azimuth offset δ here is `-rot_correction` there.

/// One laser channel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Laser {
    /// Elevation above the sensor's horizontal plane, degrees.
    pub elevation_deg: f64,
    /// Azimuth offset δ added to the block's azimuth (clockwise seen from above), degrees.
    pub azimuth_offset_deg: f64,
    /// Rank by elevation, 0 = lowest beam (the ring of the Velodyne ROS drivers).
    pub ring: u16,
}

const fn laser(elevation_deg: f64, azimuth_offset_deg: f64, ring: u16) -> Laser {
    Laser { elevation_deg, azimuth_offset_deg, ring }
}

/// VLP-16 (and Puck LITE, same product id 0x22): lasers fire in the interleaved order -15°, +1°,
/// -13°, +3°, ..., -1°, +15°, all on the block's azimuth line. The manual's per-laser vertical
/// offsets of the optics (±11.2 mm at most) are left out, as the ROS drivers leave them out.
pub(super) const VLP16: [Laser; 16] = [
    laser(-15.0, 0.0, 0),
    laser(1.0, 0.0, 8),
    laser(-13.0, 0.0, 1),
    laser(3.0, 0.0, 9),
    laser(-11.0, 0.0, 2),
    laser(5.0, 0.0, 10),
    laser(-9.0, 0.0, 3),
    laser(7.0, 0.0, 11),
    laser(-7.0, 0.0, 4),
    laser(9.0, 0.0, 12),
    laser(-5.0, 0.0, 5),
    laser(11.0, 0.0, 13),
    laser(-3.0, 0.0, 6),
    laser(13.0, 0.0, 14),
    laser(-1.0, 0.0, 7),
    laser(15.0, 0.0, 15),
];

/// VLP-32C (product id 0x28), by laser id (position in the data block): elevation and azimuth
/// offset of each laser; lasers fire in pairs (ids 2k and 2k+1 together).
pub(super) const VLP32C: [Laser; 32] = [
    laser(-25.0, 1.4, 0),
    laser(-1.0, -4.2, 17),
    laser(-1.667, 1.4, 15),
    laser(-15.639, -1.4, 1),
    laser(-11.31, 1.4, 2),
    laser(0.0, -1.4, 20),
    laser(-0.667, 4.2, 18),
    laser(-8.843, -1.4, 3),
    laser(-7.254, 1.4, 4),
    laser(0.333, -4.2, 21),
    laser(-0.333, 1.4, 19),
    laser(-6.148, -1.4, 5),
    laser(-5.333, 4.2, 6),
    laser(1.333, -1.4, 24),
    laser(0.667, 4.2, 22),
    laser(-4.0, -1.4, 8),
    laser(-4.667, 1.4, 7),
    laser(1.667, -4.2, 25),
    laser(1.0, 1.4, 23),
    laser(-3.667, -4.2, 9),
    laser(-3.333, 4.2, 10),
    laser(3.333, -1.4, 27),
    laser(2.333, 1.4, 26),
    laser(-2.667, -1.4, 12),
    laser(-3.0, 1.4, 11),
    laser(7.0, -1.4, 29),
    laser(4.667, 1.4, 28),
    laser(-2.333, -4.2, 13),
    laser(-2.0, 4.2, 14),
    laser(15.0, -1.4, 31),
    laser(10.333, 1.4, 30),
    laser(-1.333, -1.4, 16),
];

#[cfg(test)]
mod tests {
    use super::*;

    /// The rings are the ranks of the elevations: every ring once, and increasing with elevation.
    fn check_rings(table: &[Laser]) {
        let mut by_elevation: Vec<&Laser> = table.iter().collect();
        by_elevation.sort_by(|a, b| a.elevation_deg.total_cmp(&b.elevation_deg));
        for (rank, l) in by_elevation.iter().enumerate() {
            assert_eq!(usize::from(l.ring), rank, "{l:?}");
        }
    }

    #[test]
    fn rings_rank_the_elevations() {
        check_rings(&VLP16);
        check_rings(&VLP32C);
    }

    #[test]
    fn vlp16_spans_minus_15_to_15_in_2_degree_steps() {
        let mut e: Vec<f64> = VLP16.iter().map(|l| l.elevation_deg).collect();
        e.sort_by(f64::total_cmp);
        for (i, v) in e.iter().enumerate() {
            assert_eq!(*v, -15.0 + 2.0 * i as f64);
        }
    }

    #[test]
    fn vlp32c_offsets_are_the_four_columns() {
        // table 9-6: each laser sits in one of four columns, 2.8 degrees apart
        for l in &VLP32C {
            assert!([4.2, 1.4, -1.4, -4.2].contains(&l.azimuth_offset_deg), "{l:?}");
        }
        let e: Vec<f64> = VLP32C.iter().map(|l| l.elevation_deg).collect();
        assert_eq!(e.iter().copied().fold(f64::MIN, f64::max), 15.0);
        assert_eq!(e.iter().copied().fold(f64::MAX, f64::min), -25.0);
    }
}
