//! SPSO's benchmark cost against its authors' MATLAB code: for 200 seeded
//! decision vectors, the nodes `SphericalToCart.m` decodes and the cost
//! `MyCost.m` gives, computed in GNU Octave by the authors' unchanged files
//! (`python/benchmarks/spso_reference.py` made `tests/fixtures/spso_reference.csv`),
//! equal quadplan's port; the bounds and the heading quirk are as the
//! reference sets them.

use quadplan::optim::Objective;
use quadplan::planning::spso::{DIMENSION, NODES, SpsoModel};

fn model() -> SpsoModel {
    let bytes = std::fs::read("maps/sites/terrain/ChrismasTerrain.tif").unwrap();
    SpsoModel::christmas_island_tiff(&bytes).unwrap()
}

/// (cost, vector, nodes) per row of the reference's CSV.
fn reference() -> Vec<(f64, Vec<f64>, Vec<f64>)> {
    let text = std::fs::read_to_string("tests/fixtures/spso_reference.csv").unwrap();
    text.lines()
        .skip(1)
        .map(|line| {
            let v: Vec<f64> = line
                .split(',')
                .map(|f| match f {
                    "Inf" => f64::INFINITY,
                    _ => f.parse().unwrap(),
                })
                .collect();
            assert_eq!(v.len(), 1 + DIMENSION + 3 * NODES);
            (v[0], v[1..=DIMENSION].to_vec(), v[DIMENSION + 1..].to_vec())
        })
        .collect()
}

#[test]
fn decoding_and_cost_equal_the_authors_code() {
    let m = model();
    let rows = reference();
    assert_eq!(rows.len(), 200);
    let (mut finite, mut worst_node, mut worst_cost) = (0, 0.0f64, 0.0f64);
    for (k, (cost, v, nodes)) in rows.iter().enumerate() {
        let got = m.decode(v);
        for (i, p) in got.iter().enumerate() {
            for c in 0..3 {
                worst_node = worst_node.max((p[c] - nodes[3 * i + c]).abs());
            }
        }
        let c = m.evaluate(v);
        if cost.is_infinite() {
            assert_eq!(c, f64::INFINITY, "vector {k}: the reference gives +inf, quadplan {c}");
        } else {
            finite += 1;
            assert!(c.is_finite(), "vector {k}: the reference gives {cost}, quadplan {c}");
            worst_cost = worst_cost.max(((c - cost) / cost).abs());
        }
    }
    eprintln!("{finite} finite costs; nodes differ by up to {worst_node:e}, costs by {worst_cost:e} relatively");
    assert!(worst_node < 1e-9, "nodes differ by up to {worst_node}");
    assert!(worst_cost < 1e-15, "costs differ by up to {worst_cost} relatively");
    assert!(finite >= 10, "the set needs finite costs: {finite}");
}

#[test]
fn the_bounds_and_the_heading_are_the_references() {
    let m = model();
    let space = m.search_space();
    let (lo, hi) = (space.lower(), space.upper());
    assert_eq!(lo.len(), DIMENSION);
    // r in [0, 2 |SE| / n]: |SE| = sqrt(600² + 700²).
    let r_max = 2.0 * (600.0f64.powi(2) + 700.0f64.powi(2)).sqrt() / 10.0;
    assert_eq!((lo[0], hi[0]), (0.0, r_max));
    assert_eq!(
        (lo[1], hi[1]),
        (-std::f64::consts::FRAC_PI_4, std::f64::consts::FRAC_PI_4)
    );
    // phi's range is centred on atan2(dy, dx), from x; the decoding measures phi from y.
    let phi0 = 0.5 * (lo[2] + hi[2]);
    assert!((phi0 - 700.0f64.atan2(600.0)).abs() < 1e-15);
    let mut v = vec![0.0; DIMENSION];
    v[0] = 50.0;
    v[2] = phi0;
    let first = m.decode(&v)[0];
    let heading_deg = (first[1] - 100.0).atan2(first[0] - 200.0).to_degrees();
    let line_deg = 700.0f64.atan2(600.0).to_degrees();
    assert!(
        (line_deg - heading_deg - 8.8).abs() < 0.05,
        "{heading_deg} against {line_deg}"
    );
    // Nodes are clipped into the box and the height band.
    let wild: Vec<f64> = (0..DIMENSION).map(|k| if k % 3 == 0 { 1e6 } else { 0.3 }).collect();
    for p in m.decode(&wild) {
        assert!((1.0..=1045.0).contains(&p[0]) && (1.0..=879.0).contains(&p[1]) && (100.0..=200.0).contains(&p[2]));
    }
    assert_eq!(m.evaluate(&[1.0; 3]), f64::INFINITY, "a vector of the wrong length");
}

#[test]
fn a_map_that_lays_the_dem_out_otherwise_is_refused_by_field() {
    let site =
        quadplan::planning::Map::load(std::path::Path::new("maps/sites/spso-christmas-island.toml"), 0.377).unwrap();
    assert!(SpsoModel::from_map(&site).is_ok());
    let mut north = site.clone();
    north.terrain.as_mut().unwrap().image_top = Some(quadplan::world::ImageTop::North);
    let e = SpsoModel::from_map(&north).unwrap_err().to_string();
    assert!(e.contains("terrain.image_top") && e.contains("south"), "{e}");
    let mut scaled = site.clone();
    scaled.terrain.as_mut().unwrap().height_scale_m = Some(2.0);
    assert!(SpsoModel::from_map(&scaled).is_err());
}
