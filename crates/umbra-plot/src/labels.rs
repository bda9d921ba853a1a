//! Label placement: names beside points, placed so that no two labels overlap.

/// A box in pixels: left, top, width and height (y grows downwards, as on the backends).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LabelBox {
    /// Left edge, px.
    pub x: i32,
    /// Top edge, px.
    pub y: i32,
    /// Width, px.
    pub w: i32,
    /// Height, px.
    pub h: i32,
}

impl LabelBox {
    /// A `w` × `h` box centred on (`x`, `y`): a marker's footprint.
    pub fn around(x: i32, y: i32, w: i32, h: i32) -> Self {
        Self { x: x - w / 2, y: y - h / 2, w, h }
    }

    /// The area the two boxes share, px² (0 when they only touch).
    pub fn overlap(&self, other: &LabelBox) -> i64 {
        let w = (self.x + self.w).min(other.x + other.w) - self.x.max(other.x);
        let h = (self.y + self.h).min(other.y + other.h) - self.y.max(other.y);
        if w > 0 && h > 0 { i64::from(w) * i64::from(h) } else { 0 }
    }

    /// Whether the two boxes share any area.
    pub fn intersects(&self, other: &LabelBox) -> bool {
        self.overlap(other) > 0
    }

    /// The part of the box outside `bounds`, px².
    fn outside(&self, bounds: &LabelBox) -> i64 {
        i64::from(self.w) * i64::from(self.h) - self.overlap(bounds)
    }
}

/// A label to place: its point and its text's size, px.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LabelRequest {
    /// The point the label names, px.
    pub anchor: (i32, i32),
    /// The text's width and height, px.
    pub size: (i32, i32),
}

/// The offsets tried around a point, in order of preference, for a `w` × `h` label at
/// `gap` px from the point: right, above right, below right, left, above left, below left,
/// above, below; then the same further out, at 2·`gap` + h/2 and 3·`gap` + h px, for dense
/// layouts.
fn candidates(anchor: (i32, i32), (w, h): (i32, i32), gap: i32) -> Vec<LabelBox> {
    let (ax, ay) = anchor;
    let mut out = Vec::with_capacity(24);
    for ring in 1..=3 {
        let g = gap * ring + (ring - 1) * h / 2;
        let right = ax + g;
        let left = ax - g - w;
        let mid_x = ax - w / 2;
        let above = ay - g - h;
        let below = ay + g;
        let mid_y = ay - h / 2;
        for (x, y) in [
            (right, mid_y),
            (right, above),
            (right, below),
            (left, mid_y),
            (left, above),
            (left, below),
            (mid_x, above),
            (mid_x, below),
        ] {
            out.push(LabelBox { x, y, w, h });
        }
    }
    out
}

/// Places labels greedily, one after another in the order given: each takes the first
/// candidate position around its point (see below) whose box meets no label already placed,
/// lies inside `bounds` and covers no marker; failing that, the candidate with the least
/// overlap with placed labels, then the least area outside `bounds`, then the least area over
/// markers. `markers` are the footprints of the drawn points (a label may cover a marker
/// only when nothing else is free). Deterministic: the same requests give the same boxes.
///
/// The candidates, 24 in all: right, above right, below right, left, above left, below left,
/// above and below the point, at `gap` px from it, then at 2·`gap` + h/2 and 3·`gap` + h px
/// (h the label's height).
///
/// Returns one box per request, in the requests' order.
pub fn place_labels(
    requests: &[LabelRequest],
    markers: &[LabelBox],
    bounds: Option<LabelBox>,
    gap: i32,
) -> Vec<LabelBox> {
    let mut placed: Vec<LabelBox> = Vec::with_capacity(requests.len());
    for r in requests {
        let best = candidates(r.anchor, r.size, gap)
            .into_iter()
            .enumerate()
            .map(|(k, b)| {
                let labels: i64 = placed.iter().map(|p| b.overlap(p)).sum();
                let outside = bounds.map_or(0, |bd| b.outside(&bd));
                let covered: i64 = markers.iter().map(|m| b.overlap(m)).sum();
                ((labels, outside, covered, k), b)
            })
            .min_by_key(|(score, _)| *score)
            .map(|(_, b)| b);
        // `candidates` is never empty.
        placed.push(best.unwrap_or(LabelBox { x: r.anchor.0, y: r.anchor.1, w: r.size.0, h: r.size.1 }));
    }
    placed
}

#[cfg(test)]
mod tests {
    use super::*;

    fn no_two_intersect(boxes: &[LabelBox]) -> Result<(), String> {
        for (i, a) in boxes.iter().enumerate() {
            for (j, b) in boxes.iter().enumerate().skip(i + 1) {
                if a.intersects(b) {
                    return Err(format!("labels {i} {a:?} and {j} {b:?} overlap"));
                }
            }
        }
        Ok(())
    }

    #[test]
    fn boxes_overlap_by_their_shared_area() {
        let a = LabelBox { x: 0, y: 0, w: 10, h: 10 };
        assert_eq!(a.overlap(&LabelBox { x: 5, y: 5, w: 10, h: 10 }), 25);
        assert_eq!(a.overlap(&LabelBox { x: 10, y: 0, w: 10, h: 10 }), 0);
        assert!(!a.intersects(&LabelBox { x: 0, y: 10, w: 10, h: 10 }));
        assert_eq!(LabelBox::around(10, 10, 6, 4), LabelBox { x: 7, y: 8, w: 6, h: 4 });
        assert_eq!(a.outside(&LabelBox { x: 0, y: 0, w: 5, h: 10 }), 50);
    }

    #[test]
    fn a_free_label_goes_right_of_its_point() {
        let r = [LabelRequest { anchor: (100, 100), size: (40, 12) }];
        assert_eq!(place_labels(&r, &[], None, 6), vec![LabelBox { x: 106, y: 94, w: 40, h: 12 }]);
        // Two points side by side: the second label moves off the first.
        let r = [r[0], LabelRequest { anchor: (110, 100), size: (40, 12) }];
        let b = place_labels(&r, &[], None, 6);
        assert!(!b[0].intersects(&b[1]), "{b:?}");
        assert_eq!(b, place_labels(&r, &[], None, 6));
    }

    /// 20 nodes spread over a 2 km square and 30 UAVs started on two rings around its centre,
    /// drawn on a 780 × 780 px plot: UAV names at 11 px, node names at 16 px, nodes placed
    /// first, as a tracks figure of a large team draws them.
    #[test]
    fn thirty_uavs_and_twenty_nodes_get_labels_that_do_not_overlap() {
        let (plot_px, extent_m) = (780.0, 2000.0);
        let px = |x: f64, y: f64| -> (i32, i32) {
            ((x / extent_m * plot_px).round() as i32, ((1.0 - y / extent_m) * plot_px).round() as i32)
        };
        let width = |name: &str, font_px: i32| (name.len() as f64 * f64::from(font_px) * 0.62).ceil() as i32;
        // Nodes spread over the area, UAVs started in a ring formation around its centre.
        let nodes: Vec<(f64, f64)> = (0..20)
            .map(|j| {
                let (a, b) = ((j * 7 % 20) as f64, (j * 13 % 20) as f64);
                (150.0 + a * 85.0, 150.0 + b * 85.0)
            })
            .collect();
        let uavs: Vec<(f64, f64)> = (0..30)
            .map(|i| {
                let a = std::f64::consts::TAU * i as f64 / 30.0;
                let r = if i % 2 == 0 { 260.0 } else { 200.0 };
                (1000.0 + r * a.cos(), 1000.0 + r * a.sin())
            })
            .collect();
        let mut requests = Vec::new();
        let mut markers = Vec::new();
        for (j, &(x, y)) in nodes.iter().enumerate() {
            let anchor = px(x, y);
            requests.push(LabelRequest { anchor, size: (width(&format!("q{}", j + 1), 16), 19) });
            markers.push(LabelBox::around(anchor.0, anchor.1, 14, 14));
        }
        for (i, &(x, y)) in uavs.iter().enumerate() {
            let anchor = px(x, y);
            requests.push(LabelRequest { anchor, size: (width(&format!("uav{}", i + 1), 11), 13) });
            markers.push(LabelBox::around(anchor.0, anchor.1, 10, 10));
        }
        let bounds = LabelBox { x: 0, y: 0, w: plot_px as i32, h: plot_px as i32 };
        // Every label right of its point would overlap: the layout is dense enough to matter.
        let naive: Vec<LabelBox> = requests.iter().map(|r| candidates(r.anchor, r.size, 6)[0]).collect();
        assert!(no_two_intersect(&naive).is_err());
        let boxes = place_labels(&requests, &markers, Some(bounds), 6);
        assert_eq!(boxes.len(), 50);
        no_two_intersect(&boxes).unwrap();
        // Each label stays beside its point.
        for (b, r) in boxes.iter().zip(&requests) {
            let (cx, cy) = (b.x + b.w / 2, b.y + b.h / 2);
            assert!((cx - r.anchor.0).abs() <= 3 * 6 + r.size.0 && (cy - r.anchor.1).abs() <= 3 * 6 + 2 * r.size.1);
        }
    }
}
