//! Covariance time update by Runge-Kutta with fused stages, and the measurement update of P.
//!
//! The Riccati equation `Ṗ = F P + P Fᵀ + G Q Gᵀ` (eq. 7) is linear in P, and P is symmetric.
//! [`chain_step`] integrates it with a chain tableau (Euler, Heun, RK4; see
//! [`integrator::Chain`]) in place, with the scratch matrices in a caller-held [`Workspace`]:
//!
//! 1. `B = P Fᵀ` by F's blocks ([`Linearization::mul_ft_into`]: columns of B are short
//!    combinations of contiguous columns of P);
//! 2. `Ṗ = B + Bᵀ` in one pass ([`add_transpose_into`]), then `G Q Gᵀ` on its 3×3 blocks;
//! 3. one pass adds `w Ṗ` to the result and writes the next stage's input `P₀ + a Ṗ`.
//!
//! Working on one triangle only (and mirroring the stage inputs, since B needs whole columns)
//! was measured slower than these three contiguous passes, and so was fusing 2 and 3 into one
//! pass with strided reads. The result is bit-for-bit that of [`integrator::rk_step`] with
//! [`Linearization::riccati`]: the same products are summed in the same order (tested below),
//! and exactly symmetric. `benches/benches/filter.rs` (`riccati_rk4_15`) measures it against
//! the generic step and against dense products.

use nalgebra::{SMatrix, SVector};

use crate::integrator::{self, Chain, Method};
use crate::jacobian::{add_transpose_into, Linearization, NoiseVariances};

/// Scratch matrices of [`chain_step`], held by the caller so that a step neither clears nor
/// copies them (an `N×N` matrix of `f64` is 1.8 kB at N = 15).
#[derive(Debug, Clone)]
pub struct Workspace<const N: usize> {
    p0: SMatrix<f64, N, N>,
    b: SMatrix<f64, N, N>,
    k: SMatrix<f64, N, N>,
    stage: [SMatrix<f64, N, N>; 2],
}

impl<const N: usize> Default for Workspace<N> {
    fn default() -> Self {
        let z = SMatrix::<f64, N, N>::zeros();
        Self {
            p0: z,
            b: z,
            k: z,
            stage: [z; 2],
        }
    }
}

/// One step of size `h_s` (s) of the Riccati equation, in place on the symmetric `p`, with F
/// and G linearised at `lins[i]` in stage `i` and noise `q` (spectral densities).
///
/// The weights of a chain tableau are all non-zero (Euler, Heun, RK4), so no stage is skipped.
pub fn chain_step<const N: usize, const S: usize>(
    tab: &Chain<S>,
    p: &mut SMatrix<f64, N, N>,
    h_s: f64,
    q: &NoiseVariances,
    lins: &[Linearization; S],
    ws: &mut Workspace<N>,
) {
    let Workspace { p0, b, k, stage } = ws;
    // p accumulates the result; p0 keeps the start value that every stage input is built on.
    p0.copy_from(p);
    for i in 0..S {
        // Stage inputs alternate between two buffers; stage 0 reads p0 itself.
        let (even, odd) = stage.split_at_mut(1);
        let (input, next) = if i % 2 == 0 {
            (&odd[0], &mut even[0])
        } else {
            (&even[0], &mut odd[0])
        };
        lins[i].mul_ft_into(if i == 0 { &*p0 } else { input }, b);
        // k = B + Bᵀ in one pass that reads B both ways, then G Q Gᵀ on its blocks; the
        // combination below then runs over contiguous memory (measured faster than combining
        // only the upper triangle column by column, or fusing everything into the strided pass).
        add_transpose_into(b, k);
        lins[i].add_gqg(q, 1.0, k);
        let w = h_s * tab.b[i];
        if i + 1 < S {
            let a = h_s * tab.sub[i + 1];
            let it = p.as_mut_slice().iter_mut().zip(next.as_mut_slice());
            for ((ac, nx), (p, d)) in it.zip(p0.as_slice().iter().zip(k.as_slice())) {
                *ac += d * w;
                *nx = p + d * a;
            }
        } else {
            for (ac, d) in p.as_mut_slice().iter_mut().zip(k.as_slice()) {
                *ac += d * w;
            }
        }
    }
}

/// One step with method `m`, in place on `p`: [`chain_step`] for Euler, Heun and RK4, the
/// generic [`integrator::rk_step`] for RK6. `lins[i]` is the linearization of stage `i`.
pub fn step<const N: usize>(
    m: Method,
    p: &mut SMatrix<f64, N, N>,
    h_s: f64,
    q: &NoiseVariances,
    lins: &[Linearization; 7],
    ws: &mut Workspace<N>,
) {
    let l = lins;
    match m {
        Method::Euler => chain_step(&integrator::EULER_CHAIN, p, h_s, q, &[l[0]], ws),
        Method::Heun => chain_step(&integrator::HEUN_CHAIN, p, h_s, q, &[l[0], l[1]], ws),
        Method::Rk4 => chain_step(
            &integrator::RK4_CHAIN,
            p,
            h_s,
            q,
            &[l[0], l[1], l[2], l[3]],
            ws,
        ),
        Method::Rk6 => {
            let mut i = 0;
            *p = integrator::rk_step(&integrator::RK6, p, h_s, |_, s| {
                let k = l[i].riccati(s, q);
                i += 1;
                k
            });
        }
    }
}

/// OpenShoe's discrete covariance step (eqs. 12–13), in place on the symmetric `p`:
/// `Φ = I + Ts F`, `P ← Φ P Φᵀ + Ts² G Q Gᵀ`, expanded as
/// `P + Ts (F P + P Fᵀ) + Ts² F P Fᵀ + Ts² G Q Gᵀ` and formed column by column:
/// `B = P Fᵀ`, `Bᵀ = F P`, `F P Fᵀ = (F P) Fᵀ`, all with F's blocks.
/// `q` holds the per-sample variances σ². The result is symmetrised.
pub fn discrete_step<const N: usize>(
    p: &mut SMatrix<f64, N, N>,
    lin: &Linearization,
    q: &NoiseVariances,
    ts_s: f64,
    ws: &mut Workspace<N>,
) {
    let Workspace { b, stage, .. } = ws;
    let [fp, fpf] = stage;
    lin.mul_ft_into(p, b);
    {
        let (bc, tc) = (&b.data.0, &mut fp.data.0);
        for j in 0..N {
            for r in 0..N {
                tc[j][r] = bc[r][j];
            }
        }
    }
    lin.mul_ft_into(fp, fpf);
    let ts2 = ts_s * ts_s;
    let it = p
        .as_mut_slice()
        .iter_mut()
        .zip(fp.as_slice().iter().zip(b.as_slice()));
    for ((p, (a, at)), c) in it.zip(fpf.as_slice()) {
        *p = (*p + (a + at) * ts_s) + c * ts2;
    }
    // Ts² G Q Gᵀ last, on its blocks only (elsewhere it is zero, and adding zero is exact).
    lin.add_gqg(q, ts2, p);
    symmetrize(p);
}

/// The measurement update of P for a measurement of the states `idx` themselves (H selects
/// them, as ZUPT and ZARU do: eqs. 5, 17) with variances `r_var`, in place; returns the gain K
/// of eq. (9), or `None` if `H P Hᵀ + R` is not positive definite (P is unchanged then).
///
/// `P Hᵀ` is P's columns `idx` and `H P Hᵀ` their rows `idx`, so nothing is multiplied by H.
/// `joseph` selects eq. (11), `(I − K H) P (I − K H)ᵀ + K R Kᵀ`, over OpenShoe's `(I − K H) P`;
/// every product runs over contiguous columns. The result is symmetrised.
pub fn selection_update<const N: usize, const M: usize>(
    p: &mut SMatrix<f64, N, N>,
    idx: [usize; M],
    r_var: &SVector<f64, M>,
    joseph: bool,
) -> Option<SMatrix<f64, N, M>> {
    let mut pht = SMatrix::<f64, N, M>::zeros();
    for (m, &i) in idx.iter().enumerate() {
        pht.data.0[m] = p.data.0[i];
    }
    let s = SMatrix::<f64, M, M>::from_fn(|i, j| {
        pht[(idx[i], j)] + if i == j { r_var[i] } else { 0.0 }
    });
    let s_inv = s.cholesky()?.inverse();
    // K = P Hᵀ S⁻¹, column by column.
    let mut k = SMatrix::<f64, N, M>::zeros();
    for m in 0..M {
        let col = &mut k.data.0[m];
        for l in 0..M {
            let (src, w) = (&pht.data.0[l], s_inv[(l, m)]);
            for e in 0..N {
                col[e] += src[e] * w;
            }
        }
    }
    // (I − K H) P: column c is P₍c₎ − Σₘ Kₘ (P Hᵀ)₍c,m₎.
    for c in 0..N {
        let mut t = [0.0; N];
        for m in 0..M {
            let (km, w) = (&k.data.0[m], pht[(c, m)]);
            for e in 0..N {
                t[e] += km[e] * w;
            }
        }
        for (pe, te) in p.data.0[c].iter_mut().zip(t) {
            *pe -= te;
        }
    }
    if joseph {
        // A = (I − K H) P; A (I − K H)ᵀ + K R Kᵀ: column c is A₍c₎ − Σₘ A₍idx m₎ K₍c,m₎ + Σₘ Kₘ rₘ K₍c,m₎.
        let mut aht = SMatrix::<f64, N, M>::zeros();
        for (m, &i) in idx.iter().enumerate() {
            aht.data.0[m] = p.data.0[i];
        }
        for c in 0..N {
            let (mut u, mut v) = ([0.0; N], [0.0; N]);
            for m in 0..M {
                let kcm = k[(c, m)];
                let (am, km, rk) = (&aht.data.0[m], &k.data.0[m], r_var[m] * kcm);
                for e in 0..N {
                    u[e] += am[e] * kcm;
                    v[e] += km[e] * rk;
                }
            }
            for ((pe, ue), ve) in p.data.0[c].iter_mut().zip(u).zip(v) {
                *pe = (*pe - ue) + ve;
            }
        }
    }
    symmetrize(p);
    Some(k)
}

/// `P ← (P + Pᵀ) / 2`.
#[inline]
pub fn symmetrize<const N: usize>(p: &mut SMatrix<f64, N, N>) {
    let c = &mut p.data.0;
    for j in 0..N {
        for i in (j + 1)..N {
            let m = 0.5 * (c[j][i] + c[i][j]);
            c[j][i] = m;
            c[i][j] = m;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math;
    use crate::mechanization::BiasRates;
    use nalgebra::Vector3;

    fn lins() -> [Linearization; 7] {
        std::array::from_fn(|i| {
            let t = i as f64 * 0.3;
            Linearization {
                r_nb: math::dcm_from_euler(0.1 + t, -0.2 * t, 0.7 - t),
                f_n: Vector3::new(1.0 + t, -2.0, -9.0 + t * t),
                rates: BiasRates {
                    acc_per_s: Vector3::new(0.0, 0.01, 0.02),
                    gyro_per_s: Vector3::new(0.03, 0.0, 0.05),
                },
            }
        })
    }

    fn spd<const N: usize>() -> SMatrix<f64, N, N> {
        let m = SMatrix::<f64, N, N>::from_fn(|i, j| ((i * 7 + j * 3) % 11) as f64 * 0.01 - 0.05);
        m * m.transpose() + SMatrix::<f64, N, N>::identity() * 1e-3
    }

    /// The fused step equals the generic Runge-Kutta step of
    /// [`Linearization::riccati`] to the last bit, for 9 and 15 states and every method,
    /// with F different in every stage.
    #[test]
    fn fused_equals_generic_bitwise() {
        fn check<const N: usize>() {
            let l = lins();
            let q = NoiseVariances {
                acc: 0.3,
                gyro: 0.2,
                acc_bias: 0.1,
                gyro_bias: 0.05,
            };
            let p0 = spd::<N>();
            for m in [Method::Euler, Method::Heun, Method::Rk4, Method::Rk6] {
                let mut i = 0;
                let generic = integrator::step(m, &p0, 0.004, |_, p| {
                    let k = l[i].riccati(p, &q);
                    i += 1;
                    k
                });
                let mut fused = p0;
                step(m, &mut fused, 0.004, &q, &l, &mut Workspace::default());
                assert_eq!(generic, fused, "{m:?}, N = {N}");
                assert_eq!(fused, fused.transpose());
            }
        }
        check::<9>();
        check::<15>();
    }

    /// The selection update equals the textbook dense update with H as a matrix, for both forms
    /// (relative 1e-13: the sums are grouped differently), and the Joseph form stays positive
    /// definite where the plain form is algebraically identical.
    #[test]
    fn selection_update_equals_dense() {
        let p0 = spd::<15>();
        let idx = [3, 4, 5, 12, 13, 14];
        let r = SVector::<f64, 6>::new(1e-4, 2e-4, 3e-4, 1e-3, 2e-3, 3e-3);
        let mut h = SMatrix::<f64, 6, 15>::zeros();
        for (m, &i) in idx.iter().enumerate() {
            h[(m, i)] = 1.0;
        }
        let rm = SMatrix::<f64, 6, 6>::from_diagonal(&r);
        let s = h * p0 * h.transpose() + rm;
        let k = p0 * h.transpose() * s.try_inverse().unwrap();
        let ikh = SMatrix::<f64, 15, 15>::identity() - k * h;
        let simple = ikh * p0;
        let joseph = ikh * p0 * ikh.transpose() + k * rm * k.transpose();
        for (form, want) in [(false, simple), (true, joseph)] {
            let mut p = p0;
            let kk = selection_update(&mut p, idx, &r, form).unwrap();
            assert!((kk - k).norm() <= 1e-13 * k.norm());
            let want = (want + want.transpose()) * 0.5;
            assert!((p - want).norm() <= 1e-13 * want.norm(), "joseph = {form}");
        }
        let mut bad = p0;
        let neg = SVector::<f64, 6>::repeat(-10.0);
        assert!(selection_update(&mut bad, idx, &neg, true).is_none());
        assert_eq!(bad, p0);
    }
}
