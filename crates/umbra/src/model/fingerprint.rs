//! A scenario's identity: a 64-bit fingerprint of its content.
//!
//! A planner, an execution or a [`super::Model`] is built for one scenario and keeps numbers
//! taken from it (increments, limits, nodes); a problem from another scenario would be planned
//! or flown with the wrong ones. Each of them keeps the fingerprint of the scenario it was
//! built for, every interval problem carries its scenario's, and the two are compared before
//! anything is planned or flown.
//!
//! The fingerprint is 64-bit FNV-1a (Fowler–Noll–Vo, variant 1a) over a value's `Debug`
//! rendering, which names every field and writes every `f64` in its shortest round-trip form,
//! so two values that differ in any field rendered, down to the last bit of a number, have
//! different renderings (a scenario's fingerprint renders every field but the seed). It is
//! deterministic within one build of Umbra (it is compared in memory and between agents of the
//! same binary, never stored in files), and is not meant to be stable across versions.

use std::fmt;

/// FNV-1a's 64-bit offset basis.
const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
/// FNV-1a's 64-bit prime.
const PRIME: u64 = 0x0100_0000_01b3;

/// The identity of a scenario's content ([module docs](self)).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Fingerprint(u64);

impl Fingerprint {
    /// The fingerprint of `value`'s `Debug` rendering.
    pub fn of(value: &impl fmt::Debug) -> Self {
        let mut h = Fnv(OFFSET);
        // Writing into the hasher cannot fail, and a `Debug` impl fails only when its writer does.
        let _ = fmt::write(&mut h, format_args!("{value:?}"));
        Self(h.0)
    }

    /// The 64 bits.
    pub fn value(self) -> u64 {
        self.0
    }
}

impl fmt::Display for Fingerprint {
    /// 16 hexadecimal digits.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:016x}", self.0)
    }
}

/// FNV-1a fed by `fmt::Write`, so a rendering is hashed without being allocated.
struct Fnv(u64);

impl fmt::Write for Fnv {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        self.0 = s.bytes().fold(self.0, |h, b| (h ^ u64::from(b)).wrapping_mul(PRIME));
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A value whose `Debug` rendering is exactly the given text.
    struct Text(&'static str);

    impl fmt::Debug for Text {
        fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            f.write_str(self.0)
        }
    }

    #[test]
    fn is_fnv1a_of_the_rendering() {
        // FNV-1a's published 64-bit test vectors.
        assert_eq!(Fingerprint::of(&Text("")).value(), 0xcbf2_9ce4_8422_2325);
        assert_eq!(Fingerprint::of(&Text("a")).value(), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(Fingerprint::of(&Text("foobar")).value(), 0x8594_4171_f739_67e8);
        assert_eq!(Fingerprint::of(&Text("a")).to_string(), "af63dc4c8601ec8c");
    }

    #[test]
    fn sees_the_last_bit_of_a_number() {
        let x = 400.0f64;
        let y = f64::from_bits(x.to_bits() + 1);
        assert_ne!(Fingerprint::of(&[x]), Fingerprint::of(&[y]));
        assert_eq!(Fingerprint::of(&[x]), Fingerprint::of(&[400.0f64]));
    }
}
