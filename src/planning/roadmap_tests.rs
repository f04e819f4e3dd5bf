//! Unit tests of the roadmap starts (`roadmap.rs`).

use super::*;

fn sphere(center_m: DVec3, radius_m: f64) -> Obstacle {
    Obstacle { center_m, radius_m }
}

#[test]
fn a_route_around_a_wall_of_spheres_goes_through_its_gap() {
    // A wall of overlapping unit spheres across x = 5 (centres 1 m
    // apart, covering the box's whole y-z face) with one gap, y in
    // (7, 8): the straight line is blocked and the only way is the gap.
    let obstacles: Vec<Obstacle> = (0..=10)
        .filter(|k| ![7, 8].contains(k))
        .flat_map(|k| (0..=10).map(move |l| sphere(DVec3::new(5.0, k as f64, l as f64), 1.0)))
        .collect();
    let bounds = Bounds {
        min_m: DVec3::new(0.0, 0.0, 0.0),
        max_m: DVec3::new(10.0, 10.0, 10.0),
    };
    let stops = [
        DVec3::new(1.0, 2.0, 5.0),
        DVec3::new(9.0, 2.0, 5.0),
        DVec3::new(1.0, 2.0, 5.0),
    ];
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let params = RoadmapParams {
        uniform_nodes: 400,
        bridge_nodes: 400,
        ..RoadmapParams::default()
    };
    let graph = Roadmap::build(
        &bounds,
        &obstacles,
        &[],
        0.0,
        stops,
        &crease_nodes(&bounds, &obstacles, 0.0, &params),
        &params,
        &mut rng,
    );
    let route = graph.shortcut(&graph.shortest(0, 1).expect("the gap joins the two sides"));
    assert!(route.windows(2).all(|w| graph.segment_free(w[0], w[1])));
    let crossing = route
        .windows(2)
        .find(|w| (w[0].x - 5.0) * (w[1].x - 5.0) <= 0.0)
        .expect("the route crosses the wall");
    let t = (5.0 - crossing[0].x) / (crossing[1].x - crossing[0].x);
    let at = crossing[0].lerp(crossing[1], t);
    assert!(
        (at.y - 7.5).abs() < 0.75,
        "crosses the wall at y = {} (gap near 7..8)",
        at.y
    );
}

#[test]
fn disjoint_stops_get_no_route_and_starts_fall_back_to_the_straight_line() {
    let obstacles = [sphere(DVec3::new(5.0, 5.0, 5.0), 3.0)];
    let bounds = Bounds {
        min_m: DVec3::ZERO,
        max_m: DVec3::splat(10.0),
    };
    // The second stop sits inside the (inflated) obstacle: nothing joins it.
    let stops = [
        DVec3::new(1.0, 1.0, 1.0),
        DVec3::new(5.0, 5.0, 5.0),
        DVec3::new(9.0, 9.0, 9.0),
    ];
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let graph = Roadmap::build(
        &bounds,
        &obstacles,
        &[],
        0.5,
        stops,
        &[],
        &RoadmapParams::default(),
        &mut rng,
    );
    assert!(graph.shortest(0, 1).is_none());
    assert!(graph.shortest(0, 2).is_some());
    assert_eq!(
        point_at_fraction(&[DVec3::ZERO, DVec3::X, DVec3::new(1.0, 1.0, 0.0)], 0.75),
        DVec3::new(1.0, 0.5, 0.0)
    );
}
