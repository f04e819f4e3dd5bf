//! Simple polygons in the plane: signed area, crossing edges (a polygon
//! that is not simple), and ear clipping into triangles. The no-fly
//! prisms are cut with it, and the view caps their walls with the same
//! triangles.

use glam::DVec2;

/// Twice the polygon's signed area: positive counter-clockwise.
pub(super) fn twice_area(ring: &[DVec2]) -> f64 {
    (0..ring.len())
        .map(|k| ring[k].perp_dot(ring[(k + 1) % ring.len()]))
        .sum()
}

/// The first pair of edges (by index) that touch or cross without being
/// neighbours, if any.
pub(super) fn crossing_edges(ring: &[DVec2]) -> Option<(usize, usize)> {
    let n = ring.len();
    let edge = |k: usize| (ring[k], ring[(k + 1) % n]);
    for i in 0..n {
        for j in i + 2..n {
            if i == 0 && j == n - 1 {
                continue;
            }
            let ((a, b), (c, d)) = (edge(i), edge(j));
            if segments_meet(a, b, c, d) {
                return Some((i, j));
            }
        }
    }
    None
}

fn segments_meet(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> bool {
    let side = |p: DVec2, q: DVec2, r: DVec2| (q - p).perp_dot(r - p);
    let (d1, d2, d3, d4) = (side(c, d, a), side(c, d, b), side(a, b, c), side(a, b, d));
    if ((d1 > 0.0) != (d2 > 0.0)) && ((d3 > 0.0) != (d4 > 0.0)) && d1 != 0.0 && d2 != 0.0 && d3 != 0.0 && d4 != 0.0 {
        return true;
    }
    let on = |p: DVec2, q: DVec2, r: DVec2| side(p, q, r) == 0.0 && r.cmpge(p.min(q)).all() && r.cmple(p.max(q)).all();
    on(c, d, a) || on(c, d, b) || on(a, b, c) || on(a, b, d)
}

/// A simple polygon (either sense) as triangles of corner indices, each
/// counter-clockwise: the pieces the prisms are cut into, and the caps the
/// view draws.
pub fn triangulate_polygon(ring: &[DVec2]) -> Vec<[usize; 3]> {
    if ring.len() < 3 || twice_area(ring) >= 0.0 {
        return ear_clip(ring);
    }
    // The same points counter-clockwise; a triangle keeps its corners' order.
    let reversed: Vec<DVec2> = ring.iter().rev().copied().collect();
    let last = ring.len() - 1;
    ear_clip(&reversed).into_iter().map(|t| t.map(|k| last - k)).collect()
}

/// Ear clipping of a simple counter-clockwise polygon: its triangles as
/// corner indices. A corner in line with its neighbours is dropped.
pub(super) fn ear_clip(ring: &[DVec2]) -> Vec<[usize; 3]> {
    let mut left: Vec<usize> = (0..ring.len()).collect();
    let mut out = Vec::with_capacity(ring.len().saturating_sub(2));
    let turn = |a: usize, b: usize, c: usize| (ring[b] - ring[a]).perp_dot(ring[c] - ring[b]);
    while left.len() > 3 {
        let n = left.len();
        let ear = (0..n).find(|&k| {
            let (a, b, c) = (left[(k + n - 1) % n], left[k], left[(k + 1) % n]);
            turn(a, b, c) > 0.0
                && left
                    .iter()
                    .filter(|&&v| v != a && v != b && v != c)
                    .all(|&v| !in_triangle(ring[v], ring[a], ring[b], ring[c]))
        });
        match ear {
            Some(k) => {
                out.push([left[(k + n - 1) % n], left[k], left[(k + 1) % n]]);
                left.remove(k);
            }
            // No ear: drop a corner in line with its neighbours, if any.
            None => match (0..n).find(|&k| turn(left[(k + n - 1) % n], left[k], left[(k + 1) % n]) == 0.0) {
                Some(k) => {
                    left.remove(k);
                }
                None => break,
            },
        }
    }
    if left.len() == 3 && turn(left[0], left[1], left[2]) > 0.0 {
        out.push([left[0], left[1], left[2]]);
    }
    out
}

/// Whether `p` lies in the counter-clockwise triangle `a`, `b`, `c` (its edges included).
fn in_triangle(p: DVec2, a: DVec2, b: DVec2, c: DVec2) -> bool {
    (b - a).perp_dot(p - a) >= 0.0 && (c - b).perp_dot(p - b) >= 0.0 && (a - c).perp_dot(p - c) >= 0.0
}
