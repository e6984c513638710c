//! Fixed-interval smoothing of a whole record: Rauch–Tung–Striebel over the forward filter's
//! own linearization.
//!
//! The forward pass is exactly [`crate::navigator::run`] (same alignment, detector and filter
//! steps); each step also records the prediction `x̂ₖ|ₖ₋₁, Pₖ|ₖ₋₁`, the transition matrix Φₖ of
//! the interval (from [`Ekf::propagate_with_transition`]: `I + Ts F` for OpenShoe's discrete
//! step, Φ' = F Φ integrated by the variant's Runge-Kutta method over the same linearizations
//! as its covariance) and the filtered `x̂ₖ|ₖ, Pₖ|ₖ`. The backward pass works in the error
//! state, as the filter does (closed-loop, so the error estimate is zero after every step):
//!
//! - `Cₖ = Pₖ|ₖ Φₖ₊₁ᵀ Pₖ₊₁|ₖ⁻¹` (by a Cholesky solve),
//! - `δ = x̂ₖ₊₁|N ⊖ x̂ₖ₊₁|ₖ`, `x̂ₖ|N = x̂ₖ|ₖ ⊕ Cₖ δ`,
//! - `Pₖ|N = Pₖ|ₖ + Cₖ (Pₖ₊₁|N − Pₖ₊₁|ₖ) Cₖᵀ`.
//!
//! `⊖` and `⊕` are the filter's error convention (`R_true = (I − [ε×]) R̂`), with the attitude
//! applied as an exact rotation for every variant. It smooths positions, velocities, attitude,
//! biases (15-state variants) and their covariance. Memory is O(N): one [`Step`] per sample
//! ([`bytes_per_sample`]).

#![allow(non_snake_case)]

use nalgebra::{SMatrix, Vector3};

use crate::config::Config;
use crate::detector::StreamingDetector;
use crate::error::{Error, Result};
use crate::filter::{Ekf, Filter};
use crate::math;
use crate::navigator::{alignment_start, check_sample, initial_state_from, Output};
use crate::state::{ImuSample, NavState, Origin, ATT, BA, BG, N15, POS, VEL};

/// What the forward pass keeps of one sample.
#[derive(Debug, Clone)]
pub struct Step<const N: usize> {
    /// Sample time (s).
    pub t_s: f64,
    /// Stance decision.
    pub stance: bool,
    /// Prediction x̂ₖ|ₖ₋₁ (the initial state at k = 0).
    pub x_pred: NavState,
    /// Its covariance Pₖ|ₖ₋₁.
    pub p_pred: SMatrix<f64, N, N>,
    /// Transition Φₖ from sample k − 1 to k (identity at k = 0).
    pub phi: SMatrix<f64, N, N>,
    /// Filtered x̂ₖ|ₖ.
    pub x_filt: NavState,
    /// Its covariance Pₖ|ₖ.
    pub p_filt: SMatrix<f64, N, N>,
}

/// Bytes of one step record of the backward pass for a filter with `n` error states (9 or
/// 15); the smoother holds [`segment_len`] of them at a time, not one per sample.
pub fn bytes_per_sample(n: usize) -> usize {
    if n == N15 {
        std::mem::size_of::<Step<15>>()
    } else {
        std::mem::size_of::<Step<9>>()
    }
}

/// Run the forward filter over a whole record and smooth it: one output per input sample, as
/// [`crate::navigator::run`], with smoothed states and σ.
///
/// # Errors
/// As [`crate::navigator::run`]; [`Error::Numerical`] naming the sample time if a predicted
/// covariance is not positive definite; [`Error::Config`] if the record's steps do not fit in
/// memory.
pub fn run(cfg: &Config, samples: &[ImuSample], stance: Option<&[bool]>) -> Result<Vec<Output>> {
    run_from(cfg, samples, &[], stance)
}

/// [`run`] with each sample's [`Origin`] (`origins[k]` for `samples[k]`; missing ones are
/// measured): a filled sample adds [`crate::config::FilledSamples`]' noise, as
/// [`crate::navigator::Navigator::push_detected_from`] does.
///
/// # Errors
/// As [`run`].
pub fn run_from(
    cfg: &Config,
    samples: &[ImuSample],
    origins: &[Origin],
    stance: Option<&[bool]>,
) -> Result<Vec<Output>> {
    cfg.validate()?;
    // The stance flags exactly as the navigator decides them.
    let mut det = StreamingDetector::new(&cfg.detector, cfg.gravity_m_s2, cfg.sample_period_s);
    let mut flags = Vec::with_capacity(samples.len());
    for (k, s) in samples.iter().enumerate() {
        check_sample(s, k as u64, k.checked_sub(1).map(|j| samples[j].t_s))?;
        det.push(*s, stance.map(|z| z[k]), |_, st| flags.push(st));
    }
    det.finish(|_, st| flags.push(st));
    if samples.is_empty() {
        return Ok(Vec::new());
    }
    // Aligned where the navigator aligns; the samples before are held at the smoothed start.
    let from = alignment_start(cfg, samples);
    let x0 = initial_state_from(cfg, samples, from);
    let (rest, rest_flags) = (&samples[from..], &flags[from..]);
    let rest_origins = origins.get(from..).unwrap_or(&[]);
    let mut out = match Filter::new(cfg, x0, samples[from]) {
        Filter::Nine(f) => smooth(f, rest, rest_origins, rest_flags)?,
        Filter::Fifteen(f) => smooth(f, rest, rest_origins, rest_flags)?,
    };
    if from > 0 {
        let start = out[0];
        let held = samples[..from].iter().zip(&flags[..from]).enumerate();
        let mut all: Vec<Output> = held
            .map(|(k, (s, st))| Output {
                index: k as u64,
                t_s: s.t_s,
                stance: *st,
                ..start
            })
            .collect();
        all.extend(out.into_iter().map(|o| Output {
            index: o.index + from as u64,
            ..o
        }));
        out = all;
    }
    Ok(out)
}

/// Samples per segment of the checkpointed backward pass for a record of `n` samples: about
/// √n, so that one segment's steps and the checkpoints between segments take about the same
/// memory (√n records each), never fewer than [`MIN_SEGMENT`].
pub fn segment_len(n: usize) -> usize {
    ((n as f64).sqrt().ceil() as usize).max(MIN_SEGMENT)
}

/// Fewest samples in a segment of the backward pass.
pub const MIN_SEGMENT: usize = 256;

fn smooth<const N: usize>(
    f: Ekf<N>,
    samples: &[ImuSample],
    origins: &[Origin],
    flags: &[bool],
) -> Result<Vec<Output>> {
    smooth_segments(f, samples, origins, flags, segment_len(samples.len()))
}

/// The origin of sample `i` (measured where `origins` ends).
fn origin(origins: &[Origin], i: usize) -> Origin {
    origins.get(i).copied().unwrap_or_default()
}

/// The smoother with checkpoints: the forward pass keeps the filter only at the start of
/// each segment of `seg` samples; the backward pass runs the segments last to first, each one
/// forward again from its checkpoint (the same operations, so the same bits) and then
/// backward, carrying the smoothed first step of the segment after it. Memory: one segment's
/// steps, one filter per segment and the outputs, instead of a step per sample (2.2 kB for
/// 9 states, 5.7 kB for 15); time: the forward pass twice.
fn smooth_segments<const N: usize>(
    f: Ekf<N>,
    samples: &[ImuSample],
    origins: &[Origin],
    flags: &[bool],
    seg: usize,
) -> Result<Vec<Output>> {
    let n = samples.len();
    let seg = seg.max(1);
    let mut outputs: Vec<Output> = Vec::new();
    outputs.try_reserve_exact(n).map_err(|_| Error::Config {
        field: "smooth".into(),
        message: format!(
            "{n} samples need {} MB for the smoothed outputs, more than this machine gives",
            n * std::mem::size_of::<Output>() / 1_000_000
        ),
    })?;
    // Forward: the filter before each segment's first sample (segment 0: the initial one).
    let mut checkpoints = Vec::with_capacity(n.div_ceil(seg));
    let mut fwd = f.clone();
    checkpoints.push(f);
    let mut phi = SMatrix::<f64, N, N>::identity();
    for (i, (u, st)) in samples.iter().zip(flags).enumerate().skip(1) {
        if i % seg == 0 {
            checkpoints.push(fwd.clone());
        }
        fwd.propagate_with_transition(u, origin(origins, i), &mut phi);
        if *st {
            fwd.stance_update(u)?;
        }
    }
    // Backward, a segment at a time from the last.
    let placeholder = output(0, &initial_step(&checkpoints[0], samples, flags));
    outputs.resize(n, placeholder);
    let mut carry: Option<Step<N>> = None;
    for (j, cp) in checkpoints.iter().enumerate().rev() {
        let (from, to) = (j * seg, ((j + 1) * seg).min(n));
        let mut steps = replay(cp, samples, origins, flags, from, to)?;
        if let Some(c) = carry.take() {
            steps.push(c);
        }
        backward(&mut steps)?;
        for (k, st) in steps.iter().take(to - from).enumerate() {
            outputs[from + k] = output(from + k, st);
        }
        steps.truncate(1);
        carry = steps.pop();
    }
    Ok(outputs)
}

/// The step of sample 0: the initial state, before any update.
fn initial_step<const N: usize>(f: &Ekf<N>, samples: &[ImuSample], flags: &[bool]) -> Step<N> {
    let eye = SMatrix::<f64, N, N>::identity();
    Step {
        t_s: samples[0].t_s,
        stance: flags[0],
        x_pred: *f.state(),
        p_pred: *f.covariance(),
        phi: eye,
        x_filt: *f.state(),
        p_filt: *f.covariance(),
    }
}

/// The forward steps of samples `from..to` from the filter `cp` as it was before `from` (the
/// initial filter for `from` = 0).
fn replay<const N: usize>(
    cp: &Ekf<N>,
    samples: &[ImuSample],
    origins: &[Origin],
    flags: &[bool],
    from: usize,
    to: usize,
) -> Result<Vec<Step<N>>> {
    let mut f = cp.clone();
    let mut steps = Vec::with_capacity(to - from + 1);
    let mut phi = SMatrix::<f64, N, N>::identity();
    let start = if from == 0 {
        steps.push(initial_step(&f, samples, flags));
        1
    } else {
        from
    };
    for i in start..to {
        let (u, st) = (&samples[i], flags[i]);
        f.propagate_with_transition(u, origin(origins, i), &mut phi);
        let (x_pred, p_pred) = (*f.state(), *f.covariance());
        if st {
            f.stance_update(u)?;
        }
        steps.push(Step {
            t_s: u.t_s,
            stance: st,
            x_pred,
            p_pred,
            phi,
            x_filt: *f.state(),
            p_filt: *f.covariance(),
        });
    }
    Ok(steps)
}

/// The backward pass in place: afterwards `x_filt`, `p_filt` hold x̂ₖ|N, Pₖ|N.
///
/// # Errors
/// [`Error::Numerical`] if a predicted covariance is not positive definite.
pub fn backward<const N: usize>(steps: &mut [Step<N>]) -> Result<()> {
    for k in (0..steps.len().saturating_sub(1)).rev() {
        let (head, tail) = steps.split_at_mut(k + 1);
        let (cur, next) = (&mut head[k], &tail[0]);
        // Cᵀ = P_pred⁻¹ Φ P_filt (both covariances symmetric).
        let chol = next.p_pred.cholesky().ok_or_else(|| {
            Error::Numerical(format!(
                "smoother: predicted covariance at t = {} s is not positive definite",
                next.t_s
            ))
        })?;
        let ct = chol.solve(&(next.phi * cur.p_filt));
        let c = ct.transpose();
        let d = c * error_between::<N>(&next.x_filt, &next.x_pred);
        inject::<N>(&mut cur.x_filt, d.as_slice());
        let mut p = cur.p_filt + c * (next.p_filt - next.p_pred) * ct;
        p = (p + p.transpose()) * 0.5;
        cur.p_filt = p;
    }
    Ok(())
}

/// `a ⊖ b`: the error state that takes `b` to `a` in the filter's convention.
fn error_between<const N: usize>(a: &NavState, b: &NavState) -> SMatrix<f64, N, 1> {
    let mut d = SMatrix::<f64, N, 1>::zeros();
    let put = |d: &mut SMatrix<f64, N, 1>, o: usize, v: Vector3<f64>| {
        d[o] = v.x;
        d[o + 1] = v.y;
        d[o + 2] = v.z;
    };
    put(&mut d, POS, a.pos_m - b.pos_m);
    put(&mut d, VEL, a.vel_m_s - b.vel_m_s);
    // R_a = exp(−[ε×]) R_b  ⇒  ε = −log(R_a R_bᵀ).
    // R_a R_bᵀ as a quaternion: q_a ⊗ q_b*, both of unit norm.
    let rel = a.q_nb.normalize() * b.q_nb.normalize().conjugate();
    put(&mut d, ATT, -crate::math::quat_log(&rel));
    if N == N15 {
        put(&mut d, BA, a.bias_acc_m_s2 - b.bias_acc_m_s2);
        put(&mut d, BG, a.bias_gyro_rad_s - b.bias_gyro_rad_s);
    }
    d
}

/// `x ⊕ dx`, the attitude as the exact rotation `q ← exp(−ε/2) ⊗ q`.
fn inject<const N: usize>(x: &mut NavState, dx: &[f64]) {
    let v3 = |o: usize| Vector3::new(dx[o], dx[o + 1], dx[o + 2]);
    x.pos_m += v3(POS);
    x.vel_m_s += v3(VEL);
    x.q_nb = math::quat_exp(&-v3(ATT)) * x.q_nb;
    x.normalize();
    if N == N15 {
        x.bias_acc_m_s2 += v3(BA);
        x.bias_gyro_rad_s += v3(BG);
    }
}

fn output<const N: usize>(k: usize, s: &Step<N>) -> Output {
    let p = &s.p_filt;
    Output {
        index: k as u64,
        t_s: s.t_s,
        state: s.x_filt,
        euler_rad: s.x_filt.euler_rad(),
        stance: s.stance,
        pos_std_m: Vector3::new(
            p[(POS, POS)].sqrt(),
            p[(POS + 1, POS + 1)].sqrt(),
            p[(POS + 2, POS + 2)].sqrt(),
        ),
        yaw_std_rad: p[(ATT + 2, ATT + 2)].sqrt(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::navigator;
    use crate::navigator::initial_state;
    use crate::portable::Portable;

    /// Segments of any length give the bits of the whole record held at once (one segment).
    #[test]
    fn segments_give_the_bits_of_one_pass() {
        for variant in [1u8, 4] {
            let mut cfg = Config::variant(variant).unwrap();
            cfg.sample_period_s = 0.01;
            let samples = walk(0.01);
            let whole = {
                let from = alignment_start(&cfg, &samples);
                assert_eq!(from, 0);
                let mut det =
                    StreamingDetector::new(&cfg.detector, cfg.gravity_m_s2, cfg.sample_period_s);
                let mut flags = Vec::new();
                for s in &samples {
                    det.push(*s, None, |_, st| flags.push(st));
                }
                det.finish(|_, st| flags.push(st));
                let n_align = cfg.alignment_samples.min(samples.len());
                let x0 = initial_state(&cfg, samples[..n_align].iter());
                let by = |seg: usize| match Filter::new(&cfg, x0, samples[0]) {
                    Filter::Nine(f) => smooth_segments(f, &samples, &[], &flags, seg).unwrap(),
                    Filter::Fifteen(f) => smooth_segments(f, &samples, &[], &flags, seg).unwrap(),
                };
                let one = by(samples.len());
                for seg in [1, 7, 256, samples.len() - 1] {
                    assert_eq!(by(seg), one, "variant {variant}, segments of {seg}");
                }
                one
            };
            assert_eq!(whole, run(&cfg, &samples, None).unwrap());
        }
    }

    /// Bytes per sample: time and flag (16), two states (2 × 128) and three N×N matrices.
    #[test]
    fn bytes_per_sample_is_the_step_record() {
        assert_eq!(bytes_per_sample(15), 16 + 2 * 128 + 3 * 15 * 15 * 8);
        assert_eq!(bytes_per_sample(9), 16 + 2 * 128 + 3 * 9 * 9 * 8);
        assert_eq!(bytes_per_sample(15), 5672);
    }

    /// A short synthetic walk: stance, a forward swing with pitch motion, stance again.
    fn walk(ts: f64) -> Vec<ImuSample> {
        let g = Config::default().gravity_m_s2;
        (0..1500)
            .map(|k| {
                let t = k as f64 * ts;
                let phase = t % 1.2;
                let (a, w) = if phase > 0.5 {
                    let s = (phase - 0.5) / 0.7 * std::f64::consts::TAU;
                    (6.0 * s.psin(), 4.0 * s.psin())
                } else {
                    (
                        0.002 * (k as f64 * 0.9).psin(),
                        0.001 * (k as f64 * 1.7).pcos(),
                    )
                };
                ImuSample::new(t, [a, 0.1 * w, -g + 0.5 * a], [0.05 * w, w, 0.02 * w])
            })
            .collect()
    }

    /// Smoothing uses every measurement of the record, so its covariance is at most the forward
    /// one: no smoothed σ (position, yaw) exceeds the forward σ at any sample, for every variant;
    /// the smoothed and forward estimates agree at the last sample (nothing comes after it).
    #[test]
    fn smoothed_sigma_never_exceeds_forward_sigma() {
        for v in 1..=7 {
            let cfg = Config::variant(v).unwrap();
            let s = walk(cfg.sample_period_s);
            let fwd = navigator::run(&cfg, &s, None).unwrap();
            let sm = run(&cfg, &s, None).unwrap();
            assert_eq!(fwd.len(), sm.len());
            let (mut sum_f, mut sum_s) = (0.0, 0.0);
            for (a, b) in fwd.iter().zip(&sm) {
                assert_eq!(a.t_s, b.t_s);
                assert_eq!(a.stance, b.stance);
                for i in 0..3 {
                    assert!(
                        b.pos_std_m[i] <= a.pos_std_m[i] * (1.0 + 1e-9),
                        "variant {v} t {}: pos σ {} > {}",
                        a.t_s,
                        b.pos_std_m[i],
                        a.pos_std_m[i]
                    );
                }
                assert!(b.yaw_std_rad <= a.yaw_std_rad * (1.0 + 1e-9), "variant {v}");
                sum_f += a.pos_std_m.norm();
                sum_s += b.pos_std_m.norm();
            }
            // The smoother does something: the position σ drops over the record (a backward
            // pass with C = 0 would leave the ratio at exactly 1).
            assert!(sum_s < 0.98 * sum_f, "variant {v}: {sum_s} vs {sum_f}");
            let (a, b) = (fwd.last().unwrap(), sm.last().unwrap());
            assert_eq!(a.state, b.state, "variant {v}");
        }
    }

    /// The forward pass inside the smoother is the navigator's filter: with the backward pass
    /// left out, its filtered states are the navigator's outputs bit for bit.
    #[test]
    fn forward_pass_is_the_navigator() {
        let cfg = Config::variant(4).unwrap();
        let s = walk(cfg.sample_period_s);
        let fwd = navigator::run(&cfg, &s, None).unwrap();
        let mut det = StreamingDetector::new(&cfg.detector, cfg.gravity_m_s2, cfg.sample_period_s);
        let mut flags = Vec::new();
        for x in &s {
            det.push(*x, None, |_, st| flags.push(st));
        }
        det.finish(|_, st| flags.push(st));
        let x0 = initial_state(&cfg, s[..cfg.alignment_samples].iter());
        let Filter::Fifteen(mut f) = Filter::new(&cfg, x0, s[0]) else {
            panic!("15 states")
        };
        let mut phi = SMatrix::<f64, 15, 15>::zeros();
        for k in 1..s.len() {
            f.propagate_with_transition(&s[k], Origin::Measured, &mut phi);
            if flags[k] {
                f.stance_update(&s[k]).unwrap();
            }
            assert_eq!(*f.state(), fwd[k].state, "sample {k}");
        }
    }
}
