//! Shards: the K-th of N disjoint slices of an experiment's runs, for job arrays.
//!
//! Shard K of N (1-based) holds runs ⌊(K − 1)·R/N⌋ .. ⌊K·R/N⌋ of every planner (and, in a
//! sweep, of every point), so the N slices cover runs 0..R once each. Run r keeps its seed
//! `scenario seed + r` wherever it runs, so merging the shards' rows in (planner, run) order
//! gives exactly the unsharded experiment's (`format::shard::merge`).

use std::fmt;
use std::ops::Range;
use std::str::FromStr;

/// Shard `index` of `count` (1 ≤ index ≤ count), made only by [`Shard::new`] (or parsed, or
/// from Slurm), so that its runs never leave 0..R and no count is 0.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Shard {
    index: usize,
    count: usize,
}

/// Why a shard could not be made, or does not fit an experiment.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum ShardError {
    /// K/N with N = 0, K = 0 or K > N.
    #[error("shard {index}/{count}: expected K/N with 1 ≤ K ≤ N")]
    OutOfRange {
        /// K given.
        index: usize,
        /// N given.
        count: usize,
    },
    /// Text that is not K/N.
    #[error("`{text}` is not K/N (e.g. 2/4) or auto")]
    Syntax {
        /// The text given.
        text: String,
    },
    /// A Slurm variable that `--shard auto` needs is not set.
    #[error("{name} is not set: --shard auto runs inside a Slurm job array (sbatch --array)")]
    SlurmUnset {
        /// The variable.
        name: String,
    },
    /// A Slurm variable that is not a whole number.
    #[error("{name} = `{value}` is not a whole number")]
    SlurmNotNumber {
        /// The variable.
        name: String,
        /// Its value.
        value: String,
    },
    /// A task ID that is not MIN + k·STEP.
    #[error(
        "SLURM_ARRAY_TASK_ID = {id} is not MIN + k·STEP (MIN = {min}, STEP = {step}); use an array such as --array=0-{}",
        count.saturating_sub(1)
    )]
    SlurmStep {
        /// SLURM_ARRAY_TASK_ID.
        id: usize,
        /// SLURM_ARRAY_TASK_MIN.
        min: usize,
        /// SLURM_ARRAY_TASK_STEP.
        step: usize,
        /// SLURM_ARRAY_TASK_COUNT.
        count: usize,
    },
    /// A Slurm task whose K/N is out of range.
    #[error(
        "shard {index}/{count}: expected K/N with 1 ≤ K ≤ N (from SLURM_ARRAY_TASK_ID = {id}, SLURM_ARRAY_TASK_COUNT = {count})"
    )]
    SlurmOutOfRange {
        /// K derived from the task ID.
        index: usize,
        /// N, SLURM_ARRAY_TASK_COUNT.
        count: usize,
        /// SLURM_ARRAY_TASK_ID.
        id: usize,
    },
    /// More shards than runs: some shard would hold none.
    #[error("shard {shard}: {} shards of {runs} runs would leave some empty; use at most {runs} shards", shard.count)]
    TooMany {
        /// The shard.
        shard: Shard,
        /// The experiment's runs.
        runs: usize,
    },
}

impl Shard {
    /// The whole experiment: shard 1 of 1.
    pub const WHOLE: Shard = Shard { index: 1, count: 1 };

    /// Shard `index` of `count`; both from 1, index at most count
    /// ([`ShardError::OutOfRange`] otherwise).
    pub fn new(index: usize, count: usize) -> Result<Self, ShardError> {
        if count == 0 || index == 0 || index > count {
            return Err(ShardError::OutOfRange { index, count });
        }
        Ok(Self { index, count })
    }

    /// K, from 1.
    pub fn index(&self) -> usize {
        self.index
    }

    /// N, at least 1.
    pub fn count(&self) -> usize {
        self.count
    }

    /// The shard of a Slurm job-array task, from the values of `SLURM_ARRAY_TASK_ID`,
    /// `SLURM_ARRAY_TASK_COUNT`, and (optional) `SLURM_ARRAY_TASK_MIN` (default 0) and
    /// `SLURM_ARRAY_TASK_STEP` (default 1), as `var` returns them: K = (ID − MIN)/STEP + 1,
    /// N = COUNT. So `--array=0-3` and `--array=1-4` both give shards 1/4 … 4/4.
    pub fn from_slurm(var: impl Fn(&str) -> Option<String>) -> Result<Self, ShardError> {
        let read = |name: &str, default: Option<usize>| -> Result<usize, ShardError> {
            match var(name) {
                Some(v) => v
                    .trim()
                    .parse::<usize>()
                    .map_err(|_| ShardError::SlurmNotNumber { name: name.to_string(), value: v.clone() }),
                None => default.ok_or_else(|| ShardError::SlurmUnset { name: name.to_string() }),
            }
        };
        let (id, count) = (read("SLURM_ARRAY_TASK_ID", None)?, read("SLURM_ARRAY_TASK_COUNT", None)?);
        let (min, step) = (read("SLURM_ARRAY_TASK_MIN", Some(0))?, read("SLURM_ARRAY_TASK_STEP", Some(1))?.max(1));
        if id < min || (id - min) % step != 0 {
            return Err(ShardError::SlurmStep { id, min, step, count });
        }
        let index = (id - min) / step + 1;
        Self::new(index, count).map_err(|_| ShardError::SlurmOutOfRange { index, count, id })
    }

    /// The run indices of this shard among `runs` runs: within 0..`runs`, since 1 ≤ K ≤ N.
    pub fn runs(&self, runs: usize) -> Range<usize> {
        let at = |k: usize| (k as u128 * runs as u128 / self.count as u128) as usize;
        at(self.index - 1)..at(self.index)
    }

    /// Whether every shard of this count holds at least one of `runs` runs.
    pub fn fits(&self, runs: usize) -> Result<(), ShardError> {
        if self.count > runs {
            return Err(ShardError::TooMany { shard: *self, runs });
        }
        Ok(())
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Shard {
    type Err = ShardError;

    /// `K/N`, e.g. `2/4`.
    fn from_str(s: &str) -> Result<Self, ShardError> {
        let parse = |t: &str| t.trim().parse::<usize>().ok();
        match s.split_once('/').map(|(k, n)| (parse(k), parse(n))) {
            Some((Some(k), Some(n))) => Self::new(k, n),
            _ => Err(ShardError::Syntax { text: s.to_string() }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slices_cover_every_run_once() {
        for runs in 1..40 {
            for count in 1..=runs.min(9) {
                let mut next = 0;
                for index in 1..=count {
                    let r = Shard::new(index, count).unwrap().runs(runs);
                    assert_eq!(r.start, next, "runs {runs}, shard {index}/{count}");
                    assert!(!r.is_empty());
                    next = r.end;
                }
                assert_eq!(next, runs);
            }
        }
        // 10 runs in 4 shards: ⌊10k/4⌋ = 0, 2, 5, 7, 10.
        let sizes: Vec<_> = (1..=4).map(|k| Shard::new(k, 4).unwrap().runs(10)).collect();
        assert_eq!(sizes, vec![0..2, 2..5, 5..7, 7..10]);
        assert!(Shard::new(4, 4).unwrap().fits(3).is_err());
    }

    #[test]
    fn parses_and_refuses() {
        assert_eq!("2/4".parse::<Shard>().unwrap(), Shard { index: 2, count: 4 });
        for (bad, k, n) in [("0/4", 0, 4), ("5/4", 5, 4), ("1/0", 1, 0), ("0/0", 0, 0)] {
            assert_eq!(bad.parse::<Shard>(), Err(ShardError::OutOfRange { index: k, count: n }), "{bad}");
        }
        for bad in ["2", "a/b", "1/2/3", ""] {
            assert_eq!(bad.parse::<Shard>(), Err(ShardError::Syntax { text: bad.into() }), "{bad}");
        }
        assert_eq!(
            "5/2".parse::<Shard>().unwrap_err().to_string(),
            "shard 5/2: expected K/N with 1 ≤ K ≤ N",
            "the message the CLI prints"
        );
        let four = Shard::new(4, 4).unwrap();
        assert_eq!((four.index(), four.count()), (4, 4));
        assert_eq!(four.fits(3), Err(ShardError::TooMany { shard: four, runs: 3 }));
        assert_eq!(
            four.fits(3).unwrap_err().to_string(),
            "shard 4/4: 4 shards of 3 runs would leave some empty; use at most 3 shards"
        );
    }

    #[test]
    fn slurm_arrays_from_zero_one_or_with_a_step() {
        let env = |pairs: &'static [(&'static str, &'static str)]| {
            move |k: &str| pairs.iter().find(|(n, _)| *n == k).map(|(_, v)| v.to_string())
        };
        let s = Shard::from_slurm(env(&[("SLURM_ARRAY_TASK_ID", "0"), ("SLURM_ARRAY_TASK_COUNT", "4")])).unwrap();
        assert_eq!(s, Shard { index: 1, count: 4 });
        let s = Shard::from_slurm(env(&[
            ("SLURM_ARRAY_TASK_ID", "4"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
        ]))
        .unwrap();
        assert_eq!(s, Shard { index: 4, count: 4 });
        let s = Shard::from_slurm(env(&[
            ("SLURM_ARRAY_TASK_ID", "12"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
            ("SLURM_ARRAY_TASK_MIN", "0"),
            ("SLURM_ARRAY_TASK_STEP", "4"),
        ]))
        .unwrap();
        assert_eq!(s, Shard { index: 4, count: 4 });
        let e = Shard::from_slurm(env(&[("SLURM_ARRAY_TASK_COUNT", "4")])).unwrap_err();
        assert_eq!(e, ShardError::SlurmUnset { name: "SLURM_ARRAY_TASK_ID".into() });
        assert!(e.to_string().contains("SLURM_ARRAY_TASK_ID is not set"), "{e}");
        let e = Shard::from_slurm(env(&[("SLURM_ARRAY_TASK_ID", "4"), ("SLURM_ARRAY_TASK_COUNT", "4")])).unwrap_err();
        assert_eq!(e, ShardError::SlurmOutOfRange { index: 5, count: 4, id: 4 });
        assert_eq!(
            e.to_string(),
            "shard 5/4: expected K/N with 1 ≤ K ≤ N (from SLURM_ARRAY_TASK_ID = 4, SLURM_ARRAY_TASK_COUNT = 4)"
        );
        let e = Shard::from_slurm(env(&[("SLURM_ARRAY_TASK_ID", "x"), ("SLURM_ARRAY_TASK_COUNT", "4")])).unwrap_err();
        assert_eq!(e, ShardError::SlurmNotNumber { name: "SLURM_ARRAY_TASK_ID".into(), value: "x".into() });
        assert!(e.to_string().contains("not a whole number"), "{e}");
        let e = Shard::from_slurm(env(&[("SLURM_ARRAY_TASK_ID", "0"), ("SLURM_ARRAY_TASK_COUNT", "0")])).unwrap_err();
        assert_eq!(e, ShardError::SlurmOutOfRange { index: 1, count: 0, id: 0 });
        let e = Shard::from_slurm(env(&[
            ("SLURM_ARRAY_TASK_ID", "3"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
            ("SLURM_ARRAY_TASK_STEP", "2"),
        ]))
        .unwrap_err();
        assert_eq!(e, ShardError::SlurmStep { id: 3, min: 0, step: 2, count: 4 });
    }
}
