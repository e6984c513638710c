//! A standard normal sampler that gives the same draws on every platform.
//!
//! `rand_distr::StandardNormal` is a ziggurat whose wedge and tail branches (about 1 % of the
//! draws) call `f64::exp` and `f64::ln`, that is the platform's C library; glibc and Windows'
//! msvcrt differ in the last bit for some arguments, so a simulated walk drifted apart between
//! the Linux and Windows builds of the GaitSim FMU. This is the same method (Marsaglia and
//! Tsang, "The Ziggurat Method for Generating Random Variables", J. Stat. Softw. 5(8), 2000,
//! with 256 layers), its table computed once from [`zupt_core::portable`]'s `exp` and `ln`, so
//! every operation is either IEEE-754 exact or `libm`'s.
//!
//! ```
//! use rand::{Rng, SeedableRng};
//! use zupt_gait_sim::normal::StandardNormal;
//! let mut rng = rand::rngs::StdRng::seed_from_u64(1);
//! let x: f64 = rng.sample(StandardNormal);
//! assert!(x.is_finite());
//! ```

use std::sync::OnceLock;

use rand::distr::Distribution;
use rand::Rng;
use zupt_core::portable::Portable;

/// Number of layers of the ziggurat.
const LAYERS: usize = 256;
/// Where the tail begins for 256 layers (Marsaglia and Tsang, Table 1).
const R: f64 = 3.654_152_885_361_009;
/// The area of each layer, the tail included in the base one (Marsaglia and Tsang, Table 1).
const V: f64 = 4.928_673_233_990_25e-3;

/// The unnormalised density `exp(−x²/2)`.
fn density(x: f64) -> f64 {
    (-0.5 * x * x).pexp()
}

/// The layers' right edges `x[0] > x[1] = R > … > x[256] = 0` (`x[0]` is the base layer's
/// width were it a rectangle of area `V`) and their densities.
struct Table {
    x: [f64; LAYERS + 1],
    f: [f64; LAYERS + 1],
}

fn table() -> &'static Table {
    static T: OnceLock<Table> = OnceLock::new();
    T.get_or_init(|| {
        let mut x = [0.0; LAYERS + 1];
        x[0] = V / density(R);
        x[1] = R;
        for i in 2..LAYERS {
            // Each layer has area V: x[i-1] (f(x[i]) − f(x[i-1])) = V.
            let y = V / x[i - 1] + density(x[i - 1]);
            x[i] = (-2.0 * y.min(1.0).pln()).max(0.0).sqrt();
        }
        x[LAYERS] = 0.0;
        let f = x.map(density);
        Table { x, f }
    })
}

/// The standard normal distribution N(0, 1), drawn by a portable ziggurat.
#[derive(Debug, Clone, Copy, Default)]
pub struct StandardNormal;

impl Distribution<f64> for StandardNormal {
    fn sample<G: Rng + ?Sized>(&self, rng: &mut G) -> f64 {
        let t = table();
        loop {
            let bits = rng.next_u64();
            // The low 8 bits pick the layer, the top 53 a uniform u in [−1, 1).
            let i = (bits & 0xff) as usize;
            let u = ((bits >> 11) as f64) * (2.0 / (1u64 << 53) as f64) - 1.0;
            let x = u * t.x[i];
            if x.abs() < t.x[i + 1] {
                return x;
            }
            if i == 0 {
                // The tail beyond R (Marsaglia, 1964).
                loop {
                    let a = -open01(rng).pln() / R;
                    let b = -open01(rng).pln();
                    if 2.0 * b > a * a {
                        return if u < 0.0 { -(R + a) } else { R + a };
                    }
                }
            }
            // The wedge between the layer's rectangle and the density.
            let y = t.f[i] + open01(rng) * (t.f[i + 1] - t.f[i]);
            if y < density(x) {
                return x;
            }
        }
    }
}

/// A uniform draw in (0, 1].
fn open01<G: Rng + ?Sized>(rng: &mut G) -> f64 {
    ((rng.next_u64() >> 11) as f64 + 1.0) / (1u64 << 53) as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    /// The layers have equal areas, so the table ends at zero with a last layer of area V.
    #[test]
    fn the_table_closes_at_zero() {
        let t = table();
        assert!(t.x.windows(2).all(|w| w[0] > w[1]), "edges decrease");
        // Last layer: width x[255], from f(x[255]) to f(0) = 1.
        let last = t.x[LAYERS - 1] * (1.0 - t.f[LAYERS - 1]);
        assert!((last - V).abs() < 1e-3 * V, "{last} against {V}");
        // The base layer: the rectangle under f(R) plus the tail is V.
        assert!((t.x[0] * t.f[1] - V).abs() < 1e-15);
    }

    /// Moments and tail masses of N(0, 1) from a million draws: mean 0, variance 1, kurtosis 3,
    /// P(|x| > 2) = 0.0455, P(|x| > R) = 2.58e-4, P(|x| > 4) = 6.3e-5, and symmetric.
    #[test]
    fn draws_follow_the_standard_normal() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(7);
        let n = 1_000_000;
        let d: Vec<f64> = (0..n).map(|_| rng.sample(StandardNormal)).collect();
        let m = d.iter().sum::<f64>() / n as f64;
        let v = d.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n as f64;
        let k = d.iter().map(|x| (x - m).powi(4)).sum::<f64>() / n as f64 / (v * v);
        let frac = |c: f64| d.iter().filter(|x| x.abs() > c).count() as f64 / n as f64;
        assert!(m.abs() < 5.0 / (n as f64).sqrt(), "mean {m}");
        assert!((v - 1.0).abs() < 0.006, "variance {v}");
        assert!((k - 3.0).abs() < 0.03, "kurtosis {k}");
        assert!((frac(2.0) - 0.0455).abs() < 0.001, "P(|x|>2) {}", frac(2.0));
        assert!((frac(R) - 2.58e-4).abs() < 6e-5, "P(|x|>R) {}", frac(R));
        assert!((frac(4.0) - 6.33e-5).abs() < 3e-5, "P(|x|>4) {}", frac(4.0));
        let neg = d.iter().filter(|x| **x < 0.0).count() as f64 / n as f64;
        assert!((neg - 0.5).abs() < 0.002, "P(x<0) {neg}");
    }
}
