//! The message counters an agent keeps and logs, per interval and after its last interval,
//! and that the merge adds up into metrics.json's `messages` and team.csv.

use serde::{Deserialize, Serialize};

/// Datagrams and bytes an agent counted over some stretch of its run. The field names are the
/// keys of the agent's log records.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default)]
pub struct MessageCounts {
    /// Datagrams sent to teammates (before faults).
    pub sent: u64,
    /// Datagrams received from teammates that passed the checks.
    pub received: u64,
    /// Boundary states that came after their deadline.
    pub late: u64,
    /// Sequence numbers missing between a teammate's fresh frames (lost, dropped or overtaken
    /// on the way).
    pub lost: u64,
    /// Boundary states received again (repeats).
    pub duplicate: u64,
    /// Boundary states that differ from the first one received for the same interval.
    pub conflicting: u64,
    /// Boundary states for intervals long past (replays) or not yet gathered.
    pub stale: u64,
    /// Datagrams that were not one valid MAVLink 2 frame.
    pub garbage: u64,
    /// Valid frames without a signature.
    pub unsigned: u64,
    /// Signed frames whose signature is not the team key's.
    pub bad_signature: u64,
    /// Correctly signed frames seen before (timestamp not newer than the last of their
    /// stream), from an address that is not their sender's, or the agent's own.
    pub replay: u64,
    /// Correctly signed frames from outside the team, or messages it does not use.
    pub foreign: u64,
    /// Datagrams the injected faults dropped.
    pub dropped: u64,
    /// Bytes sent to teammates.
    pub bytes_team: u64,
    /// Bytes sent to the ground station.
    pub bytes_gcs: u64,
}

impl MessageCounts {
    /// Datagrams ignored: not valid, not signed with the key, replayed, foreign, or boundary
    /// states that were stale or conflicting.
    pub fn ignored(&self) -> u64 {
        self.garbage + self.unsigned + self.bad_signature + self.replay + self.foreign + self.stale + self.conflicting
    }

    /// The counts as the fields of a log record.
    pub fn to_json(&self) -> serde_json::Map<String, serde_json::Value> {
        match serde_json::to_value(self) {
            Ok(serde_json::Value::Object(map)) => map,
            _ => serde_json::Map::new(), // a struct of integers always serialises to an object
        }
    }
}

impl std::ops::AddAssign for MessageCounts {
    fn add_assign(&mut self, c: Self) {
        self.sent += c.sent;
        self.received += c.received;
        self.late += c.late;
        self.lost += c.lost;
        self.duplicate += c.duplicate;
        self.conflicting += c.conflicting;
        self.stale += c.stale;
        self.garbage += c.garbage;
        self.unsigned += c.unsigned;
        self.bad_signature += c.bad_signature;
        self.replay += c.replay;
        self.foreign += c.foreign;
        self.dropped += c.dropped;
        self.bytes_team += c.bytes_team;
        self.bytes_gcs += c.bytes_gcs;
    }
}

impl std::iter::Sum for MessageCounts {
    fn sum<I: Iterator<Item = Self>>(iter: I) -> Self {
        iter.fold(Self::default(), |mut a, c| {
            a += c;
            a
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_round_trip_through_a_log_record_and_add_field_by_field() {
        let a = MessageCounts { sent: 3, received: 2, garbage: 1, stale: 4, bytes_team: 100, ..Default::default() };
        let b = MessageCounts { sent: 1, conflicting: 2, replay: 5, bytes_gcs: 7, ..Default::default() };
        let mut record = serde_json::Map::new();
        record.insert("kind".into(), "end".into());
        record.extend(a.to_json());
        let back: MessageCounts = serde_json::from_value(serde_json::Value::Object(record)).unwrap();
        assert_eq!(back, a);
        let total: MessageCounts = [a, b].into_iter().sum();
        assert_eq!((total.sent, total.received, total.bytes_team, total.bytes_gcs), (4, 2, 100, 7));
        assert_eq!(total.ignored(), 1 + 4 + 2 + 5);
    }
}
