//! Normal gravity (m/s²) from latitude and altitude, as OpenShoe's `gravity.m` (WGS84 formula).

use crate::portable::Portable;
/// Magnitude of normal gravity in m/s² at `latitude_deg` (degrees) and `altitude_m` (m above the ellipsoid).
///
/// # Example
/// ```
/// let g = zupt_core::gravity::normal_gravity(58.0, 100.0);
/// assert!((g - 9.817269).abs() < 1e-6);
/// ```
pub fn normal_gravity(latitude_deg: f64, altitude_m: f64) -> f64 {
    let lambda = latitude_deg.to_radians();
    let s2 = lambda.psin().powi(2);
    let gamma = 9.780327 * (1.0 + 0.0053024 * s2 - 0.0000058 * (2.0 * lambda).psin().powi(2));
    gamma - (3.0877e-6 - 0.004e-6 * s2) * altitude_m + 0.072e-12 * altitude_m * altitude_m
}
