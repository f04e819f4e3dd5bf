//! pycma's default box handling, `BoundTransform`: each coordinate of a
//! candidate is mapped into its interval by `BoxConstraintsLinQuadTransformation`
//! (pycma 4.x, `cma/transformations.py`), the identity inside the interval
//! but for a margin at each end where it bends quadratically back, continued
//! periodically (with mirroring) over the whole line. The search runs on the
//! untransformed points and the objective sees only points inside the box,
//! with no penalty that depends on the objective's values.

/// The transformation of one box, coordinate by coordinate.
#[derive(Clone, Debug, PartialEq)]
pub struct LinQuad {
    lower: Vec<f64>,
    upper: Vec<f64>,
    /// Widths of the quadratic margins at the lower and upper bound:
    /// min((ub - lb) / 2, max(1, |bound|) / 20), pycma's `margin_width2`.
    margin_lower: Vec<f64>,
    margin_upper: Vec<f64>,
}

impl LinQuad {
    /// The transformation of the box [lower, upper] (finite, lower < upper).
    pub fn new(lower: &[f64], upper: &[f64]) -> Self {
        let margin = |lb: f64, ub: f64, bound: f64| ((ub - lb) / 2.0).min(bound.abs().max(1.0) / 20.0);
        Self {
            lower: lower.to_vec(),
            upper: upper.to_vec(),
            margin_lower: lower.iter().zip(upper).map(|(&l, &u)| margin(l, u, l)).collect(),
            margin_upper: lower.iter().zip(upper).map(|(&l, &u)| margin(l, u, u)).collect(),
        }
    }

    /// Coordinate `i` of `x` mapped into [lower_i, upper_i].
    pub fn apply_coord(&self, i: usize, x: f64) -> f64 {
        let (lb, ub) = (self.lower[i], self.upper[i]);
        let (al, au) = (self.margin_lower[i], self.margin_upper[i]);
        let mut x = x;
        // Far from the box: shift by whole periods (pycma's _shift_or_mirror_into_invertible_i).
        if x < lb - 2.0 * al - (ub - lb) / 2.0 || x > ub + 2.0 * au + (ub - lb) / 2.0 {
            let period = 2.0 * (ub - lb + al + au);
            let start = lb - 2.0 * al - (ub - lb) / 2.0;
            x -= period * ((x - start) / period).floor();
        }
        if x > ub + au {
            x -= 2.0 * (x - ub - au);
        }
        if x < lb - al {
            x += 2.0 * (lb - al - x);
        }
        let y = if x < lb + al {
            lb + (x - (lb - al)).powi(2) / 4.0 / al
        } else if x < ub - au {
            x
        } else {
            ub - (x - (ub + au)).powi(2) / 4.0 / au
        };
        // Round-off at the ends (and NaN, to the middle).
        if y.is_nan() { 0.5 * (lb + ub) } else { y.clamp(lb, ub) }
    }

    /// `x` mapped into the box, in place.
    pub fn apply(&self, x: &mut [f64]) {
        for (i, v) in x.iter_mut().enumerate() {
            *v = self.apply_coord(i, *v);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identity_inside_and_bends_back_at_the_ends() {
        let t = LinQuad::new(&[-5.0], &[5.0]);
        // Margins max(1, 5) / 20 = 0.25 at both ends.
        for x in [-4.7, -1.0, 0.0, 3.3, 4.74] {
            assert_eq!(t.apply_coord(0, x), x);
        }
        // Quadratic: lb + (x - (lb - al))^2 / (4 al), so lb - al maps to lb.
        assert_eq!(t.apply_coord(0, -5.25), -5.0);
        assert!((t.apply_coord(0, -5.0) - (-5.0 + 0.0625)).abs() < 1e-15);
        assert_eq!(t.apply_coord(0, 5.25), 5.0);
        // Mirrored past the margin: lb - al - d maps as lb - al + d.
        assert!((t.apply_coord(0, -5.35) - t.apply_coord(0, -5.15)).abs() < 1e-15);
    }

    #[test]
    fn periodic_continuous_and_always_inside() {
        let t = LinQuad::new(&[0.0, 2.0], &[1.0, 2.5]);
        let period = 2.0 * (1.0 + 0.05 + 0.05);
        let mut prev = t.apply_coord(0, -20.0);
        let mut x = -20.0;
        while x < 20.0 {
            let y = t.apply_coord(0, x);
            assert!((0.0..=1.0).contains(&y), "{x} -> {y}");
            assert!((y - prev).abs() < 2e-3, "continuous at {x}");
            assert!((t.apply_coord(0, x + period) - y).abs() < 1e-9, "periodic at {x}");
            prev = y;
            x += 1e-3;
        }
        // A narrow interval's margins are capped by half its width... and 1/20.
        assert_eq!(t.apply_coord(1, 2.2), 2.2);
        assert!(t.apply_coord(1, f64::NAN) == 2.25 && t.apply_coord(1, 1e300) <= 2.5);
    }
}
