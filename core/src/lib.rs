//! # zupt-core
//!
//! Foot-mounted inertial navigation with zero-velocity updates, after Wagner, Kohl and Györfi,
//! *Reevaluation of Algorithmic Basics for ZUPT-Based Pedestrian Navigation*, IEEE Access 2022.
//!
//! Frames and units: the navigation frame is local North-East-Down with gravity `[0, 0, +g]`;
//! the body frame is the IMU's. Specific force in m/s², angular rate in rad/s, positions in m.
//!
//! - [`mechanization`]: the strapdown ODE (eq. 2) and OpenShoe's discrete step.
//! - [`jacobian`]: F, G, H (eqs. 4, 5, 8, 17, 23), applied block by block.
//! - [`integrator`]: Euler, Heun, RK4, Butcher's RK6, generic over the ODE.
//! - [`covariance`]: the covariance: Riccati equation by fused Runge-Kutta stages, measurement update.
//! - [`filter`]: the EKF for 9 or 15 error states, error- or total-state, Joseph or `(I − KH)P`.
//! - [`detector`]: SHOE, ARE, MV, MAG, batch and streaming.
//! - [`navigator`]: alignment, detection and filtering of a sample stream.
//! - [`smoother`]: Rauch–Tung–Striebel smoothing of a whole record.
//! - [`observability`]: B of eq. (6) and the Appendix's classification.
//! - [`config`]: every knob, and the seven variants as presets.
//! - [`io`], [`metrics`]: readers and error metrics.
//!
//! # Example
//! A still IMU, lying flat (z down), stays where it is under variant 4:
//! ```
//! use zupt_core::{config::Config, navigator, state::ImuSample};
//! let cfg = Config::variant(4)?;
//! let g = cfg.gravity_m_s2;
//! let samples: Vec<_> = (0..500)
//!     .map(|k| ImuSample::new(k as f64 * cfg.sample_period_s, [0.0, 0.0, -g], [0.0; 3]))
//!     .collect();
//! let out = navigator::run(&cfg, &samples, None)?;
//! assert_eq!(out.len(), 500);
//! assert!(out.last().unwrap().state.pos_m.norm() < 1e-9);
//! assert!(out.iter().all(|o| o.stance));
//! # Ok::<(), zupt_core::Error>(())
//! ```

#![forbid(unsafe_code)]

pub mod checks;
pub mod config;
pub mod covariance;
pub mod detector;
mod error;
pub mod filter;
pub mod gaps;
pub mod gravity;
pub mod input;
pub mod integrator;
pub mod io;
pub mod jacobian;
pub mod math;
pub mod mechanization;
pub mod metrics;
pub mod navigator;
pub mod observability;
pub mod portable;
pub mod smoother;
pub mod stand;
pub mod state;
pub mod strides;
pub mod timestamp;
pub mod toml_lines;

pub use config::Config;
pub use error::{Error, Result};
pub use navigator::{Navigator, Output};
pub use state::{ImuSample, NavState, Origin};
