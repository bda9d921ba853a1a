//! Seeded loss, delay and jitter on an agent's links to its teammates, in its send path.
//!
//! Every datagram to every teammate is dropped with probability `loss`; the others leave after
//! `delay` + a uniform draw in [−`jitter`, `jitter`] (at least 0), so with jitter they may
//! overtake each other. Draws come from a ChaCha8 stream of the fault seed and the sender's
//! index. The ground-station link is not faulted: it only observes.

use crate::error::TeamError;
use rand::{RngExt, SeedableRng};
use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::net::SocketAddr;
use std::time::{Duration, Instant};

/// The faults of every link.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FaultConfig {
    /// Probability that a datagram is lost.
    pub loss: f64,
    /// Delay of every datagram, ms (wall clock).
    pub delay_ms: f64,
    /// Half-width of the uniform jitter around the delay, ms.
    pub jitter_ms: f64,
    /// Seed of the draws.
    pub seed: u64,
}

impl FaultConfig {
    /// Checks the figures; the error names the option.
    pub fn validate(&self) -> Result<(), TeamError> {
        if !(0.0..=1.0).contains(&self.loss) {
            return Err(TeamError::Input(format!("--loss: a probability in [0, 1], got {}", self.loss)));
        }
        for (flag, v) in [("--delay-ms", self.delay_ms), ("--jitter-ms", self.jitter_ms)] {
            if !(v.is_finite() && (0.0..=3_600_000.0).contains(&v)) {
                return Err(TeamError::Input(format!("{flag}: milliseconds in [0, 3600000], got {v}")));
            }
        }
        Ok(())
    }
}

/// A datagram waiting: departure time, order of queueing, destination, bytes.
type Queued = Reverse<(Instant, u64, SocketAddr, Vec<u8>)>;

/// Datagrams waiting for their (delayed) departure.
pub struct Outbox {
    faults: FaultConfig,
    rng: rand::rngs::ChaCha8Rng,
    queue: BinaryHeap<Queued>,
    order: u64,
    /// Datagrams the faults dropped.
    pub dropped: u64,
}

impl Outbox {
    /// The outbox of agent `index`.
    pub fn new(faults: FaultConfig, index: usize) -> Self {
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(faults.seed);
        rng.set_stream(index as u64);
        Self { faults, rng, queue: BinaryHeap::new(), order: 0, dropped: 0 }
    }

    /// Queues `bytes` for `to` through the faults; returns false when it is dropped.
    pub fn push(&mut self, now: Instant, to: SocketAddr, bytes: Vec<u8>) -> bool {
        // The same draws whatever the settings, so that one seed gives one pattern.
        let (lost, jitter) = (self.rng.random::<f64>() < self.faults.loss, self.rng.random::<f64>() * 2.0 - 1.0);
        if lost {
            self.dropped += 1;
            return false;
        }
        let ms = (self.faults.delay_ms + jitter * self.faults.jitter_ms).max(0.0);
        self.order += 1;
        self.queue.push(Reverse((now + Duration::from_secs_f64(ms / 1e3), self.order, to, bytes)));
        true
    }

    /// The datagrams due by `now`, in departure order.
    pub fn due(&mut self, now: Instant) -> Vec<(SocketAddr, Vec<u8>)> {
        let mut out = Vec::new();
        while self.queue.peek().is_some_and(|Reverse((t, ..))| *t <= now) {
            if let Some(Reverse((_, _, to, b))) = self.queue.pop() {
                out.push((to, b));
            }
        }
        out
    }

    /// When the next datagram is due.
    pub fn next_due(&self) -> Option<Instant> {
        self.queue.peek().map(|Reverse((t, ..))| *t)
    }

    /// Datagrams queued.
    pub fn len(&self) -> usize {
        self.queue.len()
    }

    /// Whether none is queued.
    pub fn is_empty(&self) -> bool {
        self.queue.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn loss_and_delay_follow_their_settings() {
        let to: SocketAddr = "127.0.0.1:9".parse().unwrap();
        let t0 = Instant::now();
        let mut o = Outbox::new(FaultConfig { loss: 0.3, delay_ms: 10.0, jitter_ms: 4.0, seed: 7 }, 2);
        let kept = (0..20_000).filter(|_| o.push(t0, to, vec![1])).count();
        // 14 000 expected; the binomial σ is 65.
        assert!((13_700..=14_300).contains(&kept), "{kept}");
        assert!(o.due(t0 + Duration::from_millis(5)).is_empty());
        assert_eq!(o.due(t0 + Duration::from_millis(15)).len(), kept);
        // The same seed and index give the same pattern.
        let pattern = |seed| {
            let mut o = Outbox::new(FaultConfig { loss: 0.5, seed, ..Default::default() }, 0);
            (0..64).map(|_| o.push(t0, to, vec![])).collect::<Vec<_>>()
        };
        assert_eq!(pattern(1), pattern(1));
        assert_ne!(pattern(1), pattern(2));
    }
}
