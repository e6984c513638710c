//! Small rotation helpers shared by the mechanization and the Jacobians.
//!
//! Quaternions are Hamilton, scalar first (`nalgebra::Quaternion` stores `[i, j, k, w]`),
//! and rotate body-frame vectors into the NED navigation frame: `v_n = R_nb(q) v_b`.

use crate::portable::Portable;
use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};

/// Skew-symmetric cross-product matrix: `skew(a) b = a × b`.
#[inline]
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// Rotation matrix R_nb of a (not necessarily unit) quaternion `q = w + x i + y j + z k`; the
/// result is orthonormal. It is the homogeneous form, every entry a quadratic in q divided by
/// `|q|²` (`[w²+x²−y²−z², 2(xy−wz), 2(xz+wy); …]`), which is the rotation of `q / |q|` without
/// the square root of normalising q first.
#[inline]
pub fn dcm(q: &Quaternion<f64>) -> Matrix3<f64> {
    let (w, x, y, z) = (q.w, q.i, q.j, q.k);
    let (ww, xx, yy, zz) = (w * w, x * x, y * y, z * z);
    let s = 1.0 / (ww + xx + yy + zz);
    let (xy, wz, xz, wy, yz, wx) = (x * y, w * z, x * z, w * y, y * z, w * x);
    let d = 2.0 * s;
    Matrix3::new(
        (ww + xx - yy - zz) * s,
        (xy - wz) * d,
        (xz + wy) * d,
        (xy + wz) * d,
        (ww - xx + yy - zz) * s,
        (yz - wx) * d,
        (xz - wy) * d,
        (yz + wx) * d,
        (ww - xx - yy + zz) * s,
    )
}

/// Rotation matrix of a quaternion that is already of unit norm (not normalised again; use
/// [`dcm`] for any other).
#[inline]
pub fn dcm_unit(q: &Quaternion<f64>) -> Matrix3<f64> {
    UnitQuaternion::new_unchecked(*q)
        .to_rotation_matrix()
        .into_inner()
}

/// Quaternion of a rotation matrix, OpenShoe's `dcm2q` branch structure (Shepperd's method).
///
/// The matrix is not re-orthonormalised first (as in OpenShoe); the result is not normalised.
pub fn quat_from_dcm(r: &Matrix3<f64>) -> Quaternion<f64> {
    let t = 1.0 + r[(0, 0)] + r[(1, 1)] + r[(2, 2)];
    if t > 1e-8 {
        let s = 0.5 / t.sqrt();
        Quaternion::new(
            0.25 / s,
            (r[(2, 1)] - r[(1, 2)]) * s,
            (r[(0, 2)] - r[(2, 0)]) * s,
            (r[(1, 0)] - r[(0, 1)]) * s,
        )
    } else if r[(0, 0)] > r[(1, 1)] && r[(0, 0)] > r[(2, 2)] {
        let s = (1.0 + r[(0, 0)] - r[(1, 1)] - r[(2, 2)]).sqrt() * 2.0;
        Quaternion::new(
            (r[(2, 1)] - r[(1, 2)]) / s,
            0.25 * s,
            (r[(0, 1)] + r[(1, 0)]) / s,
            (r[(0, 2)] + r[(2, 0)]) / s,
        )
    } else if r[(1, 1)] > r[(2, 2)] {
        let s = (1.0 + r[(1, 1)] - r[(0, 0)] - r[(2, 2)]).sqrt() * 2.0;
        Quaternion::new(
            (r[(0, 2)] - r[(2, 0)]) / s,
            (r[(0, 1)] + r[(1, 0)]) / s,
            0.25 * s,
            (r[(1, 2)] + r[(2, 1)]) / s,
        )
    } else {
        let s = (1.0 + r[(2, 2)] - r[(0, 0)] - r[(1, 1)]).sqrt() * 2.0;
        Quaternion::new(
            (r[(1, 0)] - r[(0, 1)]) / s,
            (r[(0, 2)] + r[(2, 0)]) / s,
            (r[(1, 2)] + r[(2, 1)]) / s,
            0.25 * s,
        )
    }
}

/// Roll, pitch, yaw (rad; ZYX Euler angles of R_nb) of a rotation matrix.
pub fn euler_from_dcm(r: &Matrix3<f64>) -> Vector3<f64> {
    let roll = r[(2, 1)].patan2(r[(2, 2)]);
    let s = r[(2, 0)].clamp(-1.0, 1.0);
    let pitch = -(s / (1.0 - s * s).max(0.0).sqrt()).patan();
    let yaw = r[(1, 0)].patan2(r[(0, 0)]);
    Vector3::new(roll, pitch, yaw)
}

/// R_nb from roll, pitch, yaw (rad), ZYX convention: `R = Rz(yaw) Ry(pitch) Rx(roll)`.
pub fn dcm_from_euler(roll: f64, pitch: f64, yaw: f64) -> Matrix3<f64> {
    // nalgebra's `from_euler_angles`, with the sines from `portable`.
    let (sr, cr) = (roll * 0.5).psin_cos();
    let (sp, cp) = (pitch * 0.5).psin_cos();
    let (sy, cy) = (yaw * 0.5).psin_cos();
    let q = Quaternion::new(
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    );
    UnitQuaternion::new_unchecked(q)
        .to_rotation_matrix()
        .into_inner()
}

/// The rotation vector (rad) of the unit quaternion `q`: `log(q)`, the angle in [0, π] times
/// the axis (nalgebra's `scaled_axis`, with the arc tangent from `portable`).
pub fn quat_log(q: &Quaternion<f64>) -> Vector3<f64> {
    // q and −q are one rotation; the one with w ≥ 0 turns by at most π.
    let (w, v) = if q.w < 0.0 {
        (-q.w, -q.imag())
    } else {
        (q.w, q.imag())
    };
    let n = v.norm();
    if n == 0.0 {
        return Vector3::zeros();
    }
    v * (2.0 * n.patan2(w) / n)
}

/// The rotation by `angle` (rad) about the z axis.
pub fn rot_z(angle: f64) -> Matrix3<f64> {
    let (s, c) = angle.psin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// Quaternion increment `exp(½ θ)` for a rotation vector θ (rad), closed form as OpenShoe.
#[inline]
pub fn quat_exp(theta: &Vector3<f64>) -> Quaternion<f64> {
    let v = theta.norm();
    if v == 0.0 {
        return Quaternion::identity();
    }
    let (s, c) = (0.5 * v).psin_cos();
    let k = s / v;
    Quaternion::new(c, k * theta.x, k * theta.y, k * theta.z)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The portable forms equal nalgebra's to rounding.
    #[test]
    fn portable_forms_match_nalgebra() {
        for &(r, p, y) in &[(0.1, 0.2, 0.3), (3.1, -0.1, 2.0), (-1.0, 1.4, -3.0)] {
            let ours = dcm_from_euler(r, p, y);
            let theirs = UnitQuaternion::from_euler_angles(r, p, y)
                .to_rotation_matrix()
                .into_inner();
            assert!((ours - theirs).amax() < 1e-15);
            let q = UnitQuaternion::from_euler_angles(r, p, y);
            for q in [q.into_inner(), -q.into_inner()] {
                let want = UnitQuaternion::from_quaternion(q).scaled_axis();
                assert!((quat_log(&q) - want).amax() < 1e-14, "{q:?}");
            }
        }
        assert_eq!(quat_log(&Quaternion::identity()), Vector3::zeros());
        let z = rot_z(1.1);
        let want = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), 1.1).into_inner();
        assert!((z - want).amax() < 1e-15);
    }

    /// dcm ∘ quat_from_dcm is the identity on rotations, on every branch of Shepperd's method.
    #[test]
    fn dcm_quat_roundtrip_all_branches() {
        for &(r, p, y) in &[
            (0.1, 0.2, 0.3),
            (3.1, 0.1, 0.2),
            (0.1, 3.0, 0.1),
            (3.1, 0.05, 3.1),
            (-2.9, 0.4, -1.0),
        ] {
            let m = dcm_from_euler(r, p, y);
            let q = quat_from_dcm(&m);
            assert!((dcm(&q) - m).norm() < 1e-12, "{r} {p} {y}");
            let e = euler_from_dcm(&m);
            assert!((dcm_from_euler(e.x, e.y, e.z) - m).norm() < 1e-12);
        }
    }

    /// The homogeneous form of `dcm` is the rotation of the normalised quaternion (nalgebra's)
    /// to rounding, and orthonormal with determinant 1, for quaternions far from unit norm.
    #[test]
    fn dcm_of_non_unit_quaternion_is_the_rotation() {
        for (k, scale) in [1.0, 0.5, 1.7, 1e-3, 40.0].into_iter().enumerate() {
            let t = k as f64;
            let q = Quaternion::new(0.3 - t, 0.5 * t + 0.1, -0.7, 0.2 + t * t) * scale;
            let want = UnitQuaternion::from_quaternion(q)
                .to_rotation_matrix()
                .into_inner();
            let r = dcm(&q);
            assert!((r - want).norm() < 1e-15, "{q:?}");
            assert!((r * r.transpose() - Matrix3::identity()).norm() < 1e-15);
            assert!((r.determinant() - 1.0).abs() < 1e-15);
        }
    }
}
