//! `zupt simulate`: a simulated walk and its IMU, written as a directory that `zupt run --input DIR` reads.

use crate::error::Result;
use crate::outdir::{prepare_dir, DirKind, Staged};
use std::io::Write;
use std::path::{Path, PathBuf};

use clap::Args;
use serde::{Deserialize, Serialize};
use zupt_core::ImuSample;
use zupt_gait_sim::gait::{self, Checkpoint, GaitParams, GaitStats, Walk, GRAVITY};
use zupt_gait_sim::imu_model::ImuModel;
use zupt_gait_sim::scenario::{self, Scenario, ScenarioParams};

/// Options of `zupt simulate`.
#[derive(Args)]
pub struct SimArgs {
    /// Scenario: straight, rectangle, figure8, random, stairs, corridor (out and back with a
    /// U-turn on the spot).
    #[arg(long, default_value = "rectangle")]
    pub scenario: Scenario,
    /// IMU: a preset (ideal, bmi085, adis16465-2, 3dm-gx2) or a TOML file (`preset = …` plus overrides).
    #[arg(long, default_value = "bmi085")]
    pub imu: String,
    /// Heel-strike harshness, 0..1.
    #[arg(long)]
    pub harshness: Option<f64>,
    /// IMU output rate (Hz); overrides the preset's.
    #[arg(long)]
    pub rate: Option<f64>,
    /// Seed of the walk and of the IMU errors.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Strides for `straight` and `random`; each way for `corridor`.
    #[arg(long)]
    pub strides: Option<usize>,
    /// `stairs`: riser height of each step (m, default 0.17).
    #[arg(long, value_name = "M")]
    pub riser: Option<f64>,
    /// `stairs`: number of steps climbed (default 10; two per stride).
    #[arg(long, value_name = "N")]
    pub steps: Option<usize>,
    /// Gait speed (m/s): 0.5–2.0 walking, 2.5–4.0 running; stride length, period and stance
    /// fraction follow from it (`GaitParams::at_speed`). Default: the 1.3 m, 1.1 s walk.
    #[arg(long)]
    pub speed: Option<f64>,
    /// Gait: walk or run (with `--speed`; default walk).
    #[arg(long, default_value = "walk")]
    pub gait: zupt_gait_sim::gait::GaitKind,
    /// Out-of-plane foot motion: planar (default) or natural (toe-out, inversion, sway, swing
    /// yaw and stride variation from the gait literature; `FootMotion`).
    #[arg(long, default_value = "planar")]
    pub foot_motion: zupt_gait_sim::gait::FootMotion,
    /// How the world is stepped: multi-rate (8 kHz around each heel strike and toe off, 4 kHz
    /// between; default) or single (8 kHz throughout; `Physics`).
    #[arg(long, default_value = "multi-rate")]
    pub physics: zupt_gait_sim::gait::Physics,
    /// The sensor's tilt on the shoe (deg): roll, pitch, yaw of its axes against the shoe's
    /// forward-right-down frame (`GaitParams::mount_tilt_deg`), e.g. `0,30,0` for a sensor on
    /// the laces pitched 30° nose-up. Default 0,0,0.
    #[arg(long, value_name = "ROLL,PITCH,YAW", allow_hyphen_values = true)]
    pub mount_tilt: Option<MountTilt>,
    /// Output directory.
    #[arg(long, default_value = "sim")]
    pub out: PathBuf,
    /// Also draw PNG pictures of the ground track and of the IMU signals.
    #[arg(long)]
    pub plot: bool,
    /// Write into a non-empty output directory.
    #[arg(long)]
    pub force: bool,
}

/// `--mount-tilt ROLL,PITCH,YAW` (deg).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MountTilt(pub [f64; 3]);

impl std::str::FromStr for MountTilt {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        let v: Vec<&str> = s.split(',').map(str::trim).collect();
        let bad = || {
            format!(
                "`{s}`: three angles in degrees, roll,pitch,yaw (such as 0,30,0), each within ±180"
            )
        };
        if v.len() != 3 {
            return Err(bad());
        }
        let mut a = [0.0; 3];
        for (x, t) in a.iter_mut().zip(&v) {
            *x = t.parse::<f64>().map_err(|_| bad())?;
            if !(x.is_finite() && x.abs() <= 180.0) {
                return Err(bad());
            }
        }
        Ok(MountTilt(a))
    }
}

/// Everything that reproduces a simulated run (`DIR/config.toml`).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimSpec {
    /// Scenario.
    pub scenario: Scenario,
    /// Seed of the walk (reference tremor, random scenario).
    pub seed: u64,
    /// Seed of the IMU errors.
    pub imu_seed: u64,
    /// Gravity of the world (m/s²).
    pub gravity_m_s2: f64,
    /// Gait.
    pub gait: GaitParams,
    /// Scenario settings.
    pub scenario_params: ScenarioParams,
    /// IMU model.
    pub imu: ImuModel,
    /// Measured statistics (written for information; ignored when read).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stats: Option<GaitStats>,
}

/// A simulated walk and its IMU output.
pub struct SimRun {
    /// The walk.
    pub walk: Walk,
    /// IMU output samples.
    pub imu: Vec<ImuSample>,
    /// Truth stance (foot flat) at each IMU sample.
    pub stance: Vec<bool>,
}

/// The IMU model named by a preset or a TOML file.
///
/// # Errors
/// A message naming the preset or the file, line and key.
pub fn load_imu(spec: &str) -> Result<ImuModel> {
    if spec.ends_with(".toml") {
        let p = Path::new(spec);
        let text = zupt_core::toml_lines::read(p).map_err(|e| crate::error::Error::io(p, e))?;
        ImuModel::from_toml(&text, p).map_err(crate::error::Error::from)
    } else {
        ImuModel::preset(spec).map_err(crate::error::Error::from)
    }
}

/// Set the output rate (Hz), raising the internal rate where the rate does not divide it
/// (`ImuModel::set_output_rate`).
pub fn set_rate(imu: &mut ImuModel, rate: f64) -> Result<()> {
    if !(rate.is_finite() && rate > 0.0) {
        return Err(format!("--rate {rate}: must be > 0").into());
    }
    imu.set_output_rate(rate).map_err(crate::error::Error::from)
}

/// The walk only (the expensive part), reusable across IMU realisations.
pub fn walk(spec: &SimSpec) -> Result<Walk> {
    let fp = scenario::footprints(spec.scenario, &spec.scenario_params, &spec.gait, spec.seed)?;
    gait::simulate(&fp, &spec.gait, spec.seed).map_err(crate::error::Error::from)
}

/// The walk of `spec`, from the walk library `lib` when one is given (simulated and stored
/// there when it is not yet), and how it was found.
///
/// # Errors
/// As [`walk`], and a library entry that cannot be written.
pub fn walk_in(
    spec: &SimSpec,
    lib: &zupt_gait_sim::library::WalkLibrary,
) -> Result<(Walk, zupt_gait_sim::library::Lookup)> {
    let key = zupt_gait_sim::library::WalkKey::new(
        spec.scenario,
        &spec.scenario_params,
        &spec.gait,
        spec.seed,
    );
    let fp = scenario::footprints(spec.scenario, &spec.scenario_params, &spec.gait, spec.seed)?;
    lib.get_or_simulate(&key, || gait::simulate(&fp, &spec.gait, spec.seed))
        .map_err(crate::error::Error::from)
}

/// Check the walk of `spec` (its scenario's footprints and the planned walk's parameters and
/// duration) without simulating it.
///
/// # Errors
/// The scenario's or the simulator's message, as [`walk`] would give it.
pub fn check_walk(spec: &SimSpec) -> Result<()> {
    let fp = scenario::footprints(spec.scenario, &spec.scenario_params, &spec.gait, spec.seed)?;
    gait::WalkStream::new(&fp, &spec.gait, spec.seed)?;
    Ok(())
}

/// One IMU realisation of a walk.
pub fn imu_of(walk: &Walk, imu: &ImuModel, seed: u64) -> Result<(Vec<ImuSample>, Vec<bool>)> {
    let truth = walk.true_imu();
    let out = imu.apply(&truth, walk.rate_hz, seed)?;
    let stance = out
        .iter()
        .map(|s| walk.truth_for(s.t_s).foot_flat)
        .collect();
    Ok((out, stance))
}

/// Simulate a walk and its IMU.
///
/// # Errors
/// A message from the simulator or the IMU model.
pub fn run_spec(spec: &SimSpec) -> Result<SimRun> {
    let w = walk(spec)?;
    let (imu, stance) = imu_of(&w, &spec.imu, spec.imu_seed)?;
    Ok(SimRun {
        walk: w,
        imu,
        stance,
    })
}

fn write_file(path: &Path, f: impl FnOnce(&mut dyn Write) -> std::io::Result<()>) -> Result<()> {
    let file = std::fs::File::create(path).map_err(|e| crate::error::Error::io(path, e))?;
    let mut w = std::io::BufWriter::new(file);
    f(&mut w)
        .and_then(|_| w.flush())
        .map_err(|e| crate::error::Error::io(path, e))
}

/// One CSV row of numbers written shortest round-trip (`zmij`, as `zupt run --output`: a
/// field read back is the very `f64`), then flags as 0 or 1; about 3× faster than `{}`
/// formatting, which is most of `zupt simulate`'s time at 8 kHz of truth.
#[derive(Default)]
struct Row {
    num: zmij::Buffer,
    line: Vec<u8>,
}

impl Row {
    fn write(&mut self, w: &mut dyn Write, values: &[f64], flags: &[bool]) -> std::io::Result<()> {
        self.line.clear();
        for (k, &v) in values.iter().enumerate() {
            if k > 0 {
                self.line.push(b',');
            }
            self.line.extend_from_slice(self.num.format(v).as_bytes());
        }
        for &f in flags {
            self.line.extend_from_slice(if f { b",1" } else { b",0" });
        }
        self.line.push(b'\n');
        w.write_all(&self.line)
    }
}

/// Write a simulated run to `dir` (imu.csv, truth.csv, checkpoints.csv, config.toml), each
/// under a temporary name first: the four files replace an earlier run's only when all four
/// are whole.
pub fn write_dir(dir: &Path, spec: &SimSpec, run: &SimRun) -> Result<()> {
    let mut staged = Staged::default();
    write_file(&staged.path(&dir.join("imu.csv")), |w| {
        writeln!(w, "t_s,ax,ay,az,gx,gy,gz,stance")?;
        let mut row = Row::default();
        for (s, st) in run.imu.iter().zip(&run.stance) {
            let (f, g) = (s.acc_m_s2, s.gyro_rad_s);
            row.write(w, &[s.t_s, f.x, f.y, f.z, g.x, g.y, g.z], &[*st])?;
        }
        Ok(())
    })?;
    write_file(&staged.path(&dir.join("truth.csv")), |w| {
        writeln!(w, "t_s,pos_n_m,pos_e_m,pos_d_m,vel_n_m_s,vel_e_m_s,vel_d_m_s,qw,qx,qy,qz,wx_rad_s,wy_rad_s,wz_rad_s,fx_m_s2,fy_m_s2,fz_m_s2,contact,foot_flat")?;
        let mut row = Row::default();
        for x in &run.walk.truth {
            let q = x.q_nb.quaternion();
            let (p, v, wb, fb) = (x.pos_m, x.vel_m_s, x.w_b, x.f_b);
            let values = [
                x.t_s, p.x, p.y, p.z, v.x, v.y, v.z, q.w, q.i, q.j, q.k, wb.x, wb.y, wb.z, fb.x,
                fb.y, fb.z,
            ];
            row.write(w, &values, &[x.contact, x.foot_flat])?;
        }
        Ok(())
    })?;
    write_checkpoints(
        &staged.path(&dir.join("checkpoints.csv")),
        &run.walk.checkpoints,
    )?;
    let mut s = spec.clone();
    s.stats = Some(run.walk.stats);
    let text = toml::to_string(&s)?;
    write_file(&staged.path(&dir.join("config.toml")), |w| {
        w.write_all(text.as_bytes())
    })?;
    staged.commit()
}

fn write_checkpoints(path: &Path, cps: &[Checkpoint]) -> Result<()> {
    write_file(path, |w| {
        writeln!(w, "t_s,pos_n_m,pos_e_m,pos_d_m,yaw_rad")?;
        for c in cps {
            writeln!(
                w,
                "{},{},{},{},{}",
                c.t_s, c.pos_m[0], c.pos_m[1], c.pos_m[2], c.yaw_rad
            )?;
        }
        Ok(())
    })
}

/// Read `DIR/checkpoints.csv`.
pub fn read_checkpoints(path: &Path) -> Result<Vec<Checkpoint>> {
    let text = std::fs::read_to_string(path).map_err(|e| crate::error::Error::io(path, e))?;
    let mut out = Vec::new();
    for (i, l) in text.lines().enumerate().skip(1) {
        if l.trim().is_empty() {
            continue;
        }
        let v: Result<Vec<f64>, _> = l.split(',').map(|x| x.trim().parse::<f64>()).collect();
        let v = v.map_err(|_| format!("{}:{}: not a number", path.display(), i + 1))?;
        if v.len() != 5 {
            return Err(format!(
                "{}:{}: expected 5 columns t_s,pos_n_m,pos_e_m,pos_d_m,yaw_rad",
                path.display(),
                i + 1
            )
            .into());
        }
        out.push(Checkpoint {
            t_s: v[0],
            pos_m: [v[1], v[2], v[3]],
            yaw_rad: v[4],
        });
    }
    Ok(out)
}

/// Read `DIR/config.toml`.
pub fn read_spec(path: &Path) -> Result<SimSpec> {
    let text = zupt_core::toml_lines::read(path).map_err(|e| crate::error::Error::io(path, e))?;
    toml::from_str(&text)
        .map_err(|e: toml::de::Error| zupt_core::toml_lines::describe(path, &text, &e).into())
}

/// The spec from the command line.
pub fn spec_of(a: &SimArgs) -> Result<SimSpec> {
    let mut imu = load_imu(&a.imu)?;
    if let Some(r) = a.rate {
        set_rate(&mut imu, r)?;
    }
    let mut g = GaitParams::default()
        .with_foot_motion(a.foot_motion)
        .with_physics(a.physics);
    if let Some(MountTilt(t)) = a.mount_tilt {
        g.mount_tilt_deg = t;
    }
    if let Some(h) = a.harshness {
        g.harshness = h;
    }
    if let Some(v) = a.speed {
        g = g
            .at_speed(a.gait, v)
            .map_err(|e| format!("--speed {v}: {e}"))?;
    } else if a.gait == zupt_gait_sim::gait::GaitKind::Run {
        return Err("--gait run needs --speed (2.5–4.0 m/s)".into());
    }
    g.validate()?;
    if let Some(w) = a
        .physics
        .sample_rate_warning(imu.output_rate_hz, "--physics single")
    {
        eprintln!("zupt: warning: {w}");
    }
    let mut sp = ScenarioParams::default();
    if let Some(n) = a.strides {
        if n == 0 || n > scenario::MAX_STRIDES {
            return Err(format!(
                "--strides {n}: need 1 to {} (a walk is simulated in memory; split a longer study into several walks, as `zupt montecarlo` does)",
                scenario::MAX_STRIDES
            )
            .into());
        }
        sp.strides = n;
    }
    if let Some(r) = a.riser {
        sp.stair_riser_m = r;
    }
    if let Some(n) = a.steps {
        sp.stair_count = n;
    }
    if (a.riser.is_some() || a.steps.is_some()) && a.scenario != Scenario::Stairs {
        return Err(format!(
            "--riser and --steps shape the stairs scenario; --scenario {} has no stairs",
            a.scenario
        )
        .into());
    }
    Ok(SimSpec {
        scenario: a.scenario,
        seed: a.seed,
        imu_seed: gait::imu_seed_of(a.seed),
        gravity_m_s2: GRAVITY,
        gait: g,
        scenario_params: sp,
        imu,
        stats: None,
    })
}

/// Run the command.
pub fn run(a: SimArgs) -> Result<()> {
    let spec = spec_of(&a)?;
    let _lock = prepare_dir(&a.out, a.force, DirKind::Simulate)?;
    let t0 = std::time::Instant::now();
    let r = run_spec(&spec)?;
    let wall = t0.elapsed().as_secs_f64();
    write_dir(&a.out, &spec, &r)?;
    let s = r.walk.stats;
    let dur = r.walk.truth.last().map(|x| x.t_s).unwrap_or(0.0);
    let planned_contact_s = spec.gait.stance_fraction * spec.gait.stride_period_s;
    eprintln!(
        "{}: {} strides, stride length {:.3} m, stride period {:.3} s, stance fraction {:.3} (contact {:.3} s, planned {:.3} s), peak swing pitch rate {:.0} deg/s, peak heel-strike specific force {:.1} g; {:.1} m, {dur:.1} s simulated in {wall:.1} s",
        spec.scenario, s.strides, s.stride_length_m, s.stride_period_s, s.stance_fraction, s.contact_time_s, planned_contact_s, s.peak_swing_pitch_rate_dps, s.peak_heel_strike_g, s.distance_m
    );
    let pk = s.phase_peaks_g;
    // A window without a sample (running's loading is shorter than the heel-strike window).
    let g = |x: f64, digits: usize| {
        if x > 0.0 {
            format!("{x:.digits$} g")
        } else {
            "none (no sample in the window)".into()
        }
    };
    eprintln!(
        "{}: peak |f| per phase: heel strike {}, loading {}, foot flat {}, heel off {}, toe off {}, swing {}",
        spec.scenario,
        g(pk.heel_strike, 1),
        g(pk.loading, 1),
        g(pk.foot_flat, 2),
        g(pk.heel_off, 1),
        g(pk.toe_off, 1),
        g(pk.swing, 1)
    );
    if let Some(w) = spec.imu.clipped_warning(&spec.imu.clipped(&r.imu)) {
        eprintln!("zupt: warning: {}: {w}", spec.imu.name);
    }
    if a.plot {
        let mut pics = crate::plot::Pictures::default();
        let track: Vec<(f64, f64)> = r
            .walk
            .truth
            .iter()
            .step_by(40)
            .map(|x| (x.pos_m.y, x.pos_m.x))
            .collect();
        let cps: Vec<(f64, f64)> = r
            .walk
            .checkpoints
            .iter()
            .map(|c| (c.pos_m[1], c.pos_m[0]))
            .collect();
        crate::plot::lines(
            &mut pics,
            &a.out.join("ground_track.png"),
            &format!("{}: true ground track (IMU)", spec.scenario),
            "east (m)",
            "north (m)",
            &[
                crate::plot::Series {
                    label: "truth".into(),
                    points: &track,
                },
                crate::plot::Series {
                    label: "checkpoints".into(),
                    points: &cps,
                },
            ],
            true,
        )?;
        let t_end = r.imu.first().map(|s| s.t_s).unwrap_or(0.0) + 6.0;
        let win: Vec<&ImuSample> = r.imu.iter().filter(|s| s.t_s <= t_end).collect();
        let ax = |k: usize| -> Vec<(f64, f64)> {
            win.iter()
                .map(|s| {
                    (
                        s.t_s,
                        if k < 3 {
                            s.acc_m_s2[k]
                        } else {
                            s.gyro_rad_s[k - 3] * 10.0
                        },
                    )
                })
                .collect()
        };
        let data: Vec<Vec<(f64, f64)>> = (0..6).map(ax).collect();
        let names = [
            "f_x (m/s²)",
            "f_y (m/s²)",
            "f_z (m/s²)",
            "ω_x ×10 (rad/s)",
            "ω_y ×10 (rad/s)",
            "ω_z ×10 (rad/s)",
        ];
        let series: Vec<crate::plot::Series> = data
            .iter()
            .zip(names)
            .map(|(d, n)| crate::plot::Series {
                label: n.into(),
                points: d,
            })
            .collect();
        crate::plot::lines(
            &mut pics,
            &a.out.join("imu_signals.png"),
            &format!(
                "{} IMU output, first 6 s ({} Hz)",
                spec.imu.name, spec.imu.output_rate_hz
            ),
            "time (s)",
            "",
            &series,
            false,
        )?;
        pics.commit()?;
    }
    Ok(())
}
