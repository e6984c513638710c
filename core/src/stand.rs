//! The gyro bias read from the record's initial stand ([`crate::config::GyroBiasInit::Stand`]).
//!
//! At rest a gyro reads its bias (the Earth's rate, 7·10⁻⁵ rad/s, is far below a MEMS gyro's
//! bias). A stand is told from a slow rotation by the accelerometer: a foot that turns tilts
//! gravity in the body frame, a gyro bias does not. So the stand runs, from the alignment
//! window on, while every 0.1 s window ([`STAND_WINDOW_S`]) of it
//! - has a rate that varies about its own mean by at most [`STAND_RATE_SPREAD_RAD_S`] RMS,
//! - has a mean rate of at most [`MAX_STAND_BIAS_RAD_S`] (a turn in place is faster),
//! - has a mean specific force within [`STAND_TILT_RAD`] of the first window's direction and
//!   [`crate::input::QUIET_SPREAD`] of its magnitude,
//!
//! up to [`MAX_STAND_S`]. Its mean rate is the bias when it lasts at least [`MIN_STAND_S`].
//! Everything is counted in samples, so the streaming [`crate::Navigator`] (which waits for
//! the stand to end) and the batch paths decide the same stand.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::config::Config;
use crate::state::ImuSample;

/// Window of the stand's tests (s): long against the sensor's noise, short against a stand.
pub const STAND_WINDOW_S: f64 = 0.1;
/// Largest RMS spread of the rate about its window mean (rad/s) in a stand: a MEMS gyro's
/// noise at its output rate is a few hundredths of a rad/s or less, a moving foot's rate
/// changes by tenths within 0.1 s.
pub const STAND_RATE_SPREAD_RAD_S: f64 = 0.05;
/// Largest mean rate taken for a bias (rad/s, 20 °/s): a consumer gyro's uncalibrated
/// zero-rate offset is specified to about that; a person turning in place turns faster.
pub const MAX_STAND_BIAS_RAD_S: f64 = 0.35;
/// Largest change of the specific force's direction over the stand (rad, 1°): a foot turning
/// at 0.02 rad/s tilts that far in a second.
pub const STAND_TILT_RAD: f64 = 0.0175;
/// Shortest stand whose mean rate is used (s): its mean then averages the noise of at least
/// five windows.
pub const MIN_STAND_S: f64 = 0.5;
/// Longest stand read (s): the alignment's own longest wait
/// ([`crate::navigator::MAX_ALIGNMENT_WAIT_S`]).
pub const MAX_STAND_S: f64 = crate::navigator::MAX_ALIGNMENT_WAIT_S;

/// The initial stand a gyro bias was read from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StandBias {
    /// Samples in the stand, from the alignment window's first on.
    pub samples: u64,
    /// Its duration (s).
    pub duration_s: f64,
    /// Its mean angular rate (rad/s, body frame).
    pub rate_rad_s: Vector3<f64>,
    /// Whether it was long enough ([`MIN_STAND_S`]) to be the initial gyro bias.
    pub used: bool,
}

impl StandBias {
    /// The bias the filter starts from: the stand's mean rate, or zero for a stand too short.
    pub fn bias_rad_s(&self) -> Vector3<f64> {
        if self.used {
            self.rate_rad_s
        } else {
            Vector3::zeros()
        }
    }

    /// The note (used) or warning (too short) for the summary.
    pub fn message(&self) -> (bool, String) {
        let d = self.rate_rad_s.map(f64::to_degrees);
        if self.used {
            (
                false,
                format!(
                    "gyro bias from the initial stand ({:.2} s): [{:.3}, {:.3}, {:.3}] °/s, subtracted over the whole record",
                    self.duration_s, d.x, d.y, d.z
                ),
            )
        } else {
            (
                true,
                format!(
                    "gyro_bias_init = \"stand\", but the record's initial stand lasts {:.2} s, less than {MIN_STAND_S} s: the gyro bias starts at zero; start the record with a stand of a second or more",
                    self.duration_s
                ),
            )
        }
    }
}

/// Samples in a window of the stand's tests ([`STAND_WINDOW_S`]).
pub fn window_len(cfg: &Config) -> usize {
    samples_of(STAND_WINDOW_S, cfg)
}

fn samples_of(seconds: f64, cfg: &Config) -> usize {
    ((seconds / cfg.sample_period_s).round() as usize).max(1)
}

/// The longest a stand is read for (samples), the alignment's bound on buffering included.
pub fn max_stand_samples(cfg: &Config) -> usize {
    samples_of(MAX_STAND_S, cfg).min(crate::navigator::MAX_ALIGNMENT_WAIT_SAMPLES)
}

/// Mean of vectors (zero for none).
pub fn mean<'a>(it: impl Iterator<Item = &'a Vector3<f64>>) -> Vector3<f64> {
    let (mut s, mut n) = (Vector3::zeros(), 0usize);
    for v in it {
        s += v;
        n += 1;
    }
    s / n.max(1) as f64
}

/// Whether the window `w` still belongs to the stand that started with mean specific force
/// `f0`.
pub fn window_quiet<'a>(w: impl Iterator<Item = &'a ImuSample> + Clone, f0: &Vector3<f64>) -> bool {
    let n = w.clone().count();
    let rate = mean(w.clone().map(|s| &s.gyro_rad_s));
    let spread2 = w
        .clone()
        .map(|s| (s.gyro_rad_s - rate).norm_squared())
        .sum::<f64>()
        / n.max(1) as f64;
    let f = mean(w.map(|s| &s.acc_m_s2));
    let (nf, n0) = (f.norm(), f0.norm());
    let tilt = if nf > 0.0 && n0 > 0.0 {
        (f.dot(f0) / (nf * n0)).clamp(-1.0, 1.0).acos()
    } else {
        f64::INFINITY
    };
    spread2 <= STAND_RATE_SPREAD_RAD_S * STAND_RATE_SPREAD_RAD_S
        && rate.norm() <= MAX_STAND_BIAS_RAD_S
        && tilt <= STAND_TILT_RAD
        && (nf / n0 - 1.0).abs() <= crate::input::QUIET_SPREAD
}

/// Samples of the stand that starts at `samples[0]` (the alignment window's first), and
/// whether the stand is decided: a window left it, or it reached [`max_stand_samples`].
/// Undecided while the samples end inside the stand (a stream waits for more).
fn stand_length(cfg: &Config, samples: &[ImuSample]) -> (usize, bool) {
    let w = window_len(cfg);
    let max = max_stand_samples(cfg);
    if samples.len() < w {
        return (0, false);
    }
    let f0 = mean(samples[..w].iter().map(|s| &s.acc_m_s2));
    let last = samples.len().min(max);
    for k in w..=last {
        if !window_quiet(samples[k - w..k].iter(), &f0) {
            return (k - w, true);
        }
    }
    (last, last == max)
}

/// The initial stand of `samples` (from the alignment window's first sample on) and its mean
/// rate; for a record that ends within its stand, all of it.
pub fn stand_bias(cfg: &Config, samples: &[ImuSample]) -> StandBias {
    let (n, _) = stand_length(cfg, samples);
    let rate = mean(samples[..n].iter().map(|s| &s.gyro_rad_s));
    let duration_s = n as f64 * cfg.sample_period_s;
    StandBias {
        samples: n as u64,
        duration_s,
        rate_rad_s: rate,
        used: n > 0 && n >= samples_of(MIN_STAND_S, cfg),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(k: usize, ts: f64, w: Vector3<f64>, f: Vector3<f64>) -> ImuSample {
        ImuSample {
            t_s: k as f64 * ts,
            acc_m_s2: f,
            gyro_rad_s: w,
        }
    }

    /// A stand reads the bias however large (within a consumer gyro's offset), and it ends
    /// where the foot starts turning, which tilts gravity in the body frame.
    #[test]
    fn a_stand_reads_the_bias_until_the_foot_turns() {
        let cfg = Config {
            sample_period_s: 0.01,
            ..Config::default()
        };
        let bias = Vector3::new(0.02, -0.01, 0.05);
        let g = Vector3::new(0.0, 0.0, -9.81);
        let mut s: Vec<ImuSample> = (0..150).map(|k| sample(k, 0.01, bias, g)).collect();
        // From sample 150 on the foot pitches at 0.5 rad/s: gravity turns in the body frame.
        for k in 150..300 {
            let a = 0.5 * (k - 150) as f64 * 0.01;
            let f = Vector3::new(9.81 * a.sin(), 0.0, -9.81 * a.cos());
            s.push(sample(k, 0.01, bias + Vector3::new(0.0, 0.5, 0.0), f));
        }
        let b = stand_bias(&cfg, &s);
        assert!(b.used, "{b:?}");
        // The windows that reach into the turn end the stand within one window of it.
        assert!((140..=150).contains(&b.samples), "{b:?}");
        assert!((b.rate_rad_s - bias).norm() < 1e-12, "{b:?}");
        assert!(stand_length(&cfg, &s[..160]).1);
        assert!(!stand_length(&cfg, &s[..100]).1);
        // Too short a stand is reported and leaves the bias at zero.
        let short = stand_bias(&cfg, &s[100..]);
        assert!(
            !short.used && short.bias_rad_s() == Vector3::zeros(),
            "{short:?}"
        );
        assert!(short.message().0);
    }

    /// The streaming navigator waits for the stand's end and starts from the same bias as the
    /// batch paths (`alignment_of`, the smoother's `initial_state_from`), pushed one sample at
    /// a time or all at once.
    #[test]
    fn the_navigator_starts_from_the_batch_stand() {
        use crate::config::GyroBiasInit;
        use crate::navigator::{alignment_of, initial_state_from};
        let cfg = Config {
            sample_period_s: 0.01,
            gyro_bias_init: GyroBiasInit::Stand,
            ..Config::default()
        };
        let bias = Vector3::new(-0.01, 0.015, 0.02);
        let s: Vec<ImuSample> = (0..400)
            .map(|k| {
                let t = k as f64 * 0.01;
                // At rest for 2 s, then a swing-like pitch oscillation.
                let w = if k < 200 {
                    bias
                } else {
                    bias + Vector3::new(0.0, 3.0 * (6.0 * (t - 2.0)).sin(), 0.0)
                };
                let a = if k < 200 {
                    0.0
                } else {
                    0.5 * (1.0 - (6.0 * (t - 2.0)).cos())
                };
                sample(
                    k,
                    0.01,
                    w,
                    Vector3::new(9.81 * a.sin(), 0.0, -9.81 * a.cos()),
                )
            })
            .collect();
        let batch = alignment_of(&cfg, &s).unwrap();
        let stand = batch.stand.expect("stand read");
        assert!(
            stand.used && (stand.rate_rad_s - bias).norm() < 1e-12,
            "{stand:?}"
        );
        assert_eq!(
            initial_state_from(&cfg, &s, 0).bias_gyro_rad_s,
            stand.rate_rad_s
        );
        let mut nav = crate::Navigator::new(&cfg).unwrap();
        let mut first = None;
        for x in &s {
            nav.push(*x, None, |o| {
                first.get_or_insert(o.state.bias_gyro_rad_s);
            })
            .unwrap();
        }
        nav.finish(|_| {}).unwrap();
        assert_eq!(nav.aligned(), Some(batch));
        assert_eq!(first, Some(stand.rate_rad_s));
        // Off (the default): zero, and no stand read.
        let off = Config {
            gyro_bias_init: GyroBiasInit::Zero,
            ..cfg
        };
        assert_eq!(alignment_of(&off, &s).unwrap().stand, None);
        assert_eq!(
            initial_state_from(&off, &s, 0).bias_gyro_rad_s,
            Vector3::zeros()
        );
    }
}
