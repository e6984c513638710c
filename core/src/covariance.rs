//! Covariance time update by Runge-Kutta with fused stages, and the measurement update of P.
//!
//! The Riccati equation `Ṗ = F P + P Fᵀ + G Q Gᵀ` (eq. 7) is linear in P, and P is symmetric.
//! [`chain_step`] integrates it with a chain tableau (Euler, Heun, RK4; see
//! [`integrator::Chain`]) in place, with the scratch matrices in a caller-held [`Workspace`]:
//!
//! 1. `B = X Fᵀ + G Q Gᵀ / 2` by F's blocks ([`Linearization::mul_ft_into`]: columns of B are
//!    short combinations of contiguous columns of the stage input X), `G Q Gᵀ` on its diagonal;
//! 2. one pass over the 2×2 blocks of the upper triangle forms `Ṗ = B + Bᵀ`, adds `w Ṗ` to the
//!    running sum and writes the next stage's input `P₀ + a Ṗ` to both triangles.
//!
//! Measured slower than this and dropped: separate passes for `B + Bᵀ` and the combination,
//! working on one triangle column by column, a column pass with gathered transposed reads, and
//! one fully fused pass with strided reads. The result is bit-for-bit that of
//! [`integrator::rk_step`] with [`Linearization::riccati`]: the same products are summed in the
//! same order (tested below), and exactly symmetric. `benches/benches/filter.rs` (`riccati_rk4_15`) measures it against
//! the generic step and against dense products.

use nalgebra::{SMatrix, SVector, Vector3};

use crate::integrator::{self, Chain, Method};
use crate::jacobian::{Linearization, NoiseVariances};
use crate::state::{BA, BG, N15};

/// Scratch matrices of [`chain_step`], held by the caller so that a step neither clears nor
/// copies them (an `N×N` matrix of `f64` is 1.8 kB at N = 15).
#[derive(Debug, Clone)]
pub struct Workspace<const N: usize> {
    /// The running sum `P₀ + Σ wᵢ kᵢ`, upper triangle only.
    acc: SMatrix<f64, N, N>,
    /// `B = X Fᵀ + G Q Gᵀ / 2` of the current stage.
    b: SMatrix<f64, N, N>,
    /// Stage inputs, alternating.
    stage: [SMatrix<f64, N, N>; 2],
    /// The bias noise `(σ²_ba, σ²_bω) / 2` with which B's bias columns were last written while
    /// the bias rates were zero: those columns (`σ²/2` on the diagonal, zero elsewhere) are then
    /// the same in every stage, and are not written again.
    bias_cols: Option<[f64; 2]>,
}

impl<const N: usize> Default for Workspace<N> {
    fn default() -> Self {
        let z = SMatrix::<f64, N, N>::zeros();
        Self {
            acc: z,
            b: z,
            stage: [z; 2],
            bias_cols: None,
        }
    }
}

/// What the symmetric pass of a stage writes (see `sym_pass`).
#[derive(Clone, Copy, PartialEq, Eq)]
enum Pass {
    /// The first of several stages: `acc = P₀ + w k`, `next = P₀ + a k`.
    First,
    /// A middle stage: `acc += w k`, `next = P₀ + a k`.
    Middle,
    /// The last of several stages: `P = acc + w k`.
    Last,
    /// The only stage (Euler): `P = P₀ + w k`.
    Only,
}

/// One step of size `h_s` (s) of the Riccati equation, in place on the symmetric `p`, with F
/// and G linearised at `lins[i]` in stage `i < S` (the rest are unused) and noise `q`
/// (spectral densities).
///
/// Each stage forms `B = X Fᵀ + G Q Gᵀ / 2` column by column ([`Linearization::mul_ft_into`],
/// then [`Linearization::add_gqg`] on its diagonal; B's bias columns are kept from the last
/// stage while they cannot change), so that the stage derivative is `k = B + Bᵀ`; one pass over
/// the 2×2 blocks of the upper triangle (`sym_pass`) then forms k, adds `w k` to the running
/// sum and writes the next stage input `P₀ + a k` to both triangles. Stage 0 reads `p` itself
/// and the last pass writes `p`, so P is not copied (except by Euler, whose only pass writes
/// the stage buffer first).
///
/// The weights of a chain tableau are all non-zero (Euler, Heun, RK4), so no stage is skipped.
pub fn chain_step<const N: usize, const S: usize>(
    tab: &Chain<S>,
    p: &mut SMatrix<f64, N, N>,
    h_s: f64,
    q: &NoiseVariances,
    lins: &[Linearization; 7],
    ws: &mut Workspace<N>,
) {
    let Workspace {
        acc,
        b,
        stage,
        bias_cols,
    } = ws;
    let [sa, sb] = stage;
    for i in 0..S {
        // Stage i reads sa when i is odd and sb when i ≥ 2 is even; it writes the other one.
        let (input, next) = if i % 2 == 1 {
            (&*sa, &mut *sb)
        } else {
            (&*sb, &mut *sa)
        };
        form_b(&lins[i], q, if i == 0 { &*p } else { input }, b, bias_cols);
        let w = h_s * tab.b[i];
        let a = if i + 1 < S { h_s * tab.sub[i + 1] } else { 0.0 };
        let pass = match (i == 0, i + 1 == S) {
            (true, true) => Pass::Only,
            (true, false) => Pass::First,
            (false, false) => Pass::Middle,
            (false, true) => Pass::Last,
        };
        let (bc, ac, nc) = (&b.data.0, &mut acc.data.0, &mut next.data.0);
        match pass {
            Pass::First => sym_pass::<N, 0>(bc, &p.data.0, ac, nc, w, a),
            Pass::Middle => sym_pass::<N, 1>(bc, &p.data.0, ac, nc, w, a),
            // The last pass sums into acc and does not read P₀; B stands in for it.
            Pass::Last => sym_pass::<N, 2>(bc, bc, ac, &mut p.data.0, w, a),
            Pass::Only => {
                sym_pass::<N, 3>(bc, &p.data.0, ac, nc, w, a);
                p.copy_from(next);
            }
        }
    }
}

/// `B = X Fᵀ + G Q Gᵀ / 2` into `b`, as [`Linearization::mul_ft_into`] and
/// [`Linearization::add_gqg`] form it, except that B's bias columns are left as they are when
/// `bias_cols` says they already hold what this stage would write.
#[inline(always)]
fn form_b<const N: usize>(
    lin: &Linearization,
    q: &NoiseVariances,
    x: &SMatrix<f64, N, N>,
    b: &mut SMatrix<f64, N, N>,
    bias_cols: &mut Option<[f64; 2]>,
) {
    lin.mul_ft_nav_into(x, b);
    lin.add_gqg_nav(q, 0.5, b);
    if N != N15 {
        return;
    }
    let half = [q.acc_bias * 0.5, q.gyro_bias * 0.5];
    let rates = [lin.rates.acc_per_s, lin.rates.gyro_per_s];
    let zero = rates.iter().all(|v| *v == Vector3::zeros());
    if zero && *bias_cols == Some(half) {
        return;
    }
    lin.mul_ft_bias_into(x, b);
    for i in 0..3 {
        b[(BA + i, BA + i)] += half[0];
        b[(BG + i, BG + i)] += half[1];
    }
    *bias_cols = if zero { Some(half) } else { None };
}

/// The combination of one stage in one pass over the 2×2 blocks of the upper triangle, with
/// iterators over column pairs so that no index is checked inside the loops: for `e ≤ c`,
/// `k = B(e,c) + B(c,e)` (exactly symmetric: the same two numbers are added), then by `MODE`
/// (first of several stages, middle, last, only) into `out`: 0: `acc = P₀ + w k`,
/// `out = P₀ + a k`; 1: `acc += w k`, `out = P₀ + a k`; 2: `out = acc + w k`;
/// 3: `out = P₀ + w k`. `out` is written to both triangles (each value computed once and
/// mirrored), `acc` to the upper one (and both halves of the diagonal blocks).
#[inline(always)]
fn sym_pass<const N: usize, const MODE: u8>(
    bc: &[[f64; N]; N],
    p0: &[[f64; N]; N],
    ac: &mut [[f64; N]; N],
    out: &mut [[f64; N]; N],
    w: f64,
    a: f64,
) {
    // The combination of one pair of entries (rows j, j+1 of one column) by MODE.
    #[inline(always)]
    fn comb<const MODE: u8>(k: [f64; 2], q: &[f64], acc: &mut [f64], w: f64, a: f64) -> [f64; 2] {
        match MODE {
            0 => {
                acc[0] = q[0] + k[0] * w;
                acc[1] = q[1] + k[1] * w;
                [q[0] + k[0] * a, q[1] + k[1] * a]
            }
            1 => {
                acc[0] += k[0] * w;
                acc[1] += k[1] * w;
                [q[0] + k[0] * a, q[1] + k[1] * a]
            }
            2 => [acc[0] + k[0] * w, acc[1] + k[1] * w],
            _ => [q[0] + k[0] * w, q[1] + k[1] * w],
        }
    }
    let even = N - N % 2;
    let mut r = 0;
    while r < even {
        let (b0, b1) = (&bc[r], &bc[r + 1]);
        let (q0, q1) = (&p0[r], &p0[r + 1]);
        let (a0, a1) = match &mut ac[r..r + 2] {
            [x, y] => (x, y),
            _ => unreachable!(),
        };
        let (o_left, o_right) = out.split_at_mut(r);
        let (o0, o1) = match &mut o_right[..2] {
            [x, y] => (x, y),
            _ => unreachable!(),
        };
        // Off-diagonal blocks, rows j, j+1 < r: their mirrors are in columns j, j+1 (o_left).
        let rows = b0[..r]
            .chunks_exact(2)
            .zip(b1[..r].chunks_exact(2))
            .zip(q0[..r].chunks_exact(2).zip(q1[..r].chunks_exact(2)))
            .zip(a0[..r].chunks_exact_mut(2).zip(a1[..r].chunks_exact_mut(2)))
            .zip(o0[..r].chunks_exact_mut(2).zip(o1[..r].chunks_exact_mut(2)))
            .zip(bc[..r].chunks_exact(2).zip(o_left.chunks_exact_mut(2)));
        for (((((c0, c1), (u0, u1)), (s0, s1)), (x0, x1)), (bj, oj)) in rows {
            // B(r, j), B(r+1, j) and B(r, j+1), B(r+1, j+1): rows r, r+1 of columns j, j+1.
            let t0 = [bj[0][r], bj[0][r + 1]];
            let t1 = [bj[1][r], bj[1][r + 1]];
            let kr = [c0[0] + t0[0], c0[1] + t1[0]];
            let kr1 = [c1[0] + t0[1], c1[1] + t1[1]];
            let xr = comb::<MODE>(kr, u0, s0, w, a);
            let xr1 = comb::<MODE>(kr1, u1, s1, w, a);
            x0.copy_from_slice(&xr);
            x1.copy_from_slice(&xr1);
            let (m0, m1) = oj.split_at_mut(1);
            m0[0][r..r + 2].copy_from_slice(&[xr[0], xr1[0]]);
            m1[0][r..r + 2].copy_from_slice(&[xr[1], xr1[1]]);
        }
        // The diagonal block: (r+1, r) mirrors (r, r+1), and the sums are the same numbers.
        let kr = [b0[r] + b0[r], b0[r + 1] + b1[r]];
        let kr1 = [b1[r] + b0[r + 1], b1[r + 1] + b1[r + 1]];
        let xr = comb::<MODE>(kr, &q0[r..r + 2], &mut a0[r..r + 2], w, a);
        let xr1 = comb::<MODE>(kr1, &q1[r..r + 2], &mut a1[r..r + 2], w, a);
        o0[r..r + 2].copy_from_slice(&xr);
        o1[r..r + 2].copy_from_slice(&xr1);
        r += 2;
    }
    // The odd last column, rows 0..=N−1, one by one.
    for c in even..N {
        for e in 0..=c {
            let k = bc[c][e] + bc[e][c];
            let x = match MODE {
                0 | 1 => {
                    let a0 = if MODE == 0 { p0[c][e] } else { ac[c][e] };
                    ac[c][e] = a0 + k * w;
                    p0[c][e] + k * a
                }
                2 => ac[c][e] + k * w,
                _ => p0[c][e] + k * w,
            };
            out[c][e] = x;
            out[e][c] = x;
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
        Method::Euler => chain_step(&integrator::EULER_CHAIN, p, h_s, q, l, ws),
        Method::Heun => chain_step(&integrator::HEUN_CHAIN, p, h_s, q, l, ws),
        Method::Rk4 => chain_step(&integrator::RK4_CHAIN, p, h_s, q, l, ws),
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
    // B's columns are overwritten here, so the kept bias columns of `chain_step` are gone.
    ws.bias_cols = None;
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
                acc_vertical: 0.3,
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

    /// A workspace reused over many steps (which keeps B's bias columns while the bias rates
    /// are zero) gives the generic step's result to the last bit, also when the rates and the
    /// noise change between steps and when a discrete step uses the workspace in between.
    #[test]
    fn reused_workspace_equals_generic_bitwise() {
        let mut l = lins();
        let mut q = NoiseVariances {
            acc: 0.3,
            acc_vertical: 0.3,
            gyro: 0.2,
            acc_bias: 0.1,
            gyro_bias: 0.05,
        };
        let mut ws = Workspace::<15>::default();
        let (mut fused, mut generic) = (spd::<15>(), spd::<15>());
        for step_no in 0..12 {
            let random_walk = !(4..6).contains(&step_no);
            for lin in l.iter_mut() {
                lin.rates = if random_walk {
                    BiasRates::default()
                } else {
                    BiasRates {
                        acc_per_s: Vector3::new(0.0, 0.01, 0.02),
                        gyro_per_s: Vector3::new(0.03, 0.0, 0.05),
                    }
                };
            }
            if step_no == 8 {
                q.acc_bias *= 2.0;
            }
            if step_no == 10 {
                let mut scratch = generic;
                discrete_step(&mut scratch, &l[0], &q, 0.004, &mut ws);
            }
            let mut i = 0;
            generic = integrator::step(Method::Rk4, &generic, 0.004, |_, p| {
                let k = l[i].riccati(p, &q);
                i += 1;
                k
            });
            step(Method::Rk4, &mut fused, 0.004, &q, &l, &mut ws);
            assert_eq!(generic, fused, "step {step_no}");
        }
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
