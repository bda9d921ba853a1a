//! Fuzzing an agent's datagram input (`umbra_team::protocol::Receiver::classify`): arbitrary
//! bytes, mutated signed frames, frames signed with another key, and correctly signed frames
//! with hostile content (what an agent holding the key could send). It must never panic; a
//! frame that is not byte for byte one the key's holder signed must never pass; and nothing
//! that is not a boundary state in its documented form (finite, in range) may pass as one.
//! The default suite runs a short form; the long one (10⁵ cases per strategy):
//!
//!     cargo test --release -p umbra-team --test fuzz_datagram -- --ignored --nocapture

use mavlink::dialects::common::{MavMessage, MavTunnelPayloadType, TUNNEL_DATA};
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};
use std::sync::atomic::{AtomicU64, Ordering};
use umbra::model::dynamics::{Choice, UavState};
use umbra::team::BoundaryState;
use umbra_team::protocol::{self, BoundaryMessage, Ignored, InboundKind, Receiver};
use umbra_team::signing::{Key, Signer};

static EXECUTIONS: AtomicU64 = AtomicU64::new(0);

const KEY: [u8; 32] = [0x42; 32];

fn from() -> std::net::SocketAddr {
    "127.0.0.1:9".parse().unwrap()
}

/// Classifies `bytes` with a fresh receiver and checks what passed: only a frame in `signed`
/// (every frame the key's holder made in this strategy) may.
fn check(bytes: &[u8], signed: &[Vec<u8>]) {
    EXECUTIONS.fetch_add(1, Ordering::Relaxed);
    if let Ok(m) = Receiver::new(Key::from_bytes(KEY), 5, 0).classify(bytes, from()) {
        assert!(signed.iter().any(|f| f == bytes), "an unsigned or altered frame passed: {bytes:02x?}");
        assert!(m.uav < 5);
        if let InboundKind::Boundary(b) = m.kind {
            let s = b.entry.state;
            assert!(s.position_m.iter().all(|x| x.is_finite() && x.abs() <= 1e8), "{b:?}");
            assert!(s.heading_rad.is_finite() && s.heading_rad.abs() <= std::f64::consts::PI, "{b:?}");
        }
    }
}

fn valid_frames(key: &Key) -> Vec<Vec<u8>> {
    let signers = [Signer::new(key, protocol::MONITOR_LINK), Signer::new(key, protocol::BOUNDARY_LINK)];
    let frame = |uav: usize, seq: u8, m: &MavMessage| {
        protocol::encode(&signers[usize::from(protocol::link_of(m))], uav, seq, m)
    };
    let b = BoundaryMessage {
        interval: 3,
        entry: BoundaryState {
            state: UavState { position_m: [10.5, -20.25, 400.0], heading_rad: 1.0 },
            turn: Choice::Minus,
            certified: true,
        },
        adopted: true,
        last_plan: 42,
    };
    let s = UavState { position_m: [1.0, 2.0, 300.0], heading_rad: -0.5 };
    let mut out = vec![frame(0, 1, &protocol::heartbeat()), frame(1, 2, &b.message())];
    for m in protocol::state_messages(15_000, &s, [20.0, 1.0, 0.0]) {
        out.push(frame(2, 3, &m));
    }
    out
}

fn tunnel(signer: &Signer, sys: usize, len: u8, payload: Vec<u8>) -> Vec<u8> {
    let mut p = [0u8; 128];
    p[..payload.len().min(128)].copy_from_slice(&payload[..payload.len().min(128)]);
    protocol::encode(
        signer,
        sys,
        0,
        &MavMessage::TUNNEL(TUNNEL_DATA {
            payload_type: MavTunnelPayloadType::MAV_TUNNEL_PAYLOAD_TYPE_UNKNOWN,
            target_system: 0,
            target_component: 0,
            payload_length: len,
            payload: p,
        }),
    )
}

fn run(cases: u32) {
    let config = Config { cases, failure_persistence: None, ..Config::default() };
    let signer = Signer::new(&Key::from_bytes(KEY), protocol::BOUNDARY_LINK);
    let frames = valid_frames(&Key::from_bytes(KEY));
    // 1. Arbitrary bytes, and arbitrary bytes behind a MAVLink 2 start byte.
    TestRunner::new(config.clone())
        .run(&(any::<bool>(), proptest::collection::vec(any::<u8>(), 0..300)), |(stx, mut bytes)| {
            if stx && !bytes.is_empty() {
                bytes[0] = 0xFD;
            }
            check(&bytes, &[]);
            Ok(())
        })
        .unwrap();
    // 2. Signed frames, mutated: flipped bytes, cut, extended, length byte changed. Only an
    //    unchanged frame may pass.
    let n = frames.len();
    TestRunner::new(config.clone())
        .run(
            &(0..n, proptest::collection::vec((any::<usize>(), any::<u8>()), 0..6), 0usize..4, any::<u8>()),
            |(f, flips, op, x)| {
                let mut b = frames[f].clone();
                for (at, v) in flips {
                    let i = at % b.len();
                    b[i] ^= v;
                }
                match op {
                    0 => b.truncate(usize::from(x) % (b.len() + 1)),
                    1 => b.extend(std::iter::repeat_n(x, usize::from(x) % 40)),
                    2 => b[1] = x,
                    _ => {}
                }
                check(&b, &frames);
                Ok(())
            },
        )
        .unwrap();
    // 3. Well-formed TUNNEL frames with hostile payloads (any bytes, any length, the magic
    //    with random state bits: NaN, infinities, huge values), from any sender, signed with
    //    the key (an insider: they pass the signature, and the content check must hold) or
    //    with another key (never pass).
    TestRunner::new(config)
        .run(
            &(
                0usize..8,
                any::<u8>(),
                proptest::collection::vec(any::<u8>(), 0..128),
                any::<bool>(),
                any::<[u64; 4]>(),
                any::<bool>(),
            ),
            |(sys, len, mut payload, magic, bits, insider)| {
                if magic && payload.len() >= 49 {
                    payload[..4].copy_from_slice(b"UMB1");
                    for (k, v) in bits.iter().enumerate() {
                        payload[9 + 8 * k..17 + 8 * k].copy_from_slice(&v.to_le_bytes());
                    }
                }
                let frame = if insider {
                    tunnel(&signer, sys, len, payload)
                } else {
                    tunnel(&Signer::new(&Key::from_bytes([0x43; 32]), protocol::BOUNDARY_LINK), sys, len, payload)
                };
                if !insider {
                    let got = Receiver::new(Key::from_bytes(KEY), 5, 0).classify(&frame, from());
                    assert_eq!(got.err(), Some(Ignored::BadSignature));
                }
                check(&frame, if insider { std::slice::from_ref(&frame) } else { &[] });
                Ok(())
            },
        )
        .unwrap();
}

#[test]
fn datagram_input_survives_a_short_fuzz_run() {
    run(2_000);
    // And the signed frames pass, once each.
    let mut receiver = Receiver::new(Key::from_bytes(KEY), 5, 0);
    for f in valid_frames(&Key::from_bytes(KEY)) {
        assert!(receiver.classify(&f, from()).is_ok());
        assert!(matches!(receiver.classify(&f, from()), Err(Ignored::Replay(_))));
    }
}

#[test]
#[ignore = "long: 3·10⁵ executions; run with --ignored"]
fn datagram_input_survives_a_long_fuzz_run() {
    let before = EXECUTIONS.load(Ordering::Relaxed);
    let t = std::time::Instant::now();
    run(100_000);
    let done = EXECUTIONS.load(Ordering::Relaxed) - before;
    println!("{done} executions, 0 panics, {:.1} s", t.elapsed().as_secs_f64());
    assert!(done >= 300_000);
}
