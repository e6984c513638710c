//! Error metrics: end-point error, PyShoe's ARMSE (BRIEF §6), checkpoint RMS (eqs. 20–21).

use nalgebra::{Rotation3, Vector3};

/// Horizontal and vertical distance (m) of `end` from `start`.
pub fn end_error(start: &Vector3<f64>, end: &Vector3<f64>) -> (f64, f64) {
    let d = end - start;
    ((d.x * d.x + d.y * d.y).sqrt(), d.z.abs())
}

/// PyShoe's 2-D ARMSE (m): shift both tracks to start at zero, rotate the estimate about z so
/// that its first point at least `align_dist_m` (PyShoe: 0.8 m) from the start points the same
/// way as the truth's, then average `sqrt((e_x² + e_y²)/2)` over all samples.
/// Both tracks must be in frames of the same handedness (see the caller).
pub fn armse_2d(est: &[Vector3<f64>], truth: &[Vector3<f64>], align_dist_m: f64) -> Option<f64> {
    if est.len() != truth.len() || est.is_empty() {
        return None;
    }
    let e0 = est[0];
    let t0 = truth[0];
    let k = (0..truth.len()).find(|&k| {
        let d = truth[k] - t0;
        (d.x * d.x + d.y * d.y).sqrt() >= align_dist_m
    })?;
    let de = est[k] - e0;
    let dt = truth[k] - t0;
    let ang = dt.y.atan2(dt.x) - de.y.atan2(de.x);
    let rot = Rotation3::from_axis_angle(&Vector3::z_axis(), ang);
    let sum: f64 = est
        .iter()
        .zip(truth)
        .map(|(e, t)| {
            let r = rot * (e - e0);
            let d = t - t0;
            (((r.x - d.x).powi(2) + (r.y - d.y).powi(2)) / 2.0).sqrt()
        })
        .sum();
    Some(sum / est.len() as f64)
}

/// RMS (eq. 20) of the horizontal distance between estimates and reference points.
pub fn rms_horizontal(est: &[Vector3<f64>], reference: &[Vector3<f64>]) -> f64 {
    let n = est.len().max(1) as f64;
    (est.iter()
        .zip(reference)
        .map(|(e, r)| (e.x - r.x).powi(2) + (e.y - r.y).powi(2))
        .sum::<f64>()
        / n)
        .sqrt()
}

/// RMS (eq. 21) of the height (down) error.
pub fn rms_height(est: &[Vector3<f64>], reference: &[Vector3<f64>]) -> f64 {
    let n = est.len().max(1) as f64;
    (est.iter()
        .zip(reference)
        .map(|(e, r)| (e.z - r.z).powi(2))
        .sum::<f64>()
        / n)
        .sqrt()
}

/// Wrap an angle (rad) into (−π, π].
pub fn wrap_pi(a: f64) -> f64 {
    let mut x = a % std::f64::consts::TAU;
    if x > std::f64::consts::PI {
        x -= std::f64::consts::TAU;
    } else if x <= -std::f64::consts::PI {
        x += std::f64::consts::TAU;
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A track rotated and shifted relative to the truth has zero ARMSE; a 0.1 m offset after the
    /// start gives 0.1/√2 per sample where it applies.
    #[test]
    fn armse_is_rotation_invariant() {
        let truth: Vec<_> = (0..100)
            .map(|k| Vector3::new(k as f64 * 0.05, (k as f64 * 0.1).sin(), 0.0))
            .collect();
        let rot = Rotation3::from_axis_angle(&Vector3::z_axis(), 1.1);
        let est: Vec<_> = truth
            .iter()
            .map(|t| rot * t + Vector3::new(3.0, -2.0, 0.0))
            .collect();
        assert!(armse_2d(&est, &truth, 0.8).unwrap() < 1e-12);
        let est2: Vec<_> = truth
            .iter()
            .enumerate()
            .map(|(k, t)| {
                if k >= 50 {
                    t + Vector3::new(0.0, 0.1, 0.0)
                } else {
                    *t
                }
            })
            .collect();
        let a = armse_2d(&est2, &truth, 0.8).unwrap();
        assert!((a - 0.5 * 0.1 / 2f64.sqrt()).abs() < 1e-12, "{a}");
    }
}
