//! What a command says on stderr besides its results: a progress bar where
//! it counts its work (drawn by indicatif only when stderr is a terminal),
//! notes, and one summary line when it ends, also when its results go to a
//! file (`--json FILE`). `--quiet` turns the bars and the summaries off;
//! notes and errors are always written. Nothing here panics on a closed or
//! full stderr: the line is lost, the command goes on.

use std::io::Write as _;
use std::sync::atomic::{AtomicBool, Ordering};

use indicatif::{ProgressBar, ProgressStyle};

static QUIET: AtomicBool = AtomicBool::new(false);

/// Set once from `--quiet` before a command runs.
pub fn set_quiet(quiet: bool) {
    QUIET.store(quiet, Ordering::Relaxed);
}

fn quiet() -> bool {
    QUIET.load(Ordering::Relaxed)
}

/// A bar of `len` steps counted in `unit` ("flights", "jobs"); hidden under
/// `--quiet`, and by indicatif itself when stderr is not a terminal.
pub fn bar(len: usize, unit: &str) -> ProgressBar {
    if quiet() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(len as u64);
    bar.set_style(
        ProgressStyle::with_template(&format!(
            "{{elapsed_precise}} [{{bar:40}}] {{pos}}/{{len}} {unit}, {{per_sec}}, eta {{eta}}"
        ))
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar
}

/// Writes a command's summary line to stderr, unless `--quiet`.
pub fn summary(line: std::fmt::Arguments) {
    if !quiet() {
        let _ = writeln!(std::io::stderr().lock(), "{line}");
    }
}

/// Writes a note (a fallback taken, an input read another way) to stderr, `--quiet` or not.
pub fn note(line: std::fmt::Arguments) {
    let _ = writeln!(std::io::stderr().lock(), "note: {line}");
}

/// Where a command's results went, for its summary line: " -> FILE", or
/// nothing when they went to stdout ("-") or were not asked for.
pub fn dest<S: AsRef<str>>(targets: &[Option<S>]) -> String {
    let files: Vec<&str> = targets
        .iter()
        .flatten()
        .map(AsRef::as_ref)
        .filter(|t| *t != "-")
        .collect();
    if files.is_empty() {
        String::new()
    } else {
        format!(" -> {}", files.join(", "))
    }
}
