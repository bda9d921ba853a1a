//! MAVLink 2 message signing on the team's links, as the MAVLink message-signing specification
//! defines it: a signed frame carries a link id, a 48-bit timestamp (10 µs units since
//! 1 January 2015 GMT, increasing on every frame of a link) and the first 48 bits of
//! SHA-256(key ‖ frame ‖ link id ‖ timestamp). Signing and the hash are the `mavlink` crate's
//! (`SigningData`, `MAVLinkV2MessageRaw::calculate_signature`); the check of a received frame is
//! done here, so that each rejection is counted by its kind (unsigned, wrong key, replay).
//!
//! One 32-byte key per mission, shared by every agent (and by a ground station that checks
//! signatures). docs/team.md has the threat model.

use crate::error::TeamError;
use mavlink::dialects::common::MavMessage;
use mavlink::{MAVLinkV2MessageRaw, MavHeader, SigningConfig, SigningData};
use std::collections::HashMap;
use std::path::Path;
use std::time::{SystemTime, UNIX_EPOCH};

/// Bytes of a key.
pub const KEY_LEN: usize = 32;
/// 1 January 2015 GMT, s since the Unix epoch: the signing timestamps' origin.
const SIGNING_EPOCH_UNIX_S: u64 = 1_420_070_400;

/// A mission's signing key. Its `Debug` form does not show it.
#[derive(Clone, PartialEq, Eq)]
pub struct Key([u8; KEY_LEN]);

impl std::fmt::Debug for Key {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Key(…)")
    }
}

impl Key {
    /// A fresh key from the operating system's random source. This is key material, not a
    /// simulation draw: it must be unpredictable, so it is exempt from the rule that every
    /// stochastic step takes a seeded stream (nothing planned or flown depends on it).
    pub fn random() -> Result<Self, TeamError> {
        let mut k = [0u8; KEY_LEN];
        getrandom::fill(&mut k).map_err(TeamError::Random)?;
        Ok(Key(k))
    }

    /// A key of these bytes.
    pub fn from_bytes(bytes: [u8; KEY_LEN]) -> Self {
        Key(bytes)
    }

    /// Its bytes (what pymavlink's `setup_signing` takes).
    pub fn bytes(&self) -> &[u8; KEY_LEN] {
        &self.0
    }

    /// 64 lowercase hex digits.
    pub fn to_hex(&self) -> String {
        self.0.iter().map(|b| format!("{b:02x}")).collect()
    }

    /// Reads 64 hex digits; `None` for anything else.
    pub fn from_hex(text: &str) -> Option<Self> {
        let t = text.as_bytes();
        if t.len() != 2 * KEY_LEN || !t.iter().all(u8::is_ascii_hexdigit) {
            return None;
        }
        let mut k = [0u8; KEY_LEN];
        for (i, b) in k.iter_mut().enumerate() {
            *b = u8::from_str_radix(std::str::from_utf8(&t[2 * i..2 * i + 2]).ok()?, 16).ok()?;
        }
        Some(Key(k))
    }

    /// Reads a key file: 64 hex digits (surrounding white space ignored) or exactly 32 raw
    /// bytes. The file must not be readable or writable by anyone but its owner (mode 0600 or
    /// stricter), as ssh requires of private keys.
    pub fn read_file(path: &Path) -> Result<Self, TeamError> {
        let bad = |message: String| TeamError::Key { path: path.to_path_buf(), message };
        let bytes = std::fs::read(path).map_err(|e| bad(format!("cannot read: {e}")))?;
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt as _;
            let mode = std::fs::metadata(path).map_err(|e| bad(format!("cannot read: {e}")))?.permissions().mode();
            if mode & 0o077 != 0 {
                return Err(bad(format!(
                    "a signing key must be private to its owner, but its mode is {:04o}: chmod 600 it",
                    mode & 0o7777
                )));
            }
        }
        if let Ok(bytes) = <[u8; KEY_LEN]>::try_from(bytes.as_slice()) {
            return Ok(Key(bytes));
        }
        std::str::from_utf8(&bytes)
            .ok()
            .and_then(|t| Key::from_hex(t.trim()))
            .ok_or_else(|| bad(format!("expected 64 hex digits or {KEY_LEN} bytes, got {} bytes", bytes.len())))
    }
}

impl serde::Serialize for Key {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.to_hex())
    }
}

impl<'de> serde::Deserialize<'de> for Key {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let text = String::deserialize(d)?;
        Key::from_hex(&text).ok_or_else(|| serde::de::Error::custom("a key: 64 hex digits"))
    }
}

/// A signing timestamp: 10 µs units since 1 January 2015 GMT.
pub fn timestamp_of_unix_ms(unix_ms: u64) -> u64 {
    unix_ms.saturating_sub(SIGNING_EPOCH_UNIX_S * 1000) * 100
}

/// The signing timestamp of now.
pub fn timestamp_now() -> u64 {
    timestamp_of_unix_ms(SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_millis() as u64))
}

/// Signs outgoing frames: the crate's `SigningData` keeps the link's timestamp increasing.
pub struct Signer(SigningData);

impl std::fmt::Debug for Signer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Signer(…)")
    }
}

impl Signer {
    /// Signs with `key` on link `link_id`.
    pub fn new(key: &Key, link_id: u8) -> Self {
        Signer(SigningData::from_config(SigningConfig::new(key.0, link_id, true, false)))
    }

    /// One signed MAVLink 2 frame.
    pub fn frame(&self, header: MavHeader, msg: &MavMessage) -> Vec<u8> {
        let mut out = Vec::with_capacity(80);
        // Writing into a Vec cannot fail.
        let _ = mavlink::write_v2_msg_signed(&mut out, header, msg, Some(&self.0));
        out
    }
}

/// Whether `frame`'s signature is `key`'s (nothing else is checked).
pub fn signed_with(key: &Key, frame: &MAVLinkV2MessageRaw) -> bool {
    let mut expected = [0u8; mavlink::consts::v2::SIGNATURE_VALUE_SIZE];
    frame.calculate_signature(&key.0, &mut expected);
    // Not constant-time: a receiver answers nothing, so timing tells a sender nothing.
    expected == frame.signature_value()
}

/// A signing stream: (link id, system id, component id).
pub type Stream = (u8, u32, u8);

/// The last timestamp accepted from each stream, for the replay rule.
#[derive(Clone, Debug)]
pub struct StreamClock {
    last: HashMap<Stream, u64>,
    not_before: u64,
}

impl StreamClock {
    /// A clock that takes a stream's first frame only if it is not older than `not_before`
    /// (a signing timestamp): so a recording from before the mission cannot open a stream.
    pub fn new(not_before: u64) -> Self {
        Self { last: HashMap::new(), not_before }
    }

    /// Takes an authenticated frame's timestamp: true, and remembered, when it is newer than
    /// the last from its stream (its first: not older than the mission); false for a replay.
    pub fn fresh(&mut self, stream: Stream, timestamp: u64) -> bool {
        let fresh = match self.last.get(&stream) {
            Some(&last) => timestamp > last,
            None => timestamp >= self.not_before,
        };
        if fresh {
            self.last.insert(stream, timestamp);
        }
        fresh
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::protocol::heartbeat;

    fn raw(bytes: &[u8]) -> MAVLinkV2MessageRaw {
        let mut buf = [0u8; mavlink::consts::MAX_FRAME_SIZE];
        buf[..bytes.len()].copy_from_slice(bytes);
        MAVLinkV2MessageRaw::from_bytes_unparsed(buf)
    }

    #[test]
    fn frames_verify_with_their_key_only_and_timestamps_increase() {
        let key = Key::from_bytes([7; KEY_LEN]);
        let signer = Signer::new(&key, 3);
        let header = MavHeader { system_id: 2, component_id: 191, sequence: 5 };
        let before = timestamp_now();
        let (a, b) = (signer.frame(header, &heartbeat()), signer.frame(header, &heartbeat()));
        // The signed layout: flags 0x01, 13 signature bytes after the checksum.
        assert_eq!(a[2], 0x01);
        assert_eq!(a.len(), 12 + usize::from(a[1]) + 13);
        let (ra, rb) = (raw(&a), raw(&b));
        assert_eq!(ra.signature_link_id(), 3);
        assert!(ra.signature_timestamp() >= before && rb.signature_timestamp() > ra.signature_timestamp());
        assert!(signed_with(&key, &ra) && signed_with(&key, &rb));
        assert!(!signed_with(&Key::from_bytes([8; KEY_LEN]), &ra));
        // Any changed byte of the signed part breaks the signature.
        for i in 1..a.len() - 6 {
            let mut c = a.clone();
            c[i] ^= 0x10;
            assert!(!signed_with(&key, &raw(&c)), "byte {i}");
        }
    }

    #[test]
    fn a_stream_takes_only_newer_timestamps() {
        let mut clock = StreamClock::new(1000);
        assert!(!clock.fresh((0, 1, 191), 999), "older than the mission");
        assert!(clock.fresh((0, 1, 191), 1000));
        assert!(!clock.fresh((0, 1, 191), 1000), "the same timestamp again");
        assert!(clock.fresh((0, 1, 191), 1005));
        assert!(!clock.fresh((0, 1, 191), 1001), "overtaken");
        // Streams are independent.
        assert!(clock.fresh((1, 1, 191), 1001) && clock.fresh((0, 2, 191), 1001));
    }

    #[test]
    fn keys_read_from_files_and_hex() {
        let key = Key::from_bytes(std::array::from_fn(|i| i as u8 * 7));
        assert_eq!(Key::from_hex(&key.to_hex()), Some(key.clone()));
        assert_eq!(Key::from_hex("00"), None);
        assert_eq!(format!("{key:?}"), "Key(…)");
        let dir = tempfile::tempdir().unwrap();
        let write = |name: &str, bytes: &[u8], mode: u32| {
            let p = dir.path().join(name);
            std::fs::write(&p, bytes).unwrap();
            #[cfg(unix)]
            {
                use std::os::unix::fs::PermissionsExt as _;
                std::fs::set_permissions(&p, std::fs::Permissions::from_mode(mode)).unwrap();
            }
            p
        };
        let hex = write("hex", format!("{}\n", key.to_hex()).as_bytes(), 0o600);
        assert_eq!(Key::read_file(&hex).unwrap(), key);
        let raw = write("raw", key.bytes(), 0o400);
        assert_eq!(Key::read_file(&raw).unwrap(), key);
        let short = write("short", b"abc", 0o600);
        assert!(Key::read_file(&short).unwrap_err().to_string().contains("64 hex digits"));
        #[cfg(unix)]
        {
            let open = write("open", key.to_hex().as_bytes(), 0o644);
            let e = Key::read_file(&open).unwrap_err().to_string();
            assert!(e.contains("0644") && e.contains("chmod 600"), "{e}");
        }
    }
}
