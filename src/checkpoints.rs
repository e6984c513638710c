//! A simulated walk's truth checkpoints against the estimate: the outputs at the checkpoints'
//! times, picked while the run streams (the trajectory is not held).

use nalgebra::Vector3;
use zupt_core::{metrics, Output};
use zupt_gait_sim::gait::Checkpoint;

/// The outputs at given times, picked from a stream in time order: for each time the first
/// output at or after it, else the stream's last output.
#[derive(Debug, Clone, Default)]
pub struct AtTimes {
    times: Vec<f64>,
    picked: Vec<Output>,
    last: Option<Output>,
}

impl AtTimes {
    /// Pick at `times` (s, ascending).
    pub fn new(times: Vec<f64>) -> Self {
        Self {
            picked: Vec::with_capacity(times.len()),
            times,
            last: None,
        }
    }

    /// The next output of the stream.
    pub fn push(&mut self, o: &Output) {
        while self.picked.len() < self.times.len() && o.t_s >= self.times[self.picked.len()] {
            self.picked.push(*o);
        }
        self.last = Some(*o);
    }

    /// One output per time (the last output for times after the stream's end); empty when
    /// the stream was.
    pub fn picked(&self) -> Vec<Output> {
        let Some(last) = self.last else {
            return Vec::new();
        };
        let mut v = self.picked.clone();
        v.resize(self.times.len(), last);
        v
    }
}

/// The outputs of a whole trajectory at `cps`' times, as [`AtTimes`] picks them.
fn pick(out: &[Output], cps: &[Checkpoint]) -> Vec<Output> {
    let mut at = AtTimes::new(cps.iter().map(|c| c.t_s).collect());
    for o in out {
        at.push(o);
    }
    at.picked()
}

/// Checkpoint metrics of a run against the truth checkpoints of a simulated directory:
/// eq. 20 (horizontal RMS), eq. 21 (height RMS) and the yaw RMS (deg), over every checkpoint
/// after the start one, with the truth taken relative to the start (where the filter starts).
pub fn checkpoint_errors(out: &[Output], cps: &[Checkpoint]) -> Option<(f64, f64, f64)> {
    errors_at(&pick(out, cps), cps)
}

/// The error at the walk's last checkpoint of a simulated directory (where every scenario
/// ends), horizontal and vertical (m), with the truth taken relative to the start: the end
/// error against the truth, where the summary's `end_error_*` is the distance from the start.
pub fn end_error_to_truth(out: &[Output], cps: &[Checkpoint]) -> Option<(f64, f64)> {
    end_error_at(&pick(out, cps), cps)
}

/// [`checkpoint_errors`] on the outputs `picked` at the checkpoints, one each.
pub(super) fn errors_at(picked: &[Output], cps: &[Checkpoint]) -> Option<(f64, f64, f64)> {
    let start = cps.first()?;
    if picked.len() != cps.len() {
        return None;
    }
    let mut est = Vec::new();
    let mut reference = Vec::new();
    let mut yaw2 = 0.0;
    for (o, c) in picked.iter().zip(cps).skip(1) {
        est.push(o.state.pos_m);
        reference.push(Vector3::from(c.pos_m) - Vector3::from(start.pos_m));
        yaw2 += metrics::wrap_pi(o.euler_rad.z - (c.yaw_rad - start.yaw_rad)).powi(2);
    }
    if est.is_empty() {
        return None;
    }
    Some((
        metrics::rms_horizontal(&est, &reference),
        metrics::rms_height(&est, &reference),
        (yaw2 / est.len() as f64).sqrt().to_degrees(),
    ))
}

/// [`end_error_to_truth`] on the outputs `picked` at the checkpoints, one each.
pub(super) fn end_error_at(picked: &[Output], cps: &[Checkpoint]) -> Option<(f64, f64)> {
    let (start, end) = (cps.first()?, cps.last()?);
    if cps.len() < 2 || picked.len() != cps.len() {
        return None;
    }
    let o = picked.last()?;
    let d = o.state.pos_m - (Vector3::from(end.pos_m) - Vector3::from(start.pos_m));
    Some(((d.x * d.x + d.y * d.y).sqrt(), d.z.abs()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn out(t: f64) -> Output {
        Output {
            index: 0,
            t_s: t,
            state: Default::default(),
            euler_rad: Vector3::zeros(),
            stance: false,
            pos_std_m: Vector3::zeros(),
            yaw_std_rad: 0.0,
        }
    }

    /// Each time gets the first output at or after it, a time past the end the last output,
    /// as a binary search over the whole trajectory would.
    #[test]
    fn picks_first_at_or_after_else_last() {
        let mut at = AtTimes::new(vec![0.0, 0.25, 0.3, 5.0]);
        for k in 0..10 {
            at.push(&out(k as f64 * 0.1));
        }
        let t: Vec<f64> = at.picked().iter().map(|o| o.t_s).collect();
        assert_eq!(t.len(), 4);
        assert_eq!(t[0], 0.0);
        assert!((t[1] - 0.3).abs() < 1e-12, "{t:?}");
        assert!(
            (t[2] - 0.3).abs() < 1e-12 || (t[2] - 0.4).abs() < 1e-12,
            "{t:?}"
        );
        assert!((t[3] - 0.9).abs() < 1e-12, "{t:?}");
        assert!(AtTimes::new(vec![1.0]).picked().is_empty());
    }
}
