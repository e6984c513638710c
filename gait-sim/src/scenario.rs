//! Named walking scenarios: footprint sequences with checkpoints.

use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};
use zupt_core::portable::Portable;

use crate::error::{Error, Result};
use crate::gait::{Footprint, GaitParams};

/// A walking scenario (`--scenario`; `scenario = "…"` in TOML, its name in lower case).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Scenario {
    /// [`ScenarioParams::strides`] strides North.
    #[default]
    Straight,
    /// A rectangle of [`ScenarioParams::rectangle_m`] with a pause at each corner.
    Rectangle,
    /// Two loops of [`ScenarioParams::loop_radius_m`].
    Figure8,
    /// Random turns and stride lengths ([`ScenarioParams::random_turn_deg`],
    /// [`ScenarioParams::random_length_spread`]).
    Random,
    /// A staircase ([`ScenarioParams::stair_riser_m`], [`ScenarioParams::stair_tread_m`],
    /// [`ScenarioParams::stair_count`]).
    Stairs,
    /// Out and back along a corridor with a U-turn on the spot.
    Corridor,
}

impl Scenario {
    /// Every scenario, in the order of the GaitSim FMU's `scenario` parameter (1…6).
    pub const ALL: [Scenario; 6] = [
        Scenario::Straight,
        Scenario::Rectangle,
        Scenario::Figure8,
        Scenario::Random,
        Scenario::Stairs,
        Scenario::Corridor,
    ];

    /// Its name, as `--scenario` and TOML write it.
    pub fn name(self) -> &'static str {
        match self {
            Scenario::Straight => "straight",
            Scenario::Rectangle => "rectangle",
            Scenario::Figure8 => "figure8",
            Scenario::Random => "random",
            Scenario::Stairs => "stairs",
            Scenario::Corridor => "corridor",
        }
    }
}

impl std::fmt::Display for Scenario {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Scenario {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        Scenario::ALL
            .into_iter()
            .find(|x| x.name() == s)
            .ok_or_else(|| format!("unknown scenario `{s}` (one of {})", SCENARIOS.join(", ")))
    }
}

/// Scenario names, in [`Scenario::ALL`]'s order.
pub const SCENARIOS: [&str; 6] = [
    "straight",
    "rectangle",
    "figure8",
    "random",
    "stairs",
    "corridor",
];

/// Most strides of one simulated walk, bounded before its footprints are listed (10¹²
/// strides were listed until memory ran out). A walk also lasts at most
/// [`crate::gait::MAX_WALK_S`], which 10,000 strides of the fastest running exceed.
pub const MAX_STRIDES: usize = 10_000;

/// Scenario settings (each used by the scenarios it names).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ScenarioParams {
    /// `straight`, `random`: number of strides; `corridor`: strides each way.
    pub strides: usize,
    /// `rectangle`: side lengths North and East (m).
    pub rectangle_m: [f64; 2],
    /// `rectangle`: still time at each checkpoint (s).
    pub checkpoint_pause_s: f64,
    /// `figure8`: loop radius (m).
    pub loop_radius_m: f64,
    /// `random`: largest turn between strides (deg) and stride-length spread (fraction).
    pub random_turn_deg: f64,
    /// `random`: stride-length spread (fraction of the nominal).
    pub random_length_spread: f64,
    /// `stairs`: riser height of each step (m; building codes: 0.15–0.20).
    pub stair_riser_m: f64,
    /// `stairs`: tread depth of each step (m; 0.25–0.32).
    pub stair_tread_m: f64,
    /// `stairs`: number of steps climbed (two per stride, as people climb).
    pub stair_count: usize,
}

impl Default for ScenarioParams {
    fn default() -> Self {
        Self {
            strides: 10,
            rectangle_m: [4.0, 3.0],
            checkpoint_pause_s: 12.0,
            loop_radius_m: 2.5,
            random_turn_deg: 30.0,
            random_length_spread: 0.2,
            stair_riser_m: 0.17,
            stair_tread_m: 0.29,
            stair_count: 10,
        }
    }
}

fn fp(n: f64, e: f64, yaw: f64) -> Footprint {
    Footprint {
        n_m: n,
        e_m: e,
        yaw_rad: yaw,
        pause_s: 0.0,
        checkpoint: false,
        d_m: 0.0,
    }
}

/// Most steps of a `stairs` walk (a tall building's stairwell climbs about 20 per floor).
pub const MAX_STAIR_COUNT: usize = 200;

/// Footprints walking from `a` to `b` (N, E) in whole strides close to the nominal length,
/// turning on the spot first where the heading changes by more than the largest turn per stride.
fn walk_segment(out: &mut Vec<Footprint>, b: [f64; 2], g: &GaitParams) {
    let last = *out.last().expect("a start footprint");
    let (dn, de) = (b[0] - last.n_m, b[1] - last.e_m);
    let d = (dn * dn + de * de).sqrt();
    let yaw = de.patan2(dn);
    let max_turn = g.max_turn_per_stride_deg.to_radians();
    let mut turn = zupt_core::metrics::wrap_pi(yaw - last.yaw_rad);
    let mut heading = last.yaw_rad;
    // turn in place with short steps until within one stride's turn
    while turn.abs() > max_turn {
        heading += max_turn * turn.signum();
        turn -= max_turn * turn.signum();
        let l = out.last().expect("start");
        out.push(fp(l.n_m, l.e_m, zupt_core::metrics::wrap_pi(heading)));
    }
    let n = (d / g.stride_length_m).round().max(1.0) as usize;
    let base = *out.last().expect("start");
    for k in 1..=n {
        let s = k as f64 / n as f64;
        out.push(fp(
            base.n_m + (b[0] - base.n_m) * s,
            base.e_m + (b[1] - base.e_m) * s,
            yaw,
        ));
    }
}

/// The footprints of `scenario`.
///
/// # Errors
/// [`Error::Config`] for bad parameters.
pub fn footprints(
    scenario: Scenario,
    s: &ScenarioParams,
    g: &GaitParams,
    seed: u64,
) -> Result<Vec<Footprint>> {
    if s.strides == 0 || s.strides > MAX_STRIDES {
        return Err(Error::Config {
            field: "strides".into(),
            message: format!("{} strides: from 1 to {MAX_STRIDES} in one walk", s.strides),
        });
    }
    let mut out = vec![Footprint {
        checkpoint: true,
        ..fp(0.0, 0.0, 0.0)
    }];
    match scenario {
        Scenario::Straight => {
            for _ in 0..s.strides {
                let l = *out.last().expect("start");
                out.push(fp(l.n_m + g.stride_length_m, l.e_m, 0.0));
            }
        }
        Scenario::Corridor => {
            // Out and back along a corridor: `strides` strides North, a U-turn on the spot at
            // its end (two steps in place turning by the largest turn per stride, 60° by
            // default, and the first stride back turning the rest), and back to the start.
            // Closed: it ends where it began, facing the other way.
            for _ in 0..s.strides {
                let l = *out.last().expect("start");
                out.push(fp(l.n_m + g.stride_length_m, l.e_m, 0.0));
            }
            walk_segment(&mut out, [0.0, 0.0], g);
        }
        Scenario::Rectangle => {
            // The paper's test track (Figs. 9–10): lower left → upper left → upper right →
            // lower right → diagonal to upper left → upper right → diagonal to lower left,
            // a checkpoint at each corner: six visits after the start.
            let [a, b] = s.rectangle_m;
            let corners = [[a, 0.0], [a, b], [0.0, b], [a, 0.0], [a, b], [0.0, 0.0]];
            for c in corners {
                walk_segment(&mut out, c, g);
                let l = out.last_mut().expect("walked");
                l.pause_s = s.checkpoint_pause_s;
                l.checkpoint = true;
            }
            out[0].yaw_rad = 0.0;
        }
        Scenario::Figure8 => {
            // Two loops of radius R touching at the start, walked as an 8; end = start.
            let r = s.loop_radius_m;
            let circ = std::f64::consts::TAU * r;
            let n = (circ / g.stride_length_m).round().max(6.0) as usize;
            for (sign, k0) in [(1.0, 0), (-1.0, n)] {
                let _ = k0;
                for k in 1..=n {
                    let th = std::f64::consts::TAU * k as f64 / n as f64;
                    // circle centred at E = ±R through the origin, heading tangent
                    let (nn, ee) = (r * th.psin(), sign * r * (1.0 - th.pcos()));
                    let yaw = (sign * th.psin()).patan2(th.pcos());
                    out.push(fp(nn, ee, yaw));
                }
            }
            let l = out.last_mut().expect("walked");
            l.n_m = 0.0;
            l.e_m = 0.0;
            l.checkpoint = true;
        }
        Scenario::Random => {
            let mut rng = rand::rngs::StdRng::seed_from_u64(seed ^ 0x5eed);
            let mut yaw: f64 = 0.0;
            for _ in 0..s.strides {
                yaw += rng
                    .random_range(-s.random_turn_deg..=s.random_turn_deg)
                    .to_radians();
                let len = g.stride_length_m
                    * (1.0 + rng.random_range(-s.random_length_spread..=s.random_length_spread));
                let l = *out.last().expect("start");
                out.push(fp(
                    l.n_m + len * yaw.pcos(),
                    l.e_m + len * yaw.psin(),
                    zupt_core::metrics::wrap_pi(yaw),
                ));
            }
            out.last_mut().expect("walked").checkpoint = true;
        }
        Scenario::Stairs => {
            let (r, t, n) = (s.stair_riser_m, s.stair_tread_m, s.stair_count);
            if !(r.is_finite() && (0.0..=0.3).contains(&r) && (0.2..=0.5).contains(&t))
                || n == 0
                || n > MAX_STAIR_COUNT
            {
                return Err(Error::Config {
                    field: "scenario_params".into(),
                    message: format!(
                        "stairs of riser {r} m, tread {t} m, {n} steps: need a riser of 0 to 0.3 m, a tread of 0.2 to 0.5 m and 1 to {MAX_STAIR_COUNT} steps"
                    ),
                });
            }
            // Two strides to the stairs, the steps two at a time (an odd last one straight onto
            // the landing: a foot stepping onto the next tread starts 13 mm from its riser and
            // its toe would catch it), two strides on the landing.
            for _ in 0..2 {
                let l = *out.last().expect("start");
                out.push(fp(l.n_m + g.stride_length_m, 0.0, 0.0));
            }
            let first_riser = out.last().expect("walked").n_m + 0.35;
            for k in (2..n).step_by(2) {
                out.push(Footprint {
                    d_m: -(k as f64) * r,
                    ..fp(first_riser + (k as f64 - 0.5) * t, 0.0, 0.0)
                });
            }
            if n % 2 == 0 {
                out.push(Footprint {
                    d_m: -(n as f64) * r,
                    ..fp(first_riser + (n as f64 - 0.5) * t, 0.0, 0.0)
                });
            }
            let top = first_riser + n as f64 * t;
            for j in 0..2 {
                out.push(Footprint {
                    d_m: -(n as f64) * r,
                    ..fp(top + 0.3 + 2.0 * t * j as f64, 0.0, 0.0)
                });
            }
        }
    }
    if scenario != Scenario::Rectangle {
        out.last_mut().expect("walked").checkpoint = true;
    }
    Ok(out)
}
