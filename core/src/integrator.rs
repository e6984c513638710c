//! Explicit Runge-Kutta one-step methods, generic over the ODE (paper §II.D).
//!
//! Euler (eq. 14), Heun (eq. 15 with k = 1), classical RK4 (eq. 16) and Butcher's (1964)
//! sixth-order, seven-stage method. Each is a Butcher tableau; [`rk_step`] runs any of them.
//! The derivative closure receives the stage node `c ∈ [0, 1]` so that a caller can
//! interpolate its input between neighbouring samples (paper, Remark 2).

use serde::{Deserialize, Serialize};

/// A state that an ODE integrator can combine linearly.
pub trait OdeState: Clone {
    /// `self + Σ aᵢ kᵢ`; terms with a zero coefficient must be skipped.
    fn add_scaled(&self, terms: &[(f64, &Self)]) -> Self;
}

impl<const R: usize, const C: usize> OdeState for nalgebra::SMatrix<f64, R, C> {
    #[inline]
    fn add_scaled(&self, terms: &[(f64, &Self)]) -> Self {
        let mut o = *self;
        for &(a, d) in terms {
            if a != 0.0 {
                o += d * a;
            }
        }
        o
    }
}

/// Which integration method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Explicit Euler, order 1 (eq. 14).
    Euler,
    /// Heun, order 2 (eq. 15, k = 1).
    Heun,
    /// Classical Runge-Kutta, order 4 (eq. 16).
    Rk4,
    /// Butcher's seven-stage Runge-Kutta, order 6.
    Rk6,
}

impl Method {
    /// Order of accuracy.
    pub fn order(self) -> u32 {
        match self {
            Method::Euler => 1,
            Method::Heun => 2,
            Method::Rk4 => 4,
            Method::Rk6 => 6,
        }
    }
}

/// An explicit Butcher tableau with `S` stages.
#[derive(Debug, Clone, Copy)]
pub struct Tableau<const S: usize> {
    /// Stage coefficients (strictly lower triangular).
    pub a: [[f64; S]; S],
    /// Weights.
    pub b: [f64; S],
    /// Nodes.
    pub c: [f64; S],
}

/// Euler.
pub const EULER: Tableau<1> = Tableau {
    a: [[0.0]],
    b: [1.0],
    c: [0.0],
};
/// Heun.
pub const HEUN: Tableau<2> = Tableau {
    a: [[0.0, 0.0], [1.0, 0.0]],
    b: [0.5, 0.5],
    c: [0.0, 1.0],
};
/// Classical RK4.
pub const RK4: Tableau<4> = Tableau {
    a: [
        [0.0; 4],
        [0.5, 0.0, 0.0, 0.0],
        [0.0, 0.5, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
    ],
    b: [1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0],
    c: [0.0, 0.5, 0.5, 1.0],
};
/// Butcher's (1964) sixth-order method with seven stages.
pub const RK6: Tableau<7> = Tableau {
    a: [
        [0.0; 7],
        [1.0 / 3.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [0.0, 2.0 / 3.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [1.0 / 12.0, 1.0 / 3.0, -1.0 / 12.0, 0.0, 0.0, 0.0, 0.0],
        [
            -1.0 / 16.0,
            9.0 / 8.0,
            -3.0 / 16.0,
            -3.0 / 8.0,
            0.0,
            0.0,
            0.0,
        ],
        [0.0, 9.0 / 8.0, -3.0 / 8.0, -3.0 / 4.0, 1.0 / 2.0, 0.0, 0.0],
        [
            9.0 / 44.0,
            -9.0 / 11.0,
            63.0 / 44.0,
            18.0 / 11.0,
            0.0,
            -16.0 / 11.0,
            0.0,
        ],
    ],
    b: [
        11.0 / 120.0,
        0.0,
        27.0 / 40.0,
        27.0 / 40.0,
        -4.0 / 15.0,
        -4.0 / 15.0,
        11.0 / 120.0,
    ],
    c: [0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0 / 3.0, 0.5, 0.5, 1.0],
};

/// One step of size `h` of `y' = f(c, y)` with tableau `tab`; `f` is called with the node `c`.
#[inline]
pub fn rk_step<Y: OdeState, const S: usize>(
    tab: &Tableau<S>,
    y: &Y,
    h: f64,
    mut f: impl FnMut(f64, &Y) -> Y,
) -> Y {
    let mut k: [Option<Y>; S] = std::array::from_fn(|_| None);
    for i in 0..S {
        let yi = if i == 0 {
            y.clone()
        } else {
            let terms: [(f64, &Y); S] = std::array::from_fn(|j| {
                if j < i {
                    (h * tab.a[i][j], k[j].as_ref().expect("earlier stage"))
                } else {
                    (0.0, y)
                }
            });
            y.add_scaled(&terms[..i])
        };
        k[i] = Some(f(tab.c[i], &yi));
    }
    let terms: [(f64, &Y); S] =
        std::array::from_fn(|j| (h * tab.b[j], k[j].as_ref().expect("all stages")));
    y.add_scaled(&terms)
}

/// One step with the method named by `m`.
#[inline]
pub fn step<Y: OdeState>(m: Method, y: &Y, h: f64, f: impl FnMut(f64, &Y) -> Y) -> Y {
    match m {
        Method::Euler => rk_step(&EULER, y, h, f),
        Method::Heun => rk_step(&HEUN, y, h, f),
        Method::Rk4 => rk_step(&RK4, y, h, f),
        Method::Rk6 => rk_step(&RK6, y, h, f),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    /// Global error at t = 1 of the linear time-varying ODE y' = [y₁·cos t, −y₀] … replaced by a
    /// system with a known solution: y₀' = y₁, y₁' = −y₀ + cos(t)·0 (harmonic oscillator), plus a
    /// time-dependent forcing through the node to exercise `c`: y' = A y + [0, t], exact solution known.
    fn global_error(m: Method, n: usize) -> f64 {
        // y0' = y1, y1' = -y0 + t ; y(0) = (1, 0).  Exact: y0 = t + cos t − sin t, y1 = 1 − sin t − cos t.
        let t_end = 2.0;
        let h = t_end / n as f64;
        let mut y = Vector2::new(1.0, 0.0);
        for i in 0..n {
            let t0 = i as f64 * h;
            y = step(m, &y, h, |c, s| Vector2::new(s[1], -s[0] + t0 + c * h));
        }
        let exact = Vector2::new(
            t_end + t_end.cos() - t_end.sin(),
            1.0 - t_end.sin() - t_end.cos(),
        );
        (y - exact).norm()
    }

    /// The empirical order of convergence, the slope of log(error) against log(h) between
    /// step counts 10 and 40, matches each method's theoretical order within ±0.3.
    #[test]
    fn order_of_convergence() {
        for m in [Method::Euler, Method::Heun, Method::Rk4, Method::Rk6] {
            let (n1, n2) = (10usize, 40usize);
            let slope =
                (global_error(m, n1) / global_error(m, n2)).ln() / ((n2 as f64 / n1 as f64).ln());
            assert!(
                (slope - m.order() as f64).abs() <= 0.3,
                "{m:?}: slope {slope}, expected {}",
                m.order()
            );
        }
    }

    /// Every tableau is consistent: weights sum to one and each node is its row sum.
    #[test]
    fn tableaux_consistent() {
        fn check<const S: usize>(t: &Tableau<S>) {
            assert!((t.b.iter().sum::<f64>() - 1.0).abs() < 1e-14);
            for i in 0..S {
                assert!((t.a[i].iter().sum::<f64>() - t.c[i]).abs() < 1e-14);
            }
        }
        check(&EULER);
        check(&HEUN);
        check(&RK4);
        check(&RK6);
    }
}
