//! Observability during a stance phase (paper, Appendix): the matrix B of eq. (6) and a
//! null-space classification of each error state.
//!
//! A direction `v` of the error state is unobservable when `Bᵀ v = 0`: no output derivative sees
//! it. The null space of `Bᵀ` comes from the SVD of B with the rank tolerance
//! `tol = max(rows, cols) · ε · σ_max` (the standard choice of numerical rank). State i is
//! - `unobservable` when its row of B is zero (within `tol`),
//! - `observable` when the unit vector eᵢ is orthogonal to the null space, i.e. the row i of an
//!   orthonormal null basis has norm below `sqrt(max(rows, cols) · ε)` (the size of the
//!   subspace perturbation that `tol` allows, relative to σ_max),
//! - otherwise `indistinguishable` from the states j that share a null vector with it
//!   (|(N Nᵀ)ᵢⱼ| above the same bound).

#![allow(non_snake_case)]

use nalgebra::{DMatrix, SMatrix, Vector3};
use serde::Serialize;

use crate::jacobian::{self, Linearization};
use crate::math;
use crate::mechanization::BiasRates;
use crate::state::{N15, STATE_NAMES};

/// Class of one state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Class {
    /// Observable.
    Observable,
    /// Not seen by any output derivative.
    Unobservable,
    /// Observable only in combination with other states.
    Indistinguishable,
}

/// The classification of one state.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StateClass {
    /// Observable, unobservable or indistinguishable.
    pub class: Class,
    /// The states it cannot be told from (names as [`STATE_NAMES`]).
    pub with: Vec<&'static str>,
}

/// Result of the analysis.
#[derive(Debug, Clone)]
pub struct Analysis {
    /// B of eq. (6).
    pub b: DMatrix<f64>,
    /// Numerical rank of B.
    pub rank: usize,
    /// Rank tolerance on singular values.
    pub tol: f64,
    /// Bound on null-space projections.
    pub proj_tol: f64,
    /// Orthonormal basis of the null space of Bᵀ (columns).
    pub null_basis: DMatrix<f64>,
    /// One entry per state, in offset order.
    pub states: Vec<StateClass>,
}

/// `B = [Hᵀ, Fᵀ Hᵀ, …, (Fᵀ)ⁿ⁻¹ Hᵀ]` of eq. (6), n × n·m.
pub fn observability_matrix(F: &DMatrix<f64>, H: &DMatrix<f64>) -> DMatrix<f64> {
    let n = F.nrows();
    let m = H.nrows();
    let mut b = DMatrix::zeros(n, n * m);
    let mut blk = H.transpose();
    let ft = F.transpose();
    for k in 0..n {
        b.view_mut((0, k * m), (n, m)).copy_from(&blk);
        blk = &ft * blk;
    }
    b
}

impl Analysis {
    /// Classify the states of the pair (F, H); `names` labels them (15 for the full model).
    pub fn new(F: &DMatrix<f64>, H: &DMatrix<f64>) -> Self {
        let b = observability_matrix(F, H);
        let n = b.nrows();
        let svd = b.clone().svd(true, false);
        let u = svd.u.expect("U requested");
        let smax = svd.singular_values.max();
        let dim = b.nrows().max(b.ncols()) as f64;
        let tol = dim * f64::EPSILON * smax.max(f64::MIN_POSITIVE);
        let proj_tol = (dim * f64::EPSILON).sqrt();
        let null_cols: Vec<usize> = (0..n).filter(|&i| svd.singular_values[i] <= tol).collect();
        let rank = n - null_cols.len();
        let null_basis = DMatrix::from_fn(n, null_cols.len(), |i, j| u[(i, null_cols[j])]);
        let proj = &null_basis * null_basis.transpose();
        let states = (0..n)
            .map(|i| {
                if b.row(i).norm() <= tol {
                    StateClass {
                        class: Class::Unobservable,
                        with: vec![],
                    }
                } else if null_basis.row(i).norm() <= proj_tol {
                    StateClass {
                        class: Class::Observable,
                        with: vec![],
                    }
                } else {
                    let with = (0..n)
                        .filter(|&j| j != i && proj[(i, j)].abs() > proj_tol)
                        .map(|j| STATE_NAMES.get(j).copied().unwrap_or("?"))
                        .collect();
                    StateClass {
                        class: Class::Indistinguishable,
                        with,
                    }
                }
            })
            .collect();
        Self {
            b,
            rank,
            tol,
            proj_tol,
            null_basis,
            states,
        }
    }

    /// True when the error-state direction `v` is unobservable: `‖Bᵀ v‖ ≤ tol ‖v‖`.
    pub fn is_unobservable_direction(&self, v: &[f64]) -> bool {
        let v = nalgebra::DVector::from_column_slice(v);
        (self.b.transpose() * &v).norm() <= self.tol * v.norm()
    }

    /// The class of the state called `name`.
    pub fn class_of(&self, name: &str) -> &StateClass {
        let i = STATE_NAMES
            .iter()
            .position(|n| *n == name)
            .expect("known state name");
        &self.states[i]
    }
}

/// F and H of the filter's own linearization at a stance (zero velocity and angular rate,
/// specific force `R_nbᵀ (−g_n)`) with attitude roll, pitch, yaw (rad).
pub fn stance_model(
    roll: f64,
    pitch: f64,
    yaw: f64,
    g_m_s2: f64,
    zaru: bool,
) -> (DMatrix<f64>, DMatrix<f64>) {
    let r = math::dcm_from_euler(roll, pitch, yaw);
    let f_b = r.transpose() * Vector3::new(0.0, 0.0, -g_m_s2);
    let lin = Linearization {
        r_nb: r,
        f_n: r * f_b,
        rates: BiasRates::default(),
    };
    let F: SMatrix<f64, N15, N15> = lin.dense();
    let H = if zaru {
        DMatrix::from_column_slice(6, 15, jacobian::h_zupt_zaru().as_slice())
    } else {
        DMatrix::from_column_slice(3, 15, jacobian::h_zupt::<N15>().as_slice())
    };
    (DMatrix::from_column_slice(15, 15, F.as_slice()), H)
}

/// F and H exactly as the paper's eqs. (22) and (23) (level stance, `T_nb = I`).
pub fn paper_model(g_m_s2: f64, zaru: bool) -> (DMatrix<f64>, DMatrix<f64>) {
    let mut F = DMatrix::zeros(15, 15);
    for i in 0..3 {
        F[(i, 3 + i)] = 1.0; // ṙ = v
        F[(3 + i, 9 + i)] = 1.0; // T_nb
        F[(6 + i, 12 + i)] = 1.0; // T_nb
    }
    F[(3, 7)] = -g_m_s2; // A
    F[(4, 6)] = g_m_s2;
    let m = if zaru { 6 } else { 3 };
    let mut H = DMatrix::zeros(m, 15);
    for i in 0..3 {
        H[(i, 3 + i)] = 1.0;
        if zaru {
            H[(3 + i, 12 + i)] = 1.0;
        }
    }
    (F, H)
}
