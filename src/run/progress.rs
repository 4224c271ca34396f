//! What every long run sets up the same way: a progress bar on the
//! terminal (hidden elsewhere, so logs stay clean) and a pool of worker
//! threads of the size asked for.
//!
//! Neither changes any result: the bar only draws, and the planner's work
//! is the same on any number of threads (see ARCHITECTURE.md, Determinism).

use crate::error::Error;

/// A progress bar of `len` items, `{pos}/{len}` followed by `what` (e.g.
/// `"flights ({eta} left)"`), drawn only when `visible`.
pub fn bar(len: u64, what: &str, visible: bool) -> indicatif::ProgressBar {
    if !visible {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(len);
    bar.set_style(
        indicatif::ProgressStyle::with_template(&format!(
            "{{elapsed_precise}} [{{bar:40}}] {{pos}}/{{len}} {what}"
        ))
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    bar
}

/// A pool of `jobs` worker threads (0: one per core).
pub fn pool(jobs: usize) -> Result<rayon::ThreadPool, Error> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| Error::Usage(format!("cannot start {jobs} worker threads: {e}")))
}
