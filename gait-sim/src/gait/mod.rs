//! The foot, the ground and the gait: a rapier3d world driven through the phases of a step.
//!
//! The world frame is NED (z down, gravity `[0, 0, +g]`), so rapier's coordinates are the
//! navigation frame; the shoe's body frame is forward-right-down. The shoe is a dynamic box
//! (0.28 m × 0.10 m × 0.06 m) with two compliant pads, one under the toe and one under the heel:
//! each a small dynamic ball on a prismatic joint whose force-based motor is a spring and damper
//! (`k = m ω_n²`, `c = 2 ζ m ω_n`). A PD controller with feed-forward applies
//! force and torque to the shoe to follow a reference pose through heel strike, loading, foot
//! flat, heel off, toe off and swing; contacts with the ground are rapier's.

use ::nalgebra::{Matrix3, Quaternion, Rotation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rapier3d::prelude::{
    ColliderBuilder, InteractionGroups, MotorModel, PhysicsWorld, PrismaticJointBuilder,
    RigidBodyBuilder,
};
use serde::{Deserialize, Serialize};
use zupt_core::portable::Portable;

use crate::error::{Error, Result};

/// Half extents of the shoe box (m): length, width, height.
pub const SHOE_HALF: [f64; 3] = [0.14, 0.05, 0.03];
/// Radius of the toe pad and the heel pad balls (m).
pub const CONTACT_RADIUS: f64 = 0.012;
/// Longitudinal position of the toe and heel contacts in the shoe frame (m).
pub const CONTACT_X: f64 = 0.12;
/// Height of the shoe origin above the ground when the foot is flat and unloaded (m).
pub const FLAT_HEIGHT: f64 = SHOE_HALF[2] + CONTACT_RADIUS;
/// Travel of each pad, heel and toe (m).
pub const PAD_TRAVEL: f64 = 0.015;
/// A pad touches the ground when its ball is this close to it or closer (m). Rapier keeps
/// speculative contacts from 2 cm off (its prediction distance), and a resting pad floats
/// 0–0.5 mm above the ground (at 0.3 mm the foot-flat contact breaks for part of the stance:
/// `zupt simulate --scenario straight --imu ideal --rate 2000`); 1 mm is twice the largest
/// resting gap, so every stance stays one contact. Only the gait statistics and
/// the truth's `contact` column depend on it, not the motion.
pub const TOUCH_DISTANCE_M: f64 = 1e-3;
/// Mass of each pad, heel and toe (kg).
pub const PAD_MASS: f64 = 0.03;
/// Standard gravity used by the world (m/s²).
pub const GRAVITY: f64 = 9.80665;

/// Largest feed-forward acceleration of the controller (m/s²): the reference's second
/// difference is capped here, at its phase junctions (the heel strike's kink above all: a
/// higher cap drives the heel harder into the ground, 24 g instead of 16 g at harshness 0.5
/// with 150 m/s²). Beyond it, in the swing of fast walking and running, the PD loop tracks.
const MAX_FEED_FORWARD_ACC_M_S2: f64 = 60.0;
/// Largest feed-forward angular acceleration of the controller (rad/s²).
const MAX_FEED_FORWARD_ANG_ACC_RAD_S2: f64 = 800.0;

/// The seed of the IMU errors that `zupt simulate` and the GaitSim FMU derive from a walk's
/// seed.
pub const fn imu_seed_of(seed: u64) -> u64 {
    seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ 1
}

/// Longest walk simulated (s): at the default 8 kHz its truth alone holds about 9 GB (152 B a
/// physics step; `zupt simulate --strides 100`, a 114 s walk, peaks at 182 MB).
pub const MAX_WALK_S: f64 = 7200.0;

/// Gait parameters, each with its unit. `harshness` in 0..1 sets the heel-pad natural frequency
/// (10–25 Hz) and the impact speed (0.3–1.0 m/s, more in a run: [`GaitParams::impact_speed`])
/// unless they are given explicitly.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GaitParams {
    /// Stride length, one foot's advance per stride (m).
    pub stride_length_m: f64,
    /// Stride period (s).
    pub stride_period_s: f64,
    /// Fraction of the stride with ground contact (heel strike to toe off).
    pub stance_fraction: f64,
    /// Apex clearance of the swing, added to the straight path (m).
    pub foot_clearance_m: f64,
    /// Pitch at toe off (deg, negative: toe down).
    pub toe_off_pitch_deg: f64,
    /// Peak pitch rate of the planned swing (deg/s); when given, the toe-off pitch is set to
    /// reach it. The measured rate of the physical foot can exceed it (tracking overshoot).
    pub peak_swing_pitch_rate_dps: Option<f64>,
    /// Pitch at heel strike (deg, positive: toe up).
    pub heel_strike_pitch_deg: f64,
    /// Largest turn per stride (deg); turns are spread over several strides if larger.
    pub max_turn_per_stride_deg: f64,
    /// Heel-strike harshness in 0..1.
    pub harshness: f64,
    /// Heel-pad natural frequency (Hz); overrides harshness.
    pub pad_frequency_hz: Option<f64>,
    /// Heel-pad damping ratio.
    pub pad_damping_ratio: f64,
    /// Vertical impact speed of the heel (m/s); overrides harshness.
    pub impact_speed_m_s: Option<f64>,
    /// Residual stance motion: translation tremor amplitude (m).
    pub stance_tremor_m: f64,
    /// Residual stance motion: rocking amplitude (rad).
    pub stance_rocking_rad: f64,
    /// Physics rate (Hz).
    pub physics_rate_hz: f64,
    /// Solver substeps per physics step (rapier's `num_solver_iterations` of its soft TGS
    /// solver), 1–16. Default 1.
    pub solver_iterations: usize,
    /// Coarse physics rate (Hz) of the multi-rate world: it steps at
    /// [`GaitParams::physics_rate_hz`] only in the impact windows
    /// ([`GaitParams::heel_strike_window_s`], [`GaitParams::toe_off_window_s`], and after any
    /// contact that begins or ends outside them) and at this rate elsewhere, and the poses
    /// between its steps are interpolated to the physics rate (DESIGN.md, "Multi-rate
    /// physics"), so the truth stays one uniform stream. It must divide the physics rate.
    /// `None`: one rate throughout. Default `None`.
    pub coarse_physics_rate_hz: Option<f64>,
    /// The fine-rate window around each planned heel strike (the end of a swing): from
    /// `[0]` s before it to `[1]` s after. Default `[0.02, 0.06]`: the impact and the heel
    /// pad's first rings (its time constant 1/(ζ ω_n) is 21–53 ms).
    pub heel_strike_window_s: [f64; 2],
    /// The fine-rate window around each planned toe off (the end of heel off): from `[0]` s
    /// before it to `[1]` s after. Default `[0.03, 0.02]`: the push-off and the toe pad's
    /// release.
    pub toe_off_window_s: [f64; 2],
    /// Shoe mass with the foot (kg).
    pub shoe_mass_kg: f64,
    /// IMU position in the shoe frame (m, forward-right-down from the shoe's centre).
    pub lever_arm_m: [f64; 3],
    /// The sensor's axes on the shoe (deg): roll, pitch and yaw of the IMU body frame against
    /// the shoe's forward-right-down frame, `R_shoe←imu = Rz(yaw) Ry(pitch) Rx(roll)`. The
    /// truth (attitude, rate, specific force) is the sensor's; the foot's motion does not
    /// change. Default `[0, 0, 0]`. Real mounts are tilted: PyShoe's sensor about 18°, an
    /// NGIMU on the laces about 30°, Xsens sensors on the instep 35–50°.
    pub mount_tilt_deg: [f64; 3],
    /// Still time at the start and at the end (s), for the initial alignment.
    pub rest_s: f64,
    /// Controller bandwidth (Hz).
    pub control_bandwidth_hz: f64,
    /// Foot progression angle (deg): the foot's long axis turned outward from the walking
    /// direction, through stance and swing (the simulated foot is a right foot: positive turns
    /// its toe to the right). Default 0 (planar); [`FootMotion::Natural`] sets 6°.
    pub toe_out_deg: f64,
    /// Inversion at heel strike (deg, positive: sole turned inward, the lateral edge low),
    /// returning to flat through loading. Default 0; natural 3°.
    pub heel_strike_inversion_deg: f64,
    /// Inversion at toe off (deg), built up through heel off and carried into the swing.
    /// Default 0; natural 8°.
    pub toe_off_inversion_deg: f64,
    /// Lateral sway of the swing foot (m): outward displacement at mid swing, `sin²(π u)` over
    /// the swing. Default 0; natural 0.02 m.
    pub lateral_sway_m: f64,
    /// Yaw oscillation of the swing foot (deg): extra toe-out at mid swing, `sin²(π u)` over the
    /// swing. Default 0; natural 5°.
    pub swing_yaw_deg: f64,
    /// Stride-to-stride variation: coefficient of variation of each stride's duration (its
    /// phases scale together), seeded. Default 0; natural 0.02.
    pub stride_time_cv: f64,
}

impl Default for GaitParams {
    fn default() -> Self {
        Self {
            stride_length_m: 1.3,
            stride_period_s: 1.1,
            stance_fraction: 0.6,
            foot_clearance_m: 0.10,
            toe_off_pitch_deg: -60.0,
            peak_swing_pitch_rate_dps: None,
            heel_strike_pitch_deg: 20.0,
            max_turn_per_stride_deg: 60.0,
            harshness: 0.5,
            pad_frequency_hz: None,
            pad_damping_ratio: 0.3,
            impact_speed_m_s: None,
            stance_tremor_m: 1e-4,
            stance_rocking_rad: 1e-3,
            physics_rate_hz: 8000.0,
            solver_iterations: 1,
            coarse_physics_rate_hz: Some(MULTI_RATE_COARSE_HZ),
            heel_strike_window_s: [0.02, 0.06],
            toe_off_window_s: [0.03, 0.02],
            shoe_mass_kg: 0.8,
            lever_arm_m: [0.05, 0.0, -0.01],
            mount_tilt_deg: [0.0; 3],
            rest_s: 2.0,
            control_bandwidth_hz: 12.0,
            toe_out_deg: 0.0,
            heel_strike_inversion_deg: 0.0,
            toe_off_inversion_deg: 0.0,
            lateral_sway_m: 0.0,
            swing_yaw_deg: 0.0,
            stride_time_cv: 0.0,
        }
    }
}

impl GaitParams {
    /// The sensor's attitude on the shoe, `q_shoe←imu` ([`GaitParams::mount_tilt_deg`]);
    /// `None` when it is not tilted.
    pub fn mount_rotation(&self) -> Option<UnitQuaternion<f64>> {
        let [r, p, y] = self.mount_tilt_deg.map(f64::to_radians);
        (self.mount_tilt_deg != [0.0; 3]).then(|| {
            UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(
                zupt_core::math::dcm_from_euler(r, p, y),
            ))
        })
    }

    /// Heel-pad natural frequency (Hz).
    pub fn pad_hz(&self) -> f64 {
        self.pad_frequency_hz
            .unwrap_or(10.0 + 15.0 * self.harshness)
    }
    /// Toe-off pitch (deg): the given one, or the one whose swing reaches the peak pitch rate.
    /// The swing pitch is `θ_to + (θ_hs − θ_to)·w(s)`, `w(s) = min_jerk(1 − (1 − s)²)`, over the swing
    /// duration `T_sw`, so the peak rate is `(θ_hs − θ_to)·max w′ / T_sw`.
    pub fn toe_off_pitch(&self) -> f64 {
        match self.peak_swing_pitch_rate_dps {
            None => self.toe_off_pitch_deg,
            Some(rate) => {
                let t_sw = (1.0 - self.stance_fraction) * self.stride_period_s;
                let n = 10_000;
                let w = swing_weight;
                let max_slope = (0..n)
                    .map(|k| (w((k + 1) as f64 / n as f64) - w(k as f64 / n as f64)) * n as f64)
                    .fold(0.0, f64::max);
                self.heel_strike_pitch_deg - rate * t_sw / max_slope
            }
        }
    }

    /// Peak pitch rate of the planned swing (deg/s), by differentiating the reference profile.
    /// The physical foot follows it through the controller and can overshoot it (the walk's
    /// [`GaitStats::peak_swing_pitch_rate_dps`] is the measured one).
    pub fn planned_peak_swing_pitch_rate_dps(&self) -> f64 {
        let t_sw = (1.0 - self.stance_fraction) * self.stride_period_s;
        let (tto, ths) = (
            self.toe_off_pitch().to_radians(),
            self.heel_strike_pitch_deg.to_radians(),
        );
        let n = 20_000;
        (0..n)
            .map(|k| {
                (swing_pitch(tto, ths, (k + 1) as f64 / n as f64)
                    - swing_pitch(tto, ths, k as f64 / n as f64))
                .abs()
                    * n as f64
                    / t_sw
            })
            .fold(0.0, f64::max)
            .to_degrees()
    }

    /// Heel impact speed (m/s, vertical, down): [`GaitParams::impact_speed_m_s`] when given,
    /// else `0.3 + 0.7·harshness` (0.3–1.0 m/s), plus, in a run, the body's fall over each
    /// step's flight, g·t_flight / 2 with t_flight = stride period / 2 − contact time (zero
    /// while walking, which has no flight): about 0.35 m/s at 2.5 m/s and 0.55 m/s at 4 m/s
    /// ([`GaitParams::at_speed`]). The walking heel's speed is not scaled with the gait.
    pub fn impact_speed(&self) -> f64 {
        if let Some(v) = self.impact_speed_m_s {
            return v;
        }
        let flight_s = (0.5 - self.stance_fraction) * self.stride_period_s;
        0.3 + 0.7 * self.harshness + GRAVITY * flight_s.max(0.0) / 2.0
    }
    /// Check ranges.
    ///
    /// # Errors
    /// [`Error::Config`] naming the key.
    pub fn validate(&self) -> Result<()> {
        let chk = |f: &str, ok: bool, v: f64| {
            if ok {
                Ok(())
            } else {
                Err(Error::Config {
                    field: f.into(),
                    message: format!("{v} out of range"),
                })
            }
        };
        chk(
            "stride_length_m",
            self.stride_length_m > 0.05 && self.stride_length_m < 3.0,
            self.stride_length_m,
        )?;
        chk(
            "stride_period_s",
            self.stride_period_s > 0.3 && self.stride_period_s < 5.0,
            self.stride_period_s,
        )?;
        chk(
            "stance_fraction",
            self.stance_fraction > 0.2 && self.stance_fraction < 0.9,
            self.stance_fraction,
        )?;
        chk(
            "foot_clearance_m",
            (0.0..0.5).contains(&self.foot_clearance_m),
            self.foot_clearance_m,
        )?;
        chk(
            "harshness",
            (0.0..=1.0).contains(&self.harshness),
            self.harshness,
        )?;
        chk(
            "pad_frequency_hz",
            self.pad_hz() > 1.0 && self.pad_hz() < 200.0,
            self.pad_hz(),
        )?;
        chk(
            "impact_speed_m_s",
            self.impact_speed() >= 0.0 && self.impact_speed() < 5.0,
            self.impact_speed(),
        )?;
        chk(
            "solver_iterations",
            (1..=16).contains(&self.solver_iterations),
            self.solver_iterations as f64,
        )?;
        chk(
            "physics_rate_hz",
            self.physics_rate_hz >= 500.0 && self.physics_rate_hz <= 100_000.0,
            self.physics_rate_hz,
        )?;
        if let Some(c) = self.coarse_physics_rate_hz {
            let ratio = self.physics_rate_hz / c;
            if !(c >= 100.0
                && c <= self.physics_rate_hz
                && (ratio - ratio.round()).abs() < 1e-9 * ratio)
            {
                return Err(Error::Config {
                    field: "coarse_physics_rate_hz".into(),
                    message: format!(
                        "{c} Hz: must be 100 Hz or more and divide physics_rate_hz ({} Hz), as 1000 divides 8000",
                        self.physics_rate_hz
                    ),
                });
            }
        }
        for v in self.mount_tilt_deg {
            chk("mount_tilt_deg", v.abs() <= 180.0, v)?;
        }
        for (f, w) in [
            ("heel_strike_window_s", self.heel_strike_window_s),
            ("toe_off_window_s", self.toe_off_window_s),
        ] {
            for v in w {
                chk(f, (0.0..=1.0).contains(&v), v)?;
            }
        }
        chk(
            "shoe_mass_kg",
            self.shoe_mass_kg > 0.1 && self.shoe_mass_kg < 5.0,
            self.shoe_mass_kg,
        )?;
        chk(
            "stance_tremor_m",
            (0.0..0.01).contains(&self.stance_tremor_m),
            self.stance_tremor_m,
        )?;
        chk(
            "stance_rocking_rad",
            (0.0..0.1).contains(&self.stance_rocking_rad),
            self.stance_rocking_rad,
        )?;
        chk("rest_s", (0.0..600.0).contains(&self.rest_s), self.rest_s)?;
        for (f, v, lim) in [
            ("toe_out_deg", self.toe_out_deg, 30.0),
            (
                "heel_strike_inversion_deg",
                self.heel_strike_inversion_deg,
                20.0,
            ),
            ("toe_off_inversion_deg", self.toe_off_inversion_deg, 20.0),
            ("swing_yaw_deg", self.swing_yaw_deg, 20.0),
        ] {
            chk(f, v.abs() <= lim, v)?;
        }
        chk(
            "lateral_sway_m",
            (0.0..=0.1).contains(&self.lateral_sway_m),
            self.lateral_sway_m,
        )?;
        chk(
            "stride_time_cv",
            (0.0..=0.1).contains(&self.stride_time_cv),
            self.stride_time_cv,
        )?;
        chk(
            "peak_swing_pitch_rate_dps",
            (-170.0..0.0).contains(&self.toe_off_pitch()),
            self.peak_swing_pitch_rate_dps.unwrap_or(f64::NAN),
        )?;
        Ok(())
    }
}

/// Where the foot stands: shoe origin North and East (m), heading (rad), and an extra still
/// time (s) at this footprint, with a checkpoint in the middle of it if `checkpoint`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Footprint {
    /// North (m).
    pub n_m: f64,
    /// East (m).
    pub e_m: f64,
    /// Heading (rad).
    pub yaw_rad: f64,
    /// Extra foot-flat time (s).
    pub pause_s: f64,
    /// A checkpoint is taken in the middle of the pause.
    pub checkpoint: bool,
    /// The floor under the footprint, down (m, NED): 0 is the start's floor, −0.17 a stair
    /// step up. A footprint off the start's floor stands on a block of that height.
    pub d_m: f64,
}

/// One ground-truth sample at the physics rate, at the IMU mount point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TruthSample {
    /// Time (s).
    pub t_s: f64,
    /// IMU position, NED (m).
    pub pos_m: Vector3<f64>,
    /// IMU velocity, NED (m/s).
    pub vel_m_s: Vector3<f64>,
    /// Attitude R_nb.
    pub q_nb: UnitQuaternion<f64>,
    /// Angular rate, body frame (rad/s).
    pub w_b: Vector3<f64>,
    /// Specific force at the IMU, body frame (m/s²).
    pub f_b: Vector3<f64>,
    /// True contact with the ground: the heel pad or the toe pad within
    /// [`TOUCH_DISTANCE_M`] of it.
    pub contact: bool,
    /// In a foot-flat phase of the reference (the zero-velocity phases).
    pub foot_flat: bool,
}

/// A checkpoint visit: time, true IMU position and yaw.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Checkpoint {
    /// Time (s).
    pub t_s: f64,
    /// True IMU position, NED (m).
    pub pos_m: [f64; 3],
    /// True yaw (rad).
    pub yaw_rad: f64,
}

/// Measured gait statistics of a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GaitStats {
    /// Strides walked.
    pub strides: usize,
    /// Median stride length, strides that move (m).
    pub stride_length_m: f64,
    /// Median stride period, swing start to swing start (s).
    pub stride_period_s: f64,
    /// Stance fraction: [`GaitStats::contact_time_s`] over the stride period.
    pub stance_fraction: f64,
    /// Median duration of the ground contacts between the first and the last swing, each
    /// from the first touch of a pad ([`TOUCH_DISTANCE_M`]) to the last pad leaving (s);
    /// checkpoint pauses and the rests at both ends are not stances.
    #[serde(default)]
    pub contact_time_s: f64,
    /// Largest |pitch rate| in swing (deg/s).
    pub peak_swing_pitch_rate_dps: f64,
    /// Median over strides of the largest |f| − g after heel strike (g units).
    pub peak_heel_strike_g: f64,
    /// Path length (m).
    pub distance_m: f64,
    /// Largest |f| of each phase of the step over the walk (g units).
    #[serde(default)]
    pub phase_peaks_g: PhasePeaks,
}

/// Largest specific-force magnitude |f| (g units, 1 g = [`GRAVITY`]) in each phase of the step,
/// over all strides. Windows, from the reference's schedule: heel strike from 10 ms before the
/// swing ends to 50 ms after; loading the rest of the loading phase; foot flat the flat phase;
/// heel off the heel-off phase up to 30 ms before its end; toe off ±30 ms around the end of
/// heel off; swing from 30 ms after toe off to 10 ms before heel strike. A phase whose window
/// holds no sample reads 0 (running's loading, shorter than the heel-strike window).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct PhasePeaks {
    /// Heel strike.
    pub heel_strike: f64,
    /// Loading.
    pub loading: f64,
    /// Foot flat.
    pub foot_flat: f64,
    /// Heel off.
    pub heel_off: f64,
    /// Toe off.
    pub toe_off: f64,
    /// Swing.
    pub swing: f64,
}

/// Walking or running (`--gait`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GaitKind {
    /// Walking, 0.5–2.0 m/s: always one foot on the ground.
    Walk,
    /// Running, 2.5–4.0 m/s: a flight phase, 0.2–0.3 s of stance.
    Run,
}

impl std::str::FromStr for GaitKind {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "walk" => Ok(GaitKind::Walk),
            "run" => Ok(GaitKind::Run),
            _ => Err(format!("`{s}`: walk or run")),
        }
    }
}

/// The out-of-plane motion of the foot (`--foot-motion`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FootMotion {
    /// The foot moves in the sagittal plane and every stride is the same (the default: every
    /// published simulated result used it).
    #[default]
    Planar,
    /// Values from the gait literature for healthy adults in level walking: toe-out 6°
    /// (foot progression angle, typically 5–7°), inversion 3° at heel strike and 8° at toe off
    /// (rearfoot motion of about 10° over the stance), 2 cm of lateral swing-foot sway, 5° of
    /// swing yaw, 2 % stride-time variability (coefficient of variation, typically 1.5–3 %).
    /// None was fitted to a recording.
    Natural,
}

impl std::str::FromStr for FootMotion {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "planar" => Ok(FootMotion::Planar),
            "natural" => Ok(FootMotion::Natural),
            _ => Err(format!("`{s}`: planar or natural")),
        }
    }
}

/// How the world is stepped (`--physics`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Physics {
    /// [`GaitParams::physics_rate_hz`] throughout.
    Single,
    /// The physics rate in the impact windows and [`MULTI_RATE_COARSE_HZ`] between them, with
    /// the windows' defaults ([`GaitParams::heel_strike_window_s`],
    /// [`GaitParams::toe_off_window_s`]); the default: RESULTS.md, "Multi-rate physics",
    /// measures its speed (1.5–1.7× the single rate) and its fidelity (heel-strike bands within
    /// 7.3 % of the single rate's, the claims' outcomes unchanged).
    #[default]
    MultiRate,
}

/// The coarse physics rate of [`Physics::MultiRate`] (Hz): twice the fastest sensor rate
/// of the paper's experiments (2 kHz). A coarse step at the sensor's own rate puts every
/// sample at the same place between two world states, and a point-sampled sensor then reads
/// the interpolation, not the motion: with 2 kHz between the windows the noise-free height
/// errors at 2 kHz were 1.7–3.3× the single rate's, with 4 kHz they are the single rate's
/// (RESULTS.md, "Multi-rate physics").
pub const MULTI_RATE_COARSE_HZ: f64 = 4000.0;

impl Physics {
    /// A warning for a sensor sampled at `rate_hz` under this physics: multi-rate above half
    /// [`MULTI_RATE_COARSE_HZ`] reads the coarse steps' interpolation. `single` names how the
    /// caller's user picks the single rate (`--physics single`, or an FMU's `physics` = 1).
    pub fn sample_rate_warning(self, rate_hz: f64, single: &str) -> Option<String> {
        (self == Physics::MultiRate && rate_hz > 0.5 * MULTI_RATE_COARSE_HZ).then(|| {
            format!(
                "a {rate_hz} Hz sensor with multi-rate physics: the world steps at {MULTI_RATE_COARSE_HZ} Hz between the impacts, less than twice the sample rate, so the samples read the interpolation between its steps; use {single} above {} Hz",
                0.5 * MULTI_RATE_COARSE_HZ
            )
        })
    }
}

impl std::str::FromStr for Physics {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "single" => Ok(Physics::Single),
            "multi-rate" => Ok(Physics::MultiRate),
            _ => Err(format!("`{s}`: single or multi-rate")),
        }
    }
}

impl GaitParams {
    /// These parameters stepped as `m` says: [`GaitParams::coarse_physics_rate_hz`] is
    /// `None` for [`Physics::Single`] and [`MULTI_RATE_COARSE_HZ`] for [`Physics::MultiRate`].
    pub fn with_physics(self, m: Physics) -> Self {
        Self {
            coarse_physics_rate_hz: match m {
                Physics::Single => None,
                Physics::MultiRate => Some(MULTI_RATE_COARSE_HZ),
            },
            ..self
        }
    }

    /// These parameters with the out-of-plane foot motion of `m` (the six parameters from
    /// [`GaitParams::toe_out_deg`] to [`GaitParams::stride_time_cv`]).
    pub fn with_foot_motion(self, m: FootMotion) -> Self {
        let (toe, ihs, ito, sway, yaw, cv) = match m {
            FootMotion::Planar => (0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
            FootMotion::Natural => (6.0, 3.0, 8.0, 0.02, 5.0, 0.02),
        };
        Self {
            toe_out_deg: toe,
            heel_strike_inversion_deg: ihs,
            toe_off_inversion_deg: ito,
            lateral_sway_m: sway,
            swing_yaw_deg: yaw,
            stride_time_cv: cv,
            ..self
        }
    }
}

/// Speed range of walking (m/s).
pub const WALK_SPEED_M_S: (f64, f64) = (0.5, 2.0);
/// Speed range of running (m/s).
pub const RUN_SPEED_M_S: (f64, f64) = (2.5, 4.0);
/// Reference walking speed of the relations (m/s): the default gait's 1.3 m in 1.1 s.
const WALK_V0_M_S: f64 = 1.3 / 1.1;
/// Exponent of stride length over speed in walking: Kuo (2001) finds preferred step length
/// ∝ v^0.42 in Grieve's data.
const WALK_LENGTH_EXPONENT: f64 = 0.42;
/// Ground-contact time of running at [`RUN_SPEED_M_S`]'s lower end (s).
const RUN_CONTACT_S: f64 = 0.28;
/// Exponent of running's contact time over speed: `t_c = RUN_CONTACT_S·(2.5 m/s / v)^0.5`.
/// Contact time falls with speed more slowly than 1/v (Weyand et al. 2000: the contact length
/// L_c = v·t_c grows as the leg sweeps a wider angle), from about 0.28–0.30 s at 2.5 m/s to
/// 0.20–0.23 s at 4 m/s in recreational runners; the published fits put the exponent between
/// about 0.5 and 0.8, and 0.5 was taken because the simulated toe leaves 15–20 ms before the
/// planned toe off at 3–4 m/s (docs/RESULTS.md, "Simulated walks"), so the measured contact
/// stays in 0.2–0.3 s: 0.28, 0.26, 0.24 and 0.22 s planned at 2.5, 3, 3.5 and 4 m/s
/// (L_c 0.70–0.89 m).
const RUN_CONTACT_EXPONENT: f64 = 0.5;

impl GaitParams {
    /// The gait at `speed_m_s` (m/s) for `kind`, other parameters kept. Relations to speed:
    /// - walking: stride length `1.3 m·(v/v₀)^0.42` with v₀ = 1.18 m/s, the default gait
    ///   (Kuo 2001: step length ∝ v^0.42); period = length / v; stance fraction
    ///   `0.6 − 0.06·(v − v₀)`, falling with speed from about 0.64 at 0.5 m/s to 0.55 at 2 m/s
    ///   (stance is about 60 % of the cycle at preferred speed and shortens as walking
    ///   speeds up; an assumed linear slope, not fitted to data);
    /// - running: stride frequency `1.3 + 0.05·v` Hz (cadence rises little; runners speed up
    ///   mostly by longer strides), contact time `0.28 s·(2.5 m/s / v)^0.5` (see
    ///   `RUN_CONTACT_EXPONENT`), so the stance fraction falls from 0.40 to 0.33 over
    ///   2.5–4 m/s and there is a flight phase;
    ///   heel-strike pitch 10° (a flatter, mid-foot landing).
    ///
    /// # Errors
    /// [`Error::Config`] for a speed outside [`WALK_SPEED_M_S`] or [`RUN_SPEED_M_S`].
    pub fn at_speed(&self, kind: GaitKind, speed_m_s: f64) -> Result<GaitParams> {
        let (lo, hi) = match kind {
            GaitKind::Walk => WALK_SPEED_M_S,
            GaitKind::Run => RUN_SPEED_M_S,
        };
        if !(speed_m_s >= lo && speed_m_s <= hi) {
            return Err(Error::Config {
                field: "speed".into(),
                message: format!(
                    "{speed_m_s} m/s is outside {lo}–{hi} m/s for {}",
                    if kind == GaitKind::Walk {
                        "walking"
                    } else {
                        "running"
                    }
                ),
            });
        }
        let mut g = *self;
        let v = speed_m_s;
        match kind {
            GaitKind::Walk => {
                g.stride_length_m = 1.3 * (v / WALK_V0_M_S).ppowf(WALK_LENGTH_EXPONENT);
                g.stride_period_s = g.stride_length_m / v;
                g.stance_fraction = 0.6 - 0.06 * (v - WALK_V0_M_S);
            }
            GaitKind::Run => {
                g.stride_period_s = 1.0 / (1.3 + 0.05 * v);
                g.stride_length_m = v * g.stride_period_s;
                let contact_s = RUN_CONTACT_S * (RUN_SPEED_M_S.0 / v).ppowf(RUN_CONTACT_EXPONENT);
                g.stance_fraction = contact_s / g.stride_period_s;
                g.heel_strike_pitch_deg = 10.0;
            }
        }
        g.validate()?;
        Ok(g)
    }
}

/// Heel-strike window of [`PhasePeaks`] after the swing's end (s).
pub const HEEL_STRIKE_WINDOW_S: f64 = 0.05;

/// A whole simulated walk.
#[derive(Debug, Clone)]
pub struct Walk {
    /// Truth at the physics rate.
    pub truth: Vec<TruthSample>,
    /// Checkpoints.
    pub checkpoints: Vec<Checkpoint>,
    /// Statistics.
    pub stats: GaitStats,
    /// Physics rate (Hz).
    pub rate_hz: f64,
}

impl Walk {
    /// The truth sample an IMU sample stamped `t_s` (s) stands for: the physics step that ends
    /// at it (the IMU model stamps each output at the end of its last input step).
    pub fn truth_for(&self, t_s: f64) -> &TruthSample {
        let dt = 1.0 / self.rate_hz;
        let k = ((t_s / dt).round() as usize).saturating_sub(1);
        &self.truth[k.min(self.truth.len() - 1)]
    }

    /// The truth as the IMU model's input: time, specific force and angular rate per sample.
    pub fn true_imu(&self) -> Vec<crate::imu_model::TrueImu> {
        self.truth
            .iter()
            .map(|x| crate::imu_model::TrueImu {
                t_s: x.t_s,
                f_b: x.f_b,
                w_b: x.w_b,
            })
            .collect()
    }
}

mod multirate;
mod post;
mod reference;
mod stream;

use post::*;
use reference::*;
pub use stream::WalkStream;

/// Rotation vector of a rotation matrix, robust near the identity (via the quaternion).
fn rotvec(r: &Rotation3<f64>) -> Vector3<f64> {
    zupt_core::math::quat_log(UnitQuaternion::from_rotation_matrix(r).quaternion())
}

fn v3(v: &Vector3<f64>) -> rapier3d::math::Vector {
    rapier3d::math::Vector::new(v.x, v.y, v.z)
}

fn n3(v: rapier3d::math::Vector) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

fn nq(q: &rapier3d::math::Rotation) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(Quaternion::new(q.w, q.x, q.y, q.z))
}

/// Simulate a walk over the footprints.
///
/// # Errors
/// [`Error::Config`] for invalid parameters or fewer than two footprints;
/// [`Error::Simulation`] if the shoe leaves the reference by more than 0.2 m.
pub fn simulate(footprints: &[Footprint], p: &GaitParams, seed: u64) -> Result<Walk> {
    let mut stream = WalkStream::new(footprints, p, seed)?;
    let mut truth = Vec::with_capacity(stream.len_hint());
    while let Some(x) = stream.next_truth()? {
        truth.push(x);
    }
    let dt = 1.0 / p.physics_rate_hz;
    let checkpoints = checkpoints_of(&stream.reference, &truth, dt);
    let stats = stats_of(&stream.reference, &truth);
    Ok(Walk {
        truth,
        checkpoints,
        stats,
        rate_hz: p.physics_rate_hz,
    })
}
