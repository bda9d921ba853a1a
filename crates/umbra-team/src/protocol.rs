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
//! `TUNNEL` is the common dialect's message for data "whose encoding is determined by the
//! source". rust-mavlink types its `payload_type` as the registered enum, so the local range
//! (≥ 32768) cannot be sent; the payload type is 0 (unknown) and the payload starts with the
//! magic `UMB1`.

use mavlink::dialects::common::{
    ATTITUDE_DATA, HEARTBEAT_DATA, LOCAL_POSITION_NED_DATA, MavAutopilot, MavMessage, MavModeFlag, MavState,
    MavTunnelPayloadType, MavType, TUNNEL_DATA,
};
use mavlink::{MavHeader, MavlinkVersion};
use umbra::geo::yaw_from_heading;
use umbra::model::dynamics::{Choice, UavState};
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

/// One datagram: a MAVLink 2 frame of `msg` from UAV `uav` (system `uav + 1`).
pub fn encode(uav: usize, sequence: u8, msg: &MavMessage) -> Vec<u8> {
    let header = MavHeader { system_id: (uav + 1) as u32, component_id: AGENT_COMPONENT_ID, sequence };
    let mut out = Vec::with_capacity(64);
    // Writing into a Vec cannot fail.
    let _ = mavlink::write_v2_msg(&mut out, header, msg);
    out
}

/// A datagram that passed the checks, from teammate `uav`.
#[derive(Clone, Debug, PartialEq)]
pub struct Inbound {
    /// The sender's index (system id − 1).
    pub uav: usize,
    /// Its MAVLink sequence number.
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
    /// A valid frame from outside the team, or a message the team does not use.
    Foreign(&'static str),
}

/// Checks one datagram strictly: exactly one unsigned MAVLink 2 frame filling it, valid
/// checksum, from system 1..=`team` and the agents' component, and one of the team's
/// messages in its documented form. Never panics, whatever the bytes.
pub fn classify(bytes: &[u8], team: usize) -> Result<Inbound, Ignored> {
    if bytes.len() < 12 || bytes[0] != 0xFD {
        return Err(Ignored::Garbage("not a MAVLink 2 frame"));
    }
    if bytes[2] != 0 {
        return Err(Ignored::Garbage("incompatibility flags (signing, 32-bit ids) are not used"));
    }
    if bytes.len() != 12 + usize::from(bytes[1]) {
        return Err(Ignored::Garbage("the datagram is not exactly one frame"));
    }
    let mut reader = mavlink::MavlinkReader::new(bytes);
    let (h, msg) = reader
        .read_message::<MavMessage>(MavlinkVersion::V2)
        .map_err(|_| Ignored::Garbage("bad checksum or unknown message"))?;
    let uav = match usize::try_from(h.system_id) {
        Ok(s) if (1..=team).contains(&s) => s - 1,
        _ => return Err(Ignored::Foreign("system id outside the team")),
    };
    if h.component_id != AGENT_COMPONENT_ID {
        return Err(Ignored::Foreign("component is not an agent"));
    }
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
    Ok(Inbound { uav, sequence: h.sequence, kind })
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

    #[test]
    fn a_boundary_state_travels_bit_for_bit() {
        let m = boundary();
        let bytes = encode(2, 9, &m.message());
        let got = classify(&bytes, 3).unwrap();
        assert_eq!(got, Inbound { uav: 2, sequence: 9, kind: InboundKind::Boundary(m) });
        // The documented layout, read by hand: x's bits at payload bytes 9..17.
        let p = m.payload();
        assert_eq!(&p[..4], b"UMB1");
        assert_eq!(p[4], 0b011);
        assert_eq!(u64::from_le_bytes(p[9..17].try_into().unwrap()), (-123.456789012345f64).to_bits());
    }

    #[test]
    fn bad_datagrams_are_named() {
        let good = encode(0, 0, &heartbeat());
        assert!(classify(&good, 3).is_ok());
        assert_eq!(classify(&good, 0), Err(Ignored::Foreign("system id outside the team")));
        let mut flipped = good.clone();
        let last = flipped.len() - 1;
        flipped[last] ^= 1;
        assert!(matches!(classify(&flipped, 3), Err(Ignored::Garbage(_))));
        let mut two = good.clone();
        two.extend_from_slice(&good);
        assert!(matches!(classify(&two, 3), Err(Ignored::Garbage(_))));
        assert!(matches!(classify(&good[..good.len() - 1], 3), Err(Ignored::Garbage(_))));
        assert!(matches!(classify(b"hello", 3), Err(Ignored::Garbage(_))));
        let outsider = encode(5, 0, &heartbeat());
        assert!(matches!(classify(&outsider, 3), Err(Ignored::Foreign(_))));
        let mut nan = boundary();
        nan.entry.state.position_m[1] = f64::NAN;
        assert_eq!(classify(&encode(0, 0, &nan.message()), 3), Err(Ignored::Foreign("tunnel payload")));
    }
}
