//! The segments of a scan split further into straight pieces (split-and-merge, Douglas–Peucker),
//! so that each surface the robot sees — a wall, each side of a corner, a door jamb — is one piece
//! whose nearest point can stand for it (original-implementation.md §2.2 `computeObsPos`: one
//! point per costmap_converter polygon).

use publishers::msg::scan::SCAN_BEAMS;

use super::segments::Segments;

/// One straight piece: consecutive points of one segment. Neighbouring pieces of a segment share
/// their end point (the corner between them).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Piece {
    /// Index of its segment in [`Segments::segments`].
    pub segment: usize,
    /// Index of its first point in the segments' points.
    pub first: usize,
    /// Number of points (≥ 1).
    pub len: usize,
}

impl Piece {
    const EMPTY: Piece = Piece {
        segment: 0,
        first: 0,
        len: 0,
    };
}

/// A scan's straight pieces, in beam order, in fixed-capacity buffers (no allocation per scan).
#[derive(Debug, Clone)]
pub(super) struct Pieces {
    pieces: [Piece; SCAN_BEAMS],
    count: usize,
    /// The split's work list of point ranges (first, last), inclusive.
    stack: [(usize, usize); SCAN_BEAMS],
}

impl Pieces {
    pub fn new() -> Self {
        Self {
            pieces: [Piece::EMPTY; SCAN_BEAMS],
            count: 0,
            stack: [(0, 0); SCAN_BEAMS],
        }
    }

    /// Splits every segment of `segments` into pieces along which no point lies farther than
    /// `tolerance` (m) from the chord between the piece's end points: a range of points is split
    /// at its point farthest from the chord as long as that one is farther than `tolerance`.
    pub fn split(&mut self, segments: &Segments, tolerance: f64) {
        self.count = 0;
        let points = segments.points();
        for (s, seg) in segments.segments().iter().enumerate() {
            if seg.len == 0 {
                continue;
            }
            let mut top = 0;
            self.stack[top] = (seg.first, seg.first + seg.len - 1);
            top += 1;
            while top > 0 {
                top -= 1;
                let (a, b) = self.stack[top];
                match farthest_from_chord(&points[a..=b]) {
                    Some((k, d)) if d > tolerance => {
                        // The first half goes on top, so pieces come out in beam order. Each
                        // split shortens both halves, so the list never holds more ranges than
                        // a segment has points.
                        self.stack[top] = (a + k, b);
                        self.stack[top + 1] = (a, a + k);
                        top += 2;
                    }
                    _ => {
                        self.pieces[self.count] = Piece {
                            segment: s,
                            first: a,
                            len: b - a + 1,
                        };
                        self.count += 1;
                    }
                }
            }
        }
    }

    /// The pieces, in beam order.
    pub fn pieces(&self) -> &[Piece] {
        &self.pieces[..self.count]
    }
}

/// The inner point of `pts` farthest from the chord between its first and last point (the
/// first of equals), with its distance; `None` with fewer than 3 points. A chord of zero length
/// (a ring closing on itself) measures the distance to its end.
fn farthest_from_chord(pts: &[[f64; 2]]) -> Option<(usize, f64)> {
    if pts.len() < 3 {
        return None;
    }
    let (p, q) = (pts[0], pts[pts.len() - 1]);
    let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
    let length = dx.hypot(dy);
    let mut best: Option<(usize, f64)> = None;
    for (i, r) in pts.iter().enumerate().take(pts.len() - 1).skip(1) {
        let (ex, ey) = (r[0] - p[0], r[1] - p[1]);
        let d = if length > 0.0 {
            (dx * ey - dy * ex).abs() / length
        } else {
            ex.hypot(ey)
        };
        if best.is_none_or(|(_, b)| d > b) {
            best = Some((i, d));
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pieces_of_a_square_room_are_its_walls() {
        // A 4 × 4 m room around the laser: one ring segment, starting at −π in the middle of the
        // wall at x = −2, so that wall comes as two pieces and the others as one each.
        let image =
            super::super::segments::tests::image(|b| 2.0 / b.cos().abs().max(b.sin().abs()));
        let mut segments = Segments::new();
        segments.split(&image, 0.01, 0.8);
        assert_eq!(segments.segments().len(), 1);
        let mut pieces = Pieces::new();
        pieces.split(&segments, 0.08);
        let p = pieces.pieces();
        assert_eq!(p.len(), 5, "{p:?}");
        // In beam order, covering the ring, neighbours sharing their corner.
        assert_eq!(p[0].first, 0);
        for w in p.windows(2) {
            assert_eq!(w[1].first, w[0].first + w[0].len - 1, "{p:?}");
        }
        assert_eq!(p[4].first + p[4].len, SCAN_BEAMS);
        // Each piece lies on one wall.
        let pts = segments.points();
        for piece in p {
            let on = &pts[piece.first..piece.first + piece.len];
            let on_x = on.iter().all(|q| (q[0].abs() - 2.0).abs() < 1e-9);
            let on_y = on.iter().all(|q| (q[1].abs() - 2.0).abs() < 1e-9);
            assert!(on_x || on_y, "{piece:?}: {on:?}");
        }
        // A tolerance wider than the room merges it all.
        pieces.split(&segments, 10.0);
        assert_eq!(pieces.pieces().len(), 1);
    }

    #[test]
    fn pieces_farthest_from_chord_finds_the_corner() {
        // An L: along x to (1, 0), then up to (1, 1).
        let pts: Vec<[f64; 2]> = (0..=10)
            .map(|i| [0.1 * i as f64, 0.0])
            .chain((1..=10).map(|i| [1.0, 0.1 * i as f64]))
            .collect();
        let (k, d) = farthest_from_chord(&pts).unwrap();
        assert_eq!(k, 10);
        assert!((d - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-12, "{d}");
        // A straight run has nothing off its chord, and two points have no inner point.
        let (_, d) = farthest_from_chord(&pts[..11]).unwrap();
        assert!(d < 1e-12);
        assert_eq!(farthest_from_chord(&pts[..2]), None);
        // A closed chord measures from its end.
        let ring = [[0.0, 0.0], [0.0, 0.3], [0.0, 0.0]];
        assert_eq!(farthest_from_chord(&ring), Some((1, 0.3)));
    }
}
