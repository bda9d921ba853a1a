//! The team's messages: MAVLink 2, common dialect, one datagram per message.
//!
//! UAV i is MAVLink system i + 1, component [`AGENT_COMPONENT_ID`] (`MAV_COMP_ID_ONBOARD_COMPUTER`).
//!
//! | message | when | content |
//! |---|---|---|
//! | `HEARTBEAT` | at start, then at least once a wall-clock second | `MAV_TYPE_FIXED_WING`, `MAV_AUTOPILOT_INVALID`, `MAV_STATE_ACTIVE` |
//! | `LOCAL_POSITION_NED` | every slot | `time_boot_ms` = the slot's mission time (step·τ, ms): the slot tag; x north = y, y east = x, z down = −z; velocity of the slot just flown, NED |
//! | `ATTITUDE` | every slot, with the position | same tag; yaw = π/2 − θ (clockwise from north), roll = pitch = 0 |
//! | `TUNNEL` | from the moment a UAV's state at the next boundary is known until that interval's deadline, once a slot | the boundary state exactly ([`BoundaryMessage`]) |
//!
//! Every frame is signed (MAVLink 2 message signing, [`crate::signing`]); [`Receiver`] checks
//! the signature before it trusts anything in a frame. An agent sends on two signing links,
//! each with its own timestamps and sequence numbers ([`Sender`]): [`MONITOR_LINK`] for
//! `HEARTBEAT`, `LOCAL_POSITION_NED` and `ATTITUDE`, [`BOUNDARY_LINK`] for `TUNNEL`. Signing
//! rejects a frame that is older than the last of its link, so a network that reorders
//! datagrams costs frames; with boundary states on a link of their own, a position frame that
//! overtakes a boundary state cannot make it be rejected, and what a boundary-state frame can
//! be overtaken by is a later copy of the same or a newer state.
//!
//! `TUNNEL` is the common dialect's message for data "whose encoding is determined by the
//! source". rust-mavlink types its `payload_type` as the registered enum, so the local range
//! (≥ 32768) cannot be sent; the payload type is 0 (unknown) and the payload starts with the
//! magic `UMB1`.

use crate::signing::{self, Key, Signer, StreamClock};
use mavlink::dialects::common::{
    ATTITUDE_DATA, HEARTBEAT_DATA, LOCAL_POSITION_NED_DATA, MavAutopilot, MavMessage, MavModeFlag, MavState,
    MavTunnelPayloadType, MavType, TUNNEL_DATA,
};
use mavlink::{MAVLinkV2MessageRaw, MavHeader, MavlinkVersion, Message as _};
use std::net::SocketAddr;
use umbra::model::dynamics::{Choice, UavState};
use umbra::model::geodetic::yaw_from_heading;
use umbra::team::BoundaryState;

/// The agents' component id (`MAV_COMP_ID_ONBOARD_COMPUTER`).
pub const AGENT_COMPONENT_ID: u8 = 191;
/// The first bytes of a boundary state's `TUNNEL` payload.
pub const MAGIC: [u8; 4] = *b"UMB1";
/// The length of that payload.
pub const BOUNDARY_PAYLOAD_LEN: usize = 49;
/// Largest coordinate a boundary state may carry, m (scenarios keep far inside).
const MAX_COORDINATE_M: f64 = 1e8;

/// What a UAV announces for an interval boundary: its state there, exactly, the circle it
/// loiters if it misses the next plan, and the plan it flew last.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoundaryMessage {
    /// k: the interval this state starts.
    pub interval: u32,
    /// The state, turn and certificate flag.
    pub entry: BoundaryState,
    /// Whether it flew the team's plan in the interval that ends here (false: its fallback).
    pub adopted: bool,
    /// The hash of the last joint plan it flew (0: none).
    pub last_plan: u64,
}

impl BoundaryMessage {
    /// The `TUNNEL` payload: magic, flags (bit 0 certified, bit 1 turn anticlockwise, bit 2
    /// adopted), k (u32), x, y, z, θ (f64 bits), last plan hash (u64), all little-endian.
    pub fn payload(&self) -> [u8; BOUNDARY_PAYLOAD_LEN] {
        let mut p = [0u8; BOUNDARY_PAYLOAD_LEN];
        p[..4].copy_from_slice(&MAGIC);
        p[4] = u8::from(self.entry.certified)
            | (u8::from(self.entry.turn == Choice::Plus) << 1)
            | (u8::from(self.adopted) << 2);
        p[5..9].copy_from_slice(&self.interval.to_le_bytes());
        let s = &self.entry.state;
        for (k, v) in s.position_m.iter().chain(std::iter::once(&s.heading_rad)).enumerate() {
            p[9 + 8 * k..17 + 8 * k].copy_from_slice(&v.to_bits().to_le_bytes());
        }
        p[41..49].copy_from_slice(&self.last_plan.to_le_bytes());
        p
    }

    /// Reads a payload back; `None` unless it has exactly the documented form, finite
    /// coordinates within 10⁸ m and a heading in [−π, π].
    pub fn from_payload(p: &[u8]) -> Option<Self> {
        if p.len() != BOUNDARY_PAYLOAD_LEN || p[..4] != MAGIC || p[4] > 7 {
            return None;
        }
        let f = |k: usize| f64::from_bits(u64::from_le_bytes(p[9 + 8 * k..17 + 8 * k].try_into().unwrap_or_default()));
        let (x, y, z, h) = (f(0), f(1), f(2), f(3));
        let in_range = [x, y, z].iter().all(|v| v.is_finite() && v.abs() <= MAX_COORDINATE_M);
        if !(in_range && h.is_finite() && h.abs() <= std::f64::consts::PI) {
            return None;
        }
        Some(Self {
            interval: u32::from_le_bytes(p[5..9].try_into().ok()?),
            entry: BoundaryState {
                state: UavState { position_m: [x, y, z], heading_rad: h },
                turn: if p[4] & 2 != 0 { Choice::Plus } else { Choice::Minus },
                certified: p[4] & 1 != 0,
            },
            adopted: p[4] & 4 != 0,
            last_plan: u64::from_le_bytes(p[41..49].try_into().ok()?),
        })
    }

    /// As a `TUNNEL` message (broadcast: target system and component 0).
    pub fn message(&self) -> MavMessage {
        let mut payload = [0u8; 128];
        payload[..BOUNDARY_PAYLOAD_LEN].copy_from_slice(&self.payload());
        MavMessage::TUNNEL(TUNNEL_DATA {
            payload_type: MavTunnelPayloadType::MAV_TUNNEL_PAYLOAD_TYPE_UNKNOWN,
            target_system: 0,
            target_component: 0,
            payload_length: BOUNDARY_PAYLOAD_LEN as u8,
            payload,
        })
    }
}

/// An agent's HEARTBEAT.
pub fn heartbeat() -> MavMessage {
    MavMessage::HEARTBEAT(HEARTBEAT_DATA {
        custom_mode: 0,
        mavtype: MavType::MAV_TYPE_FIXED_WING,
        autopilot: MavAutopilot::MAV_AUTOPILOT_INVALID,
        base_mode: MavModeFlag::empty(),
        system_status: MavState::MAV_STATE_ACTIVE,
        mavlink_version: 3,
    })
}

/// The slot tag: mission time of step `step`, ms (rounded).
pub fn slot_time_ms(step: usize, slot_s: f64) -> u32 {
    (step as f64 * slot_s * 1000.0).round().clamp(0.0, f64::from(u32::MAX)) as u32
}

/// NED from Umbra's frame (x east, y north, z up): north = y, east = x, down = −z.
pub fn ned(v: [f64; 3]) -> [f64; 3] {
    [v[1], v[0], -v[2]]
}

/// `LOCAL_POSITION_NED` and `ATTITUDE` of a state at `time_ms`, with the velocity of the slot
/// that ended there (Umbra's frame, m/s).
pub fn state_messages(time_ms: u32, s: &UavState, velocity_mps: [f64; 3]) -> [MavMessage; 2] {
    let p = ned(s.position_m);
    let v = ned(velocity_mps);
    [
        MavMessage::LOCAL_POSITION_NED(LOCAL_POSITION_NED_DATA {
            time_boot_ms: time_ms,
            x: p[0] as f32,
            y: p[1] as f32,
            z: p[2] as f32,
            vx: v[0] as f32,
            vy: v[1] as f32,
            vz: v[2] as f32,
        }),
        MavMessage::ATTITUDE(ATTITUDE_DATA {
            time_boot_ms: time_ms,
            roll: 0.0,
            pitch: 0.0,
            yaw: yaw_from_heading(s.heading_rad) as f32,
            rollspeed: 0.0,
            pitchspeed: 0.0,
            yawspeed: 0.0,
        }),
    ]
}

/// The signing link of heartbeats, positions and attitudes.
pub const MONITOR_LINK: u8 = 0;
/// The signing link of boundary states (`TUNNEL`).
pub const BOUNDARY_LINK: u8 = 1;

/// The link a message travels on.
pub fn link_of(msg: &MavMessage) -> u8 {
    if matches!(msg, MavMessage::TUNNEL(_)) { BOUNDARY_LINK } else { MONITOR_LINK }
}

/// One datagram: a MAVLink 2 frame of `msg` from UAV `uav` (system `uav + 1`), signed by
/// `signer` (whose link should be [`link_of`] the message).
pub fn encode(signer: &Signer, uav: usize, sequence: u8, msg: &MavMessage) -> Vec<u8> {
    signer.frame(MavHeader { system_id: (uav + 1) as u32, component_id: AGENT_COMPONENT_ID, sequence }, msg)
}

/// An agent's sending side: one signer and one sequence counter per link.
#[derive(Debug)]
pub struct Sender {
    uav: usize,
    signers: [Signer; 2],
    sequences: [u8; 2],
}

impl Sender {
    /// UAV `uav`'s sender, signing with `key`.
    pub fn new(key: &Key, uav: usize) -> Self {
        Self { uav, signers: [Signer::new(key, MONITOR_LINK), Signer::new(key, BOUNDARY_LINK)], sequences: [0; 2] }
    }

    /// The next datagram of `msg`, on its link.
    pub fn frame(&mut self, msg: &MavMessage) -> Vec<u8> {
        let link = usize::from(link_of(msg));
        let bytes = encode(&self.signers[link], self.uav, self.sequences[link], msg);
        self.sequences[link] = self.sequences[link].wrapping_add(1);
        bytes
    }
}

/// A datagram that passed the checks, from teammate `uav`.
#[derive(Clone, Debug, PartialEq)]
pub struct Inbound {
    /// The sender's index (system id − 1).
    pub uav: usize,
    /// The signing link it came on ([`MONITOR_LINK`] or [`BOUNDARY_LINK`]).
    pub link: u8,
    /// Its MAVLink sequence number (counted per link).
    pub sequence: u8,
    /// What it says.
    pub kind: InboundKind,
}

/// The messages an agent takes in.
#[derive(Clone, Debug, PartialEq)]
pub enum InboundKind {
    /// A boundary state.
    Boundary(BoundaryMessage),
    /// A slot's position or attitude (monitoring only).
    Slot,
    /// A heartbeat.
    Heartbeat,
}

/// Why a datagram was ignored.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ignored {
    /// Not one well-formed MAVLink 2 frame with a valid checksum.
    Garbage(&'static str),
    /// A well-formed frame without a signature.
    Unsigned,
    /// A signed frame whose signature is not the team key's (another key, or altered bytes).
    BadSignature,
    /// A frame signed with the team key that its sender did not send to this agent now: its
    /// timestamp is not newer than the last from its stream, or it comes from an address that
    /// is not its sender's, or it is this agent's own.
    Replay(&'static str),
    /// A correctly signed frame from outside the team, or a message the team does not use.
    Foreign(&'static str),
}

/// The receiving end of an agent's links: the key, where each teammate sends from, and the
/// last signing timestamp of every stream.
#[derive(Clone, Debug)]
pub struct Receiver {
    key: Key,
    team: usize,
    me: Option<usize>,
    addresses: Option<Vec<SocketAddr>>,
    clock: StreamClock,
}

impl Receiver {
    /// Checks frames of a team of `team` UAVs signed with `key`, from any address; a stream's
    /// first frame must not be older than `not_before` (a signing timestamp).
    pub fn new(key: Key, team: usize, not_before: u64) -> Self {
        Self { key, team, me: None, addresses: None, clock: StreamClock::new(not_before) }
    }

    /// The receiver of UAV `me`'s agent: teammate i's frames count only from `addresses[i]`.
    pub fn for_agent(key: Key, addresses: Vec<SocketAddr>, me: usize, not_before: u64) -> Self {
        let team = addresses.len();
        Self { key, team, me: Some(me), addresses: Some(addresses), clock: StreamClock::new(not_before) }
    }

    /// Checks one datagram strictly, nothing in it trusted before its signature is: exactly
    /// one MAVLink 2 frame filling it, valid checksum, signed (incompatibility flags exactly
    /// 0x01) with the team key; then from system 1..=N and the agents' component, from that
    /// system's address, not this agent's own; newer than the last from its stream; and one
    /// of the team's messages in its documented form, on its link. Never panics, whatever the
    /// bytes.
    pub fn classify(&mut self, bytes: &[u8], from: SocketAddr) -> Result<Inbound, Ignored> {
        if bytes.len() < 12 || bytes[0] != mavlink::MAV_STX_V2 {
            return Err(Ignored::Garbage("not a MAVLink 2 frame"));
        }
        let signed = match bytes[2] {
            0 => false,
            f if f == mavlink::consts::v2::IFLAG_SIGNED => true,
            _ => return Err(Ignored::Garbage("incompatibility flags other than signing")),
        };
        let signature = if signed { mavlink::consts::v2::SIGNATURE_SIZE } else { 0 };
        if bytes.len() != 12 + usize::from(bytes[1]) + signature {
            return Err(Ignored::Garbage("the datagram is not exactly one frame"));
        }
        let mut buf = [0u8; mavlink::consts::MAX_FRAME_SIZE];
        buf[..bytes.len()].copy_from_slice(bytes);
        let raw = MAVLinkV2MessageRaw::from_bytes_unparsed(buf);
        if !raw.has_valid_crc::<MavMessage>() {
            return Err(Ignored::Garbage("bad checksum or unknown message"));
        }
        if !signed {
            return Err(Ignored::Unsigned);
        }
        if !signing::signed_with(&self.key, &raw) {
            return Err(Ignored::BadSignature);
        }
        // From here on the header is the sender's own.
        let uav = match usize::try_from(raw.system_id()) {
            Ok(s) if (1..=self.team).contains(&s) => s - 1,
            _ => return Err(Ignored::Foreign("system id outside the team")),
        };
        if raw.component_id() != AGENT_COMPONENT_ID {
            return Err(Ignored::Foreign("component is not an agent"));
        }
        if self.me == Some(uav) {
            return Err(Ignored::Replay("this agent's own frame"));
        }
        // Before the stream's clock moves: a copy relayed from elsewhere that overtakes the
        // original must not make the original look like a replay.
        if self.addresses.as_ref().is_some_and(|a| a[uav] != from) {
            return Err(Ignored::Replay("a copy from an address that is not its sender's"));
        }
        let stream = (raw.signature_link_id(), raw.system_id(), raw.component_id());
        if !self.clock.fresh(stream, raw.signature_timestamp()) {
            return Err(Ignored::Replay("timestamp not newer than the last from its stream"));
        }
        let msg = MavMessage::parse(MavlinkVersion::V2, raw.message_id(), raw.payload())
            .map_err(|_| Ignored::Garbage("unknown message"))?;
        let kind = match &msg {
            MavMessage::TUNNEL(t) => {
                let len = usize::from(t.payload_length).min(t.payload.len());
                if t.payload_type != MavTunnelPayloadType::MAV_TUNNEL_PAYLOAD_TYPE_UNKNOWN {
                    return Err(Ignored::Foreign("tunnel payload type"));
                }
                InboundKind::Boundary(
                    BoundaryMessage::from_payload(&t.payload[..len]).ok_or(Ignored::Foreign("tunnel payload"))?,
                )
            }
            MavMessage::LOCAL_POSITION_NED(_) | MavMessage::ATTITUDE(_) => InboundKind::Slot,
            MavMessage::HEARTBEAT(_) => InboundKind::Heartbeat,
            _ => return Err(Ignored::Foreign("a message the team does not use")),
        };
        if raw.signature_link_id() != link_of(&msg) {
            return Err(Ignored::Foreign("a message on another link than its own"));
        }
        Ok(Inbound { uav, link: raw.signature_link_id(), sequence: raw.sequence(), kind })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn boundary() -> BoundaryMessage {
        BoundaryMessage {
            interval: 7,
            entry: BoundaryState {
                state: UavState { position_m: [-123.456789012345, 0.1 + 0.2, 400.0], heading_rad: -3.0 },
                turn: Choice::Plus,
                certified: true,
            },
            adopted: false,
            last_plan: 0xdead_beef_0123_4567,
        }
    }

    fn key() -> Key {
        Key::from_bytes([0x5a; 32])
    }

    fn any() -> SocketAddr {
        "127.0.0.1:9".parse().unwrap()
    }

    #[test]
    fn a_boundary_state_travels_bit_for_bit() {
        let m = boundary();
        let bytes = encode(&Signer::new(&key(), BOUNDARY_LINK), 2, 9, &m.message());
        let got = Receiver::new(key(), 3, 0).classify(&bytes, any()).unwrap();
        assert_eq!(got, Inbound { uav: 2, link: BOUNDARY_LINK, sequence: 9, kind: InboundKind::Boundary(m) });
        // On the other link it is refused.
        let wrong = encode(&Signer::new(&key(), MONITOR_LINK), 2, 9, &m.message());
        assert_eq!(
            Receiver::new(key(), 3, 0).classify(&wrong, any()),
            Err(Ignored::Foreign("a message on another link than its own"))
        );
        // The documented layout, read by hand: x's bits at payload bytes 9..17.
        let p = m.payload();
        assert_eq!(&p[..4], b"UMB1");
        assert_eq!(p[4], 0b011);
        assert_eq!(u64::from_le_bytes(p[9..17].try_into().unwrap()), (-123.456789012345f64).to_bits());
    }

    #[test]
    fn bad_datagrams_are_named() {
        let signer = Signer::new(&key(), 0);
        let check = |bytes: &[u8], team: usize| Receiver::new(key(), team, 0).classify(bytes, any());
        let good = encode(&signer, 0, 0, &heartbeat());
        assert!(check(&good, 3).is_ok());
        assert_eq!(check(&good, 0), Err(Ignored::Foreign("system id outside the team")));
        let mut flipped = good.clone();
        let last = flipped.len() - 1;
        flipped[last] ^= 1;
        assert_eq!(check(&flipped, 3), Err(Ignored::BadSignature));
        let mut crc = good.clone();
        crc[12 + usize::from(good[1]) - 1] ^= 1;
        assert!(matches!(check(&crc, 3), Err(Ignored::Garbage(_))));
        let mut two = good.clone();
        two.extend_from_slice(&good);
        assert!(matches!(check(&two, 3), Err(Ignored::Garbage(_))));
        assert!(matches!(check(&good[..good.len() - 1], 3), Err(Ignored::Garbage(_))));
        assert!(matches!(check(b"hello", 3), Err(Ignored::Garbage(_))));
        let outsider = encode(&signer, 5, 0, &heartbeat());
        assert!(matches!(check(&outsider, 3), Err(Ignored::Foreign(_))));
        let mut nan = boundary();
        nan.entry.state.position_m[1] = f64::NAN;
        let tunnel_signer = Signer::new(&key(), BOUNDARY_LINK);
        assert_eq!(check(&encode(&tunnel_signer, 0, 0, &nan.message()), 3), Err(Ignored::Foreign("tunnel payload")));
        // Without the key: unsigned, or signed with another.
        let mut unsigned = Vec::new();
        let header = MavHeader { system_id: 1, component_id: AGENT_COMPONENT_ID, sequence: 0 };
        mavlink::write_v2_msg(&mut unsigned, header, &boundary().message()).unwrap();
        assert_eq!(check(&unsigned, 3), Err(Ignored::Unsigned));
        let other = encode(&Signer::new(&Key::from_bytes([1; 32]), BOUNDARY_LINK), 0, 0, &boundary().message());
        assert_eq!(check(&other, 3), Err(Ignored::BadSignature));
    }

    #[test]
    fn an_agent_takes_a_frame_once_from_its_senders_address_only() {
        let addresses: Vec<SocketAddr> = (0..3).map(|i| format!("127.0.0.1:{}", 24000 + i).parse().unwrap()).collect();
        let mut rx = Receiver::for_agent(key(), addresses.clone(), 0, 0);
        let uav1 = Signer::new(&key(), 0);
        let (a, b) = (encode(&uav1, 1, 0, &heartbeat()), encode(&uav1, 1, 1, &heartbeat()));
        // A copy from elsewhere is a replay, and does not spend the original.
        assert_eq!(
            rx.classify(&a, addresses[2]),
            Err(Ignored::Replay("a copy from an address that is not its sender's"))
        );
        assert!(rx.classify(&a, addresses[1]).is_ok());
        // The same frame again, even from the right address, is a replay; so is an older one
        // after a newer.
        let replay = Err(Ignored::Replay("timestamp not newer than the last from its stream"));
        assert_eq!(rx.classify(&a, addresses[1]), replay);
        assert!(rx.classify(&b, addresses[1]).is_ok());
        assert_eq!(rx.classify(&a, addresses[1]), replay);
        // Its own frames, sent back to it.
        let own = encode(&Signer::new(&key(), 0), 0, 0, &heartbeat());
        assert_eq!(rx.classify(&own, addresses[0]), Err(Ignored::Replay("this agent's own frame")));
        // A frame older than the mission opens no stream.
        let mut late = Receiver::for_agent(key(), addresses.clone(), 0, signing::timestamp_now() + 10_000_000);
        assert_eq!(late.classify(&encode(&uav1, 1, 2, &heartbeat()), addresses[1]), replay);
    }

    /// A position frame that overtakes a boundary state does not make it a replay: they are
    /// on different links; within one link an overtaken frame is.
    #[test]
    fn links_keep_their_own_timestamps_and_sequences() {
        let mut tx = Sender::new(&key(), 1);
        let state = tx.frame(&boundary().message());
        let [position, attitude] = state_messages(0, &boundary().entry.state, [0.0; 3]).map(|m| tx.frame(&m));
        let mut rx = Receiver::new(key(), 3, 0);
        let got = |r: Result<Inbound, Ignored>| r.map(|m| (m.link, m.sequence));
        assert_eq!(got(rx.classify(&attitude, any())), Ok((MONITOR_LINK, 1)));
        assert_eq!(got(rx.classify(&state, any())), Ok((BOUNDARY_LINK, 0)));
        assert!(matches!(rx.classify(&position, any()), Err(Ignored::Replay(_))));
    }
}
