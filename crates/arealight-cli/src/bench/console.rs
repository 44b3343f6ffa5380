//! The text table on stdout, printed row by row while the bench runs.

use std::io::Write as _;

use super::measure::{Row, Timing};

/// Prints `text` and a newline on stdout. A closed stdout (the table piped
/// into `head`) does not stop the bench: the files are still written.
pub fn say(text: &str) {
    let mut out = std::io::stdout().lock();
    let _ = writeln!(out, "{text}").and_then(|()| out.flush());
}

/// Column titles of the text table.
pub fn header_line() -> String {
    format!(
        "  {:<12} {:>7} {:>10} {:>17} {:>9} {:>10} {:>10} {:>10} {:>10}",
        "method",
        "K/N",
        "time [s]",
        "min–max [s]",
        "setup [s]",
        "RMSE",
        "max abs",
        "RMSE/pk",
        "max/pk"
    )
}

/// One row of the text table.
pub fn row_line(row: &Row) -> String {
    let t = &row.timing;
    format!(
        "  {:<12} {:>7} {:>10.4} {:>8.4}–{:<8.4} {:>9.4} {:>10.3e} {:>10.3e} {:>10.3e} {:>10.3e}",
        row.family.label(),
        row.parameter.map_or("-".into(), |k| k.to_string()),
        t.median_s,
        t.min_s,
        t.max_s,
        t.setup_s,
        row.rmse,
        row.max_abs,
        row.rel_rmse,
        row.rel_max_abs,
    )
}

/// The primary-rays-only line of the text table.
pub fn visibility_line(t: &Timing) -> String {
    format!(
        "  {:<12} {:>7} {:>10.4} {:>8.4}–{:<8.4} {:>9}   (primary rays only, no shading)",
        "rays only", "-", t.median_s, t.min_s, t.max_s, "-",
    )
}

/// The D-alone line of the text table.
pub fn diffuse_only_line(t: &Timing) -> String {
    format!(
        "  {:<12} {:>7} {:>10.4} {:>8.4}–{:<8.4} {:>9.4}   (Lambert's D alone, S not computed)",
        "D only", "-", t.median_s, t.min_s, t.max_s, t.setup_s,
    )
}
