//! The streaming `zupt run`: an input read in two passes by the library's checked reader
//! ([`zupt_core::io::reader`]), its trajectory written as it is estimated, in memory that does
//! not grow with the input. Pass 2 pushes every row through the [`Navigator`]; every output
//! goes to the trajectory file and to the summary's statistics ([`Stats`]) at once.
//! `--smooth` needs the whole record and holds it.

use crate::error::{Error, Result};
use std::path::Path;

use nalgebra::Vector3;
use zupt_core::config::Config;
use zupt_core::navigator::Navigator;
use zupt_core::{ImuSample, Origin, Output};

mod stats;
mod summary;

pub use stats::{PlotPoint, PlotPoints, Stats, TruthTrack, ARMSE_ALIGN_M};
pub use summary::{RunChecks, RunSummary, StrideSummary, StrideTruth};
pub use zupt_core::io::reader::{
    check_text_head, Collected, FedRow, Prepared, Source, FORCED_GAP_WARN_S, HEAD_BYTES,
    PARALLEL_SCAN_BYTES,
};

/// Most points a `--plot` picture draws: outputs are taken at a fixed stride to stay below.
pub const PLOT_POINTS: usize = 20_000;

/// Samples (or outputs) handed between the threads of [`stream`] at a time.
const BATCH: usize = 8192;
/// Batches in flight between two threads: memory stays a few MB whatever the input.
const IN_FLIGHT: usize = 4;

/// Stream `input` through a navigator for `cfg` (or, with `smooth`, the smoother over the
/// whole record): each output to `writer` and `stats`. `external` feeds the file's stance
/// column to the detector.
///
/// Three threads share the work: one reads and checks the input and runs the stance detector,
/// one runs the filter ([`Navigator::push_detected`]) and the statistics, one formats and
/// writes the trajectory. They hand each other batches of
/// 8,192 in order through bounded channels, so results do not depend on the threads'
/// timing and memory does not grow with the input.
///
/// # Errors
/// The input's, the estimator's (prefixed by the input's name) or the writer's error.
pub fn stream(
    input: &Prepared,
    label: &Path,
    cfg: &Config,
    external: bool,
    smooth: bool,
    writer: Option<&mut crate::trajectory::TrajectoryWriter>,
    stats: &mut Stats,
) -> Result<()> {
    use std::sync::mpsc::sync_channel;
    let est = |source: zupt_core::Error| Error::Estimator {
        path: label.to_path_buf(),
        source,
    };
    std::thread::scope(|scope| {
        let (tx_out, rx_out) = sync_channel::<Vec<Output>>(IN_FLIGHT);
        let written = writer.map(|w| {
            scope.spawn(move || -> Result<()> {
                for batch in rx_out {
                    for o in &batch {
                        w.row(o)?;
                    }
                }
                Ok(())
            })
        });
        let mut out = Outbox {
            tx: written.is_some().then_some(tx_out),
            batch: Vec::with_capacity(BATCH),
            stopped: false,
        };
        let run = if smooth {
            smooth_whole(input, cfg, external, stats, &mut out, &est)
        } else {
            let (tx_in, rx_in) = sync_channel::<Result<Vec<Decided>>>(IN_FLIGHT);
            scope.spawn(move || {
                let mut det = zupt_core::navigator::detector(cfg);
                // True positions wait here while the detector holds their samples.
                let mut truths = std::collections::VecDeque::new();
                let mut batch = Vec::with_capacity(BATCH);
                let send = |batch: &mut Vec<Decided>| {
                    let full = std::mem::replace(batch, Vec::with_capacity(BATCH));
                    // A closed channel: the navigator stopped, and says why.
                    tx_in
                        .send(Ok(full))
                        .map_err(|_| Error::Invalid(String::new()))
                };
                let r = input.feed(|(s, st, truth, origin)| {
                    truths.push_back((truth, origin));
                    det.push(s, st.filter(|_| external), |x, z| {
                        let (t, o) = truths.pop_front().unwrap_or_default();
                        batch.push((x, z, t, o));
                    });
                    if batch.len() >= BATCH {
                        send(&mut batch)?;
                    }
                    Ok(())
                });
                let r = r.map(|()| {
                    det.finish(|x, z| {
                        let (t, o) = truths.pop_front().unwrap_or_default();
                        batch.push((x, z, t, o))
                    });
                    batch
                });
                let _ = tx_in.send(r);
            });
            navigate(rx_in, cfg, stats, &mut out, &est)
        };
        out.flush();
        drop(out);
        let wrote = written.map_or(Ok(()), |h| {
            h.join()
                .unwrap_or_else(|_| Err("writer thread failed".into()))
        });
        // The first error in stream order: the input's or the estimator's, else the writer's.
        run.and(wrote)
    })
}

/// Outputs on their way to the writer thread, a batch at a time.
struct Outbox {
    tx: Option<std::sync::mpsc::SyncSender<Vec<Output>>>,
    batch: Vec<Output>,
    /// The writer hung up (its error comes from its thread).
    stopped: bool,
}

impl Outbox {
    fn push(&mut self, o: &Output, stats: &mut Stats) {
        stats.output(o);
        if self.tx.is_some() {
            self.batch.push(*o);
            if self.batch.len() == BATCH {
                self.flush();
            }
        }
    }

    fn flush(&mut self) {
        if let Some(tx) = &self.tx {
            if !self.batch.is_empty() {
                let full = std::mem::replace(&mut self.batch, Vec::with_capacity(BATCH));
                self.stopped |= tx.send(full).is_err();
            }
        }
    }
}

/// A sample (SI, body frame) with its stance decision, true position and origin.
type Decided = (ImuSample, bool, Option<Vector3<f64>>, Origin);

/// The navigator over the decided batches of the reader thread.
fn navigate(
    rx: std::sync::mpsc::Receiver<Result<Vec<Decided>>>,
    cfg: &Config,
    stats: &mut Stats,
    out: &mut Outbox,
    est: &dyn Fn(zupt_core::Error) -> Error,
) -> Result<()> {
    let mut nav = Navigator::new(cfg).map_err(est)?;
    for batch in rx {
        for (s, st, truth, origin) in batch? {
            stats.input(&s, truth);
            nav.push_detected_from(s, origin, st, |o| out.push(o, stats))
                .map_err(est)?;
        }
        if out.stopped {
            return Ok(());
        }
    }
    nav.finish_detected(|o| out.push(o, stats)).map_err(est)?;
    stats.aligned = nav.aligned();
    Ok(())
}

/// `--smooth`: the whole record through the smoother.
fn smooth_whole(
    input: &Prepared,
    cfg: &Config,
    external: bool,
    stats: &mut Stats,
    out: &mut Outbox,
    est: &dyn Fn(zupt_core::Error) -> Error,
) -> Result<()> {
    let (mut samples, mut stance) = (Vec::with_capacity(input.n), Vec::new());
    let mut origins = Vec::with_capacity(input.n);
    input.feed(|(s, st, truth, origin)| {
        stats.input(&s, truth);
        samples.push(s);
        stance.push(st.unwrap_or(false));
        origins.push(origin);
        Ok::<(), Error>(())
    })?;
    let res =
        zupt_core::smoother::run_from(cfg, &samples, &origins, external.then_some(&stance[..]));
    for o in &res.map_err(est)? {
        out.push(o, stats);
    }
    stats.aligned = zupt_core::navigator::alignment_of(cfg, &samples);
    Ok(())
}
