//! Writing an output directory so that a failed run leaves nothing behind, and a reused one
//! holds exactly one run's files.
//!
//! Files are written into a hidden staging directory beside the target. On success the
//! staging directory becomes the target: an existing target is moved aside first and removed
//! after, so no file of an earlier run survives. Only directories Umbra wrote (they hold the
//! marker file [`MARKER`]) or empty ones are ever replaced; any other existing directory is
//! refused before any work starts.

use anyhow::{Context, Result};
use std::fs;
use std::io::Write as _;
use std::path::{Path, PathBuf};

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

/// Whether an existing `dir` may be replaced: empty, or written by Umbra.
fn replaceable(dir: &Path) -> Result<bool> {
    if dir.join(MARKER).is_file() {
        return Ok(true);
    }
    let mut entries = fs::read_dir(dir).with_context(|| format!("cannot read {}", dir.display()))?;
    Ok(entries.next().is_none())
}

/// A bad-input error when the nearest existing ancestor of `--out target` is not a directory
/// (`--out afile/sub` with `afile` a regular file): nothing can be written below it.
pub fn refuse_file_ancestor(target: &Path) -> Result<()> {
    let parent = target.parent().unwrap_or(Path::new(""));
    if let Some(file) = parent.ancestors().find(|a| !a.as_os_str().is_empty() && a.exists()).filter(|a| !a.is_dir()) {
        return Err(crate::input::bad(format!(
            "--out {}: {} exists and is not a directory, so nothing can be written below it",
            target.display(),
            file.display()
        )));
    }
    Ok(())
}

/// A staging directory that becomes `target` on [`Staged::commit`] and vanishes otherwise.
pub struct Staged {
    target: PathBuf,
    staging: PathBuf,
    /// The topmost parent directory this run created, removed again if nothing is committed.
    created: Option<PathBuf>,
    committed: bool,
}

impl Staged {
    /// Starts staging files for `target`. An existing `target` must be a directory that is
    /// empty or that Umbra wrote; otherwise this is a bad-input error, before any work is done.
    pub fn new(target: &Path) -> Result<Self> {
        if target.exists() {
            if !target.is_dir() {
                return Err(crate::input::bad(format!("--out {}: exists and is not a directory", target.display())));
            }
            if !replaceable(target)? {
                return Err(crate::input::bad(format!(
                    "--out {}: the directory is not empty and was not written by umbra (no {MARKER} file); \
                     choose a new or empty directory: umbra replaces its output directory whole",
                    target.display()
                )));
            }
        }
        let parent = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        refuse_file_ancestor(target)?;
        let created =
            parent.ancestors().take_while(|a| !a.as_os_str().is_empty() && !a.exists()).last().map(Path::to_path_buf);
        fs::create_dir_all(&parent).with_context(|| format!("cannot create {}", parent.display()))?;
        let name = target.file_name().map_or("out".into(), |n| n.to_string_lossy().into_owned());
        let staging = parent.join(format!(".{name}.umbra-tmp-{}", std::process::id()));
        if staging.exists() {
            fs::remove_dir_all(&staging).ok();
        }
        fs::create_dir(&staging).with_context(|| format!("cannot create {}", staging.display()))?;
        fs::write(staging.join(MARKER), umbra::format::output_marker())
            .with_context(|| format!("cannot write {}", staging.display()))?;
        Ok(Self { target: target.to_path_buf(), staging, created, committed: false })
    }

    /// The path at which to write `name` before the commit.
    pub fn path(&self, name: &str) -> PathBuf {
        self.staging.join(name)
    }

    /// Writes a whole file into the staging directory, creating subdirectories.
    pub fn write(&self, name: &str, bytes: impl AsRef<[u8]>) -> Result<()> {
        let path = self.path(name);
        if let Some(dir) = path.parent() {
            fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
        }
        fs::write(&path, bytes).with_context(|| format!("cannot write {}", path.display()))
    }

    /// Makes the staging directory the target, replacing an earlier output directory whole.
    pub fn commit(mut self) -> Result<PathBuf> {
        let moved = |e: std::io::Error| anyhow::anyhow!("cannot move results to {}: {e}", self.target.display());
        if self.target.exists() {
            if !self.target.is_dir() || !replaceable(&self.target)? {
                anyhow::bail!(
                    "{} changed during the run and is no longer an umbra output directory; nothing written",
                    self.target.display()
                );
            }
            let old = self.staging.with_extension("umbra-old");
            fs::rename(&self.target, &old).map_err(moved)?;
            if let Err(e) = fs::rename(&self.staging, &self.target) {
                fs::rename(&old, &self.target).ok();
                return Err(moved(e));
            }
            fs::remove_dir_all(&old).ok();
        } else {
            fs::rename(&self.staging, &self.target).map_err(moved)?;
        }
        self.committed = true;
        Ok(self.target.clone())
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        if !self.committed {
            fs::remove_dir_all(&self.staging).ok();
            if let Some(dir) = &self.created {
                fs::remove_dir_all(dir).ok();
            }
        }
    }
}
