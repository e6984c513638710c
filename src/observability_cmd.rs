//! `zupt observability`.

use crate::error::Result;
use clap::Args;
use zupt_core::observability::{stance_model, Analysis, Class};
use zupt_core::state::STATE_NAMES;

/// Options of `zupt observability`.
#[derive(Args)]
pub struct ObsArgs {
    /// Add ZARU to the ZUPT measurement.
    #[arg(long)]
    zaru: bool,
    /// Roll of the stance (degrees).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    roll: f64,
    /// Pitch of the stance (degrees).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pitch: f64,
    /// Yaw of the stance (degrees).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    yaw: f64,
    /// Gravity (m/s²).
    #[arg(long, default_value_t = 9.81)]
    gravity: f64,
    /// Print one JSON object with a key per state.
    #[arg(long)]
    json: bool,
}

/// Run the command.
pub fn run(a: ObsArgs) -> Result<()> {
    for (n, v) in [
        ("roll", a.roll),
        ("pitch", a.pitch),
        ("yaw", a.yaw),
        ("gravity", a.gravity),
    ] {
        if !v.is_finite() {
            return Err(format!("--{n} must be finite").into());
        }
    }
    let (f, h) = stance_model(
        a.roll.to_radians(),
        a.pitch.to_radians(),
        a.yaw.to_radians(),
        a.gravity,
        a.zaru,
    );
    let an = Analysis::new(&f, &h);
    if a.json {
        let mut m = serde_json::Map::new();
        for (name, s) in STATE_NAMES.iter().zip(&an.states) {
            m.insert(name.to_string(), serde_json::to_value(s)?);
        }
        crate::stdout::print_json(&serde_json::Value::Object(m))?;
    } else {
        let mut t = format!(
            "stance at roll {} deg, pitch {} deg, yaw {} deg; aiding: ZUPT{}\n",
            a.roll,
            a.pitch,
            a.yaw,
            if a.zaru { " + ZARU" } else { "" }
        );
        t += &format!("rank of B: {} of 15 (tolerance {:.3e})\n", an.rank, an.tol);
        for (name, s) in STATE_NAMES.iter().zip(&an.states) {
            let c = match s.class {
                Class::Observable => "observable".to_string(),
                Class::Unobservable => "unobservable".to_string(),
                Class::Indistinguishable => format!("indistinguishable from {}", s.with.join(", ")),
            };
            t += &format!("{name:>6}  {c}\n");
        }
        crate::stdout::print_text(&t)?;
    }
    Ok(())
}
