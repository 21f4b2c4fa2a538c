//! Golden image of a drawn overlay. Regenerate after an intended change of look with
//! `UPDATE_GOLDEN=1 cargo test -p vltgs-overlay --test golden`, and look at the picture.

mod common;

use std::path::PathBuf;

use vltgs_overlay::{CameraModel, OverlayRenderer, OverlayStyle, synthetic_frame};

fn render() -> image::RgbImage {
    let camera = CameraModel::d435i_on_husky().resized(480, 270).unwrap();
    let frame = synthetic_frame(&camera, 0.0);
    let style = OverlayStyle::default().scaled(0.6).unwrap();
    let renderer = OverlayRenderer::new(camera).with_style(style).unwrap();
    let overlay = renderer.render(&frame, &common::fan(7, 10.0, 0.16), Some(4)).unwrap();
    assert_eq!(overlay.visible_numbers(), (0..7).collect::<Vec<_>>());
    overlay.image
}

#[test]
fn overlay_matches_the_golden_image() {
    let img = render();
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/golden/overlay_480x270.png");
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        img.save(&path).unwrap();
        println!("wrote {}", path.display());
        return;
    }
    let golden = image::open(&path).expect("golden image (UPDATE_GOLDEN=1 writes it)").to_rgb8();
    assert_eq!(golden.dimensions(), img.dimensions());
    let mut sum = 0u64;
    let mut bad = 0usize;
    for (a, b) in img.pixels().zip(golden.pixels()) {
        let d = (0..3).map(|c| a.0[c].abs_diff(b.0[c])).max().unwrap_or(0);
        sum += u64::from(d);
        if d > 24 {
            bad += 1;
        }
    }
    let n = (img.width() * img.height()) as f64;
    let mean = sum as f64 / n;
    // Tolerance for float rounding across platforms, not for a changed drawing.
    assert!(mean < 0.5 && (bad as f64) < 0.002 * n, "mean diff {mean:.3}, {bad} pixels differ by > 24");
}
