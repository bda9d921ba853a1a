//! Writing an output directory so that a failed run leaves nothing behind.
//!
//! Files are written into a hidden staging directory beside the target. On success, a new
//! target directory is created by renaming the staging directory; an existing one receives
//! each file by rename (replacing files of the same name, leaving others alone).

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

/// A staging directory that becomes `target` on [`Staged::commit`] and vanishes otherwise.
pub struct Staged {
    target: PathBuf,
    staging: PathBuf,
    /// The topmost parent directory this run created, removed again if nothing is committed.
    created: Option<PathBuf>,
    committed: bool,
}

impl Staged {
    /// Starts staging files for `target`.
    pub fn new(target: &Path) -> Result<Self> {
        let parent = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let created =
            parent.ancestors().take_while(|a| !a.as_os_str().is_empty() && !a.exists()).last().map(Path::to_path_buf);
        fs::create_dir_all(&parent).with_context(|| format!("cannot create {}", parent.display()))?;
        let name = target.file_name().map_or("out".into(), |n| n.to_string_lossy().into_owned());
        let staging = parent.join(format!(".{name}.umbra-tmp-{}", std::process::id()));
        if staging.exists() {
            fs::remove_dir_all(&staging).ok();
        }
        fs::create_dir(&staging).with_context(|| format!("cannot create {}", staging.display()))?;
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

    /// Moves the staged files into place.
    pub fn commit(mut self) -> Result<PathBuf> {
        if !self.target.exists() {
            fs::rename(&self.staging, &self.target)
                .with_context(|| format!("cannot move results to {}", self.target.display()))?;
        } else {
            if !self.target.is_dir() {
                anyhow::bail!("{} exists and is not a directory", self.target.display());
            }
            move_into(&self.staging, &self.target)?;
            fs::remove_dir_all(&self.staging).ok();
        }
        self.committed = true;
        Ok(self.target.clone())
    }
}

fn move_into(from: &Path, to: &Path) -> Result<()> {
    for entry in fs::read_dir(from).with_context(|| format!("cannot read {}", from.display()))? {
        let entry = entry?;
        let dest = to.join(entry.file_name());
        if entry.file_type()?.is_dir() && dest.is_dir() {
            move_into(&entry.path(), &dest)?;
        } else {
            fs::rename(entry.path(), &dest).with_context(|| format!("cannot move results to {}", dest.display()))?;
        }
    }
    Ok(())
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
