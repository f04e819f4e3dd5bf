//! Comparing algorithms over many problems (Demšar 2006, "Statistical
//! comparisons of classifiers over multiple data sets", JMLR 7): ranks per
//! problem, mean ranks, Friedman's test with the tie correction, and
//! Nemenyi's critical difference for the critical-difference diagram.

use serde::{Deserialize, Serialize};

/// Ranks of `values` (lower is better: rank 1), ties sharing the mean of their ranks.
pub fn ranks(values: &[f64]) -> Vec<f64> {
    let mut order: Vec<usize> = (0..values.len()).collect();
    order.sort_by(|&a, &b| values[a].total_cmp(&values[b]));
    let mut out = vec![0.0; values.len()];
    let mut i = 0;
    while i < order.len() {
        let mut j = i;
        while j + 1 < order.len() && values[order[j + 1]] == values[order[i]] {
            j += 1;
        }
        let shared = 0.5 * ((i + 1) + (j + 1)) as f64;
        for &k in &order[i..=j] {
            out[k] = shared;
        }
        i = j + 1;
    }
    out
}

/// Friedman's test of k algorithms over n problems.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Friedman {
    /// Problems.
    pub n: usize,
    /// Algorithms.
    pub k: usize,
    /// Mean rank of each algorithm (1 = best).
    pub mean_ranks: Vec<f64>,
    /// The chi-square statistic, tie-corrected.
    pub chi2: f64,
    /// Its p-value, chi-square with k - 1 degrees of freedom.
    pub p_value: f64,
}

/// Friedman's test on `table` (one row per problem, one column per
/// algorithm, lower is better). `None` for fewer than 2 problems or
/// algorithms, ragged rows or non-finite values.
pub fn friedman(table: &[Vec<f64>]) -> Option<Friedman> {
    let n = table.len();
    let k = table.first()?.len();
    if n < 2 || k < 2 || table.iter().any(|r| r.len() != k || r.iter().any(|v| !v.is_finite())) {
        return None;
    }
    let mut rank_sums = vec![0.0; k];
    let mut ties = 0.0;
    for row in table {
        let r = ranks(row);
        for (s, v) in rank_sums.iter_mut().zip(&r) {
            *s += v;
        }
        let mut sorted = row.clone();
        sorted.sort_by(f64::total_cmp);
        let mut i = 0;
        while i < k {
            let mut j = i;
            while j + 1 < k && sorted[j + 1] == sorted[i] {
                j += 1;
            }
            let t = (j - i + 1) as f64;
            ties += t * t * t - t;
            i = j + 1;
        }
    }
    let (nf, kf) = (n as f64, k as f64);
    let sum_sq: f64 = rank_sums.iter().map(|r| r * r).sum();
    let statistic = 12.0 / (nf * kf * (kf + 1.0)) * sum_sq - 3.0 * nf * (kf + 1.0);
    let correction = 1.0 - ties / (nf * kf * (kf * kf - 1.0));
    let chi2 = if correction > 0.0 { statistic / correction } else { 0.0 };
    Some(Friedman {
        n,
        k,
        mean_ranks: rank_sums.iter().map(|r| r / nf).collect(),
        chi2,
        p_value: chi2_sf(chi2, kf - 1.0),
    })
}

/// Upper tail of the chi-square distribution with `df` degrees of freedom.
pub fn chi2_sf(x: f64, df: f64) -> f64 {
    if x <= 0.0 {
        return 1.0;
    }
    upper_regularized_gamma(0.5 * df, 0.5 * x)
}

/// Q(a, x) = Gamma(a, x) / Gamma(a): the series for x < a + 1, the continued
/// fraction (modified Lentz) otherwise, as in Numerical Recipes 6.2.
fn upper_regularized_gamma(a: f64, x: f64) -> f64 {
    let ln_prefix = a * x.ln() - x - libm::lgamma(a);
    if x < a + 1.0 {
        let (mut term, mut sum, mut ap) = (1.0 / a, 1.0 / a, a);
        for _ in 0..1000 {
            ap += 1.0;
            term *= x / ap;
            sum += term;
            if term.abs() < sum.abs() * 1e-16 {
                break;
            }
        }
        (1.0 - sum * ln_prefix.exp()).max(0.0)
    } else {
        let tiny = 1e-300;
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / tiny;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..1000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < tiny {
                d = tiny;
            }
            c = b + an / c;
            if c.abs() < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            let delta = d * c;
            h *= delta;
            if (delta - 1.0).abs() < 1e-16 {
                break;
            }
        }
        (ln_prefix.exp() * h).min(1.0)
    }
}

/// Studentized range statistic over sqrt(2) at alpha = 0.05 for k = 2..=10
/// algorithms (Demšar 2006, Table 5a).
const NEMENYI_Q_05: [f64; 9] = [1.960, 2.343, 2.569, 2.728, 2.850, 2.949, 3.031, 3.102, 3.164];

/// Nemenyi's critical difference of mean ranks at alpha = 0.05 for `k`
/// algorithms over `n` problems: CD = q sqrt(k (k + 1) / (6 n)); `None`
/// outside k = 2..=10 or for n = 0.
pub fn nemenyi_cd(k: usize, n: usize) -> Option<f64> {
    let q = *NEMENYI_Q_05.get(k.checked_sub(2)?)?;
    (n > 0).then(|| q * ((k * (k + 1)) as f64 / (6 * n) as f64).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranks_share_ties() {
        assert_eq!(ranks(&[3.0, 1.0, 2.0]), vec![3.0, 1.0, 2.0]);
        assert_eq!(ranks(&[1.0, 1.0, 3.0, 0.5]), vec![2.5, 2.5, 4.0, 1.0]);
    }

    #[test]
    fn friedman_matches_scipy_with_a_tie() {
        // scipy.stats.friedmanchisquare (SciPy 1.17.1) on these six problems x
        // three algorithms: statistic 7.913043478260865, p 0.019129536225545064.
        let table = vec![
            vec![1.0, 2.0, 3.0],
            vec![2.0, 1.0, 3.0],
            vec![1.0, 3.0, 2.0],
            vec![1.0, 2.0, 3.0],
            vec![1.5, 1.5, 3.0],
            vec![1.0, 2.0, 3.0],
        ];
        let f = friedman(&table).unwrap();
        assert!((f.chi2 - 7.913_043_478_260_865).abs() < 1e-12, "{}", f.chi2);
        assert!((f.p_value - 0.019_129_536_225_545_064).abs() < 1e-12, "{}", f.p_value);
        assert!(friedman(&table[..1]).is_none());
    }

    #[test]
    fn chi_square_tail_and_the_critical_difference_match_published_values() {
        // scipy.stats.chi2.sf(9.28, 3) = 0.025790724198756772 (Demšar's example, section 3.2.2).
        assert!((chi2_sf(9.28, 3.0) - 0.025_790_724_198_756_772).abs() < 1e-12);
        // chi2.sf(40, 4) = 4.328422607120966e-08 (= 21 e^-20), the continued-fraction branch.
        assert!((chi2_sf(40.0, 4.0) / 4.328_422_607_120_966e-8 - 1.0).abs() < 1e-10);
        // Demšar 2006, section 3.2.2: four algorithms on 14 data sets, CD = 1.25.
        assert!((nemenyi_cd(4, 14).unwrap() - 1.2536).abs() < 1e-3);
        assert!(nemenyi_cd(11, 14).is_none() && nemenyi_cd(4, 0).is_none());
    }
}
