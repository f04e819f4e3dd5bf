//! The contour interval the terrain's shader draws lines at. The terrain's
//! mesh is drawn tile by tile ([`super::terrain_tiles`]).

/// A contour interval for heights spanning `range_m`: 1, 2 or 5 times a
/// power of ten, about fifteen lines over the range (0 on a flat terrain).
pub fn contour_interval_m(range_m: f64) -> f32 {
    if !(range_m.is_finite() && range_m > 0.0) {
        return 0.0;
    }
    let rough = range_m / 15.0;
    let decade = 10f64.powf(rough.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|k| k * decade)
        .find(|&s| s >= rough)
        .unwrap_or(10.0 * decade);
    step as f32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn contour_intervals_are_round_and_about_fifteen_to_the_range() {
        assert_eq!(contour_interval_m(247.0), 20.0);
        assert_eq!(contour_interval_m(17.0), 2.0);
        assert_eq!(contour_interval_m(1.5), 0.1);
        assert_eq!(contour_interval_m(0.0), 0.0);
        assert_eq!(contour_interval_m(f64::NAN), 0.0);
    }
}
