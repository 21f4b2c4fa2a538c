//! Shared by the integration tests that declare `mod common;`. Each such test binary uses a part
//! of it, so the rest is dead code there.

#[cfg(feature = "ros2")]
#[allow(dead_code)]
pub mod ros2;
#[allow(dead_code)]
pub mod scene;
