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
pub fn report_warnings(j: &crate::pipeline::RunSummary) {
    let c = &j.checks.checks;
    let b = c.gyro_bias_at_rest_rad_s;
    eprintln!(
        "zupt: checks: {:.2} Hz (jitter {:.1} %), at-rest |f| {:.3} m/s² against g = {:.4}, at-rest rate [{:.4}, {:.4}, {:.4}] rad/s",
        c.rate_hz,
        100.0 * c.jitter_fraction,
        c.gravity_at_rest_m_s2,
        c.gravity_configured_m_s2,
        b[0],
        b[1],
        b[2]
    );
    eprintln!(
        "zupt: checks: stance {:.1} % in {} phases, longest gap {:.2} s, {} warnings",
        100.0 * c.stance_fraction,
        c.stance_count,
        c.longest_stance_gap_s,
        j.warnings.len()
    );
    for n in &c.notes {
        eprintln!("zupt: note: {n}");
    }
    for w in &j.warnings {
        eprintln!("zupt: warning: {w}");
    }
}
