//! Analytic Jacobians of the error model: F and G of eqs. (4) and (8), H of eqs. (5), (17), (23).
//!
//! Error state `δx = [δr, δv, ε, δb_a, δb_ω]` with `r = r̂ + δr`, `v = v̂ + δv`,
//! `R_nb = (I − [ε×]) R̂_nb`, `b = b̂ + δb`. Then
//! `δṙ = δv`, `δv̇ = [f_n×] ε − R̂ δb_a − R̂ w_a`, `ε̇ = R̂ δb_ω + R̂ w_ω`, `δḃ = −δb/τ + w_b`.
//! F is mostly zero and identity blocks; [`Linearization::apply`] multiplies by it block by block.

#![allow(non_snake_case)]

use nalgebra::{Matrix3, SMatrix, Vector3};

use crate::mechanization::BiasRates;
use crate::state::{ATT, BA, BG, N15, POS, VEL};

/// The linearization reference of F and G: R̂_nb and the specific force in NED.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Linearization {
    /// R̂_nb, a rotation matrix (body of the IMU to NED).
    pub r_nb: Matrix3<f64>,
    /// Specific force in NED `R̂ (f̃ − b̂_a)` (m/s²).
    pub f_n: Vector3<f64>,
    /// Bias-model rates 1/τ (1/s).
    pub rates: BiasRates,
}

/// Noise variances that scale `G Q Gᵀ` (per triad; m²/s⁴, rad²/s², …, or their densities × time).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoiseVariances {
    /// Accelerometer white noise on the navigation frame's north and east axes (on all three
    /// when it equals `acc_vertical`: the paper's isotropic noise).
    pub acc: f64,
    /// Accelerometer white noise on the navigation frame's down axis.
    pub acc_vertical: f64,
    /// Gyro white noise.
    pub gyro: f64,
    /// Accelerometer-bias driving noise.
    pub acc_bias: f64,
    /// Gyro-bias driving noise.
    pub gyro_bias: f64,
}

impl NoiseVariances {
    /// All four multiplied by `k`.
    pub fn scaled(&self, k: f64) -> Self {
        Self {
            acc: self.acc * k,
            acc_vertical: self.acc_vertical * k,
            gyro: self.gyro * k,
            acc_bias: self.acc_bias * k,
            gyro_bias: self.gyro_bias * k,
        }
    }
}

impl Linearization {
    /// `F M` for an N×N matrix M (N = 9 or 15), using F's block structure.
    #[inline]
    pub fn apply<const N: usize>(&self, m: &SMatrix<f64, N, N>) -> SMatrix<f64, N, N> {
        let mut out = SMatrix::<f64, N, N>::zeros();
        let S = crate::math::skew(&self.f_n);
        out.fixed_rows_mut::<3>(POS)
            .copy_from(&m.fixed_rows::<3>(VEL));
        let mut vel = S * m.fixed_rows::<3>(ATT);
        if N == N15 {
            vel -= self.r_nb * m.fixed_rows::<3>(BA);
            out.fixed_rows_mut::<3>(ATT)
                .copy_from(&(self.r_nb * m.fixed_rows::<3>(BG)));
            for i in 0..3 {
                let (ka, kg) = (self.rates.acc_per_s[i], self.rates.gyro_per_s[i]);
                if ka != 0.0 {
                    out.row_mut(BA + i).copy_from(&(m.row(BA + i) * -ka));
                }
                if kg != 0.0 {
                    out.row_mut(BG + i).copy_from(&(m.row(BG + i) * -kg));
                }
            }
        }
        out.fixed_rows_mut::<3>(VEL).copy_from(&vel);
        out
    }

    /// `M Fᵀ` for an N×N matrix M, column by column: each column of the result is a short
    /// combination of contiguous columns of M (nalgebra stores column-major), so this is the fast
    /// form. For symmetric P, `P Fᵀ = (F P)ᵀ`.
    #[inline]
    pub fn mul_ft<const N: usize>(&self, m: &SMatrix<f64, N, N>) -> SMatrix<f64, N, N> {
        let mut out = SMatrix::<f64, N, N>::zeros();
        self.mul_ft_into(m, &mut out);
        out
    }

    /// [`Linearization::mul_ft`] written into `out`, every entry of which is overwritten.
    ///
    /// Column `POS+i` of `M Fᵀ` is column `VEL+i` of M; column `VEL+i` is
    /// `Σₖ [f_n×]ᵢₖ M₍ATT+k₎ − Σₖ Rᵢₖ M₍BA+k₎` (the skew matrix has a zero diagonal, so two terms);
    /// column `ATT+i` is `Σₖ Rᵢₖ M₍BG+k₎`; the bias columns are `−M₍B+i₎/τᵢ`.
    #[inline]
    pub fn mul_ft_into<const N: usize>(
        &self,
        m: &SMatrix<f64, N, N>,
        out: &mut SMatrix<f64, N, N>,
    ) {
        self.mul_ft_nav_into(m, out);
        self.mul_ft_bias_into(m, out);
    }

    /// The bias columns of [`Linearization::mul_ft_into`] alone (none for N = 9), written into
    /// `out`: `−M₍B+i₎/τᵢ`, or zero for a random walk.
    #[inline]
    pub fn mul_ft_bias_into<const N: usize>(
        &self,
        m: &SMatrix<f64, N, N>,
        out: &mut SMatrix<f64, N, N>,
    ) {
        if N == N15 {
            let (c, o) = (&m.data.0, &mut out.data.0);
            for i in 0..3 {
                let (ka, kg) = (self.rates.acc_per_s[i], self.rates.gyro_per_s[i]);
                for (col, k) in [(BA + i, ka), (BG + i, kg)] {
                    if k != 0.0 {
                        let src = c[col];
                        for e in 0..N {
                            o[col][e] = src[e] * -k;
                        }
                    } else {
                        o[col] = [0.0; N];
                    }
                }
            }
        }
    }

    /// The position, velocity and attitude columns of [`Linearization::mul_ft_into`] alone,
    /// written into `out` (its bias columns are left as they are).
    #[inline]
    pub fn mul_ft_nav_into<const N: usize>(
        &self,
        m: &SMatrix<f64, N, N>,
        out: &mut SMatrix<f64, N, N>,
    ) {
        let f = &self.f_n;
        let r = &self.r_nb;
        let skew_rows = [
            [(1, -f.z), (2, f.y)],
            [(0, f.z), (2, -f.x)],
            [(0, -f.y), (1, f.x)],
        ];
        let c = &m.data.0;
        let o = &mut out.data.0;
        for i in 0..3 {
            o[POS + i] = c[VEL + i];
            let [(k0, s0), (k1, s1)] = skew_rows[i];
            let (a0, a1) = (&c[ATT + k0], &c[ATT + k1]);
            let v = &mut o[VEL + i];
            if N == N15 {
                let (r0, r1, r2) = (r[(i, 0)], r[(i, 1)], r[(i, 2)]);
                let (b0, b1, b2) = (&c[BA], &c[BA + 1], &c[BA + 2]);
                for e in 0..N {
                    v[e] = (a0[e] * s0 + a1[e] * s1) - (b0[e] * r0 + b1[e] * r1 + b2[e] * r2);
                }
                let (g0, g1, g2) = (&c[BG], &c[BG + 1], &c[BG + 2]);
                let a = &mut o[ATT + i];
                for e in 0..N {
                    a[e] = g0[e] * r0 + g1[e] * r1 + g2[e] * r2;
                }
            } else {
                for e in 0..N {
                    v[e] = a0[e] * s0 + a1[e] * s1;
                }
                o[ATT + i] = [0.0; N];
            }
        }
    }

    /// The Riccati derivative `Ṗ = F P + P Fᵀ + G Q Gᵀ` (eq. 7) for symmetric P:
    /// `B = P Fᵀ + G Q Gᵀ / 2` by [`Linearization::mul_ft`] and [`Linearization::add_gqg`] on
    /// the diagonal, then `B + Bᵀ` ([`add_transpose_into`]). The result is exactly
    /// symmetric.
    #[inline]
    pub fn riccati<const N: usize>(
        &self,
        p: &SMatrix<f64, N, N>,
        v: &NoiseVariances,
    ) -> SMatrix<f64, N, N> {
        let mut b = self.mul_ft(p);
        self.add_gqg(v, 0.5, &mut b);
        let mut out = SMatrix::<f64, N, N>::zeros();
        add_transpose_into(&b, &mut out);
        out
    }

    /// F as a dense matrix.
    pub fn dense<const N: usize>(&self) -> SMatrix<f64, N, N> {
        self.apply(&SMatrix::<f64, N, N>::identity())
    }

    /// `G Q Gᵀ` for the diagonal Q of `v` (per-triad variances); see [`Self::add_gqg`].
    #[inline]
    pub fn gqg<const N: usize>(&self, v: &NoiseVariances) -> SMatrix<f64, N, N> {
        let mut out = SMatrix::<f64, N, N>::zeros();
        self.add_gqg(v, 1.0, &mut out);
        out
    }

    /// Add `scale · G Q Gᵀ` to `out`. G's blocks are `−R`, `R` and `I` ([`Self::g_matrix`]) with
    /// R a rotation, and Q is `σ² I` per triad, so `G Q Gᵀ` is diagonal:
    /// `diag(0, σ²_a I, σ²_ω I, σ²_ba I, σ²_bω I)` (`R Rᵀ = I`; forming it numerically would only
    /// add its rounding, ~1e-16).
    #[inline]
    pub fn add_gqg<const N: usize>(
        &self,
        v: &NoiseVariances,
        scale: f64,
        out: &mut SMatrix<f64, N, N>,
    ) {
        self.add_gqg_nav(v, scale, out);
        for i in 0..3 {
            if N == N15 {
                out[(BA + i, BA + i)] += v.acc_bias * scale;
                out[(BG + i, BG + i)] += v.gyro_bias * scale;
            }
        }
    }

    /// The velocity and attitude part of [`Linearization::add_gqg`] alone. The accelerometer
    /// noise enters the velocity as `R Q_a Rᵀ`; with `Q_a = R_nbᵀ diag(acc, acc, acc_vertical)
    /// R_nb` that is the navigation-frame diagonal, which is `acc I` in every frame when the
    /// two are equal.
    #[inline]
    pub fn add_gqg_nav<const N: usize>(
        &self,
        v: &NoiseVariances,
        scale: f64,
        out: &mut SMatrix<f64, N, N>,
    ) {
        for i in 0..3 {
            out[(VEL + i, VEL + i)] += if i == 2 { v.acc_vertical } else { v.acc } * scale;
            out[(ATT + i, ATT + i)] += v.gyro * scale;
        }
    }

    /// The noise-input matrix G (N×12) for `w = [w_a, w_ω, w_ba, w_bω]`.
    pub fn g_matrix<const N: usize>(&self) -> SMatrix<f64, N, 12> {
        let mut g = SMatrix::<f64, N, 12>::zeros();
        g.fixed_view_mut::<3, 3>(VEL, 0).copy_from(&(-self.r_nb));
        g.fixed_view_mut::<3, 3>(ATT, 3).copy_from(&self.r_nb);
        if N == N15 {
            g.fixed_view_mut::<3, 3>(BA, 6)
                .copy_from(&Matrix3::identity());
            g.fixed_view_mut::<3, 3>(BG, 9)
                .copy_from(&Matrix3::identity());
        }
        g
    }
}

/// `out = B + Bᵀ` in one pass that reads B both ways and writes `out` contiguously (exactly
/// symmetric: both triangles add the same two numbers).
#[inline]
pub fn add_transpose_into<const N: usize>(b: &SMatrix<f64, N, N>, out: &mut SMatrix<f64, N, N>) {
    let (bc, oc) = (&b.data.0, &mut out.data.0);
    // 2×2 blocks: the transposed reads of a block are two contiguous pairs (rows j, j+1 of
    // columns r and r+1), so they load as vectors; the odd last row and column go one by one.
    let even = N - N % 2;
    for j in (0..even).step_by(2) {
        for r in (0..even).step_by(2) {
            let (c0, c1) = (&bc[r], &bc[r + 1]);
            let (t00, t01, t10, t11) = (c0[j], c1[j], c0[j + 1], c1[j + 1]);
            oc[j][r] = bc[j][r] + t00;
            oc[j][r + 1] = bc[j][r + 1] + t01;
            oc[j + 1][r] = bc[j + 1][r] + t10;
            oc[j + 1][r + 1] = bc[j + 1][r + 1] + t11;
        }
        for r in even..N {
            oc[j][r] = bc[j][r] + bc[r][j];
            oc[j + 1][r] = bc[j + 1][r] + bc[r][j + 1];
        }
    }
    for j in even..N {
        for r in 0..N {
            oc[j][r] = bc[j][r] + bc[r][j];
        }
    }
}

/// H of the ZUPT (eq. 5 with `h = v`): 3×N selecting the velocity.
pub fn h_zupt<const N: usize>() -> SMatrix<f64, 3, N> {
    let mut h = SMatrix::<f64, 3, N>::zeros();
    h.fixed_view_mut::<3, 3>(0, VEL)
        .copy_from(&Matrix3::identity());
    h
}

/// H of ZUPT plus ZARU (eqs. 17, 23): 6×15 selecting velocity and gyro bias.
pub fn h_zupt_zaru() -> SMatrix<f64, 6, N15> {
    let mut h = SMatrix::<f64, 6, N15>::zeros();
    h.fixed_view_mut::<3, 3>(0, VEL)
        .copy_from(&Matrix3::identity());
    h.fixed_view_mut::<3, 3>(3, BG)
        .copy_from(&Matrix3::identity());
    h
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mechanization::derivative;
    use crate::portable::Portable;
    use crate::state::{ImuSample, NavState};
    use nalgebra::{Quaternion, UnitQuaternion};
    use rand::{Rng, SeedableRng};

    fn random_state(rng: &mut impl Rng) -> (NavState, ImuSample) {
        let mut v = || {
            Vector3::new(
                rng.random_range(-2.0..2.0),
                rng.random_range(-2.0..2.0),
                rng.random_range(-2.0..2.0),
            )
        };
        let q = UnitQuaternion::from_scaled_axis(v() * 1.3).into_inner();
        let x = NavState {
            pos_m: v(),
            vel_m_s: v(),
            q_nb: q,
            bias_acc_m_s2: v() * 0.1,
            bias_gyro_rad_s: v() * 0.01,
        };
        let u = ImuSample {
            t_s: 0.0,
            acc_m_s2: v() * 5.0,
            gyro_rad_s: v(),
        };
        (x, u)
    }

    /// F of the error model equals the finite-difference derivative of the error state under the
    /// nonlinear dynamics f of eq. (2): `d/dt (x(δx) ⊟ x̂) ≈ F δx` for small δx (central differences).
    #[test]
    fn f_matches_finite_differences() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(7);
        for _ in 0..20 {
            let (x, u) = random_state(&mut rng);
            let rates = BiasRates {
                acc_per_s: Vector3::new(0.01, 0.02, 0.03),
                gyro_per_s: Vector3::new(0.04, 0.05, 0.06),
            };
            let g = 9.81;
            let lin = Linearization {
                r_nb: x.r_nb(),
                f_n: x.r_nb() * (u.acc_m_s2 - x.bias_acc_m_s2),
                rates,
            };
            let F = lin.dense::<15>();
            // d/dt of δx(t) = x_pert(t) ⊟ x̂(t) at t = 0, by a tiny exact-enough Euler step dt.
            let dt = 1e-7;
            let flow = |s: &NavState| {
                let d = derivative(s, &u, g, &rates);
                let mut o = *s;
                o.pos_m += d.pos_m * dt;
                o.vel_m_s += d.vel_m_s * dt;
                o.q_nb = Quaternion::from(o.q_nb.coords + d.q_nb.coords * dt);
                o.bias_acc_m_s2 += d.bias_acc_m_s2 * dt;
                o.bias_gyro_rad_s += d.bias_gyro_rad_s * dt;
                o.normalize();
                o
            };
            let x1 = flow(&x);
            let h = 1e-4;
            for j in 0..15 {
                let mut col = [0.0; 15];
                for (sgn, sink) in [(1.0, 1.0), (-1.0, -1.0)] {
                    let mut dx = [0.0; 15];
                    dx[j] = sgn * h;
                    let xp = x.boxplus(&dx);
                    let e1 = flow(&xp).boxminus(&x1);
                    for i in 0..15 {
                        col[i] += sink * (e1[i] - dx[i]) / dt / (2.0 * h);
                    }
                }
                for i in 0..15 {
                    assert!(
                        (col[i] - F[(i, j)]).abs() < 2e-3 * (1.0 + F[(i, j)].abs()),
                        "F[{i},{j}] = {} fd {}",
                        F[(i, j)],
                        col[i]
                    );
                }
            }
        }
    }

    /// H of ZUPT and ZARU equals the finite-difference Jacobian of h(x) = [v, b_ω] in error coordinates.
    #[test]
    fn h_matches_finite_differences() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(8);
        let (x, _) = random_state(&mut rng);
        let h_of = |s: &NavState| {
            [
                s.vel_m_s.x,
                s.vel_m_s.y,
                s.vel_m_s.z,
                s.bias_gyro_rad_s.x,
                s.bias_gyro_rad_s.y,
                s.bias_gyro_rad_s.z,
            ]
        };
        let H = h_zupt_zaru();
        let eps = 1e-6;
        for j in 0..15 {
            let mut dx = [0.0; 15];
            dx[j] = eps;
            let (a, b) = (h_of(&x.boxplus(&dx)), h_of(&x));
            for i in 0..6 {
                assert!(((a[i] - b[i]) / eps - H[(i, j)]).abs() < 1e-6);
            }
        }
        assert_eq!(h_zupt::<15>(), H.fixed_rows::<3>(0).into_owned());
    }

    /// `add_transpose_into` is `B + Bᵀ` to the last bit, for even and odd sizes.
    #[test]
    fn add_transpose_is_b_plus_bt() {
        fn check<const N: usize>() {
            let b = SMatrix::<f64, N, N>::from_fn(|i, j| (i as f64 * 1.7 - j as f64 * 0.3).psin());
            let mut out = SMatrix::<f64, N, N>::repeat(f64::NAN);
            add_transpose_into(&b, &mut out);
            assert_eq!(out, b + b.transpose(), "N = {N}");
        }
        check::<9>();
        check::<15>();
        check::<4>();
    }

    /// `apply` equals the dense product, and the 9-state F is the 15-state F with the bias rows and columns removed.
    #[test]
    fn block_apply_equals_dense_and_nine_is_subset() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(9);
        let (x, u) = random_state(&mut rng);
        let lin = Linearization {
            r_nb: x.r_nb(),
            f_n: x.r_nb() * u.acc_m_s2,
            rates: BiasRates::default(),
        };
        let m = SMatrix::<f64, 15, 15>::from_fn(|i, j| ((i * 7 + j * 3) % 11) as f64 - 5.0);
        let dense = lin.dense::<15>() * m;
        assert!((lin.apply(&m) - dense).norm() < 1e-12);
        assert!((lin.mul_ft(&m) - m * lin.dense::<15>().transpose()).norm() < 1e-12);
        let ps = m * m.transpose();
        let qv = NoiseVariances {
            acc: 0.3,
            acc_vertical: 0.3,
            gyro: 0.2,
            acc_bias: 0.1,
            gyro_bias: 0.05,
        };
        let fd = lin.dense::<15>();
        assert!(
            (lin.riccati(&ps, &qv) - (fd * ps + ps * fd.transpose() + lin.gqg::<15>(&qv))).norm()
                < 1e-10
        );
        let f9 = lin.dense::<9>();
        assert_eq!(f9, lin.dense::<15>().fixed_view::<9, 9>(0, 0).into_owned());
        let v = NoiseVariances {
            acc: 0.3,
            acc_vertical: 0.3,
            gyro: 0.2,
            acc_bias: 0.1,
            gyro_bias: 0.05,
        };
        let g = lin.g_matrix::<15>();
        let q = SMatrix::<f64, 12, 12>::from_diagonal(&nalgebra::SVector::<f64, 12>::from_fn(
            |i, _| [v.acc, v.gyro, v.acc_bias, v.gyro_bias][i / 3],
        ));
        assert!((g * q * g.transpose() - lin.gqg::<15>(&v)).norm() < 1e-12);
    }

    /// A vertical accelerometer noise of its own is the body-frame noise
    /// `R_nbᵀ diag(acc, acc, acc_vertical) R_nb` through G: the velocity's noise is that
    /// diagonal in the navigation frame (north, east, down), whatever the attitude.
    #[test]
    fn vertical_acc_noise_is_the_navigation_frame_diagonal() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(11);
        let (x, u) = random_state(&mut rng);
        let lin = Linearization {
            r_nb: x.r_nb(),
            f_n: x.r_nb() * u.acc_m_s2,
            rates: BiasRates::default(),
        };
        let v = NoiseVariances {
            acc: 0.3,
            acc_vertical: 0.04,
            gyro: 0.2,
            acc_bias: 0.1,
            gyro_bias: 0.05,
        };
        let r = x.r_nb();
        let qa = r.transpose() * Matrix3::from_diagonal(&Vector3::new(0.3, 0.3, 0.04)) * r;
        let mut q = SMatrix::<f64, 12, 12>::from_diagonal(&nalgebra::SVector::<f64, 12>::from_fn(
            |i, _| [0.0, v.gyro, v.acc_bias, v.gyro_bias][i / 3],
        ));
        q.fixed_view_mut::<3, 3>(0, 0).copy_from(&qa);
        let g = lin.g_matrix::<15>();
        let gqg = lin.gqg::<15>(&v);
        assert!((g * q * g.transpose() - gqg).norm() < 1e-12);
        assert_eq!(gqg[(VEL + 2, VEL + 2)], 0.04);
        assert_eq!(gqg[(VEL, VEL)], 0.3);
    }
}
