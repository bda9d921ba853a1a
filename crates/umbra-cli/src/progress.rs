//! Progress of long commands (experiments by runs, missions by intervals): a bar on a
//! terminal; otherwise (CI logs, files) a plain line every [`LOG_EVERY`], and the last one at
//! the end only if there was an earlier one, so that a short command stays quiet.

use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// How often the plain log line is written.
const LOG_EVERY: Duration = Duration::from_secs(10);

/// Reports `done of total` runs (or other units) from any thread.
pub struct Progress {
    label: String,
    unit: &'static str,
    total: usize,
    bar: Option<ProgressBar>,
    started: Instant,
    /// How many have finished (the last [`Progress::tick`]).
    done: std::sync::atomic::AtomicUsize,
    /// When the last plain line was written, and whether one was.
    last_log: Mutex<(Instant, bool)>,
}

impl Progress {
    /// A reporter for `total` runs, labelled e.g. `compare case5`.
    pub fn new(label: impl Into<String>, total: usize) -> Self {
        Self::counting(label, total, "runs")
    }

    /// A reporter for `total` things called `unit` (`intervals`).
    pub fn counting(label: impl Into<String>, total: usize, unit: &'static str) -> Self {
        let label = label.into();
        let bar = std::io::stderr().is_terminal().then(|| {
            let bar = ProgressBar::new(total as u64);
            let template = format!("{{msg}} [{{bar:30}}] {{pos}}/{{len}} {unit}, {{elapsed}} (eta {{eta}})");
            if let Ok(style) = ProgressStyle::with_template(&template) {
                bar.set_style(style.progress_chars("=> "));
            }
            bar.set_message(label.clone());
            bar
        });
        let now = Instant::now();
        Self { label, unit, total, bar, started: now, done: 0.into(), last_log: Mutex::new((now, false)) }
    }

    /// Records that `done` of them have finished.
    pub fn tick(&self, done: usize) {
        self.done.store(done, std::sync::atomic::Ordering::Relaxed);
        if let Some(bar) = &self.bar {
            bar.set_position(done as u64);
            bar.set_message(self.label.clone());
            return;
        }
        let Ok(mut last) = self.last_log.lock() else { return };
        let (at, logged) = *last;
        if plain_line_due(at.elapsed(), done, self.total, logged) {
            *last = (Instant::now(), true);
            eprintln!(
                "{}: {done}/{} {} ({:.0}%), {:.1} s",
                self.label,
                self.total,
                self.unit,
                100.0 * done as f64 / self.total.max(1) as f64,
                self.started.elapsed().as_secs_f64()
            );
        }
    }

    /// Records work within the unit under way (`work` of at most `most`, e.g. a search's
    /// expanded nodes against its budget): in the bar's message on a terminal, else in a plain
    /// line every [`LOG_EVERY`].
    pub fn within(&self, work: u64, most: u64, what: &str) {
        let pct = 100.0 * work as f64 / most.max(1) as f64;
        let next = self.done.load(std::sync::atomic::Ordering::Relaxed) + 1;
        if let Some(bar) = &self.bar {
            bar.set_message(format!("{} · {next}: {work}/{most} {what} ({pct:.0}%)", self.label));
            return;
        }
        let Ok(mut last) = self.last_log.lock() else { return };
        if last.0.elapsed() >= LOG_EVERY {
            *last = (Instant::now(), true);
            eprintln!(
                "{}: {next} of {} {} under way: {work}/{most} {what} ({pct:.0}%), {:.1} s",
                self.label,
                self.total,
                self.unit,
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

/// A mission's progress, interval by interval (shared with the planner's [`Progress::within`]).
impl umbra::mission::MissionObserver for &Progress {
    fn interval_done(&mut self, done: usize, _total: usize, _record: &umbra::mission::IntervalRecord) {
        self.tick(done);
    }
}

/// Whether a plain progress line is due: every [`LOG_EVERY`], and at the end after an earlier
/// line.
fn plain_line_due(since_last: Duration, done: usize, total: usize, logged_before: bool) -> bool {
    since_last >= LOG_EVERY || (done == total && logged_before)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_commands_stay_quiet_and_long_ones_end_with_their_last_line() {
        let soon = Duration::from_secs(1);
        // A command that ends within LOG_EVERY writes nothing, not even at the end.
        assert!(!plain_line_due(soon, 3, 10, false));
        assert!(!plain_line_due(soon, 10, 10, false));
        // Every LOG_EVERY a line; once one was written, the end gets its line too.
        assert!(plain_line_due(LOG_EVERY, 3, 10, false));
        assert!(!plain_line_due(soon, 4, 10, true));
        assert!(plain_line_due(soon, 10, 10, true));
    }
}
