//! The walk library: simulated walks stored on disk, so that a study that varies only the
//! IMU model, the filter or the detector simulates each walk once, across runs.
//!
//! An entry is keyed by [`WalkKey`]: every input the walk depends on (scenario, scenario
//! parameters, gait parameters, seed) written out in full, and the simulator's build
//! fingerprint ([`SIMULATOR_FINGERPRINT`]: a hash of the simulator's and the estimator core's
//! sources, `Cargo.lock` and the target). The physics is deterministic, so a stored walk is bit
//! for bit the walk the simulator would give again.
//!
//! A file holds its whole key and a CRC-32 of its bytes. On lookup an entry whose key or
//! fingerprint differs is **stale**, one whose checksum, size or layout is wrong is
//! **corrupt**; either is simulated again and replaced. Entries are written to a temporary
//! file and renamed into place, so a reader never sees half an entry, and two processes filling
//! one library at once write the same bytes.
//!
//! ```
//! use zupt_gait_sim::gait::GaitParams;
//! use zupt_gait_sim::library::{Lookup, WalkKey, WalkLibrary};
//! use zupt_gait_sim::scenario::{self, Scenario, ScenarioParams};
//!
//! let dir = std::env::temp_dir().join(format!("zupt-walk-doc-{}", std::process::id()));
//! let lib = WalkLibrary::open(&dir)?;
//! let (g, s) = (GaitParams::default(), ScenarioParams { strides: 1, ..Default::default() });
//! let key = WalkKey::new(Scenario::Straight, &s, &g, 7);
//! let simulate = || {
//!     let fp = scenario::footprints(Scenario::Straight, &s, &g, 7)?;
//!     zupt_gait_sim::gait::simulate(&fp, &g, 7)
//! };
//! let (first, how) = lib.get_or_simulate(&key, simulate)?;
//! assert_eq!(how, Lookup::Miss);
//! let (again, how) = lib.get_or_simulate(&key, simulate)?;
//! assert_eq!(how, Lookup::Hit);
//! assert_eq!(first.truth, again.truth);
//! # std::fs::remove_dir_all(&dir).ok();
//! # Ok::<(), zupt_gait_sim::Error>(())
//! ```

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use nalgebra::{Quaternion, UnitQuaternion, Vector3};

use crate::gait::{Checkpoint, GaitParams, GaitStats, PhasePeaks, TruthSample, Walk};
use crate::scenario::{Scenario, ScenarioParams};
use crate::{Error, Result};

/// The simulator's build fingerprint (hex): a hash of `gait-sim/src`, `core/src`, `Cargo.lock`
/// and the target triple, computed by the build script. Any change of the code that makes a
/// walk gives another fingerprint, so the library never serves a walk of another build.
pub const SIMULATOR_FINGERPRINT: &str = env!("ZUPT_SIM_FINGERPRINT");

/// The file that marks a directory as a walk library.
pub const MARKER: &str = ".zupt-walk-library";

/// File layout version of an entry.
const FORMAT: u32 = 1;
/// First bytes of an entry.
const MAGIC: &[u8; 8] = b"ZUPTWALK";
/// Bytes of one truth sample: t, position, velocity, quaternion (w, i, j, k), rate, force
/// (17 f64) and a flag byte.
const TRUTH_BYTES: usize = 17 * 8 + 1;
/// Bytes of one checkpoint: t, position, yaw.
const CHECKPOINT_BYTES: usize = 5 * 8;
/// Bytes of the statistics: the stride count and 13 f64.
const STATS_BYTES: usize = 8 + 13 * 8;
/// Longest key text accepted on reading (bytes).
const MAX_KEY_BYTES: usize = 1 << 16;

/// Everything a simulated walk depends on, as text, and its file name.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct WalkKey {
    /// The simulator's fingerprint line, then the walk's inputs.
    text: String,
    /// Where the inputs start in `text`.
    inputs_at: usize,
}

impl WalkKey {
    /// The key of the walk of `scenario` with `params` and `gait`, seed `seed`. Every field is
    /// written with Rust's shortest round-trip formatting, so two keys are equal exactly when
    /// their inputs have the same bits.
    pub fn new(scenario: Scenario, params: &ScenarioParams, gait: &GaitParams, seed: u64) -> Self {
        let head = format!("simulator {SIMULATOR_FINGERPRINT}\n");
        Self {
            inputs_at: head.len(),
            text: head
                + &format!(
                    "scenario {scenario}\nscenario_params {params:?}\ngait {gait:?}\nseed {seed}\n"
                ),
        }
    }

    /// The key as written into its entry.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// The entry's file name: a 64-bit FNV-1a hash of the walk's inputs (not of the
    /// simulator's fingerprint, so that a new build finds the old entry stale and replaces it
    /// instead of leaving it behind).
    pub fn file_name(&self) -> String {
        format!(
            "{:016x}.walk",
            fnv1a(&self.text.as_bytes()[self.inputs_at..])
        )
    }
}

/// How [`WalkLibrary::get_or_simulate`] found its walk.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Lookup {
    /// Read from the library.
    Hit,
    /// Not in the library: simulated and stored.
    Miss,
    /// An entry of another key or build was there: simulated and replaced.
    Stale,
    /// The entry was damaged (checksum, size or layout): simulated and replaced.
    Corrupt,
}

/// A directory of stored walks.
#[derive(Debug, Clone)]
pub struct WalkLibrary {
    dir: PathBuf,
}

/// Temporary-file counter, so that threads of one process never share a temporary name.
static TMP_COUNTER: AtomicU64 = AtomicU64::new(0);

impl WalkLibrary {
    /// The library in `dir`: created if missing or empty (with its marker file,
    /// [`MARKER`]), opened if it holds the marker.
    ///
    /// # Errors
    /// [`Error::Io`] when the directory cannot be created, and when it holds other files but
    /// no marker: a directory that is not a walk library is never written into.
    pub fn open(dir: &Path) -> Result<Self> {
        std::fs::create_dir_all(dir).map_err(|e| io_error(dir, &e))?;
        let marker = dir.join(MARKER);
        if !marker.exists() {
            // Another process may be creating this library at this moment: the marker it has
            // just made is not a foreign file. Its entries come after its marker, so a
            // directory holding anything else still has no marker only if it is foreign.
            let others = std::fs::read_dir(dir)
                .map_err(|e| io_error(dir, &e))?
                .filter_map(|e| e.ok())
                .any(|e| e.file_name() != MARKER);
            if others && !marker.exists() {
                return Err(Error::Io {
                    path: dir.to_path_buf(),
                    message: format!(
                        "not a walk library (no {MARKER}) and not empty: give a new or empty directory"
                    ),
                });
            }
            // One process makes the marker; the others find it made.
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&marker)
            {
                Ok(mut f) => f
                    .write_all(b"zupt walk library\n")
                    .map_err(|e| io_error(&marker, &e))?,
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
                Err(e) => return Err(io_error(&marker, &e)),
            }
        }
        Ok(Self {
            dir: dir.to_path_buf(),
        })
    }

    /// The directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The walk of `key`: read from the library, or `simulate`d and stored.
    ///
    /// # Errors
    /// The simulator's error, or [`Error::Io`] when a new entry cannot be written.
    pub fn get_or_simulate(
        &self,
        key: &WalkKey,
        simulate: impl FnOnce() -> Result<Walk>,
    ) -> Result<(Walk, Lookup)> {
        let path = self.dir.join(key.file_name());
        let how = match std::fs::read(&path) {
            Ok(bytes) => match decode(&bytes, key) {
                Ok(w) => return Ok((w, Lookup::Hit)),
                Err(how) => how,
            },
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Lookup::Miss,
            Err(_) => Lookup::Corrupt,
        };
        let walk = simulate()?;
        self.store(&path, key, &walk)?;
        Ok((walk, how))
    }

    /// Write `walk` as the entry of `key` at `path`: a temporary file beside it, renamed.
    fn store(&self, path: &Path, key: &WalkKey, walk: &Walk) -> Result<()> {
        let bytes = encode(key, walk);
        let tmp = self.dir.join(format!(
            ".{}.tmp-{}-{}",
            key.file_name(),
            std::process::id(),
            TMP_COUNTER.fetch_add(1, Ordering::Relaxed)
        ));
        let written = std::fs::File::create(&tmp)
            .and_then(|mut f| f.write_all(&bytes).and_then(|()| f.sync_all()))
            .and_then(|()| std::fs::rename(&tmp, path));
        if let Err(e) = written {
            let _ = std::fs::remove_file(&tmp);
            return Err(io_error(path, &e));
        }
        Ok(())
    }
}

fn io_error(path: &Path, e: &std::io::Error) -> Error {
    Error::Io {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

/// 64-bit FNV-1a.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// The entry of `walk` under `key`.
fn encode(key: &WalkKey, walk: &Walk) -> Vec<u8> {
    let Walk {
        truth,
        checkpoints,
        stats,
        rate_hz,
    } = walk;
    let mut b = Vec::with_capacity(
        64 + key.text.len()
            + truth.len() * TRUTH_BYTES
            + checkpoints.len() * CHECKPOINT_BYTES
            + STATS_BYTES,
    );
    b.extend_from_slice(MAGIC);
    b.extend_from_slice(&FORMAT.to_le_bytes());
    b.extend_from_slice(&(key.text.len() as u64).to_le_bytes());
    b.extend_from_slice(key.text.as_bytes());
    b.extend_from_slice(&rate_hz.to_le_bytes());
    b.extend_from_slice(&(truth.len() as u64).to_le_bytes());
    b.extend_from_slice(&(checkpoints.len() as u64).to_le_bytes());
    let f = |b: &mut Vec<u8>, x: f64| b.extend_from_slice(&x.to_le_bytes());
    for s in truth {
        let TruthSample {
            t_s,
            pos_m,
            vel_m_s,
            q_nb,
            w_b,
            f_b,
            contact,
            foot_flat,
        } = s;
        f(&mut b, *t_s);
        for x in pos_m.iter().chain(vel_m_s.iter()) {
            f(&mut b, *x);
        }
        let q = q_nb.quaternion();
        for x in [q.w, q.i, q.j, q.k] {
            f(&mut b, x);
        }
        for x in w_b.iter().chain(f_b.iter()) {
            f(&mut b, *x);
        }
        b.push(u8::from(*contact) | (u8::from(*foot_flat) << 1));
    }
    for c in checkpoints {
        let Checkpoint {
            t_s,
            pos_m,
            yaw_rad,
        } = c;
        for x in [*t_s, pos_m[0], pos_m[1], pos_m[2], *yaw_rad] {
            f(&mut b, x);
        }
    }
    let GaitStats {
        strides,
        stride_length_m,
        stride_period_s,
        stance_fraction,
        contact_time_s,
        peak_swing_pitch_rate_dps,
        peak_heel_strike_g,
        distance_m,
        phase_peaks_g,
    } = stats;
    let PhasePeaks {
        heel_strike,
        loading,
        foot_flat,
        heel_off,
        toe_off,
        swing,
    } = phase_peaks_g;
    b.extend_from_slice(&(*strides as u64).to_le_bytes());
    for x in [
        *stride_length_m,
        *stride_period_s,
        *stance_fraction,
        *contact_time_s,
        *peak_swing_pitch_rate_dps,
        *peak_heel_strike_g,
        *distance_m,
        *heel_strike,
        *loading,
        *foot_flat,
        *heel_off,
        *toe_off,
        *swing,
    ] {
        f(&mut b, x);
    }
    let crc = crc32fast::hash(&b);
    b.extend_from_slice(&crc.to_le_bytes());
    b
}

/// A reader over an entry's bytes that fails instead of reading past the end.
struct Bytes<'a> {
    rest: &'a [u8],
}

impl<'a> Bytes<'a> {
    fn take(&mut self, n: usize) -> Option<&'a [u8]> {
        if self.rest.len() < n {
            return None;
        }
        let (a, b) = self.rest.split_at(n);
        self.rest = b;
        Some(a)
    }
    fn u64(&mut self) -> Option<u64> {
        Some(u64::from_le_bytes(self.take(8)?.try_into().ok()?))
    }
    fn f64(&mut self) -> Option<f64> {
        self.u64().map(f64::from_bits)
    }
    fn vec3(&mut self) -> Option<Vector3<f64>> {
        Some(Vector3::new(self.f64()?, self.f64()?, self.f64()?))
    }
}

/// The walk of an entry, or why it is not `key`'s: [`Lookup::Stale`] for another key or
/// build, [`Lookup::Corrupt`] for damaged bytes.
fn decode(bytes: &[u8], key: &WalkKey) -> std::result::Result<Walk, Lookup> {
    use Lookup::{Corrupt, Stale};
    let (body, crc) = bytes
        .split_at_checked(bytes.len().wrapping_sub(4))
        .ok_or(Corrupt)?;
    let crc = u32::from_le_bytes(crc.try_into().map_err(|_| Corrupt)?);
    if crc32fast::hash(body) != crc {
        return Err(Corrupt);
    }
    let mut r = Bytes { rest: body };
    if r.take(8) != Some(MAGIC.as_slice()) {
        return Err(Corrupt);
    }
    let format = u32::from_le_bytes(r.take(4).ok_or(Corrupt)?.try_into().map_err(|_| Corrupt)?);
    if format != FORMAT {
        return Err(Stale);
    }
    let key_len = usize::try_from(r.u64().ok_or(Corrupt)?).map_err(|_| Corrupt)?;
    if key_len > MAX_KEY_BYTES {
        return Err(Corrupt);
    }
    if r.take(key_len).ok_or(Corrupt)? != key.text.as_bytes() {
        return Err(Stale);
    }
    let rate_hz = r.f64().ok_or(Corrupt)?;
    let n_truth = usize::try_from(r.u64().ok_or(Corrupt)?).map_err(|_| Corrupt)?;
    let n_check = usize::try_from(r.u64().ok_or(Corrupt)?).map_err(|_| Corrupt)?;
    // The counts must account for exactly the bytes left, before anything is allocated.
    let need = n_truth
        .checked_mul(TRUTH_BYTES)
        .and_then(|a| a.checked_add(n_check.checked_mul(CHECKPOINT_BYTES)?))
        .and_then(|a| a.checked_add(STATS_BYTES));
    if need != Some(r.rest.len()) {
        return Err(Corrupt);
    }
    let mut truth = Vec::with_capacity(n_truth);
    for _ in 0..n_truth {
        let t_s = r.f64().ok_or(Corrupt)?;
        let pos_m = r.vec3().ok_or(Corrupt)?;
        let vel_m_s = r.vec3().ok_or(Corrupt)?;
        let (w, i, j, k) = (
            r.f64().ok_or(Corrupt)?,
            r.f64().ok_or(Corrupt)?,
            r.f64().ok_or(Corrupt)?,
            r.f64().ok_or(Corrupt)?,
        );
        let w_b = r.vec3().ok_or(Corrupt)?;
        let f_b = r.vec3().ok_or(Corrupt)?;
        let flags = r.take(1).ok_or(Corrupt)?[0];
        if flags > 3 {
            return Err(Corrupt);
        }
        truth.push(TruthSample {
            t_s,
            pos_m,
            vel_m_s,
            // The stored components are the unit quaternion's own: no renormalisation, so
            // the bits are kept.
            q_nb: UnitQuaternion::new_unchecked(Quaternion::new(w, i, j, k)),
            w_b,
            f_b,
            contact: flags & 1 != 0,
            foot_flat: flags & 2 != 0,
        });
    }
    let mut checkpoints = Vec::with_capacity(n_check);
    for _ in 0..n_check {
        let t_s = r.f64().ok_or(Corrupt)?;
        let p = r.vec3().ok_or(Corrupt)?;
        checkpoints.push(Checkpoint {
            t_s,
            pos_m: [p.x, p.y, p.z],
            yaw_rad: r.f64().ok_or(Corrupt)?,
        });
    }
    let strides = usize::try_from(r.u64().ok_or(Corrupt)?).map_err(|_| Corrupt)?;
    let mut x = [0.0; 13];
    for v in &mut x {
        *v = r.f64().ok_or(Corrupt)?;
    }
    let stats = GaitStats {
        strides,
        stride_length_m: x[0],
        stride_period_s: x[1],
        stance_fraction: x[2],
        contact_time_s: x[3],
        peak_swing_pitch_rate_dps: x[4],
        peak_heel_strike_g: x[5],
        distance_m: x[6],
        phase_peaks_g: PhasePeaks {
            heel_strike: x[7],
            loading: x[8],
            foot_flat: x[9],
            heel_off: x[10],
            toe_off: x[11],
            swing: x[12],
        },
    };
    Ok(Walk {
        truth,
        checkpoints,
        stats,
        rate_hz,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn short_walk(seed: u64) -> (WalkKey, impl Fn() -> Result<Walk>) {
        let s = ScenarioParams {
            strides: 1,
            ..Default::default()
        };
        let g = GaitParams::default();
        let key = WalkKey::new(Scenario::Straight, &s, &g, seed);
        (key, move || {
            let fp = crate::scenario::footprints(Scenario::Straight, &s, &g, seed)?;
            crate::gait::simulate(&fp, &g, seed)
        })
    }

    fn tmp_dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("zupt-walk-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    /// Processes that open one new library at the same moment all succeed: the marker another
    /// one has just written is no reason to refuse the directory (two Dask workers of one
    /// study start together). Threads stand in for the processes, many rounds for the timing.
    #[test]
    fn a_new_library_opened_at_once_by_many_is_never_refused() {
        let base = tmp_dir("racing");
        for round in 0..200 {
            let dir = base.join(round.to_string());
            let start = std::sync::Barrier::new(4);
            std::thread::scope(|s| {
                let opened: Vec<_> = (0..4)
                    .map(|_| {
                        s.spawn(|| {
                            start.wait();
                            WalkLibrary::open(&dir).map(|_| ())
                        })
                    })
                    .collect();
                for o in opened {
                    o.join().unwrap().unwrap();
                }
            });
            assert_eq!(
                std::fs::read_to_string(dir.join(MARKER)).unwrap(),
                "zupt walk library\n"
            );
        }
        std::fs::remove_dir_all(&base).unwrap();
    }

    /// A stored walk reads back bit for bit, and a second lookup does not simulate.
    #[test]
    fn a_stored_walk_reads_back_bit_for_bit() {
        let dir = tmp_dir("roundtrip");
        let lib = WalkLibrary::open(&dir).unwrap();
        let (key, sim) = short_walk(3);
        let (w, how) = lib.get_or_simulate(&key, &sim).unwrap();
        assert_eq!(how, Lookup::Miss);
        let (r, how) = lib
            .get_or_simulate(&key, || panic!("a stored walk is not simulated again"))
            .unwrap();
        assert_eq!(how, Lookup::Hit);
        assert_eq!(w.truth.len(), r.truth.len());
        for (a, b) in w.truth.iter().zip(&r.truth) {
            assert_eq!(a.t_s.to_bits(), b.t_s.to_bits());
            assert_eq!(
                a.q_nb.coords.map(f64::to_bits),
                b.q_nb.coords.map(f64::to_bits)
            );
            assert_eq!(a.f_b.map(f64::to_bits), b.f_b.map(f64::to_bits));
            assert_eq!(a, b);
        }
        assert_eq!(w.checkpoints, r.checkpoints);
        assert_eq!(w.stats, r.stats);
        assert_eq!(w.rate_hz.to_bits(), r.rate_hz.to_bits());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// Every damaged byte is found (a flipped bit anywhere, a cut-off end), and an entry of
    /// another key under the same file name is stale; both are simulated again and replaced.
    #[test]
    fn damaged_and_stale_entries_are_simulated_again() {
        let dir = tmp_dir("damage");
        let lib = WalkLibrary::open(&dir).unwrap();
        let (key, sim) = short_walk(4);
        let (w, _) = lib.get_or_simulate(&key, &sim).unwrap();
        let path = dir.join(key.file_name());
        let good = std::fs::read(&path).unwrap();
        for at in [0, 9, 20, good.len() / 2, good.len() - 5, good.len() - 1] {
            let mut bad = good.clone();
            bad[at] ^= 0x10;
            std::fs::write(&path, &bad).unwrap();
            let (r, how) = lib.get_or_simulate(&key, &sim).unwrap();
            assert_eq!(how, Lookup::Corrupt, "flipped byte {at}");
            assert_eq!(r.truth, w.truth);
            assert_eq!(std::fs::read(&path).unwrap(), good, "replaced");
        }
        std::fs::write(&path, &good[..good.len() / 3]).unwrap();
        assert_eq!(lib.get_or_simulate(&key, &sim).unwrap().1, Lookup::Corrupt);
        std::fs::write(&path, b"").unwrap();
        assert_eq!(lib.get_or_simulate(&key, &sim).unwrap().1, Lookup::Corrupt);
        // Another key's entry under this key's name (a hash collision, or an older build's).
        let (other, other_sim) = short_walk(5);
        std::fs::write(&path, encode(&other, &other_sim().unwrap())).unwrap();
        let (r, how) = lib.get_or_simulate(&key, &sim).unwrap();
        assert_eq!(how, Lookup::Stale);
        assert_eq!(r.truth, w.truth);
        assert_eq!(lib.get_or_simulate(&key, &sim).unwrap().1, Lookup::Hit);
        // The same walk stored by another build: the same file, stale, replaced in place.
        let head = "simulator 0000000000000000\n";
        let older = WalkKey {
            text: head.to_string() + &key.text[key.inputs_at..],
            inputs_at: head.len(),
        };
        assert_eq!(older.file_name(), key.file_name());
        std::fs::write(&path, encode(&older, &w)).unwrap();
        assert_eq!(lib.get_or_simulate(&key, &sim).unwrap().1, Lookup::Stale);
        assert_eq!(std::fs::read(&path).unwrap(), good);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// A directory of other files is not taken for a library; an empty one becomes one.
    #[test]
    fn a_directory_of_other_files_is_refused() {
        let dir = tmp_dir("foreign");
        std::fs::create_dir_all(&dir).unwrap();
        WalkLibrary::open(&dir).unwrap();
        assert!(dir.join(MARKER).exists());
        WalkLibrary::open(&dir).unwrap();
        let other = tmp_dir("foreign-other");
        std::fs::create_dir_all(&other).unwrap();
        std::fs::write(other.join("notes.txt"), "mine").unwrap();
        let e = WalkLibrary::open(&other).unwrap_err().to_string();
        assert!(e.contains("not a walk library"), "{e}");
        assert_eq!(std::fs::read_dir(&other).unwrap().count(), 1);
        std::fs::remove_dir_all(&dir).unwrap();
        std::fs::remove_dir_all(&other).unwrap();
    }

    /// The key changes with every input of the walk.
    #[test]
    fn keys_differ_when_any_input_differs() {
        let s = ScenarioParams::default();
        let g = GaitParams::default();
        let base = WalkKey::new(Scenario::Straight, &s, &g, 1);
        assert_eq!(base, WalkKey::new(Scenario::Straight, &s, &g, 1));
        let others = [
            WalkKey::new(Scenario::Random, &s, &g, 1),
            WalkKey::new(Scenario::Straight, &s, &g, 2),
            WalkKey::new(
                Scenario::Straight,
                &ScenarioParams {
                    strides: s.strides + 1,
                    ..s
                },
                &g,
                1,
            ),
            WalkKey::new(
                Scenario::Straight,
                &s,
                &GaitParams {
                    harshness: g.harshness + 1e-12,
                    ..g
                },
                1,
            ),
        ];
        for o in &others {
            assert_ne!(o.text(), base.text());
            assert_ne!(o.file_name(), base.file_name());
        }
    }
}
