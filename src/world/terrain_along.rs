//! A segment against the terrain: its exact lowest height above the ground
//! (at every crossing of its track with a grid line or a cell's diagonal,
//! where the height along it bends), and for the objective and the export
//! how far it dips below a floor above the ground, skipping the stretches
//! the pyramid of highest heights clears; and a flown path's lowest
//! height away from the stops on the ground.

use glam::{DVec2, DVec3};

use super::Terrain;

/// Cells along a segment's longer axis per stretch that the dip below a
/// floor checks against the pyramid before measuring it.
const STRETCH_CELLS: f64 = 8.0;
/// The most stretches a segment is cut into.
const MAX_STRETCHES: usize = 64;
/// How far a stretch must clear the floor above the pyramid's highest
/// ground to be skipped (m): far above the rounding of the crossings'
/// coordinates, so a skipped stretch would have measured no dip.
const CLEAR_MARGIN_M: f64 = 1e-9;

/// Around a mission stop on the ground, within this horizontal distance
/// (m), the vehicle lands on it: a flight's clearance to the terrain aloft
/// ([`Terrain::lowest_above_away_m`]) is not measured there.
pub const LANDING_RADIUS_M: f64 = 1.0;

impl Terrain {
    /// The lowest height above the ground of the points of `path` (m)
    /// that stand farther than [`LANDING_RADIUS_M`] horizontally from each
    /// of `stops_xy`, the stops on the ground; +inf where none does.
    pub fn lowest_above_away_m(&self, path: &[DVec3], stops_xy: &[DVec2]) -> f64 {
        let r2 = LANDING_RADIUS_M * LANDING_RADIUS_M;
        path.iter()
            .filter(|p| stops_xy.iter().all(|s| s.distance_squared(p.truncate()) > r2))
            .map(|p| self.height_above_m(*p))
            .fold(f64::INFINITY, f64::min)
    }

    /// The segment's track in grid units: where `a` and `b` stand.
    fn grid_track(&self, a: DVec3, b: DVec3) -> (DVec2, DVec2) {
        let (origin, _) = self.footprint_m();
        (
            (a.truncate() - origin) / self.cell_m(),
            (b.truncate() - origin) / self.cell_m(),
        )
    }

    /// The lowest height above the ground of the segment `a`-`b` (m),
    /// exactly: the ground is flat on each triangle, so the height along the
    /// segment is linear between the points where its track crosses a grid
    /// line or a cell's diagonal, and the lowest is at one of them or an end.
    pub fn lowest_above_along_m(&self, a: DVec3, b: DVec3) -> f64 {
        let (ua, ub) = self.grid_track(a, b);
        let (nx, ny) = self.size();
        let mut lowest = self.height_above_m(a).min(self.height_above_m(b));
        // Grid lines u = k, v = k and diagonals u - v = k, each linear in t.
        let tracks = [(ua.x, ub.x), (ua.y, ub.y), (ua.x - ua.y, ub.x - ub.y)];
        for (s0, s1) in tracks {
            if s0 == s1 {
                continue;
            }
            let (lo, hi) = (s0.min(s1).ceil(), s0.max(s1).floor());
            // At most a few times the grid's size: the segment is clamped to it below.
            let span = (hi - lo).clamp(-1.0, 3.0 * (nx + ny) as f64);
            let mut k = lo;
            while k <= lo + span {
                let t = (k - s0) / (s1 - s0);
                lowest = lowest.min(self.height_above_m(a.lerp(b, t)));
                k += 1.0;
            }
        }
        lowest
    }

    /// How far the segment `a`-`b` dips below `floor_m` above the ground
    /// (m, never negative): `floor_m` less [`Self::lowest_above_along_m`],
    /// or 0 at once where the segment's lowest point clears the highest
    /// ground in its box by `floor_m` (the pyramid's bound). A long segment
    /// is cut into stretches of about 8 cells (`STRETCH_CELLS`), measured from
    /// the one that may come lowest (by the pyramid) on; a stretch that
    /// cannot come below the floor, or below the lowest point measured so
    /// far, is not measured. The dip is the same to the bit: the lowest point
    /// lies in a stretch that is measured, at the same crossings by the same
    /// arithmetic.
    pub fn depth_below_along_m(&self, a: DVec3, b: DVec3, floor_m: f64) -> f64 {
        let (lo, hi) = (a.min(b), a.max(b));
        if lo.z >= self.highest_within_m(lo.truncate(), hi.truncate()) + floor_m {
            return 0.0;
        }
        let (ua, ub) = self.grid_track(a, b);
        let (nx, ny) = self.size();
        let cells = (ub - ua).abs().max_element();
        // A short segment, and one longer than the grid (the whole search
        // box is at most the grid), is measured whole.
        if !(cells > STRETCH_CELLS && cells <= (nx + ny) as f64) {
            return (floor_m - self.lowest_above_along_m(a, b)).max(0.0);
        }
        let stretches = ((cells / STRETCH_CELLS).ceil() as usize).min(MAX_STRETCHES);
        let tracks = [(ua.x, ub.x), (ua.y, ub.y), (ua.x - ua.y, ub.x - ub.y)];
        // Each stretch's parameters and the least height above the ground it
        // may reach (its lowest end over the pyramid's highest ground).
        let mut order = [(0.0, 0.0, 0.0, 0usize); MAX_STRETCHES];
        let mut p0 = a;
        for (c, slot) in order.iter_mut().enumerate().take(stretches) {
            let last = c + 1 == stretches;
            let t1 = if last { 1.0 } else { (c + 1) as f64 / stretches as f64 };
            let p1 = if last { b } else { a.lerp(b, t1) };
            let (lo, hi) = (p0.min(p1), p0.max(p1));
            let t0 = c as f64 / stretches as f64;
            *slot = (lo.z - self.highest_within_m(lo.truncate(), hi.truncate()), t0, t1, c);
            p0 = p1;
        }
        let order = &mut order[..stretches];
        order.sort_unstable_by(|x, y| x.0.total_cmp(&y.0));
        let mut lowest = f64::INFINITY;
        for &(bound, t0, t1, c) in order.iter() {
            // Measured only where it may dip below the floor and below the lowest so far.
            if bound - CLEAR_MARGIN_M >= floor_m.min(lowest) {
                break;
            }
            let last = c + 1 == stretches;
            if c == 0 {
                lowest = lowest.min(self.height_above_m(a));
            }
            if last {
                lowest = lowest.min(self.height_above_m(b));
            }
            for (s0, s1) in tracks {
                if s0 == s1 {
                    continue;
                }
                // The stretch's ends on this family; the whole segment's own ends exactly.
                let e0 = if c == 0 { s0 } else { s0 + t0 * (s1 - s0) };
                let e1 = if last { s1 } else { s0 + t1 * (s1 - s0) };
                let mut k = e0.min(e1).ceil();
                while k <= e0.max(e1).floor() {
                    let t = (k - s0) / (s1 - s0);
                    lowest = lowest.min(self.height_above_m(a.lerp(b, t)));
                    k += 1.0;
                }
            }
        }
        (floor_m - lowest).max(0.0)
    }
}
