//! Statistics for comparing algorithms across seeds: summary figures and the
//! Wilcoxon signed-rank test for paired samples (same seed, same start
//! population, two algorithms).
//!
//! The test is two-sided. Zero differences are dropped (Wilcoxon's original
//! treatment); tied absolute differences get average ranks. With no ties and
//! at most [`EXACT_MAX_N`] pairs the p-value is exact (the null distribution
//! of W+ counted by dynamic programming); otherwise the normal approximation
//! with tie correction and continuity correction is used.

use serde::{Deserialize, Serialize};

/// Largest sample for the exact null distribution.
pub const EXACT_MAX_N: usize = 50;

/// Result of a Wilcoxon signed-rank test.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Wilcoxon {
    /// Pairs with a non-zero difference.
    pub n: usize,
    /// Sum of the ranks of the positive differences (a - b > 0).
    pub w_plus: f64,
    /// Sum of the ranks of the negative differences.
    pub w_minus: f64,
    /// Two-sided p-value (1 when every difference is zero).
    pub p_value: f64,
    /// True when the p-value is exact, false for the normal approximation.
    pub exact: bool,
}

/// Wilcoxon signed-rank test of paired samples `a` and `b` (same length).
/// Returns `None` when the lengths differ or a value is not finite.
pub fn wilcoxon_signed_rank(a: &[f64], b: &[f64]) -> Option<Wilcoxon> {
    if a.len() != b.len() || a.iter().chain(b).any(|v| !v.is_finite()) {
        return None;
    }
    let d: Vec<f64> = a.iter().zip(b).map(|(x, y)| x - y).filter(|d| *d != 0.0).collect();
    let n = d.len();
    if n == 0 {
        return Some(Wilcoxon {
            n: 0,
            w_plus: 0.0,
            w_minus: 0.0,
            p_value: 1.0,
            exact: true,
        });
    }
    let mut idx: Vec<usize> = (0..n).collect();
    idx.sort_by(|&i, &j| d[i].abs().total_cmp(&d[j].abs()));
    let mut ranks = vec![0.0; n];
    let mut ties = false;
    let mut tie_term = 0.0;
    let mut k = 0;
    while k < n {
        let mut m = k;
        while m + 1 < n && d[idx[m + 1]].abs() == d[idx[k]].abs() {
            m += 1;
        }
        let t = (m - k + 1) as f64;
        if m > k {
            ties = true;
            tie_term += t * t * t - t;
        }
        let avg = 0.5 * ((k + 1) + (m + 1)) as f64;
        for &i in &idx[k..=m] {
            ranks[i] = avg;
        }
        k = m + 1;
    }
    // `+ 0.0` turns the empty sum's -0 into 0.
    let w_plus: f64 = (0..n).filter(|&i| d[i] > 0.0).map(|i| ranks[i]).sum::<f64>() + 0.0;
    let total = (n * (n + 1)) as f64 / 2.0;
    let w_minus = total - w_plus;
    let (p_value, exact) = if !ties && n <= EXACT_MAX_N {
        (exact_two_sided(n, w_plus.min(w_minus).round() as usize), true)
    } else {
        let mean = total / 2.0;
        let var = (n * (n + 1) * (2 * n + 1)) as f64 / 24.0 - tie_term / 48.0;
        let z = ((w_plus - mean).abs() - 0.5).max(0.0) / var.sqrt();
        ((2.0 * normal_sf(z)).min(1.0), false)
    };
    Some(Wilcoxon {
        n,
        w_plus,
        w_minus,
        p_value,
        exact,
    })
}

/// P(W <= w) * 2 under the null, capped at 1, for n pairs without ties.
fn exact_two_sided(n: usize, w: usize) -> f64 {
    let max = n * (n + 1) / 2;
    // counts[s] = number of sign assignments with W+ = s.
    let mut counts = vec![0f64; max + 1];
    counts[0] = 1.0;
    for r in 1..=n {
        for s in (r..=max).rev() {
            counts[s] += counts[s - r];
        }
    }
    let total = 2f64.powi(n as i32);
    let tail: f64 = counts[..=w.min(max)].iter().sum();
    (2.0 * tail / total).min(1.0)
}

/// Upper tail of the standard normal, 1 - Phi(z), from libm's erfc (accurate
/// to a few ulps, so small p-values keep their digits).
pub fn normal_sf(z: f64) -> f64 {
    0.5 * libm::erfc(z / std::f64::consts::SQRT_2)
}

/// Mean and sample standard deviation (0 for one value; NaN for none).
pub fn mean_std(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let var = if v.len() > 1 {
        v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)
    } else {
        0.0
    };
    (mean, var.sqrt())
}

/// The `q` quantile (0..1) by linear interpolation between order statistics; NaN when empty.
pub fn quantile(v: &[f64], q: f64) -> f64 {
    let mut s: Vec<f64> = v.to_vec();
    s.sort_by(f64::total_cmp);
    if s.is_empty() {
        return f64::NAN;
    }
    let pos = q.clamp(0.0, 1.0) * (s.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    s[lo] + (s[hi] - s[lo]) * (pos - lo as f64)
}

/// The median (mean of the middle two for an even count).
pub fn median(v: &[f64]) -> f64 {
    quantile(v, 0.5)
}

/// Tukey's box-plot figures of a sample.
#[derive(Clone, Debug, PartialEq)]
pub struct BoxStats {
    /// Lower quartile.
    pub q1: f64,
    /// Median.
    pub median: f64,
    /// Upper quartile.
    pub q3: f64,
    /// Smallest value no further than 1.5 IQR below the box.
    pub whisker_lo: f64,
    /// Largest value no further than 1.5 IQR above the box.
    pub whisker_hi: f64,
    /// The values beyond the whiskers, drawn one by one.
    pub outliers: Vec<f64>,
}

impl BoxStats {
    /// Tukey's box of the finite values of `v` (quartiles by [`quantile`]);
    /// `None` when there are none. Whiskers end at data, not at the fences.
    pub fn tukey(v: &[f64]) -> Option<Self> {
        let finite: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
        if finite.is_empty() {
            return None;
        }
        let (q1, median, q3) = (quantile(&finite, 0.25), quantile(&finite, 0.5), quantile(&finite, 0.75));
        let (fence_lo, fence_hi) = (q1 - 1.5 * (q3 - q1), q3 + 1.5 * (q3 - q1));
        let inside = || finite.iter().copied().filter(|x| (fence_lo..=fence_hi).contains(x));
        let mut outliers: Vec<f64> = finite
            .iter()
            .copied()
            .filter(|x| !(fence_lo..=fence_hi).contains(x))
            .collect();
        outliers.sort_by(f64::total_cmp);
        Some(Self {
            q1,
            median,
            q3,
            // The quartiles lie inside the fences, so neither fold stays infinite.
            whisker_lo: inside().fold(f64::INFINITY, f64::min).min(q1),
            whisker_hi: inside().fold(f64::NEG_INFINITY, f64::max).max(q3),
            outliers,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tukey_whiskers_end_at_data_and_outliers_are_kept() {
        let v = [10.0, 11.0, 12.0, 13.0, 14.0, 40.0, f64::NAN];
        let b = BoxStats::tukey(&v).unwrap();
        assert_eq!((b.q1, b.median, b.q3), (11.25, 12.5, 13.75));
        // Fences at 7.5 and 17.5: the whiskers stop at the data inside them.
        assert_eq!((b.whisker_lo, b.whisker_hi), (10.0, 14.0));
        assert_eq!(b.outliers, vec![40.0]);
        assert!(BoxStats::tukey(&[f64::NAN]).is_none());
        let one = BoxStats::tukey(&[3.0]).unwrap();
        assert_eq!((one.whisker_lo, one.q1, one.q3, one.whisker_hi), (3.0, 3.0, 3.0, 3.0));
    }

    #[test]
    fn exact_p_matches_tables() {
        // n = 10, all differences positive: W- = 0, p = 2 / 1024.
        let a: Vec<f64> = (1..=10).map(f64::from).collect();
        let b = vec![0.0; 10];
        let w = wilcoxon_signed_rank(&a, &b).unwrap();
        assert!(w.exact);
        assert_eq!(w.w_plus, 55.0);
        assert!((w.p_value - 2.0 / 1024.0).abs() < 1e-12, "{}", w.p_value);
        // n = 10, critical value W = 8 at two-sided alpha 0.05 (standard tables: p(W<=8) = 0.0244 one-sided).
        let p8 = exact_two_sided(10, 8);
        assert!((p8 - 0.048_828).abs() < 1e-5, "{p8}");
        let p9 = exact_two_sided(10, 9);
        assert!(p9 > 0.05, "{p9}");
    }

    #[test]
    fn symmetric_differences_give_p_one() {
        let a = [1.0, -2.0, -3.0, 4.0];
        let b = [0.0; 4];
        let w = wilcoxon_signed_rank(&a, &b).unwrap();
        assert_eq!(w.w_plus, w.w_minus);
        assert!((w.p_value - 1.0).abs() < 1e-12);
        let same = wilcoxon_signed_rank(&b, &b).unwrap();
        assert_eq!((same.n, same.p_value), (0, 1.0));
    }

    #[test]
    fn normal_approximation_with_ties() {
        // 30 pairs with tied magnitudes: normal approximation, strongly significant.
        let a: Vec<f64> = (0..30).map(|i| 1.0 + (i % 5) as f64).collect();
        let b = vec![0.0; 30];
        let w = wilcoxon_signed_rank(&a, &b).unwrap();
        assert!(!w.exact);
        assert!(w.p_value < 1e-5, "{}", w.p_value);
        assert!((normal_sf(1.959_964) - 0.025).abs() < 1e-6);
        // scipy.stats.norm.sf at 1.96, 3, 5 and 8 (SciPy 1.x, double precision).
        for (z, sf) in [
            (1.96, 0.024_997_895_148_220_435),
            (3.0, 0.001_349_898_031_630_094_6),
            (5.0, 2.866_515_718_791_939e-7),
            (8.0, 6.220_960_574_271_785e-16),
        ] {
            let got = normal_sf(z);
            assert!((got - sf).abs() <= 1e-12 * sf, "sf({z}) = {got:e}, not {sf:e}");
        }
        assert!(wilcoxon_signed_rank(&[1.0], &[f64::NAN]).is_none());
        assert!(wilcoxon_signed_rank(&[1.0], &[]).is_none());
    }

    #[test]
    #[allow(clippy::approx_constant)] // 3.14 is a data value of SciPy's example
    fn p_values_match_scipy() {
        // Reference values from scipy.stats.wilcoxon (SciPy 1.17.1), written
        // here, not recomputed: `wilcoxon(x, y, method='exact')`, and
        // `wilcoxon(a, b, zero_method='wilcox', correction=True, method='approx')`.
        // `statistic` is min(W+, W-).
        // 1. SciPy's documentation example (Hollander and Wolfe's depression
        //    scale), nine pairs, no ties: exact, W = 5, p = 0.0390625.
        let x = [1.83, 0.50, 1.62, 2.48, 1.68, 1.88, 1.55, 3.06, 1.30];
        let y = [0.878, 0.647, 0.598, 2.05, 1.06, 1.29, 1.06, 3.14, 1.29];
        let w = wilcoxon_signed_rank(&x, &y).unwrap();
        assert!(w.exact);
        assert_eq!(w.w_plus.min(w.w_minus), 5.0);
        assert!((w.p_value - 0.0390625).abs() < 1e-15, "{}", w.p_value);
        // 2. Fifteen pairs, one zero difference (dropped) and many ties: the
        //    normal approximation with tie and continuity corrections,
        //    W = 13.5, p = 0.013328328780817546.
        let a = [
            3.1, 2.0, 4.5, 1.0, 2.0, 5.5, 3.3, 2.0, 6.1, 4.0, 1.5, 2.5, 3.0, 7.0, 2.2,
        ];
        let b = [
            2.1, 3.0, 3.5, 1.0, 1.0, 3.5, 2.3, 3.0, 4.1, 2.0, 2.5, 1.5, 1.0, 4.0, 1.2,
        ];
        let w = wilcoxon_signed_rank(&a, &b).unwrap();
        assert!(!w.exact);
        assert_eq!((w.n, w.w_plus.min(w.w_minus)), (14, 13.5));
        assert!((w.p_value - 0.013_328_328_780_817_546).abs() < 1e-12, "{}", w.p_value);
        // 3. Sixty pairs against zero, no ties: past the exact limit, so the
        //    normal approximation, W = 795, p = 0.3790155860994756.
        let u = [
            0.30123, 0.598746, 0.025862, -0.590592, -0.154671, -0.691647, 0.360144, 1.640215, -0.192207, -0.320475,
            0.789842, 0.656887, 0.405414, -0.630468, 0.270748, 0.995303, -1.044215, -0.157616, -1.601223, -0.989538,
            -1.541735, 0.064909, -0.967446, 0.571264, 0.456751, 0.113069, -2.21676, -0.238693, 0.251499, 0.413309,
            -1.230136, -0.177753, -0.678519, -0.508837, 1.360899, -0.507535, 0.267478, 1.18439, -0.2836, 0.188298,
            0.410464, 0.363782, -0.925056, 0.37614, 1.658823, -1.247145, 1.159383, 0.419354, -0.34147, 2.300417,
            1.06226, -0.899289, 0.374516, 0.87669, 0.111218, 0.98291, 0.233483, 0.967248, 1.738523, -0.375662,
        ];
        let w = wilcoxon_signed_rank(&u, &[0.0; 60]).unwrap();
        assert!(!w.exact);
        assert_eq!(w.w_plus.min(w.w_minus), 795.0);
        assert!((w.p_value - 0.379_015_586_099_475_6).abs() < 1e-12, "{}", w.p_value);
    }

    #[test]
    fn quantiles_interpolate() {
        let v = [4.0, 1.0, 3.0, 2.0];
        assert_eq!(median(&v), 2.5);
        assert_eq!(quantile(&v, 0.0), 1.0);
        assert_eq!(quantile(&v, 1.0), 4.0);
        assert!((quantile(&v, 0.25) - 1.75).abs() < 1e-12);
        let (m, s) = mean_std(&v);
        assert!((m - 2.5).abs() < 1e-12 && (s - 1.290_994).abs() < 1e-6);
    }
}
