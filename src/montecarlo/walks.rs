//! Walks shared by trials: with `--walks W` and more trials than walks, each of a cell's W
//! walks is simulated once, by the first of its trials to need it, and handed to its other
//! noise seeds; it is dropped after its last trial.
//!
//! A walk depends only on its cell and its walk index (its seed is [`trial_spec`]'s), and the
//! simulator is deterministic, so a shared walk is bit for bit the walk each trial would have
//! simulated itself: results do not change, only the time (tested in `tests/montecarlo.rs`).
//!
//! With `--walk-cache DIR` every walk is also looked up in (and added to) a walk library on disk
//! ([`zupt_gait_sim::library`]), so that a later run that varies only the filter or the
//! detector simulates nothing.

use std::collections::HashMap;
use std::sync::{Arc, OnceLock};

use std::path::Path;

use super::*;
use zupt_gait_sim::gait::Walk;
use zupt_gait_sim::library::{Lookup, WalkLibrary};

/// A walk's identity in an experiment: its cell (the cell's first trial number) and its walk
/// index in the cell.
type WalkKey = (usize, usize);

/// One walk, simulated at most once; its error as text, shared by every trial asking for it.
type Slot = Arc<OnceLock<std::result::Result<Arc<Walk>, String>>>;

/// The walks of a list of trials, each simulated once and kept while trials still need it.
pub(super) struct WalkCache {
    /// Per walk: its slot and the trials still to take it.
    walks: Mutex<HashMap<WalkKey, (Slot, usize)>>,
    /// The walk library on disk (`--walk-cache`), if any.
    library: Option<WalkLibrary>,
    /// How the library's lookups went.
    counts: Mutex<LibraryCounts>,
}

/// The walk library's lookups of a run, by outcome (`run.json`'s `walk_cache`).
#[derive(Debug, Default, Clone, Copy, serde::Serialize)]
pub(super) struct LibraryCounts {
    /// Walks read from the library.
    pub(super) read: usize,
    /// Walks simulated and added: not there before.
    pub(super) added: usize,
    /// Walks simulated again: the entry was of another build or key.
    pub(super) stale: usize,
    /// Walks simulated again: the entry was damaged.
    pub(super) corrupt: usize,
}

/// The walk of trial `id` in `e`.
fn key(e: &Experiment, id: &TrialId) -> WalkKey {
    (id.trial - id.k, walk_index(e, id))
}

impl WalkCache {
    /// The walks that `ids` (the trials about to run) share: a walk used by a single trial is
    /// not kept.
    pub(super) fn new(e: &Experiment, ids: &[TrialId]) -> Self {
        let mut uses = HashMap::<WalkKey, usize>::new();
        for id in ids {
            *uses.entry(key(e, id)).or_default() += 1;
        }
        let walks = uses
            .into_iter()
            .filter(|&(_, n)| n > 1)
            .map(|(k, n)| (k, (Slot::default(), n)))
            .collect();
        Self {
            walks: Mutex::new(walks),
            library: None,
            counts: Mutex::default(),
        }
    }

    /// Look every walk up in `library` too (and add those it lacks).
    pub(super) fn with_library(self, library: Option<WalkLibrary>) -> Self {
        Self { library, ..self }
    }

    /// The library's lookups so far, and its directory; `None` without a library.
    pub(super) fn library_counts(&self) -> Option<(&Path, LibraryCounts)> {
        let l = self.library.as_ref()?;
        Some((l.dir(), *self.counts.lock().expect("lock")))
    }

    /// Simulate the walk of `spec`, or read it from the library.
    fn simulate(&self, spec: &SimSpec) -> Result<Walk> {
        let Some(lib) = &self.library else {
            return simulate::walk(spec);
        };
        let (w, how) = simulate::walk_in(spec, lib)?;
        let mut c = self.counts.lock().expect("lock");
        match how {
            Lookup::Hit => c.read += 1,
            Lookup::Miss => c.added += 1,
            Lookup::Stale => c.stale += 1,
            Lookup::Corrupt => {
                c.corrupt += 1;
                eprintln!(
                    "zupt: warning: {}: a damaged walk entry was simulated again and replaced",
                    lib.dir().display()
                );
            }
        }
        Ok(w)
    }

    /// The walk of trial `id` (spec `spec`): the shared one, simulated now if no trial has
    /// yet; a walk no other trial shares is simulated and not kept.
    ///
    /// # Errors
    /// The simulator's error.
    pub(super) fn walk(&self, e: &Experiment, id: &TrialId, spec: &SimSpec) -> Result<Arc<Walk>> {
        let k = key(e, id);
        let slot = self
            .walks
            .lock()
            .expect("lock")
            .get(&k)
            .map(|s| s.0.clone());
        let Some(slot) = slot else {
            return Ok(Arc::new(self.simulate(spec)?));
        };
        // Trials of the same walk on other threads wait here for the first one's simulation.
        let walk = slot
            .get_or_init(|| {
                self.simulate(spec)
                    .map(Arc::new)
                    .map_err(|er| er.to_string())
            })
            .clone();
        let mut m = self.walks.lock().expect("lock");
        if let Some(entry) = m.get_mut(&k) {
            entry.1 -= 1;
            if entry.1 == 0 {
                m.remove(&k);
            }
        }
        Ok(walk?)
    }

    /// Walks held now (for the memory test).
    #[cfg(test)]
    pub(super) fn held(&self) -> usize {
        self.walks
            .lock()
            .expect("lock")
            .values()
            .filter(|s| s.0.get().is_some())
            .count()
    }
}

/// Put `ids` in walk order (cell, walk, trial), so that a shared walk's trials run one after
/// another and few walks are held at a time; the results are sorted by trial afterwards.
pub(super) fn walk_order(e: &Experiment, ids: &mut [TrialId]) {
    if e.walks > 0 {
        ids.sort_by_key(|id| (key(e, id), id.trial));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each walk of `--walks 2 --noise-seeds 3` is simulated once and dropped after its third
    /// trial; a walk of one trial is not kept.
    #[test]
    fn a_shared_walk_is_dropped_after_its_last_trial() {
        let e = Experiment {
            trials: 6,
            walks: 2,
            scenario_params: ScenarioParams {
                strides: 1,
                ..Default::default()
            },
            ..Default::default()
        };
        let mut ids = trial_ids(&e);
        walk_order(&e, &mut ids);
        assert_eq!(
            ids.iter().map(|i| i.k).collect::<Vec<_>>(),
            [0, 2, 4, 1, 3, 5]
        );
        let cache = WalkCache::new(&e, &ids);
        let mut first = None;
        for (n, id) in ids.iter().enumerate() {
            let (spec, _) = trial_spec(&e, id).unwrap();
            let w = cache.walk(&e, id, &spec).unwrap();
            if n == 0 {
                first = Some(w.clone());
            }
            if n < 3 {
                // the same walk, not a copy
                assert!(Arc::ptr_eq(first.as_ref().unwrap(), &w));
            }
            let held = [1, 1, 0, 1, 1, 0][n];
            assert_eq!(cache.held(), held, "after trial {n}");
        }
        let single = Experiment { walks: 0, ..e };
        let ids = trial_ids(&single);
        assert_eq!(WalkCache::new(&single, &ids).walks.lock().unwrap().len(), 0);
    }
}
