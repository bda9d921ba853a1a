//! Writing an output directory so that a failed run leaves nothing behind, and a reused one
//! holds exactly one run's files. The command line and the Python package both write through
//! [`Stage`].
//!
//! Files are written into a hidden staging directory beside the target,
//! `.NAME.umbra-tmp-PID`. On [`Stage::commit`] the staging directory becomes the target: an
//! existing target is first moved aside, then the staging directory is renamed to the target,
//! and the old one is removed, so no file of an earlier run survives. If that second rename
//! fails, the old directory is moved back, so the target is never lost. Only directories that
//! hold the marker file (Umbra wrote them) or empty ones are ever replaced; any other
//! existing target is refused by [`Stage::new`], before any work starts. A stage dropped
//! without a commit removes its staging directory and any parent directories it created.
//!
//! [`remove_stale`] removes the staging directories that a process killed outright left
//! behind. Standard library only.

#![deny(missing_docs)]

use std::fmt;
use std::fs;
use std::io;
use std::path::{Path, PathBuf};

/// The file that marks a directory as one a later run may replace.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Marker<'a> {
    /// Its file name, e.g. `.umbra-output`.
    pub name: &'a str,
    /// What it holds.
    pub contents: &'a str,
}

/// Why a directory cannot be staged or committed.
#[derive(Debug)]
#[non_exhaustive]
pub enum StageError {
    /// The target exists and is not a directory.
    NotADirectory {
        /// The target.
        target: PathBuf,
    },
    /// The target is a directory that is not empty and holds no marker.
    NotOurs {
        /// The target.
        target: PathBuf,
        /// The marker's file name.
        marker: String,
    },
    /// The nearest existing ancestor of the target is not a directory (`afile/sub` with `afile`
    /// a regular file): nothing can be written below it.
    FileAncestor {
        /// The target.
        target: PathBuf,
        /// That ancestor.
        file: PathBuf,
    },
    /// At the commit, the target is no longer a directory that may be replaced.
    Changed {
        /// The target.
        target: PathBuf,
    },
    /// A file or directory could not be read, created or written.
    Io {
        /// `read`, `create` or `write`.
        action: &'static str,
        /// Which.
        path: PathBuf,
        /// The cause.
        source: io::Error,
    },
    /// The staging directory could not be moved into place (an old target is back in place).
    Move {
        /// The target.
        target: PathBuf,
        /// The cause.
        source: io::Error,
    },
}

impl StageError {
    /// Whether this is the caller's bad input (a target that may not be used), found before
    /// any work, rather than a failure of the disk.
    pub fn is_bad_input(&self) -> bool {
        matches!(self, StageError::NotADirectory { .. } | StageError::NotOurs { .. } | StageError::FileAncestor { .. })
    }

    fn io(action: &'static str, path: &Path) -> impl FnOnce(io::Error) -> StageError {
        let path = path.to_path_buf();
        move |source| StageError::Io { action, path, source }
    }
}

impl fmt::Display for StageError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StageError::NotADirectory { target } => write!(f, "{}: exists and is not a directory", target.display()),
            StageError::NotOurs { target, marker } => write!(
                f,
                "{}: the directory is not empty and was not written by umbra (no {marker} file)",
                target.display()
            ),
            StageError::FileAncestor { target, file } => write!(
                f,
                "{}: {} exists and is not a directory, so nothing can be written below it",
                target.display(),
                file.display()
            ),
            StageError::Changed { target } => write!(
                f,
                "{} changed during the run and is no longer an umbra output directory; nothing written",
                target.display()
            ),
            StageError::Io { action, path, .. } => write!(f, "cannot {action} {}", path.display()),
            StageError::Move { target, .. } => write!(f, "cannot move results to {}", target.display()),
        }
    }
}

impl std::error::Error for StageError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            StageError::Io { source, .. } | StageError::Move { source, .. } => Some(source),
            _ => None,
        }
    }
}

/// Whether an existing directory may be replaced: it holds the marker, or it is empty.
pub fn replaceable(dir: &Path, marker: &str) -> Result<bool, StageError> {
    if dir.join(marker).is_file() {
        return Ok(true);
    }
    let mut entries = fs::read_dir(dir).map_err(StageError::io("read", dir))?;
    Ok(entries.next().is_none())
}

/// Refuses a target whose nearest existing ancestor is not a directory.
pub fn refuse_file_ancestor(target: &Path) -> Result<(), StageError> {
    let parent = target.parent().unwrap_or(Path::new(""));
    match parent.ancestors().find(|a| !a.as_os_str().is_empty() && a.exists()).filter(|a| !a.is_dir()) {
        Some(file) => Err(StageError::FileAncestor { target: target.to_path_buf(), file: file.to_path_buf() }),
        None => Ok(()),
    }
}

/// The directory that holds `target` (`.` for a bare name).
fn parent_of(target: &Path) -> &Path {
    match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// The start of the names of `target`'s staging directories: `.NAME.umbra-tmp-`.
fn staging_prefix(target: &Path) -> String {
    let name = target.file_name().map_or("out".into(), |n| n.to_string_lossy().into_owned());
    format!(".{name}.umbra-tmp-")
}

type Rename = fn(&Path, &Path) -> io::Result<()>;

/// A staging directory that becomes the target on [`Stage::commit`] and vanishes otherwise.
#[derive(Debug)]
pub struct Stage {
    target: PathBuf,
    staging: PathBuf,
    marker: String,
    /// The topmost parent directory this stage created, removed again if nothing is committed.
    created: Option<PathBuf>,
    committed: bool,
    /// `fs::rename`; tests put a failing one in its place.
    rename: Rename,
}

impl Stage {
    /// Starts staging files for `target`: checks it may be replaced (absent, an empty
    /// directory, or one holding `marker`), creates its parent directories and the staging
    /// directory, and writes the marker into it.
    pub fn new(target: &Path, marker: Marker<'_>) -> Result<Self, StageError> {
        if target.exists() {
            if !target.is_dir() {
                return Err(StageError::NotADirectory { target: target.to_path_buf() });
            }
            if !replaceable(target, marker.name)? {
                return Err(StageError::NotOurs { target: target.to_path_buf(), marker: marker.name.to_string() });
            }
        }
        let parent = parent_of(target).to_path_buf();
        refuse_file_ancestor(target)?;
        let created =
            parent.ancestors().take_while(|a| !a.as_os_str().is_empty() && !a.exists()).last().map(Path::to_path_buf);
        fs::create_dir_all(&parent).map_err(StageError::io("create", &parent))?;
        let staging = parent.join(format!("{}{}", staging_prefix(target), std::process::id()));
        if staging.exists() {
            fs::remove_dir_all(&staging).ok();
        }
        // From here on, dropping the stage cleans up whatever was made.
        let stage = Self {
            target: target.to_path_buf(),
            staging,
            marker: marker.name.to_string(),
            created,
            committed: false,
            rename: |from, to| fs::rename(from, to),
        };
        fs::create_dir(&stage.staging).map_err(StageError::io("create", &stage.staging))?;
        fs::write(stage.staging.join(marker.name), marker.contents).map_err(StageError::io("write", &stage.staging))?;
        Ok(stage)
    }

    /// The target.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// What dropping the stage uncommitted removes: the staging directory, then the topmost
    /// parent directory the stage created, if any. For a signal handler that must clean up
    /// without the stage itself.
    pub fn cleanup_paths(&self) -> Vec<PathBuf> {
        std::iter::once(self.staging.clone()).chain(self.created.clone()).collect()
    }

    /// The path at which to write `name` before the commit (`""`: the staging directory).
    pub fn path(&self, name: &str) -> PathBuf {
        self.staging.join(name)
    }

    /// Writes a whole file into the staging directory, creating subdirectories.
    pub fn write(&self, name: &str, bytes: impl AsRef<[u8]>) -> Result<(), StageError> {
        let path = self.path(name);
        if let Some(dir) = path.parent() {
            fs::create_dir_all(dir).map_err(StageError::io("create", dir))?;
        }
        fs::write(&path, bytes).map_err(StageError::io("write", &path))
    }

    /// Makes the staging directory the target, replacing an earlier output directory whole;
    /// if the staging directory cannot take its place, the earlier one is put back.
    pub fn commit(mut self) -> Result<PathBuf, StageError> {
        let moved = |source| StageError::Move { target: self.target.clone(), source };
        if self.target.exists() {
            if !self.target.is_dir() || !replaceable(&self.target, &self.marker)? {
                return Err(StageError::Changed { target: self.target.clone() });
            }
            let old = self.staging.with_extension("umbra-old");
            (self.rename)(&self.target, &old).map_err(moved)?;
            if let Err(e) = (self.rename)(&self.staging, &self.target) {
                fs::rename(&old, &self.target).ok();
                return Err(moved(e));
            }
            fs::remove_dir_all(&old).ok();
        } else {
            (self.rename)(&self.staging, &self.target).map_err(moved)?;
        }
        self.committed = true;
        Ok(self.target.clone())
    }

    #[cfg(test)]
    fn with_rename(mut self, rename: Rename) -> Self {
        self.rename = rename;
        self
    }
}

impl Drop for Stage {
    fn drop(&mut self) {
        if !self.committed {
            fs::remove_dir_all(&self.staging).ok();
            if let Some(dir) = &self.created {
                fs::remove_dir_all(dir).ok();
            }
        }
    }
}

/// Removes the staging directories into `target` of earlier processes that were killed
/// outright before they could remove them: those whose process is gone (Linux `/proc`; does
/// nothing elsewhere), and only if they hold `marker`. Returns how many it removed.
pub fn remove_stale(target: &Path, marker: &str) -> usize {
    if !Path::new("/proc/self").exists() || target.file_name().is_none() {
        return 0;
    }
    let prefix = staging_prefix(target);
    let mut removed = 0;
    for entry in fs::read_dir(parent_of(target)).into_iter().flatten().flatten() {
        let file = entry.file_name();
        let Some(pid) = file.to_string_lossy().strip_prefix(&prefix).and_then(|p| p.parse::<u32>().ok()) else {
            continue;
        };
        let dir = entry.path();
        if pid != std::process::id()
            && !Path::new(&format!("/proc/{pid}")).exists()
            && dir.join(marker).is_file()
            && fs::remove_dir_all(&dir).is_ok()
        {
            removed += 1;
        }
    }
    removed
}

#[cfg(test)]
mod tests {
    use super::*;

    const MARKER: Marker<'static> = Marker { name: ".umbra-output", contents: "written by a test\n" };

    /// A fresh directory under the system's temporary directory, removed when dropped.
    struct Scratch(PathBuf);

    impl Scratch {
        fn new(name: &str) -> Self {
            let dir = std::env::temp_dir().join(format!("umbra-stage-{name}-{}", std::process::id()));
            let _ = fs::remove_dir_all(&dir);
            fs::create_dir_all(&dir).unwrap();
            Scratch(dir)
        }
    }

    impl Drop for Scratch {
        fn drop(&mut self) {
            let _ = fs::remove_dir_all(&self.0);
        }
    }

    /// The sorted names in `dir`.
    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> =
            fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
        v.sort();
        v
    }

    #[test]
    fn a_commit_replaces_an_earlier_output_whole() {
        let s = Scratch::new("replace");
        let out = s.0.join("out");
        let first = Stage::new(&out, MARKER).unwrap();
        first.write("a.csv", "1").unwrap();
        first.write("sub/b.csv", "2").unwrap();
        assert!(!out.exists(), "nothing is in place before the commit");
        assert_eq!(first.commit().unwrap(), out);
        assert_eq!(names(&out), [".umbra-output", "a.csv", "sub"]);
        assert_eq!(fs::read_to_string(out.join(".umbra-output")).unwrap(), MARKER.contents);
        let second = Stage::new(&out, MARKER).unwrap();
        second.write("c.csv", "3").unwrap();
        second.commit().unwrap();
        assert_eq!(names(&out), [".umbra-output", "c.csv"]);
        assert_eq!(names(&s.0), ["out"], "no staging or old directory is left beside it");
    }

    #[test]
    fn a_failing_second_rename_puts_the_old_directory_back() {
        let s = Scratch::new("restore");
        let out = s.0.join("out");
        let first = Stage::new(&out, MARKER).unwrap();
        first.write("old.csv", "kept").unwrap();
        first.commit().unwrap();
        // The first rename (target → old) succeeds; the second (staging → target) fails.
        fn fail_into_target(from: &Path, to: &Path) -> io::Result<()> {
            if from.file_name().is_some_and(|n| n.to_string_lossy().contains("umbra-tmp")) {
                return Err(io::Error::other("simulated failure"));
            }
            fs::rename(from, to)
        }
        let second = Stage::new(&out, MARKER).unwrap().with_rename(fail_into_target);
        second.write("new.csv", "lost").unwrap();
        let e = second.commit().unwrap_err();
        assert!(matches!(e, StageError::Move { .. }), "{e:?}");
        assert!(!e.is_bad_input());
        assert_eq!(e.to_string(), format!("cannot move results to {}", out.display()));
        assert_eq!(std::error::Error::source(&e).unwrap().to_string(), "simulated failure");
        assert_eq!(fs::read_to_string(out.join("old.csv")).unwrap(), "kept");
        assert!(!out.join("new.csv").exists());
        assert_eq!(names(&s.0), ["out"], "the failed stage left nothing beside the target");
    }

    #[test]
    fn a_failing_first_rename_leaves_the_target_alone() {
        let s = Scratch::new("first");
        let out = s.0.join("out");
        Stage::new(&out, MARKER).unwrap().commit().unwrap();
        fs::write(out.join("old.csv"), "kept").unwrap();
        let stage = Stage::new(&out, MARKER).unwrap().with_rename(|_, _| Err(io::Error::other("no")));
        assert!(matches!(stage.commit(), Err(StageError::Move { .. })));
        assert_eq!(names(&out), [".umbra-output", "old.csv"]);
        assert_eq!(names(&s.0), ["out"]);
    }

    #[test]
    fn foreign_directories_files_and_file_ancestors_are_refused_before_any_work() {
        let s = Scratch::new("refuse");
        let foreign = s.0.join("mine");
        fs::create_dir(&foreign).unwrap();
        fs::write(foreign.join("notes.txt"), "keep").unwrap();
        let e = Stage::new(&foreign, MARKER).unwrap_err();
        assert!(matches!(e, StageError::NotOurs { .. }) && e.is_bad_input(), "{e:?}");
        let file = foreign.join("notes.txt");
        assert!(matches!(Stage::new(&file, MARKER), Err(StageError::NotADirectory { .. })));
        let below = file.join("deeper/out");
        let e = Stage::new(&below, MARKER).unwrap_err();
        assert!(matches!(&e, StageError::FileAncestor { file: f, .. } if *f == file), "{e:?}");
        assert_eq!(names(&foreign), ["notes.txt"]);
        assert_eq!(names(&s.0), ["mine"]);
        // An empty directory may be replaced.
        let empty = s.0.join("empty");
        fs::create_dir(&empty).unwrap();
        Stage::new(&empty, MARKER).unwrap().commit().unwrap();
        assert_eq!(names(&empty), [".umbra-output"]);
    }

    #[test]
    fn an_uncommitted_stage_removes_what_it_created() {
        let s = Scratch::new("drop");
        let out = s.0.join("a/b/out");
        let stage = Stage::new(&out, MARKER).unwrap();
        stage.write("x.csv", "1").unwrap();
        assert!(stage.path("").is_dir());
        drop(stage);
        assert_eq!(names(&s.0), Vec::<String>::new(), "the created parents a/b are gone too");
    }

    #[test]
    fn a_target_changed_during_the_run_is_not_replaced() {
        let s = Scratch::new("changed");
        let out = s.0.join("out");
        let stage = Stage::new(&out, MARKER).unwrap();
        fs::create_dir(&out).unwrap();
        fs::write(out.join("theirs.txt"), "keep").unwrap();
        let e = stage.commit().unwrap_err();
        assert!(matches!(e, StageError::Changed { .. }) && !e.is_bad_input(), "{e:?}");
        assert_eq!(names(&out), ["theirs.txt"]);
        assert_eq!(names(&s.0), ["out"]);
    }

    #[test]
    fn stale_staging_of_dead_processes_is_removed_and_nothing_else() {
        if !Path::new("/proc/self").exists() {
            return; // the rule needs /proc: it does nothing elsewhere
        }
        let s = Scratch::new("stale");
        let out = s.0.join("team");
        let mut dead = std::process::Command::new("true").spawn().unwrap();
        let dead_pid = dead.id();
        dead.wait().unwrap();
        let make = |name: String, marked: bool| {
            let d = s.0.join(name);
            fs::create_dir(&d).unwrap();
            if marked {
                fs::write(d.join(MARKER.name), MARKER.contents).unwrap();
            }
            d
        };
        let stale = make(format!(".team.umbra-tmp-{dead_pid}"), true);
        let live = make(format!(".team.umbra-tmp-{}", std::process::id()), true);
        let another_target = make(format!(".other.umbra-tmp-{dead_pid}"), true);
        let not_a_pid = make(format!(".team.umbra-tmp-x{dead_pid}"), true);
        assert_eq!(remove_stale(&out, MARKER.name), 1);
        assert!(!stale.exists());
        assert!(live.is_dir() && another_target.is_dir() && not_a_pid.is_dir());
        // A dead process's directory without the marker is not Umbra's: left alone.
        let unmarked = make(format!(".team.umbra-tmp-{dead_pid}"), false);
        assert_eq!(remove_stale(&out, MARKER.name), 0);
        assert!(unmarked.is_dir());
    }
}
