//! # zupt-gait-sim
//!
//! Synthetic ground truth for foot-mounted inertial navigation: a rapier3d foot-motion
//! simulator ([`gait`]) with configurable heel-strike harshness, named walking scenarios
//! ([`scenario`]), and an IMU error model with real-sensor presets ([`imu_model`]), independent
//! of the physics.
//!
//! Frames: the world is NED (z down), the IMU body frame forward-right-down. Units SI.

#![forbid(unsafe_code)]

mod error;
pub mod filter_noise;
pub mod gait;
pub mod imu_model;
pub mod library;
pub mod normal;
pub mod scenario;

pub use error::{Error, Result};

pub(crate) use zupt_core::toml_lines::find_key_line;

/// Recursive TOML merge: `user` keys replace `base` keys.
pub(crate) fn merge_tables(base: &mut toml::Table, user: toml::Table) {
    for (k, v) in user {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(u)) => merge_tables(b, u),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}
