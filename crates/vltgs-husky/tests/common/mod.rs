//! Shared by the integration tests that declare `mod common;`.

#[cfg(feature = "ros2")]
pub mod ros2;
