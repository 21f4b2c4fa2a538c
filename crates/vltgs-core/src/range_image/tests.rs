use super::*;
use proptest::prelude::*;
use std::f64::consts::FRAC_PI_2;

fn ring_point(x: f32, y: f32, z: f32, ring: u16) -> LidarPoint {
    LidarPoint { ring: Some(ring), ..LidarPoint::xyz(x, y, z) }
}

#[test]
fn column_convention_matches_the_formula() {
    let cfg = RangeImageConfig::vlp16();
    // Straight ahead: atan2 = 0 -> (0 + 100°) * 1824 / 200° = 912.
    let (row, col, r) = cfg.cell(&ring_point(5.0, 0.0, 0.0, 7)).unwrap().unwrap();
    assert_eq!((row, col), (7, 912));
    assert!((r - 5.0).abs() < 1e-6);
    // 90° left: (90 + 100) * 1824 / 200 = 1732.8 -> 1732.
    assert_eq!(cfg.cell(&ring_point(0.0, 3.0, 0.0, 0)).unwrap().unwrap().1, 1732);
    // 99° right: (-99 + 100) * 9.12 = 9.12 -> 9.
    let a = (-99.0f32).to_radians();
    assert_eq!(cfg.cell(&ring_point(a.cos(), a.sin(), 0.0, 0)).unwrap().unwrap().1, 9);
    // Behind the robot and beyond the range: dropped.
    assert_eq!(cfg.cell(&ring_point(-4.0, 0.1, 0.0, 0)).unwrap(), None);
    assert_eq!(cfg.cell(&ring_point(120.0, 0.0, 0.0, 0)).unwrap(), None);
    assert_eq!(cfg.cell(&ring_point(0.0, 0.0, 0.0, 0)).unwrap(), None);
}

#[test]
fn nearest_point_wins_and_empty_cells_are_zero() {
    let cfg = RangeImageConfig::vlp16();
    let cloud =
        PointCloud::new(vec![ring_point(8.0, 0.0, 0.0, 3), ring_point(2.0, 0.0, 0.0, 3), ring_point(4.0, 0.0, 0.0, 3)]);
    let img = RangeImage::from_cloud(&cloud, &cfg).unwrap();
    assert_eq!(img.get(0, 3, 912), Some(2.0));
    assert_eq!(img.data().iter().filter(|v| **v > 0.0).count(), 1);
    assert_eq!(img.filled_in_row(0, 3), 1);
}

#[test]
fn elevation_rows_without_ring() {
    let cfg = RangeImageConfig::vlp16();
    // VLP-16 beams every 2°: -15° -> row 0, +1° -> row 8, +15° -> row 15.
    for (deg, row) in [(-15.0f32, 0), (1.0, 8), (15.0, 15), (-13.2, 1)] {
        let e = deg.to_radians();
        let p = LidarPoint::xyz(10.0 * e.cos(), 0.0, 10.0 * e.sin());
        assert_eq!(cfg.cell(&p).unwrap().unwrap().0, row, "{deg}°");
    }
    let steep = LidarPoint::xyz(1.0, 0.0, 1.0); // 45° up: no beam there
    assert_eq!(cfg.cell(&steep).unwrap(), None);
}

#[test]
fn typed_errors() {
    let cfg = RangeImageConfig::vlp16();
    let empty = PointCloud::new(vec![]);
    assert!(matches!(RangeImage::from_cloud(&empty, &cfg), Err(CoreError::EmptyScan { index: 0 })));
    let ring = PointCloud::new(vec![ring_point(1.0, 0.0, 0.0, 31)]);
    assert!(matches!(RangeImage::from_cloud(&ring, &cfg), Err(CoreError::RingOutOfRange { ring: 31, rows: 16 })));
    let bad = RangeImageConfig { columns: 0, ..cfg };
    assert!(matches!(bad.validate(), Err(CoreError::OutOfRange { .. })));
    assert!(matches!(RangeImage::new(1, 1, 2, vec![1.0, f32::NAN]), Err(CoreError::InvalidRange { column: 1, .. })));
    assert!(RangeImage::new(1, 1, 2, vec![1.0]).is_err());
}

/// A deterministic cloud over every case the VLP-16 projection handles: points with and without
/// a ring, in and out of the field of view, the range limit and the elevation span.
fn pin_cloud() -> PointCloud {
    let mut state = 0x9E37_79B9_7F4A_7C15u64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let points = (0..20_000)
        .map(|i| {
            let azimuth = (next() * 360.0 - 180.0).to_radians();
            let elevation = (next() * 40.0 - 20.0).to_radians();
            let range = 0.3 + next() * 120.0;
            let ring = (i % 4 != 0).then_some((next() * 16.0) as u16);
            let (x, y, z) = (
                range * elevation.cos() * azimuth.cos(),
                range * elevation.cos() * azimuth.sin(),
                range * elevation.sin(),
            );
            LidarPoint { ring, ..LidarPoint::xyz(x as f32, y as f32, z as f32) }
        })
        .collect();
    PointCloud::new(points)
}

/// FNV-1a over the bits of the image's values.
fn fnv(data: &[f32]) -> u64 {
    data.iter()
        .flat_map(|v| v.to_bits().to_le_bytes())
        .fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3))
}

#[test]
fn the_vlp16_projection_is_pinned_bit_for_bit() {
    // The hash and count were computed with the projection as it was before other LiDARs
    // (rows from ring numbers only): a VLP-16 cloud, and so the shipped weights' input,
    // must not change.
    let cloud = pin_cloud();
    let img = RangeImage::from_cloud(&cloud, &RangeImageConfig::vlp16()).unwrap();
    assert_eq!(img.data().iter().filter(|v| **v > 0.0).count(), 7603);
    assert_eq!(fnv(img.data()), 0x403d_f909_d33e_8540);
}

#[test]
fn elevation_rows_ignore_ring_ids() {
    let ring = RangeImageConfig::vlp16();
    let elev = RangeImageConfig { rows_from: RowSource::Elevation, ..ring };
    // Ring 40 at +1°: no VLP-16 ring, but the +1° row by elevation.
    let e = 1.0f32.to_radians();
    let p = ring_point(10.0 * e.cos(), 0.0, 10.0 * e.sin(), 40);
    assert!(matches!(ring.cell(&p), Err(CoreError::RingOutOfRange { ring: 40, rows: 16 })));
    assert_eq!(elev.cell(&p).unwrap().unwrap().0, 8);
    // A ring-3 point at -1° goes to row 7 by elevation, to row 3 by ring.
    let e = (-1.0f32).to_radians();
    let p = ring_point(10.0 * e.cos(), 0.0, 10.0 * e.sin(), 3);
    assert_eq!(elev.cell(&p).unwrap().unwrap().0, 7);
    assert_eq!(ring.cell(&p).unwrap().unwrap().0, 3);
}

#[test]
fn a_tilted_mount_is_levelled_before_the_row_and_column() {
    let pitched = RangeImageConfig {
        rows_from: RowSource::Elevation,
        mount_rpy: [0.0, 5.0_f64.to_radians(), 0.0],
        ..RangeImageConfig::vlp16()
    };
    // Pitched 5° down, a beam at +4° in the sensor frame looks 1° down ahead of the robot.
    let e = 4.0f32.to_radians();
    let p = LidarPoint::xyz(10.0 * e.cos(), 0.0, 10.0 * e.sin());
    assert_eq!(pitched.cell(&p).unwrap().unwrap().0, 7);
    // Yawed 90° left, the sensor's x axis is the robot's y axis: 90° left of forward.
    let yawed = RangeImageConfig { mount_rpy: [0.0, 0.0, FRAC_PI_2], ..RangeImageConfig::vlp16() };
    assert_eq!(yawed.cell(&ring_point(3.0, 0.0, 0.0, 0)).unwrap().unwrap().1, 1732);
    let bad = RangeImageConfig { mount_rpy: [f64::NAN, 0.0, 0.0], ..yawed };
    assert!(bad.validate().is_err());
}

/// 64 rings evenly over -24.8° ... +1.9° (about KITTI's HDL-64E), ring id = rank, each ring
/// at its own range (10 m + 0.1 m per ring) on 400 azimuths over the front 180°.
fn sixty_four_rings() -> (Vec<f64>, PointCloud) {
    let elevations: Vec<f64> = (0..64).map(|k| -24.8 + 26.7 * k as f64 / 63.0).collect();
    let points = elevations
        .iter()
        .enumerate()
        .flat_map(|(k, &e)| {
            (0..400).map(move |i| {
                let a = (-90.0 + 180.0 * (i as f64 + 0.5) / 400.0).to_radians();
                let (r, e) = (10.0 + 0.1 * k as f64, e.to_radians());
                let (x, y, z) = (r * e.cos() * a.cos(), r * e.cos() * a.sin(), r * e.sin());
                ring_point(x as f32, y as f32, z as f32, k as u16)
            })
        })
        .collect();
    (elevations, PointCloud::new(points))
}

#[test]
fn a_64_ring_cloud_fills_the_rows_near_its_beams() {
    let (elevations, cloud) = sixty_four_rings();
    let cfg = RangeImageConfig { rows_from: RowSource::Elevation, ..RangeImageConfig::vlp16() };
    let img = RangeImage::from_cloud(&cloud, &cfg).unwrap();
    // Rows -15° ... +1° (0..=8) are filled on every azimuth; +3° and up (9..) no beam reaches.
    for row in 0..=8 {
        assert_eq!(img.filled_in_row(0, row), 400, "row {row}");
    }
    for row in 9..16 {
        assert_eq!(img.filled_in_row(0, row), 0, "row {row}");
    }
    // Each filled row holds its nearest beam's range: the lowest ring within ±1° of the row
    // (rows at odd degrees -15 + 2 r; the rings are 0.42° apart, none on a window's edge).
    for row in 0..=8 {
        let centre = -15.0 + 2.0 * row as f64;
        let lowest = elevations.iter().position(|e| (e - centre).abs() <= 1.0).unwrap();
        assert!(elevations.iter().all(|e| ((e - centre).abs() - 1.0).abs() > 1e-3));
        let want = 10.0 + 0.1 * lowest as f32;
        assert!(img.row(0, row).unwrap().iter().filter(|v| **v > 0.0).all(|v| (v - want).abs() < 1e-4), "row {row}");
    }
    // Beams below -16° (outside row 0's window) are dropped: 21 of the 64 rings.
    let dropped = elevations.iter().filter(|e| **e < -16.0).count();
    assert_eq!(dropped, 21);
    let kept = cloud.points().iter().filter(|p| cfg.cell(p).unwrap().is_some()).count();
    assert_eq!(kept, (64 - dropped) * 400);
}

#[test]
fn a_narrow_window_drops_the_beams_between_rows() {
    let (elevations, cloud) = sixty_four_rings();
    let cfg = RangeImageConfig {
        rows_from: RowSource::Elevation,
        elevation_window: 0.2_f64.to_radians(),
        ..RangeImageConfig::vlp16()
    };
    let img = RangeImage::from_cloud(&cloud, &cfg).unwrap();
    let kept = cloud.points().iter().filter(|p| cfg.cell(p).unwrap().is_some()).count();
    // Only beams within 0.2° of an odd degree -15 ... +1 are kept, one row each.
    let near: Vec<usize> = (0..64)
        .filter(|&k| {
            let r = ((elevations[k] + 15.0) / 2.0).round();
            (0.0..=15.0).contains(&r) && (elevations[k] - (-15.0 + 2.0 * r)).abs() <= 0.2
        })
        .collect();
    // One beam per row survives, 55 of the 64 rings are dropped between the rows.
    assert_eq!(near.len(), 9, "{near:?}");
    assert_eq!(kept, near.len() * 400);
    for (row, k) in near.iter().enumerate() {
        let want = 10.0 + 0.1 * *k as f32;
        assert!(img.row(0, row).unwrap().iter().filter(|v| **v > 0.0).all(|v| (v - want).abs() < 1e-4), "row {row}");
    }
}

proptest! {
    #[test]
    fn every_in_view_point_lands_in_the_image(
        az in -99.9f64..99.9, r in 0.5f64..99.0, ring in 0u16..16,
    ) {
        let cfg = RangeImageConfig::vlp16();
        let a = az.to_radians();
        let p = ring_point((r * a.cos()) as f32, (r * a.sin()) as f32, 0.0, ring);
        let (row, col, range) = cfg.cell(&p).unwrap().unwrap();
        prop_assert_eq!(row, usize::from(ring));
        prop_assert!(col < cfg.columns);
        // The column's azimuth span contains the point's azimuth.
        let width = cfg.horizontal_fov / cfg.columns as f64;
        let lo = col as f64 * width - cfg.horizontal_fov / 2.0;
        prop_assert!(a >= lo - 1e-6 && a < lo + width + 1e-6);
        prop_assert!((f64::from(range) - r).abs() < 1e-3);
    }
}
