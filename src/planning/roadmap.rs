//! Roadmap starts: which way around the obstacles each leg should go, from
//! the map's geometry, for the recommended planner's restarts.
//!
//! A probabilistic roadmap (Kavraki, Švestka, Latombe and Overmars, "Probabilistic
//! roadmaps for path planning in high-dimensional configuration spaces",
//! IEEE T-RA 1996) over the free space of the search box (every obstacle
//! inflated by the UAV radius and the safety margin), its nodes drawn
//! uniformly and by the bridge test (Hsu, Jiang, Reif and Sun, "The bridge
//! test for sampling narrow passages with probabilistic roadmap planners",
//! ICRA 2003: the midpoint of two nearby points that both lie inside
//! obstacles, kept when it is free). Each node is joined to its nearest
//! neighbours by the collision-free straight segments among them; Dijkstra's
//! shortest path from one stop to the next, shortened greedily (each vertex
//! joined to the farthest later one it sees), gives a leg's route, and the
//! route's points at a quarter, half and three quarters of its length are
//! the leg's three free waypoints.
//!
//! Why: on the built-in maps the best paths run along the creases where two
//! inflated obstacles overlap. A black-box restart lands in such a narrow
//! basin rarely (map 2's second leg: never in 200 measured restarts), while
//! a roadmap with bridge-test nodes finds it; CMA-ES then only has to polish.
//! The roadmap costs no objective evaluation (its time counts in a plan's).
//! Its random stream comes from the run's seed, so runs differ in their
//! roadmaps as in their optimiser's draws, and it draws in the box's own
//! coordinates, so a translated map gets translated starts.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use glam::DVec3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use super::PlanningProblem;
use super::map::{Bounds, Map, Obstacle};
use super::path::{HOLD_INDEX, MISSION_WAYPOINTS};
use crate::world::{Solid, penetration_depth_m};

/// Roadmap sizes: small enough that the starts of a map cost a few
/// milliseconds, large enough that map 2's crease route is found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoadmapParams {
    /// Roadmaps built, each with its own random stream: one start each.
    pub roadmaps: usize,
    /// Nodes drawn uniformly in the free space, per roadmap.
    pub uniform_nodes: usize,
    /// Nodes drawn by the bridge test, per roadmap, at most: the tries are
    /// bounded (50 per node asked for), and on maps of large overlapping
    /// spheres most tries fail (map 1: 5-17 of 100).
    pub bridge_nodes: usize,
    /// Nearest neighbours each node tries to join.
    pub neighbours: usize,
    /// Spread of the bridge test's second point, as a fraction of the box's largest side.
    pub bridge_spread_fraction: f64,
    /// Nodes on each circle where two inflated obstacles overlap (the
    /// crease of their union), set just outside both.
    pub crease_nodes: usize,
    /// How far outside both obstacles the crease nodes sit (m).
    pub crease_offset_m: f64,
}

impl Default for RoadmapParams {
    fn default() -> Self {
        Self {
            roadmaps: 4,
            uniform_nodes: 100,
            bridge_nodes: 100,
            neighbours: 12,
            bridge_spread_fraction: 0.05,
            crease_nodes: 16,
            crease_offset_m: 0.05,
        }
    }
}

/// Decision vectors (the six free waypoints, as [`super::PlanningProblem::decision_vector`]
/// lays them out) from `params.roadmaps` roadmaps on `map`, obstacles
/// inflated by `inflate_m`, drawn from a random stream of their own for
/// `seed` (the run's seed: each run gets its own roadmaps, and the
/// optimiser's stream is the same with or without them). A leg whose stops
/// a roadmap does not join gets the straight line's points. Every start
/// lies in the box.
pub fn roadmap_starts(map: &Map, inflate_m: f64, params: &RoadmapParams, seed: u64) -> Vec<Vec<f64>> {
    let m = &map.mission;
    let stops = [m.start_m, m.hold_m, m.release_m];
    // The creases are the map's, the same in every roadmap.
    let creases = crease_nodes(&map.bounds, &map.obstacles, inflate_m, params);
    let solids = map.shaped_solids();
    (0..params.roadmaps)
        .map(|r| {
            let stream = seed ^ 0x0b0a_d4a9_5eed_0000;
            let mut rng = ChaCha8Rng::seed_from_u64(stream.wrapping_add((r as u64) << 32));
            let graph = Roadmap::build(
                &map.bounds,
                &map.obstacles,
                &solids,
                inflate_m,
                stops,
                &creases,
                params,
                &mut rng,
            );
            // decision_vector reads only the free waypoints (the stops stay zero here).
            let mut waypoints_m = [DVec3::ZERO; MISSION_WAYPOINTS];
            for (leg, (from, to)) in [(0, 1), (1, 2)].into_iter().enumerate() {
                let (a, b) = (stops[from], stops[to]);
                let route = graph.shortest(from, to).map(|r| graph.shortcut(&r));
                for q in 1..=3 {
                    let f = q as f64 / 4.0;
                    let p = match &route {
                        Some(route) => point_at_fraction(route, f),
                        None => a.lerp(b, f),
                    };
                    waypoints_m[leg * HOLD_INDEX + q] = p.clamp(map.bounds.min_m, map.bounds.max_m);
                }
            }
            PlanningProblem::decision_vector(&waypoints_m)
        })
        .collect()
}

/// Nodes (the mission's stops first) and collision-free edges.
struct Roadmap<'a> {
    nodes: Vec<DVec3>,
    edges: Vec<Vec<(usize, f64)>>,
    obstacles: &'a [Obstacle],
    /// The map's cylinders and boxes.
    solids: &'a [Solid],
    inflate_m: f64,
}

impl<'a> Roadmap<'a> {
    #[allow(clippy::too_many_arguments)] // the map's parts, borrowed apart so tests can build one
    fn build(
        bounds: &Bounds,
        obstacles: &'a [Obstacle],
        solids: &'a [Solid],
        inflate_m: f64,
        stops: [DVec3; 3],
        creases: &[DVec3],
        params: &RoadmapParams,
        rng: &mut ChaCha8Rng,
    ) -> Self {
        let mut map = Self {
            nodes: [&stops[..], creases].concat(),
            edges: Vec::new(),
            obstacles,
            solids,
            inflate_m,
        };
        let span = bounds.max_m - bounds.min_m;
        let uniform = |rng: &mut ChaCha8Rng| bounds.min_m + span * DVec3::new(rng.random(), rng.random(), rng.random());
        // Bounded tries: a map with no obstacles (or all of them outside the box) has no bridges.
        let tries = 50 * (params.uniform_nodes + params.bridge_nodes);
        let spread = params.bridge_spread_fraction * span.max_element();
        let (mut free, mut bridges) = (0, 0);
        for _ in 0..tries {
            if free < params.uniform_nodes {
                let p = uniform(rng);
                if map.point_free(p) {
                    map.nodes.push(p);
                    free += 1;
                }
            }
            if bridges < params.bridge_nodes {
                let p = uniform(rng);
                if !map.point_free(p) {
                    let step = DVec3::new(
                        StandardNormal.sample(rng),
                        StandardNormal.sample(rng),
                        StandardNormal.sample(rng),
                    );
                    let q = p + spread * step;
                    let mid = 0.5 * (p + q);
                    if !map.point_free(q) && bounds.contains(mid) && map.point_free(mid) {
                        map.nodes.push(mid);
                        bridges += 1;
                    }
                }
            }
            if free >= params.uniform_nodes && bridges >= params.bridge_nodes {
                break;
            }
        }
        map.join(params.neighbours);
        map
    }

    fn point_free(&self, p: DVec3) -> bool {
        point_free(self.obstacles, self.inflate_m, p)
            && self
                .solids
                .iter()
                .all(|s| s.signed_distance_to_point_m(p) >= self.inflate_m)
    }

    fn segment_free(&self, a: DVec3, b: DVec3) -> bool {
        // A segment lies within half its length of its midpoint: far pairs skip the exact test.
        let (mid, half) = (0.5 * (a + b), 0.5 * a.distance(b));
        self.obstacles.iter().all(|o| {
            let far = o.radius_m + self.inflate_m + half;
            mid.distance_squared(o.center_m) >= far * far || penetration_depth_m(a, b, o, self.inflate_m) == 0.0
        }) && self.solids.iter().all(|s| {
            !s.may_reach_box(a.min(b), a.max(b), self.inflate_m) || s.penetration_depth_m(a, b, self.inflate_m) == 0.0
        })
    }

    /// Joins every node to those of its `k` nearest that it sees.
    fn join(&mut self, k: usize) {
        let n = self.nodes.len();
        self.edges = vec![Vec::new(); n];
        if k == 0 {
            return;
        }
        // The k nearest so far, nearest first (k is small: insertion beats a full selection).
        let mut near: Vec<(f64, usize)> = Vec::with_capacity(k + 1);
        for i in 0..n {
            near.clear();
            let p = self.nodes[i];
            for (j, q) in self.nodes.iter().enumerate() {
                let d2 = p.distance_squared(*q);
                if j == i || (near.len() == k && d2 >= near[k - 1].0) {
                    continue;
                }
                let at = near.partition_point(|&(e, _)| e <= d2);
                near.insert(at, (d2, j));
                near.truncate(k);
            }
            for &(_, j) in &near {
                // Each pair once: j's list may hold i too.
                if self.edges[i].iter().any(|&(e, _)| e == j) {
                    continue;
                }
                if self.segment_free(self.nodes[i], self.nodes[j]) {
                    let d = self.nodes[i].distance(self.nodes[j]);
                    self.edges[i].push((j, d));
                    self.edges[j].push((i, d));
                }
            }
        }
    }

    /// Dijkstra's shortest route from node `from` to node `to`, or `None` when they are not joined.
    fn shortest(&self, from: usize, to: usize) -> Option<Vec<DVec3>> {
        let n = self.nodes.len();
        let (mut dist, mut prev) = (vec![f64::INFINITY; n], vec![usize::MAX; n]);
        let mut queue = BinaryHeap::new();
        dist[from] = 0.0;
        queue.push(Queued(0.0, from));
        while let Some(Queued(d, i)) = queue.pop() {
            if i == to {
                break;
            }
            if d > dist[i] {
                continue;
            }
            for &(j, w) in &self.edges[i] {
                if d + w < dist[j] {
                    dist[j] = d + w;
                    prev[j] = i;
                    queue.push(Queued(d + w, j));
                }
            }
        }
        if !dist[to].is_finite() {
            return None;
        }
        let mut route = vec![self.nodes[to]];
        let mut i = to;
        while i != from {
            i = prev[i];
            route.push(self.nodes[i]);
        }
        route.reverse();
        Some(route)
    }

    /// The route with every vertex joined to the farthest later vertex it sees.
    fn shortcut(&self, route: &[DVec3]) -> Vec<DVec3> {
        let mut out = vec![route[0]];
        let mut i = 0;
        while i + 1 < route.len() {
            let mut j = route.len() - 1;
            while j > i + 1 && !self.segment_free(route[i], route[j]) {
                j -= 1;
            }
            out.push(route[j]);
            i = j;
        }
        out
    }
}

/// True when `p` lies outside every obstacle inflated by `inflate_m`.
fn point_free(obstacles: &[Obstacle], inflate_m: f64, p: DVec3) -> bool {
    obstacles.iter().all(|o| {
        let reach = o.radius_m + inflate_m;
        p.distance_squared(o.center_m) >= reach * reach
    })
}

/// Nodes around every circle where two inflated obstacles meet, pushed
/// `crease_offset_m` outside both, kept where free and in the box: the
/// shortest way past two overlapping obstacles runs along that crease,
/// which uniform samples reach only by luck.
fn crease_nodes(bounds: &Bounds, obstacles: &[Obstacle], inflate_m: f64, params: &RoadmapParams) -> Vec<DVec3> {
    let grown = |o: &Obstacle| o.radius_m + inflate_m + params.crease_offset_m;
    let mut found = Vec::new();
    for (i, a) in obstacles.iter().enumerate() {
        for b in &obstacles[i + 1..] {
            let (ra, rb) = (grown(a), grown(b));
            let d = a.center_m.distance(b.center_m);
            if d >= ra + rb || d <= (ra - rb).abs() {
                continue;
            }
            // The circle's plane is `along` from a's centre on the line of centres.
            let axis = (b.center_m - a.center_m) / d;
            let along = (d * d + ra * ra - rb * rb) / (2.0 * d);
            let radius = (ra * ra - along * along).max(0.0).sqrt();
            let centre = a.center_m + axis * along;
            let (u, v) = axis.any_orthonormal_pair();
            for k in 0..params.crease_nodes {
                let angle = std::f64::consts::TAU * k as f64 / params.crease_nodes as f64;
                let p = centre + radius * (angle.cos() * u + angle.sin() * v);
                if bounds.contains(p) && point_free(obstacles, inflate_m, p) {
                    found.push(p);
                }
            }
        }
    }
    found
}

/// A queue entry of Dijkstra's search: nearest first.
struct Queued(f64, usize);

impl PartialEq for Queued {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Queued {}
impl PartialOrd for Queued {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Queued {
    fn cmp(&self, other: &Self) -> Ordering {
        other.0.total_cmp(&self.0).then(other.1.cmp(&self.1))
    }
}

/// The point of the polyline at `fraction` of its length.
fn point_at_fraction(polyline: &[DVec3], fraction: f64) -> DVec3 {
    let total: f64 = polyline.windows(2).map(|w| w[0].distance(w[1])).sum();
    let mut left = fraction * total;
    for w in polyline.windows(2) {
        let d = w[0].distance(w[1]);
        if left <= d && d > 0.0 {
            return w[0].lerp(w[1], left / d);
        }
        left -= d;
    }
    polyline[polyline.len() - 1]
}

#[cfg(test)]
#[path = "roadmap_tests.rs"]
mod tests;
