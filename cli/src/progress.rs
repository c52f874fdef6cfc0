//! A progress bar on stderr for one stage of the bake, drawn from the crate's `Progress` by a
//! thread of its own while the stage runs on the caller's.

use std::io::{IsTerminal, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread;
use std::time::Duration;

use caustics::progress::Progress;

/// How often the bar is redrawn.
const REDRAW: Duration = Duration::from_millis(100);

/// The bar's width in characters.
const WIDTH: usize = 32;

/// Runs `work` with a fresh `Progress`, drawing it as a bar labelled `label`: redrawn in place
/// on a terminal, one line when the stage ends otherwise; nothing when `quiet`.
pub fn run<T>(label: &str, quiet: bool, work: impl FnOnce(&Progress) -> T) -> T {
    let progress = Progress::new();
    if quiet {
        return work(&progress);
    }
    let live = std::io::stderr().is_terminal();
    let finished = AtomicBool::new(false);
    let result = thread::scope(|scope| {
        scope.spawn(|| {
            while live && !finished.load(Ordering::Relaxed) {
                draw(label, progress.fraction(), false);
                thread::sleep(REDRAW);
            }
        });
        let result = work(&progress);
        finished.store(true, Ordering::Relaxed);
        result
    });
    draw(label, progress.fraction(), true);
    result
}

/// Draws the bar at `fraction` (in `[0, 1]`), ending the line when `last`.
fn draw(label: &str, fraction: f32, last: bool) {
    let filled = ((fraction * WIDTH as f32).round() as usize).min(WIDTH);
    let bar = format!("{}{}", "#".repeat(filled), "-".repeat(WIDTH - filled));
    let end = if last { "\n" } else { "" };
    let percent = (fraction * 100.0).floor();
    let mut err = std::io::stderr().lock();
    // A closed stderr only loses the bar.
    let _ = write!(err, "\r{label:>5} [{bar}] {percent:3}%{end}");
    let _ = err.flush();
}
