//! Random streams: every stochastic step draws from its own ChaCha8 stream.
//!
//! The generator is ChaCha8 (`rand::rngs::ChaCha8Rng`), keyed by the run's seed through
//! `seed_from_u64`. Each use gets its own 64-bit stream number,
//! `purpose << 56 | interval << 24 | index`, so that trees of different UAVs, different
//! intervals and different purposes never share numbers, and results do not depend on the
//! order in which threads run.

use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;

/// The generator every stochastic part of Umbra uses.
pub type UmbraRng = ChaCha8Rng;

/// What a stream is used for; part of its stream number.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
#[non_exhaustive]
pub enum Purpose {
    /// Samples that grow one UAV's tree.
    Tree = 1,
    /// Choosing one UAV's candidate paths.
    Selection = 2,
    /// Drawing combinations of paths.
    Combination = 3,
    /// Controls of the random-flight planner.
    RandomFlight = 4,
    /// Disturbances and noise when flying a plan.
    Execution = 5,
    /// Anything a planner needs beyond the above.
    Other = 6,
    /// Rician fading draws of the evaluator's decoded fraction.
    Fading = 7,
    /// Headings and climbs of the random-walk planner.
    RandomWalk = 8,
    /// Which UAVs fly each plan when adoption is partial
    /// (`experiment::adoption::fly_adopting`).
    Adoption = 9,
    /// Node places and depots of a generated wide-area scenario
    /// (`experiment::wide_area`).
    Generate = 10,
}

/// The streams of one run: a seed, from which [`Streams::rng`] derives each stream.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Streams {
    /// The run's seed.
    pub seed: u64,
}

impl Streams {
    /// The streams of a run with this seed.
    pub fn new(seed: u64) -> Self {
        Self { seed }
    }

    /// A fresh generator for (`purpose`, `interval`, `index`), where index is usually a UAV.
    ///
    /// Intervals are taken modulo 2^32 and indices modulo 2^24; scenario limits keep both
    /// within range.
    pub fn rng(&self, purpose: Purpose, interval: usize, index: usize) -> UmbraRng {
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        rng.set_stream(
            ((purpose as u64) << 56) | (((interval as u64) & 0xffff_ffff) << 24) | ((index as u64) & 0xff_ffff),
        );
        rng
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    #[test]
    fn streams_differ_and_repeat() {
        let s = Streams::new(42);
        let a = s.rng(Purpose::Tree, 0, 0).next_u64();
        assert_eq!(a, s.rng(Purpose::Tree, 0, 0).next_u64());
        assert_ne!(a, s.rng(Purpose::Tree, 0, 1).next_u64());
        assert_ne!(a, s.rng(Purpose::Tree, 1, 0).next_u64());
        assert_ne!(a, s.rng(Purpose::Selection, 0, 0).next_u64());
        assert_ne!(a, Streams::new(43).rng(Purpose::Tree, 0, 0).next_u64());
    }
}
