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
                OdeStateInPlace::axpy(&mut o, a, d);
            }
        }
        o
    }
}

/// An [`OdeState`] that can also be combined in place, for [`chain_step`].
pub trait OdeStateInPlace: OdeState {
    /// `self += a k`.
    fn axpy(&mut self, a: f64, k: &Self);
    /// `self = base + a k`.
    fn set_axpy(&mut self, base: &Self, a: f64, k: &Self);
}

impl<const R: usize, const C: usize> OdeStateInPlace for nalgebra::SMatrix<f64, R, C> {
    #[inline]
    fn axpy(&mut self, a: f64, k: &Self) {
        // Contiguous slices: nalgebra's element iterators are strided and do not vectorise.
        for (s, k) in self.as_mut_slice().iter_mut().zip(k.as_slice()) {
            *s += k * a;
        }
    }
    #[inline]
    fn set_axpy(&mut self, base: &Self, a: f64, k: &Self) {
        let it = self.as_mut_slice().iter_mut().zip(base.as_slice());
        for ((s, b), k) in it.zip(k.as_slice()) {
            *s = b + k * a;
        }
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

/// A tableau whose stage `i` reads only stage `i − 1` (`a[i][j] = 0` for `j < i − 1`), as
/// Euler, Heun and RK4: it runs in place with three registers (the stage input, its derivative
/// and the accumulated result) instead of keeping every stage.
#[derive(Debug, Clone, Copy)]
pub struct Chain<const S: usize> {
    /// `sub[i] = a[i][i−1]` (`sub[0]` unused).
    pub sub: [f64; S],
    /// Weights.
    pub b: [f64; S],
    /// Nodes.
    pub c: [f64; S],
}

impl<const S: usize> Tableau<S> {
    /// The chain form of this tableau, if it has one (and no zero weight, which
    /// [`chain_step`] does not skip).
    pub fn chain(&self) -> Option<Chain<S>> {
        if self.b.contains(&0.0) {
            return None;
        }
        let mut sub = [0.0; S];
        for i in 0..S {
            for j in 0..i {
                if j + 1 < i && self.a[i][j] != 0.0 {
                    return None;
                }
            }
            if i > 0 {
                sub[i] = self.a[i][i - 1];
            }
        }
        Some(Chain {
            sub,
            b: self.b,
            c: self.c,
        })
    }
}

/// One step of size `h` of `y' = f(c, y)` with a chain tableau (all weights non-zero, as
/// [`Tableau::chain`] guarantees), in place: `f(c, y, k)` writes
/// the derivative at `y` into `k`. The result equals [`rk_step`]'s with the same tableau to the
/// last bit (the same products are summed in the same order).
#[inline]
pub fn chain_step<Y: OdeStateInPlace, const S: usize>(
    tab: &Chain<S>,
    y: &Y,
    h: f64,
    mut f: impl FnMut(f64, &Y, &mut Y),
) -> Y {
    let mut acc = y.clone();
    let mut k = y.clone();
    f(tab.c[0], y, &mut k);
    acc.axpy(h * tab.b[0], &k);
    let mut stage = y.clone();
    for i in 1..S {
        stage.set_axpy(y, h * tab.sub[i], &k);
        f(tab.c[i], &stage, &mut k);
        acc.axpy(h * tab.b[i], &k);
    }
    acc
}

/// The chain forms of Euler, Heun and RK4.
pub const EULER_CHAIN: Chain<1> = Chain {
    sub: [0.0],
    b: EULER.b,
    c: EULER.c,
};
/// Heun as a chain.
pub const HEUN_CHAIN: Chain<2> = Chain {
    sub: [0.0, 1.0],
    b: HEUN.b,
    c: HEUN.c,
};
/// RK4 as a chain.
pub const RK4_CHAIN: Chain<4> = Chain {
    sub: [0.0, 0.5, 0.5, 1.0],
    b: RK4.b,
    c: RK4.c,
};

/// One step with the method named by `m`, in place where the method allows it ([`chain_step`]
/// for Euler, Heun and RK4; [`rk_step`] for RK6, whose stages read several earlier ones).
#[inline]
pub fn step_in_place<Y: OdeStateInPlace>(
    m: Method,
    y: &Y,
    h: f64,
    mut f: impl FnMut(f64, &Y, &mut Y),
) -> Y {
    match m {
        Method::Euler => chain_step(&EULER_CHAIN, y, h, f),
        Method::Heun => chain_step(&HEUN_CHAIN, y, h, f),
        Method::Rk4 => chain_step(&RK4_CHAIN, y, h, f),
        Method::Rk6 => rk_step(&RK6, y, h, |c, s| {
            let mut k = s.clone();
            f(c, s, &mut k);
            k
        }),
    }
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
    use crate::portable::Portable;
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
            t_end + t_end.pcos() - t_end.psin(),
            1.0 - t_end.psin() - t_end.pcos(),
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
                (global_error(m, n1) / global_error(m, n2)).pln() / ((n2 as f64 / n1 as f64).pln());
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

    /// The chain constants are the chain forms of the tableaux; RK6 has none.
    #[test]
    fn chain_forms() {
        fn same<const S: usize>(a: Chain<S>, b: Chain<S>) {
            assert_eq!((a.sub, a.b, a.c), (b.sub, b.b, b.c));
        }
        same(EULER.chain().unwrap(), EULER_CHAIN);
        same(HEUN.chain().unwrap(), HEUN_CHAIN);
        same(RK4.chain().unwrap(), RK4_CHAIN);
        assert!(RK6.chain().is_none());
    }

    /// The in-place chain step gives [`rk_step`]'s result to the last bit, for every method,
    /// on the forced oscillator of [`global_error`].
    #[test]
    fn in_place_equals_generic() {
        for m in [Method::Euler, Method::Heun, Method::Rk4, Method::Rk6] {
            let (h, t0) = (0.13, 0.4);
            let y0 = Vector2::new(0.7, -0.2);
            let a = step(m, &y0, h, |c, s| Vector2::new(s[1], -s[0] + t0 + c * h));
            let b = step_in_place(m, &y0, h, |c, s, k| {
                *k = Vector2::new(s[1], -s[0] + t0 + c * h)
            });
            assert_eq!(a, b, "{m:?}");
        }
    }
}
