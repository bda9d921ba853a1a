//! Writing an output directory so that a failed run leaves nothing behind, and a reused one
//! holds exactly one run's files.
//!
//! Files are written into a hidden staging directory beside the target ([`umbra_stage`]). On
//! success the staging directory becomes the target: an existing target is moved aside first
//! and removed after, so no file of an earlier run survives (and is moved back if the staging
//! directory cannot take its place). Only directories Umbra wrote (they hold the marker file
//! [`MARKER`]) or empty ones are ever replaced; any other existing directory is refused before
//! any work starts.

use anyhow::Result;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use umbra_stage::{Marker, Stage, StageError};

/// Writes to stdout; a closed pipe ends the process quietly with exit 0 (everything the
/// command had to write to files is already in place when it prints), any other write error
/// with exit 1.
pub fn print_out(args: std::fmt::Arguments<'_>) {
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_fmt(args).and_then(|()| out.flush()) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("error: cannot write to standard output: {e}");
        std::process::exit(1);
    }
}

/// The file that marks a directory as an Umbra output directory, which a later run may replace.
pub const MARKER: &str = umbra::format::OUTPUT_MARKER;

/// A staging error for `main`: a target that may not be used is bad input (exit 2), naming
/// `--out`; anything else is a failure (exit 1).
fn stage_error(e: StageError) -> anyhow::Error {
    match e {
        StageError::NotOurs { .. } => crate::input::bad(format!(
            "--out {e}; choose a new or empty directory: umbra replaces its output directory whole"
        )),
        _ if e.is_bad_input() => crate::input::bad(format!("--out {e}")),
        _ => anyhow::Error::new(e),
    }
}

/// A bad-input error when the nearest existing ancestor of `--out target` is not a directory
/// (`--out afile/sub` with `afile` a regular file): nothing can be written below it.
pub fn refuse_file_ancestor(target: &Path) -> Result<()> {
    umbra_stage::refuse_file_ancestor(target).map_err(stage_error)
}

/// Removes the staging directories into `target` that earlier runs killed outright left behind
/// ([`umbra_stage::remove_stale`]).
pub fn remove_stale_staging(target: &Path) {
    umbra_stage::remove_stale(target, MARKER);
}

/// A staging directory that becomes `target` on [`Staged::commit`] and vanishes otherwise
/// ([`umbra_stage::Stage`]).
pub struct Staged(Stage);

/// What the staging directories of this process would remove if dropped uncommitted
/// ([`Stage::cleanup_paths`]); an interrupt removes them. A committed stage's staging directory
/// is gone (it became the target) and its created parent holds the target, so its entry is
/// removed on commit.
static UNCOMMITTED: Mutex<Vec<(PathBuf, Vec<PathBuf>)>> = Mutex::new(Vec::new());

/// Exit status of a command interrupted by SIGINT (Ctrl-C), SIGTERM or SIGHUP: 128 + 2, as
/// shells report SIGINT (the handler cannot tell the three apart, and one status is simpler to
/// script against).
pub const INTERRUPTED_EXIT: i32 = 130;

/// On SIGINT (Ctrl-C), SIGTERM or SIGHUP, removes this process's uncommitted staging directories (and the parent
/// directories they created) and exits with [`INTERRUPTED_EXIT`], so an interrupted command
/// leaves nothing behind. Commands that handle interrupts themselves (`team`, `agent`) do not
/// install it.
pub fn clean_up_on_interrupt() {
    // Only one handler per process; a second install fails, and then the first stays.
    let _ = ctrlc::set_handler(|| {
        if let Ok(stages) = UNCOMMITTED.lock() {
            for (_, paths) in stages.iter() {
                for p in paths {
                    std::fs::remove_dir_all(p).ok();
                }
            }
        }
        eprintln!("interrupted: removed the unfinished output");
        std::process::exit(INTERRUPTED_EXIT);
    });
}

impl Staged {
    /// Starts staging files for `target`. An existing `target` must be a directory that is
    /// empty or that Umbra wrote; otherwise this is a bad-input error, before any work is done.
    pub fn new(target: &Path) -> Result<Self> {
        let marker = umbra::format::output_marker();
        let stage = Stage::new(target, Marker { name: MARKER, contents: &marker }).map_err(stage_error)?;
        if let Ok(mut stages) = UNCOMMITTED.lock() {
            stages.push((stage.path(""), stage.cleanup_paths()));
        }
        Ok(Staged(stage))
    }

    /// The path at which to write `name` before the commit.
    pub fn path(&self, name: &str) -> PathBuf {
        self.0.path(name)
    }

    /// Writes a whole file into the staging directory, creating subdirectories.
    pub fn write(&self, name: &str, bytes: impl AsRef<[u8]>) -> Result<()> {
        self.0.write(name, bytes).map_err(stage_error)
    }

    /// Makes the staging directory the target, replacing an earlier output directory whole.
    pub fn commit(self) -> Result<PathBuf> {
        let staging = self.0.path("");
        // Unregistered first: once the staging directory has become the target, an interrupt
        // must not remove what it moved into place.
        if let Ok(mut stages) = UNCOMMITTED.lock() {
            stages.retain(|(s, _)| *s != staging);
        }
        self.0.commit().map_err(stage_error)
    }
}
