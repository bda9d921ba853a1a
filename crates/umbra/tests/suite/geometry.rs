//! The obstacle geometry against an exact reference, in every listing of a footprint.
//!
//! Footprints are random star-shaped polygons with vertices on a 1/2 m grid, and points and
//! segment ends lie on a 1/16 m grid, so that every edge carries grid points between its
//! vertices. The reference works in units of 1/16 m with integers (i128) and exact rationals,
//! and shares no code with `umbra::model::obstacle`: a winding-number point test, and for
//! segments the cut-and-midpoint test (cut the segment wherever it meets an edge, and test the
//! exact midpoint of every piece). Every test of the module must agree with it, for the
//! footprint as listed, reversed, and started at every vertex.

use proptest::prelude::*;
use umbra::Scenario;
use umbra::evaluate;
use umbra::evaluate::continuous::{evaluate_segments, evaluate_track, segments};
use umbra::mission::Trajectory;
use umbra::model::dynamics::UavState;
use umbra::model::obstacle::{
    Location, Obstacle, Shape, check_simple, point_location, polygon_signed_distance, segment_enters_polygon,
    segment_segment_distance, segments_meet,
};
use umbra::scenario::Track;

/// Grid units per metre.
const UNIT: f64 = 16.0;

type G = [i64; 2];

fn metres(p: G) -> [f64; 2] {
    [p[0] as f64 / UNIT, p[1] as f64 / UNIT]
}

fn footprint(poly: &[G]) -> Vec<[f64; 2]> {
    poly.iter().map(|&p| metres(p)).collect()
}

/// The footprint as listed and reversed, each started at every vertex.
fn listings(poly: &[G]) -> Vec<Vec<[f64; 2]>> {
    let mut out = Vec::new();
    for reversed in [false, true] {
        let mut p = poly.to_vec();
        if reversed {
            p.reverse();
        }
        for _ in 0..p.len() {
            out.push(footprint(&p));
            p.rotate_left(1);
        }
    }
    out
}

// ---- The exact reference (integers and rationals; nothing from the crate) ----

fn cross(o: G, a: G, b: G) -> i128 {
    let (ax, ay) = ((a[0] - o[0]) as i128, (a[1] - o[1]) as i128);
    let (bx, by) = ((b[0] - o[0]) as i128, (b[1] - o[1]) as i128);
    ax * by - ay * bx
}

fn gcd(a: i128, b: i128) -> i128 {
    let (mut a, mut b) = (a.abs(), b.abs());
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

/// A rational n/d, d > 0, in lowest terms.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Q {
    n: i128,
    d: i128,
}

fn q(n: i128, d: i128) -> Q {
    let (n, d) = if d < 0 { (-n, -d) } else { (n, d) };
    let g = gcd(n, d).max(1);
    Q { n: n / g, d: d / g }
}

impl PartialOrd for Q {
    fn partial_cmp(&self, o: &Q) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}

impl Ord for Q {
    fn cmp(&self, o: &Q) -> std::cmp::Ordering {
        (self.n * o.d).cmp(&(o.n * self.d))
    }
}

/// The point (x/d, y/d) in grid units, d > 0.
#[derive(Clone, Copy, Debug)]
struct RatPoint {
    x: i128,
    y: i128,
    d: i128,
}

fn at(p: G, r: [i128; 2], s: Q) -> RatPoint {
    RatPoint { x: p[0] as i128 * s.d + s.n * r[0], y: p[1] as i128 * s.d + s.n * r[1], d: s.d }
}

fn between(v: i128, a: i128, b: i128) -> bool {
    a.min(b) <= v && v <= a.max(b)
}

/// Where a rational point lies: on an edge, else by the winding number (non-zero: inside).
fn ref_location(p: RatPoint, poly: &[G]) -> Location {
    let n = poly.len();
    let mut winding = 0;
    for k in 0..n {
        let (a, b) = (poly[k], poly[(k + 1) % n]);
        let (ax, ay, bx, by) = (a[0] as i128 * p.d, a[1] as i128 * p.d, b[0] as i128 * p.d, b[1] as i128 * p.d);
        // cross(b − a, p − a), times d.
        let left = (b[0] - a[0]) as i128 * (p.y - ay) - (b[1] - a[1]) as i128 * (p.x - ax);
        if left == 0 && between(p.x, ax, bx) && between(p.y, ay, by) {
            return Location::Boundary;
        }
        if ay <= p.y {
            if by > p.y && left > 0 {
                winding += 1;
            }
        } else if by <= p.y && left < 0 {
            winding -= 1;
        }
    }
    if winding != 0 { Location::Inside } else { Location::Outside }
}

fn ref_location_g(p: G, poly: &[G]) -> Location {
    ref_location(RatPoint { x: p[0] as i128, y: p[1] as i128, d: 1 }, poly)
}

/// The parameters in [0, 1] of p + s·(q − p) at which the segment meets each edge (a crossing,
/// a touch, or both ends of a collinear edge's span).
fn cuts(p: G, qq: G, poly: &[G]) -> Vec<Q> {
    let r = [(qq[0] - p[0]) as i128, (qq[1] - p[1]) as i128];
    let rr = r[0] * r[0] + r[1] * r[1];
    let n = poly.len();
    let mut out = Vec::new();
    let x = |u: [i128; 2], v: [i128; 2]| u[0] * v[1] - u[1] * v[0];
    for k in 0..n {
        let (a, b) = (poly[k], poly[(k + 1) % n]);
        let e = [(b[0] - a[0]) as i128, (b[1] - a[1]) as i128];
        let w = [(a[0] - p[0]) as i128, (a[1] - p[1]) as i128];
        let den = x(r, e);
        if den != 0 {
            let (s, u) = (q(x(w, e), den), q(x(w, r), den));
            let unit = |t: Q| t.n >= 0 && t.n <= t.d;
            if unit(s) && unit(u) {
                out.push(s);
            }
        } else if x(w, r) == 0 && rr > 0 {
            for c in [a, b] {
                let s = q((c[0] - p[0]) as i128 * r[0] + (c[1] - p[1]) as i128 * r[1], rr);
                if s.n >= 0 && s.n <= s.d {
                    out.push(s);
                }
            }
        }
    }
    out
}

/// Whether the part s ∈ [s0, s1] of p → q meets the open interior (cut and test midpoints).
fn ref_enters(p: G, qq: G, s0: Q, s1: Q, poly: &[G]) -> bool {
    let r = [(qq[0] - p[0]) as i128, (qq[1] - p[1]) as i128];
    let mut s: Vec<Q> = cuts(p, qq, poly).into_iter().filter(|c| *c >= s0 && *c <= s1).collect();
    s.push(s0);
    s.push(s1);
    s.sort();
    s.dedup();
    let inside = |t: Q| ref_location(at(p, r, t), poly) == Location::Inside;
    s.iter().any(|&t| inside(t))
        || s.windows(2).any(|w| inside(q(w[0].n * w[1].d + w[1].n * w[0].d, 2 * w[0].d * w[1].d)))
}

/// Whether the part s ∈ [s0, s1] of p → q meets the closed polygon.
fn ref_touches(p: G, qq: G, s0: Q, s1: Q, poly: &[G]) -> bool {
    let r = [(qq[0] - p[0]) as i128, (qq[1] - p[1]) as i128];
    let out = |t: Q| ref_location(at(p, r, t), poly) == Location::Outside;
    !out(s0) || !out(s1) || cuts(p, qq, poly).iter().any(|c| *c >= s0 && *c <= s1)
}

fn ref_meets(p: G, qq: G, a: G, b: G) -> bool {
    let on = |x: G, u: G, v: G| {
        cross(u, v, x) == 0
            && between(x[0] as i128, u[0] as i128, v[0] as i128)
            && between(x[1] as i128, u[1] as i128, v[1] as i128)
    };
    let (d1, d2, d3, d4) =
        (cross(a, b, p).signum(), cross(a, b, qq).signum(), cross(p, qq, a).signum(), cross(p, qq, b).signum());
    (d1 * d2 < 0 && d3 * d4 < 0) || on(p, a, b) || on(qq, a, b) || on(a, p, qq) || on(b, p, qq)
}

fn ref_simple(poly: &[G]) -> bool {
    let n = poly.len();
    if n < 3 || (0..n).any(|k| poly[k] == poly[(k + 1) % n]) {
        return false;
    }
    for i in 0..n {
        for j in i + 1..n {
            let (a0, a1, b0, b1) = (poly[i], poly[(i + 1) % n], poly[j], poly[(j + 1) % n]);
            let ok = if j == i + 1 || (i == 0 && j == n - 1) {
                // Adjacent at v, with u and w the far ends: they may not overlap.
                let (u, v, w) = if j == i + 1 { (a0, a1, b1) } else { (b0, a0, a1) };
                let same_way =
                    (u[0] - v[0]) as i128 * (w[0] - v[0]) as i128 + (u[1] - v[1]) as i128 * (w[1] - v[1]) as i128 > 0;
                !(cross(u, v, w) == 0 && same_way)
            } else {
                !ref_meets(a0, a1, b0, b1)
            };
            if !ok {
                return false;
            }
        }
    }
    (2..n).any(|k| cross(poly[0], poly[1], poly[k]) != 0)
}

/// The squared distance from p to the polygon's boundary, m².
fn ref_boundary_distance2(p: G, poly: &[G]) -> f64 {
    let n = poly.len();
    (0..n)
        .map(|k| {
            let (a, b) = (poly[k], poly[(k + 1) % n]);
            let e = [(b[0] - a[0]) as i128, (b[1] - a[1]) as i128];
            let (w, v) =
                ([(p[0] - a[0]) as i128, (p[1] - a[1]) as i128], [(p[0] - b[0]) as i128, (p[1] - b[1]) as i128]);
            let (t, len) = (w[0] * e[0] + w[1] * e[1], e[0] * e[0] + e[1] * e[1]);
            let units2 = if t <= 0 {
                (w[0] * w[0] + w[1] * w[1]) as f64
            } else if t >= len {
                (v[0] * v[0] + v[1] * v[1]) as f64
            } else {
                let c = e[0] * w[1] - e[1] * w[0];
                (c * c) as f64 / len as f64
            };
            units2 / (UNIT * UNIT)
        })
        .fold(f64::INFINITY, f64::min)
}

// ---- Generators ----

/// A star-shaped polygon about (cx, cy): vertices at sorted distinct angles, on the 1/2 m grid.
fn star() -> impl Strategy<Value = Vec<G>> {
    (-100i64..100, -100i64..100, proptest::collection::vec((0u32..720, 2i64..100), 3..9)).prop_map(|(cx, cy, mut v)| {
        v.sort_by_key(|x| x.0);
        v.dedup_by_key(|x| x.0);
        let mut poly: Vec<G> = v
            .iter()
            .map(|&(a, r)| {
                let t = a as f64 * std::f64::consts::TAU / 720.0;
                [8 * (cx + (r as f64 * t.cos()).round() as i64), 8 * (cy + (r as f64 * t.sin()).round() as i64)]
            })
            .collect();
        poly.dedup();
        poly
    })
}

/// What a point or segment end is: a vertex, a grid point on an edge (or on its line, beyond
/// it), or a grid point anywhere near.
type Pick = (u8, u32, i64, i64, i64);

fn pick() -> impl Strategy<Value = Pick> {
    (0u8..3, any::<u32>(), -24i64..48, -1600i64..1600, -1600i64..1600)
}

/// The grid step along edge k and its number of steps.
fn edge_step(poly: &[G], k: usize) -> (G, G, i64) {
    let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
    let g = gcd((b[0] - a[0]) as i128, (b[1] - a[1]) as i128) as i64;
    (a, [(b[0] - a[0]) / g, (b[1] - a[1]) / g], g)
}

fn place(poly: &[G], (kind, k, j, x, y): Pick) -> G {
    let k = k as usize % poly.len();
    match kind {
        0 => poly[k],
        1 => {
            let (a, d, g) = edge_step(poly, k);
            let j = j.rem_euclid(g + 1);
            [a[0] + j * d[0], a[1] + j * d[1]]
        }
        _ => [poly[k][0] + x, poly[k][1] + y],
    }
}

/// A segment: two placed points, or two grid points on one edge's line (overlapping the edge
/// or running past its ends), or one through a vertex.
fn place_segment(poly: &[G], kind: u8, a: Pick, b: Pick) -> (G, G) {
    let k = a.1 as usize % poly.len();
    match kind % 4 {
        0 | 1 => (place(poly, a), place(poly, b)),
        2 => {
            let (o, d, g) = edge_step(poly, k);
            let (i, j) = (a.2.rem_euclid(3 * g) - g, b.2.rem_euclid(3 * g) - g);
            ([o[0] + i * d[0], o[1] + i * d[1]], [o[0] + j * d[0], o[1] + j * d[1]])
        }
        _ => {
            let v = poly[k];
            let d = [b.3 % 97, b.4 % 89];
            let (s, t) = (1 + a.2.rem_euclid(5), 1 + b.2.rem_euclid(5));
            ([v[0] - s * d[0], v[1] - s * d[1]], [v[0] + t * d[0], v[1] + t * d[1]])
        }
    }
}

fn prism(footprint_m: Vec<[f64; 2]>, track: Option<Track>) -> Obstacle {
    Obstacle { name: "p".into(), shape: Shape::Prism { footprint_m }, z_min_m: 0.0, z_max_m: 100.0, track }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    /// Points at vertices, on edges and near: `point_location` is the reference's, and
    /// `polygon_signed_distance` and (O1) are exactly 0 on the boundary, negative exactly
    /// inside, of the reference's magnitude, and the same to the bit in every listing.
    #[test]
    fn points_agree_with_the_exact_reference_in_every_listing(
        poly in star(), picks in proptest::collection::vec(pick(), 12),
    ) {
        prop_assume!(ref_simple(&poly));
        for sel in picks {
            let p = place(&poly, sel);
            let want = ref_location_g(p, &poly);
            let magnitude = ref_boundary_distance2(p, &poly).sqrt();
            let mut seen: Option<f64> = None;
            for listing in listings(&poly) {
                prop_assert_eq!(point_location(metres(p), &listing), want, "{:?} in {:?}", p, listing);
                let d = polygon_signed_distance(metres(p), &listing);
                match want {
                    Location::Boundary => prop_assert!(d == 0.0 && d.is_sign_positive()),
                    Location::Inside => prop_assert!(d < 0.0 && (d + magnitude).abs() <= 1e-9 * (1.0 + magnitude)),
                    Location::Outside => prop_assert!(d > 0.0 && (d - magnitude).abs() <= 1e-9 * (1.0 + magnitude)),
                }
                prop_assert!(seen.is_none_or(|s| s.to_bits() == d.to_bits()), "{:?} vs {}", seen, d);
                seen = Some(d);
                // The solid, on its side wall at mid-height and on its top face.
                let o = prism(listing.clone(), None);
                let xy = metres(p);
                let wall = o.signed_distance_m(&[xy[0], xy[1], 50.0], 0.0);
                prop_assert_eq!(wall < 0.0, want == Location::Inside);
                prop_assert_eq!(wall == 0.0, want == Location::Boundary);
                let top = o.signed_distance_m(&[xy[0], xy[1], 100.0], 0.0);
                prop_assert_eq!(top == 0.0, want != Location::Outside);
            }
        }
    }

    /// Segments between vertices, along edges, through vertices and anywhere: entering the open
    /// interior (`segment_enters_polygon`, (O2) at a level inside the slab, through the top and
    /// bottom faces, and along the top face) is the reference's cut-and-midpoint answer, and the
    /// least signed distance along the segment is negative exactly when it enters, exactly 0
    /// when it only touches, and the same to the bit in every listing.
    #[test]
    fn segments_agree_with_the_exact_reference_in_every_listing(
        poly in star(),
        segs in proptest::collection::vec((any::<u8>(), pick(), pick()), 8),
    ) {
        prop_assume!(ref_simple(&poly));
        let (zero, one) = (q(0, 1), q(1, 1));
        for (kind, a, b) in segs {
            let (p, qq) = place_segment(&poly, kind, a, b);
            let flat = ref_enters(p, qq, zero, one, &poly);
            let touches = ref_touches(p, qq, zero, one, &poly);
            // Descending from 150 m to −50 m: inside the slab (0, 100) for s ∈ (1/4, 3/4).
            let (dive, dive_touches) = (ref_enters(p, qq, q(1, 4), q(3, 4), &poly), ref_touches(p, qq, q(1, 4), q(3, 4), &poly));
            let (pm, qm) = (metres(p), metres(qq));
            let mut seen: Option<[u64; 3]> = None;
            for listing in listings(&poly) {
                prop_assert_eq!(segment_enters_polygon(pm, qm, &listing), flat, "{:?} → {:?} on {:?}", p, qq, listing);
                prop_assert_eq!(segment_enters_polygon(qm, pm, &listing), flat);
                let o = prism(listing.clone(), None);
                let level = |z: f64| ([pm[0], pm[1], z], [qm[0], qm[1], z]);
                let (a3, b3) = level(50.0);
                prop_assert_eq!(o.segment_hits(&a3, &b3, 0.0, 1.0, 0.0), flat);
                let m = o.segment_min_signed_distance_m(&a3, &b3, 0.0, 1.0);
                prop_assert_eq!(m < 0.0, flat, "{}", m);
                prop_assert_eq!(m == 0.0, touches && !flat, "{}", m);
                let (d0, d1) = ([pm[0], pm[1], 150.0], [qm[0], qm[1], -50.0]);
                prop_assert_eq!(o.segment_hits(&d0, &d1, 0.0, 1.0, 0.0), dive, "dive {:?} → {:?}", p, qq);
                prop_assert_eq!(o.segment_hits(&d1, &d0, 0.0, 1.0, 0.0), dive);
                let md = o.segment_min_signed_distance_m(&d0, &d1, 0.0, 1.0);
                prop_assert_eq!(md < 0.0, dive, "{}", md);
                prop_assert_eq!(md == 0.0, dive_touches && !dive, "{}", md);
                // Along the top face: never inside; on the surface exactly where it meets the
                // footprint.
                let (t0, t1) = level(100.0);
                prop_assert!(!o.segment_hits(&t0, &t1, 0.0, 1.0, 0.0));
                let mt = o.segment_min_signed_distance_m(&t0, &t1, 0.0, 1.0);
                prop_assert_eq!(mt == 0.0, touches, "{}", mt);
                let bits = [m.to_bits(), md.to_bits(), mt.to_bits()];
                prop_assert!(seen.is_none_or(|s| s == bits), "{:?} vs {:?}", seen, bits);
                seen = Some(bits);
            }
        }
    }

    /// A moving prism and a loiter ring (O3): a hovering UAV swept by the prism's motion
    /// enters it exactly when the path of the UAV in the prism's frame (a grid segment) enters
    /// the footprint, and a ring of radius 0 to 1 µm meets it exactly when that path meets the
    /// closed footprint (grid points off the footprint are more than 10 µm from it).
    #[test]
    fn moving_prisms_and_rings_agree_with_the_exact_reference_in_every_listing(
        poly in star(), kind in any::<u8>(), a in pick(), b in pick(),
    ) {
        prop_assume!(ref_simple(&poly));
        let (p, qq) = place_segment(&poly, kind, a, b);
        // The UAV hovers at the origin; the prism moves by −p at t = 0 and −q at t = 1, so the
        // UAV is at p, then q, in its frame.
        let velocity = [metres(p)[0] - metres(qq)[0], metres(p)[1] - metres(qq)[1], 0.0];
        let track = Track::Velocity { start_m: [-metres(p)[0], -metres(p)[1], 0.0], velocity_mps: velocity };
        let (zero, one) = (q(0, 1), q(1, 1));
        let (enters, touches) = (ref_enters(p, qq, zero, one, &poly), ref_touches(p, qq, zero, one, &poly));
        let uav = [0.0, 0.0, 50.0];
        for listing in listings(&poly) {
            let o = prism(listing.clone(), Some(track.clone()));
            prop_assert_eq!(o.segment_hits(&uav, &uav, 0.0, 1.0, 0.0), enters, "{:?} → {:?} on {:?}", p, qq, listing);
            prop_assert_eq!(o.segment_min_signed_distance_m(&uav, &uav, 0.0, 1.0) < 0.0, enters);
            prop_assert_eq!(o.ring_hits([0.0, 0.0], 50.0, 0.0, 1e-6, 0.0, 1.0, 0.0), touches);
            prop_assert!(!o.ring_hits([0.0, 0.0], 150.0, 0.0, 1e-6, 0.0, 1.0, 0.0));
        }
    }

    /// `check_simple` is the reference's, in every listing, on star polygons and on arbitrary
    /// vertex lists on a coarse grid (which often cross, touch or fold back).
    #[test]
    fn simplicity_agrees_with_the_exact_reference_in_every_listing(
        poly in star(), raw in proptest::collection::vec((-3i64..4, -3i64..4), 3..7),
    ) {
        let coarse: Vec<G> = raw.iter().map(|&(x, y)| [16 * x, 16 * y]).collect();
        for poly in [poly, coarse] {
            if poly.is_empty() {
                continue;
            }
            let want = ref_simple(&poly);
            for listing in listings(&poly) {
                prop_assert_eq!(check_simple(&listing).is_ok(), want, "{:?}", listing);
            }
        }
    }

    /// `segments_meet` is the reference's, and `segment_segment_distance` is 0 exactly when they
    /// meet and the same to the bit whichever way either segment is given.
    #[test]
    fn segments_meet_exactly(poly in star(), k1 in any::<u8>(), a in pick(), b in pick(), c in pick(), d in pick()) {
        let (p0, p1) = place_segment(&poly, k1, a, b);
        let (e0, e1) = (place(&poly, c), place(&poly, d));
        let want = ref_meets(p0, p1, e0, e1);
        let m = |x: G| metres(x);
        prop_assert_eq!(segments_meet(m(p0), m(p1), m(e0), m(e1)), want, "{:?} {:?} {:?} {:?}", p0, p1, e0, e1);
        let dist = segment_segment_distance(m(p0), m(p1), m(e0), m(e1));
        prop_assert_eq!(dist == 0.0, want);
        for (u0, u1, v0, v1) in [(p1, p0, e0, e1), (p0, p1, e1, e0), (e0, e1, p0, p1), (e1, e0, p1, p0)] {
            prop_assert_eq!(segments_meet(m(u0), m(u1), m(v0), m(v1)), want);
            prop_assert_eq!(segment_segment_distance(m(u0), m(u1), m(v0), m(v1)).to_bits(), dist.to_bits());
        }
    }
}

/// nofly's zone, as shipped and listed clockwise, two intervals long.
fn nofly(clockwise: bool) -> Scenario {
    let mut s = Scenario::from_toml_str(include_str!("../../../../scenarios/extensions/nofly.toml")).unwrap();
    s.mission.intervals = 2;
    if clockwise {
        let Shape::Prism { footprint_m } = &mut s.obstacles[0].shape else { panic!("nofly's zone is a prism") };
        footprint_m.reverse();
    }
    s.validate().unwrap();
    s
}

/// uav1 rides the zone's south edge y = −300 eastwards at its speed, 30 m/s, from x = −500 to
/// 400 (over the vertices at x = ±220 and along the edge between), offset by `dy`; the others
/// fly straight, clear of it.
fn edge_rider(s: &Scenario, dy: f64) -> Trajectory {
    let steps = s.mission.total_steps();
    let state = |x: f64, y: f64, h: f64| UavState { position_m: [x, y, 400.0], heading_rad: h };
    let mut states = vec![
        (0..=steps).map(|k| state(-500.0 + 30.0 * k as f64, -300.0 + dy, 0.0)).collect::<Vec<_>>(),
        (0..=steps).map(|k| state(500.0 - 25.0 * k as f64, 300.0, std::f64::consts::PI)).collect(),
        (0..=steps).map(|k| state(0.0, 250.0 + 20.0 * k as f64, std::f64::consts::FRAC_PI_2)).collect(),
    ];
    states[0][0].position_m[1] = -300.0;
    Trajectory { states }
}

/// A UAV riding a no-fly zone's edge is on its surface, which is allowed: no step, fine instant
/// or segment is inside and the least clearance is exactly 0, whichever way the zone is
/// listed. A hair inside the edge, every figure sees it.
#[test]
fn a_uav_riding_a_no_fly_zones_edge_is_on_its_surface_in_both_orientations() {
    for clockwise in [false, true] {
        let s = nofly(clockwise);
        let t = edge_rider(&s, 0.0);
        let e = evaluate(&s, &t).unwrap();
        assert_eq!(e.violation_counts.dynamics, 0, "a (13) trajectory");
        assert_eq!((e.violation_counts.obstacle, e.min_obstacle_clearance_m), (0, Some(0.0)), "clockwise {clockwise}");
        let c = evaluate_segments(&s, &t, 20).unwrap();
        assert_eq!((c.violations.obstacle, c.obstacle_segments, c.min_obstacle_clearance_m), (0, Some(0), Some(0.0)));
        let f = evaluate_track(&s, &segments(&s, &t, 20)).unwrap();
        assert_eq!((f.violations.obstacle, f.obstacle_segments, f.min_obstacle_clearance_m), (0, Some(0), Some(0.0)));
        // 1 nm inside: the 14 steps strictly between the vertices (x = −200 … 190), the 15
        // segments over the edge (x = −230 → −200 … 190 → 220), 1 nm deep.
        let inside = edge_rider(&s, 1e-9);
        let e = evaluate(&s, &inside).unwrap();
        assert_eq!(e.violation_counts.obstacle, 14, "clockwise {clockwise}");
        let c = evaluate_segments(&s, &inside, 20).unwrap();
        assert_eq!(c.obstacle_segments, Some(15));
        let least = c.min_obstacle_clearance_m.unwrap();
        assert!(least < 0.0 && (least + 1e-9).abs() < 1e-12, "{least}");
    }
}
