//! Progress of long experiments: a bar on a terminal, a plain line every few seconds
//! otherwise (CI logs, files).

use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// How often the plain log line is written.
const LOG_EVERY: Duration = Duration::from_secs(10);

/// Reports `done of total` runs from any thread.
pub struct Progress {
    label: String,
    total: usize,
    bar: Option<ProgressBar>,
    started: Instant,
    last_log: Mutex<Instant>,
}

impl Progress {
    /// A reporter for `total` runs, labelled e.g. `compare case5`.
    pub fn new(label: impl Into<String>, total: usize) -> Self {
        let label = label.into();
        let bar = std::io::stderr().is_terminal().then(|| {
            let bar = ProgressBar::new(total as u64);
            if let Ok(style) = ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} runs, {elapsed} (eta {eta})")
            {
                bar.set_style(style.progress_chars("=> "));
            }
            bar.set_message(label.clone());
            bar
        });
        let now = Instant::now();
        Self { label, total, bar, started: now, last_log: Mutex::new(now) }
    }

    /// Records that `done` runs have finished.
    pub fn tick(&self, done: usize) {
        if let Some(bar) = &self.bar {
            bar.set_position(done as u64);
            return;
        }
        let Ok(mut last) = self.last_log.lock() else { return };
        if last.elapsed() >= LOG_EVERY || done == self.total {
            *last = Instant::now();
            eprintln!(
                "{}: {done}/{} runs ({:.0}%), {:.1} s",
                self.label,
                self.total,
                100.0 * done as f64 / self.total.max(1) as f64,
                self.started.elapsed().as_secs_f64()
            );
        }
    }

    /// Removes the bar.
    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

/// The progress of an experiment of stages: one [`Progress`] per stage, labelled as the
/// library names it (`compare case5`, `table2 case1 complete`, …).
#[derive(Default)]
pub struct Stages(Mutex<Option<Progress>>);

impl umbra::experiment::ExperimentObserver for Stages {
    fn begin(&self, label: &str, total: usize) {
        if let Ok(mut p) = self.0.lock() {
            *p = Some(Progress::new(label, total));
        }
    }

    fn run_done(&self, done: usize, _total: usize) {
        if let Ok(p) = self.0.lock()
            && let Some(p) = p.as_ref()
        {
            p.tick(done);
        }
    }

    fn end(&self) {
        if let Some(p) = self.0.lock().ok().and_then(|mut p| p.take()) {
            p.finish();
        }
    }
}
