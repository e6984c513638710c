//! What the commands print: results on stdout, the checks and warnings on stderr.

use crate::error::Result;
use std::io::Write;

/// Print a JSON value and a newline on stdout; a closed or full stdout is an error, not a panic.
///
/// # Errors
/// The write error.
pub fn print_json(j: &serde_json::Value) -> Result<()> {
    print_text(&format!("{j}\n"))
}

/// Write `text` on stdout; a closed or full stdout is an error, not a panic.
///
/// # Errors
/// The write error.
pub fn print_text(text: &str) -> Result<()> {
    let mut o = std::io::stdout().lock();
    o.write_all(text.as_bytes())
        .and_then(|_| o.flush())
        .map_err(crate::error::Error::Stdout)
}

/// Print the summary's sanity report on stderr in two lines, then its `warnings`, one a line.
pub fn report_warnings(j: &serde_json::Value) {
    let c = &j["checks"];
    let f = |k: &str| c[k].as_f64().unwrap_or(f64::NAN);
    let b = |i: usize| c["gyro_bias_at_rest_rad_s"][i].as_f64().unwrap_or(f64::NAN);
    eprintln!(
        "zupt: checks: {:.2} Hz (jitter {:.1} %), at-rest |f| {:.3} m/s² against g = {:.4}, at-rest rate [{:.4}, {:.4}, {:.4}] rad/s",
        f("rate_hz"),
        100.0 * f("jitter_fraction"),
        f("gravity_at_rest_m_s2"),
        f("gravity_configured_m_s2"),
        b(0),
        b(1),
        b(2)
    );
    eprintln!(
        "zupt: checks: stance {:.1} % in {} phases, longest gap {:.2} s, {} warnings",
        100.0 * f("stance_fraction"),
        c["stance_count"],
        f("longest_stance_gap_s"),
        j["warnings"].as_array().map_or(0, Vec::len)
    );
    for n in c["notes"].as_array().into_iter().flatten() {
        if let Some(n) = n.as_str() {
            eprintln!("zupt: note: {n}");
        }
    }
    for w in j["warnings"].as_array().into_iter().flatten() {
        if let Some(w) = w.as_str() {
            eprintln!("zupt: warning: {w}");
        }
    }
}
