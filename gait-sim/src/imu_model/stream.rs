//! The IMU model on a stream of truth samples: [`ImuModel::apply`] one sample at a time, with
//! its state (the bias processes, the sensor filter, the decimation) carried between calls, so
//! that a walk of any length needs constant memory. `apply` is this stream collected.

use crate::normal::StandardNormal;
use nalgebra::{Matrix3, Vector3};
use rand::{Rng, SeedableRng};

use super::{Decimation, ImuModel, TriadState, TrueImu};
use crate::error::{Error, Result};

/// The IMU model's state over a stream of truth samples.
pub struct ImuStream {
    model: ImuModel,
    /// Truth samples per internal sample.
    step: usize,
    /// Internal samples per output sample.
    d: usize,
    rng: rand::rngs::StdRng,
    acc: TriadState,
    gyr: TriadState,
    gs: Matrix3<f64>,
    fir: Option<Vec<f64>>,
    hist_a: Vec<Vector3<f64>>,
    hist_g: Vec<Vector3<f64>>,
    block: (Vector3<f64>, Vector3<f64>, usize),
    /// Truth samples received.
    n_truth: usize,
    /// Internal samples made.
    j: usize,
}

impl ImuStream {
    /// The model `m` over truth at `truth_rate_hz`, its random errors drawn from `seed`.
    ///
    /// # Errors
    /// [`Error::Config`] for rates that do not divide, or an invalid model.
    pub fn new(m: &ImuModel, truth_rate_hz: f64, seed: u64) -> Result<ImuStream> {
        m.validate()?;
        let step = truth_rate_hz / m.internal_rate_hz;
        if (step - step.round()).abs() > 1e-9 || step.round() < 1.0 {
            return Err(Error::Config {
                field: "internal_rate_hz".into(),
                message: format!(
                    "{} Hz must divide the truth rate {truth_rate_hz} Hz",
                    m.internal_rate_hz
                ),
            });
        }
        let step = step.round() as usize;
        let d = (m.internal_rate_hz / m.output_rate_hz).round() as usize;
        let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
        let e = &m.effects;
        // The bias-instability components beyond the first draw from their own streams, derived
        // from the seed (splitmix64 constants), so that they leave the main stream alone.
        let sub = |k: u64| {
            seed.wrapping_add(k.wrapping_mul(0x9E37_79B9_7F4A_7C15)) ^ 0xBF58_476D_1CE4_E5B9
        };
        let acc = TriadState::new(&m.acc, e, m.internal_rate_hz, &mut rng, sub(1));
        let gyr = TriadState::new(&m.gyro, e, m.internal_rate_hz, &mut rng, sub(2));
        let gs = if e.g_sensitivity {
            Matrix3::from_fn(|i, _| m.g_sensitivity.0[i] * rng.sample::<f64, _>(StandardNormal))
        } else {
            Matrix3::zeros()
        };
        let fir = match &m.decimation {
            Decimation::Fir(t) => Some(t.clone()),
            _ => None,
        };
        Ok(ImuStream {
            model: m.clone(),
            step,
            d,
            rng,
            acc,
            gyr,
            gs,
            fir,
            hist_a: Vec::new(),
            hist_g: Vec::new(),
            block: (Vector3::zeros(), Vector3::zeros(), 0),
            n_truth: 0,
            j: 0,
        })
    }

    /// Truth samples per output sample.
    pub fn truth_per_output(&self) -> usize {
        self.step * self.d
    }

    /// Feed the next truth sample; the output sample it completes, if any (stamped with this
    /// truth sample's time).
    pub fn push(&mut self, tr: &TrueImu) -> Option<zupt_core::ImuSample> {
        let k = self.n_truth;
        self.n_truth += 1;
        if !k.is_multiple_of(self.step) {
            return None;
        }
        let j = self.j;
        self.j += 1;
        let a = self.acc.sample(&tr.f_b, Vector3::zeros(), &mut self.rng);
        let g = self.gyr.sample(&tr.w_b, self.gs * tr.f_b, &mut self.rng);
        let (a, g) = match &self.fir {
            Some(taps) => {
                self.hist_a.insert(0, a);
                self.hist_g.insert(0, g);
                self.hist_a.truncate(taps.len());
                self.hist_g.truncate(taps.len());
                let fa = self
                    .hist_a
                    .iter()
                    .zip(taps)
                    .fold(Vector3::zeros(), |s, (x, w)| s + x * *w);
                let fg = self
                    .hist_g
                    .iter()
                    .zip(taps)
                    .fold(Vector3::zeros(), |s, (x, w)| s + x * *w);
                (fa, fg)
            }
            None => (a, g),
        };
        let d = self.d;
        match self.model.decimation {
            Decimation::Average => {
                self.block.0 += a;
                self.block.1 += g;
                self.block.2 += 1;
                if self.block.2 == d {
                    let (sa, sg) = (self.block.0 / d as f64, self.block.1 / d as f64);
                    self.block = (Vector3::zeros(), Vector3::zeros(), 0);
                    return Some(self.model.finish(tr.t_s, sa, sg));
                }
                None
            }
            Decimation::Subsample | Decimation::Fir(_) => (j + 1)
                .is_multiple_of(d)
                .then(|| self.model.finish(tr.t_s, a, g)),
        }
    }
}
