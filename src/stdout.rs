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
