//! The error processes of one sensor triad: band-limiting filter, flicker (1/f) bias as a sum
//! of Gauss-Markov processes, and the Allan deviation used to check them.

use super::*;

/// Second-order Butterworth low-pass as a biquad (bilinear transform with pre-warping).
#[derive(Debug, Clone, Copy)]
pub(super) struct Biquad {
    b: [f64; 3],
    a: [f64; 2],
    x: [Vector3<f64>; 2],
    y: [Vector3<f64>; 2],
}

impl Biquad {
    pub(super) fn new(fc: f64, fs: f64) -> Biquad {
        let k = (std::f64::consts::PI * fc / fs).ptan();
        let q = std::f64::consts::FRAC_1_SQRT_2;
        let n = 1.0 / (1.0 + k / q + k * k);
        let b0 = k * k * n;
        Biquad {
            b: [b0, 2.0 * b0, b0],
            a: [2.0 * (k * k - 1.0) * n, (1.0 - k / q + k * k) * n],
            x: [Vector3::zeros(); 2],
            y: [Vector3::zeros(); 2],
        }
    }
    pub(super) fn run(&mut self, x: Vector3<f64>) -> Vector3<f64> {
        let y = x * self.b[0] + self.x[0] * self.b[1] + self.x[1] * self.b[2]
            - self.y[0] * self.a[0]
            - self.y[1] * self.a[1];
        self.x = [x, self.x[0]];
        self.y = [y, self.y[0]];
        y
    }
}

/// Decades spanned by the correlation times of the bias-instability processes.
pub(super) const FLICKER_DECADES: i32 = 3;
/// Number of Gauss-Markov processes that make up the bias instability (two per decade).
pub const FLICKER_COMPONENTS: usize = 2 * FLICKER_DECADES as usize + 1;

/// Allan variance at averaging time `t` of a first-order Gauss-Markov process of unit σ and
/// correlation time `tc`: `(tc/t)² (2t/tc − 3 + 4e^(−t/tc) − e^(−2t/tc))`.
pub(super) fn gm_allan_variance(t: f64, tc: f64) -> f64 {
    let x = t / tc;
    (2.0 * x - 3.0 + 4.0 * (-x).pexp() - (-2.0 * x).pexp()) / (x * x)
}

/// Correlation time of bias-instability component `k` relative to `τ_max`.
pub(super) fn flicker_tau_ratio(k: usize) -> f64 {
    10f64.ppowf(-(k as f64) / 2.0)
}

/// σ of each bias-instability component per unit of B: the Allan deviation of the sum,
/// averaged (as a variance, over log-spaced times) across `3 τ_min … τ_max/2`, is `0.664 B`.
/// Scale-free, so one number serves every `τ_max`.
pub(crate) fn flicker_sigma_per_b() -> f64 {
    let (lo, hi) = (3.0 * 10f64.powi(-FLICKER_DECADES), 0.5);
    let n = 60;
    let mean = (0..=n)
        .map(|i| {
            let t = lo * (hi / lo).ppowf(i as f64 / n as f64);
            (0..FLICKER_COMPONENTS)
                .map(|k| gm_allan_variance(t, flicker_tau_ratio(k)))
                .sum::<f64>()
        })
        .sum::<f64>()
        / (n + 1) as f64;
    0.664 / mean.sqrt()
}

pub(super) struct TriadState {
    p: TriadErrors,
    e: Effects,
    transform: Matrix3<f64>,
    turn_on: Vector3<f64>,
    rw: Vector3<f64>,
    gm: Vector3<f64>,
    /// The bias-instability components; component 0 draws from the main stream, the others
    /// from `flicker_rng`, so the other effects' realisations do not depend on them.
    bi: [Vector3<f64>; FLICKER_COMPONENTS],
    flicker_rng: Option<rand::rngs::StdRng>,
    /// Per-sample σ of the random-walk increment, per axis.
    rw_step: Vector3<f64>,
    /// Per-sample decay and driving σ of the Gauss-Markov and bias-instability processes.
    phi_gm: Vector3<f64>,
    gm_drive: Vector3<f64>,
    phi_bi: [Vector3<f64>; FLICKER_COMPONENTS],
    bi_drive: [Vector3<f64>; FLICKER_COMPONENTS],
    /// Per-sample σ of the white noise, per axis.
    white: Vector3<f64>,
    lpf: Option<Biquad>,
    started: bool,
}

pub(super) fn randn3(rng: &mut impl Rng) -> Vector3<f64> {
    Vector3::new(
        rng.sample(StandardNormal),
        rng.sample(StandardNormal),
        rng.sample(StandardNormal),
    )
}

impl TriadState {
    pub(super) fn new(
        p: &TriadErrors,
        e: &Effects,
        fs: f64,
        rng: &mut impl Rng,
        flicker_seed: u64,
    ) -> Self {
        // Draws happen whether or not an effect is on, so switching one effect leaves the
        // realisation of the others unchanged.
        let turn_on = randn3(rng).component_mul(&p.turn_on_bias.vector());
        let sf = randn3(rng).component_mul(&p.scale_factor.vector());
        let mis = Matrix3::from_fn(|i, j| {
            if i == j {
                0.0
            } else {
                p.misalignment_rad.0[i] * Distribution::<f64>::sample(&StandardNormal, rng)
            }
        });
        let gm = randn3(rng).component_mul(&p.gm_sigma.vector());
        let bi_sigma = p.bias_instability.vector() * flicker_sigma_per_b();
        let bi0 = randn3(rng).component_mul(&bi_sigma);
        let mut transform = Matrix3::identity();
        if e.scale_factor {
            transform += Matrix3::from_diagonal(&sf);
        }
        if e.misalignment {
            transform += mis;
        }
        let lpf = if e.low_pass && p.bandwidth_hz.is_finite() && p.bandwidth_hz < fs / 2.0 {
            Some(Biquad::new(p.bandwidth_hz, fs))
        } else {
            None
        };
        let dt = 1.0 / fs;
        // Exact discretisations of the first-order processes, per axis.
        let decay = |tau: &PerAxis| tau.vector().map(|t| (-dt / t).pexp());
        let phi_gm = decay(&p.gm_tau_s);
        let drive = |sigma: Vector3<f64>, phi: &Vector3<f64>| {
            sigma.zip_map(phi, |s, f| s * (1.0 - f * f).sqrt())
        };
        let phi_bi: [Vector3<f64>; FLICKER_COMPONENTS] = std::array::from_fn(|k| {
            decay(&PerAxis(
                p.bias_instability_tau_s.0.map(|t| t * flicker_tau_ratio(k)),
            ))
        });
        let flicker_on = e.bias_instability && p.bias_instability.0.iter().any(|&b| b > 0.0);
        let mut flicker_rng = flicker_on.then(|| rand::rngs::StdRng::seed_from_u64(flicker_seed));
        let bi = std::array::from_fn(|k| match (k, flicker_rng.as_mut()) {
            (0, _) => bi0,
            (_, Some(r)) => randn3(r).component_mul(&bi_sigma),
            (_, None) => Vector3::zeros(),
        });
        TriadState {
            p: *p,
            e: *e,
            transform,
            turn_on,
            rw: Vector3::zeros(),
            gm,
            bi,
            rw_step: p.random_walk_density.vector() * dt.sqrt(),
            gm_drive: drive(p.gm_sigma.vector(), &phi_gm),
            bi_drive: std::array::from_fn(|k| drive(bi_sigma, &phi_bi[k])),
            phi_gm,
            phi_bi,
            flicker_rng,
            white: p.noise_density.vector() * fs.sqrt(),
            lpf,
            started: false,
        }
    }

    pub(super) fn sample(
        &mut self,
        x: &Vector3<f64>,
        extra: Vector3<f64>,
        rng: &mut impl Rng,
    ) -> Vector3<f64> {
        let (p, e) = (&self.p, &self.e);
        // Bias processes advance first (exact discretisations).
        let w_rw = randn3(rng);
        let w_gm = randn3(rng);
        let w_bi = randn3(rng);
        let w_n = randn3(rng);
        self.rw += w_rw.component_mul(&self.rw_step);
        self.gm = self.gm.component_mul(&self.phi_gm) + w_gm.component_mul(&self.gm_drive);
        self.bi[0] =
            self.bi[0].component_mul(&self.phi_bi[0]) + w_bi.component_mul(&self.bi_drive[0]);
        if let Some(r) = self.flicker_rng.as_mut() {
            for k in 1..FLICKER_COMPONENTS {
                let w = randn3(r);
                self.bi[k] =
                    self.bi[k].component_mul(&self.phi_bi[k]) + w.component_mul(&self.bi_drive[k]);
            }
        }
        let mut y = self.transform * x + extra;
        if e.turn_on_bias {
            y += self.turn_on;
        }
        if e.random_walk {
            y += self.rw;
        }
        if e.gauss_markov {
            y += self.gm;
        }
        if e.bias_instability {
            for b in &self.bi {
                y += b;
            }
        }
        if e.white_noise {
            y += w_n.component_mul(&self.white);
        }
        if e.saturation {
            y = y.map(|v| v.clamp(-p.range, p.range));
        }
        if let Some(f) = self.lpf.as_mut() {
            if !self.started {
                // Start the filter in steady state on the first sample (no turn-on transient).
                f.x = [y; 2];
                f.y = [y; 2];
                self.started = true;
            }
            y = f.run(y);
        }
        y
    }
}

/// Overlapping Allan deviation of a rate signal `y` sampled at `fs` Hz, at cluster times `m/fs`.
pub fn allan_deviation(y: &[f64], fs: f64, m: usize) -> f64 {
    let n = y.len();
    assert!(2 * m < n, "record too short");
    let mut c = vec![0.0; n + 1];
    for i in 0..n {
        c[i + 1] = c[i] + y[i];
    }
    let tau = m as f64 / fs;
    let mut s = 0.0;
    let k = n - 2 * m + 1;
    for i in 0..k {
        let d = (c[i + 2 * m] - 2.0 * c[i + m] + c[i]) / m as f64;
        s += d * d;
    }
    let _ = tau;
    (s / (2.0 * k as f64)).sqrt()
}
