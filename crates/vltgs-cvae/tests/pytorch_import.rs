//! Import of a PyTorch `state_dict` with the authors' names, checked against PyTorch's own output.
//!
//! The fixture is a random-initialised `MtgConfig::tiny()` network saved by torch; regenerate it
//! with `python scripts/torch_reference.py fixture tests/fixtures` (needs `pip install torch`).
#![cfg(feature = "pytorch")]

use std::path::PathBuf;

use vltgs_core::Twist2;
use vltgs_cvae::{CvaeError, Generator, MtgConfig, RangeImage};

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures").join(name)
}

#[test]
fn torch_state_dict_imports_and_matches_torch_outputs() {
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(fixture("mtg_tiny_torch.json")).unwrap()).unwrap();
    let cfg = MtgConfig::from_json(&json["config"].to_string()).unwrap();
    assert_eq!(cfg, MtgConfig::tiny());
    let floats =
        |key: &str| -> Vec<f32> { json[key].as_array().unwrap().iter().map(|v| v.as_f64().unwrap() as f32).collect() };
    let image = RangeImage::new(3, 16, 64, floats("lidar")).unwrap();
    let vel: Vec<Twist2> =
        floats("velocity").chunks(2).map(|p| Twist2::new(f64::from(p[0]), f64::from(p[1]))).collect();
    let expected = floats("waypoints");

    let g = Generator::from_pytorch(fixture("mtg_tiny_torch.pt"), cfg, Some("model")).unwrap();
    let paths = g.generate(&image, &vel).unwrap();
    let got: Vec<f32> = paths.iter().flat_map(|p| p.points()).flat_map(|p| [p.x as f32, p.y as f32]).collect();
    assert_eq!(got.len(), expected.len());
    let worst = got.iter().zip(&expected).map(|(a, b)| (a - b).abs()).fold(0.0, f32::max);
    assert!(worst < 1e-4, "largest difference from torch: {worst} m");
    // The import survives our own weight file.
    let again = Generator::from_bytes(g.to_bytes().unwrap()).unwrap();
    assert_eq!(again.generate(&image, &vel).unwrap(), paths);
}

#[test]
fn torch_file_for_another_architecture_is_refused() {
    let path = fixture("mtg_tiny_torch.pt");
    // Shapes differ: every layer after the first convolution.
    let err = Generator::from_pytorch(&path, MtgConfig::tiny().with_latent(16), Some("model")).unwrap_err();
    assert!(matches!(err, CvaeError::Weights(_)), "{err}");
    // The state_dict sits under "model": at the top level nothing maps.
    assert!(Generator::from_pytorch(&path, MtgConfig::tiny(), None).is_err());
    assert!(matches!(Generator::from_pytorch("/nonexistent.pt", MtgConfig::tiny(), None), Err(CvaeError::Io { .. })));
}
