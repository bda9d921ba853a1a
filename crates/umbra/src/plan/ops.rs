//! Operation counting for the paper's Table IV: floating-point operations counted in the
//! code that performs them, not estimated from wall time.
//!
//! Hot functions are generic over [`Ops`]; production code passes [`NoOps`], which the
//! compiler removes entirely, and measurements pass an [`OpCount`].
//!
//! Counting rule: each floating-point add, subtract, multiply, divide, comparison and abs
//! is one FPO; a square root, a logarithm, a sine–cosine pair or an arctangent is one call
//! of its kind, counted separately (MATLAB's FLOPS counter, which the paper used, weights
//! such functions by its own rules). Nearest-vertex search runs in kiddo's k-d tree, whose
//! internals are not instrumented: its queries and inserts are counted instead.

/// A sink for operation counts.
pub trait Ops {
    /// `n` floating-point operations (add, sub, mul, div, compare, abs).
    fn fpo(&mut self, n: u64);
    /// `n` transcendental calls (sqrt, log, sin–cos, atan2, pow).
    fn calls(&mut self, n: u64);
    /// One point–point distance considered by a nearest-neighbour query outside kiddo.
    fn distance_eval(&mut self);
    /// One nearest-neighbour query.
    fn query(&mut self) {}
    /// One insert into the nearest-neighbour index.
    fn insert(&mut self) {}
}

/// Counts nothing; compiles to nothing.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoOps;

impl Ops for NoOps {
    #[inline(always)]
    fn fpo(&mut self, _: u64) {}
    #[inline(always)]
    fn calls(&mut self, _: u64) {}
    #[inline(always)]
    fn distance_eval(&mut self) {}
}

/// Operation totals.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct OpCount {
    /// Floating-point add, sub, mul, div, compare, abs.
    pub fpo: u64,
    /// sqrt, log, sin–cos, atan2, pow calls.
    pub calls: u64,
    /// Distances computed by nearest-neighbour queries outside kiddo (its overflow list).
    pub distance_evals: u64,
    /// Nearest-neighbour queries.
    pub queries: u64,
    /// Inserts into the nearest-neighbour index.
    pub inserts: u64,
}

impl Ops for OpCount {
    #[inline]
    fn fpo(&mut self, n: u64) {
        self.fpo += n;
    }
    #[inline]
    fn calls(&mut self, n: u64) {
        self.calls += n;
    }
    #[inline]
    fn distance_eval(&mut self) {
        self.distance_evals += 1;
    }
    #[inline]
    fn query(&mut self) {
        self.queries += 1;
    }
    #[inline]
    fn insert(&mut self) {
        self.inserts += 1;
    }
}
