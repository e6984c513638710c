//! Statistics of the trials: means and intervals, paired differences, Wilcoxon, the χ² band.

use super::*;

/// Two-sided 95 % band of the mean of `n` independent NEES values of `dof` degrees of freedom
/// each: the 2.5 % and 97.5 % quantiles of χ²(n·dof), divided by n (Wilson–Hilferty; within
/// 0.5 % of the exact quantiles from 30 degrees of freedom on). For 64 trials of 3 dof:
/// [2.43, 3.63]; of 1 dof: [0.68, 1.38].
pub fn chi2_mean_band(dof: f64, n: usize) -> (f64, f64) {
    let k = dof * n.max(1) as f64;
    let q = |z: f64| {
        let a = 2.0 / (9.0 * k);
        k * (1.0 - a + z * a.sqrt()).powi(3)
    };
    let n = n.max(1) as f64;
    (q(-1.959_964) / n, q(1.959_964) / n)
}

/// Paired differences `b − a` of a metric over the trials both variants ran.
pub fn paired(rows: &[TrialRow], a: u8, b: u8, metric: super::Metric) -> Vec<f64> {
    let by = |v: u8| -> BTreeMap<usize, f64> {
        rows.iter()
            .filter(|r| r.variant == v)
            .map(|r| (r.trial, r.metric(metric)))
            .collect()
    };
    let (ta, tb) = (by(a), by(b));
    ta.iter()
        .filter_map(|(t, x)| tb.get(t).map(|y| y - x))
        .collect()
}

/// Descriptive statistics.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Stats {
    /// Count.
    pub n: usize,
    /// Mean.
    pub mean: f64,
    /// Median.
    pub median: f64,
    /// Sample standard deviation.
    pub sd: f64,
    /// 95 % confidence interval of the mean (Student t), lower.
    pub ci_low: f64,
    /// Upper.
    pub ci_high: f64,
}

/// Two-sided 97.5 % Student-t quantile for `df` degrees of freedom.
pub(super) fn t975(df: usize) -> f64 {
    const T: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
        2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
        2.052, 2.048, 2.045, 2.042,
    ];
    if df == 0 {
        f64::NAN
    } else if df <= 30 {
        T[df - 1]
    } else {
        1.96 + 2.4 / df as f64
    }
}

/// Statistics of `x`.
pub fn stats(x: &[f64]) -> Stats {
    let n = x.len();
    let mean = x.iter().sum::<f64>() / n.max(1) as f64;
    let mut s = x.to_vec();
    s.sort_by(f64::total_cmp);
    let median = if n == 0 {
        f64::NAN
    } else if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    };
    let sd = if n > 1 {
        (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
    } else {
        f64::NAN
    };
    let h = t975(n.saturating_sub(1)) * sd / (n as f64).sqrt();
    Stats {
        n,
        mean,
        median,
        sd,
        ci_low: mean - h,
        ci_high: mean + h,
    }
}

/// Two-sided p-value of the Wilcoxon signed-rank test of paired differences `d` (zeros dropped,
/// average ranks for ties, normal approximation with tie and continuity corrections).
pub fn wilcoxon(d: &[f64]) -> f64 {
    let mut a: Vec<(f64, f64)> = d
        .iter()
        .filter(|v| **v != 0.0)
        .map(|v| (v.abs(), v.signum()))
        .collect();
    let n = a.len();
    if n == 0 {
        return 1.0;
    }
    a.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut ranks = vec![0.0; n];
    let mut tie = 0.0;
    let mut i = 0;
    while i < n {
        let mut j = i;
        while j + 1 < n && a[j + 1].0 == a[i].0 {
            j += 1;
        }
        let r = 0.5 * ((i + 1) + (j + 1)) as f64;
        for rk in ranks.iter_mut().take(j + 1).skip(i) {
            *rk = r;
        }
        let t = (j - i + 1) as f64;
        tie += t * t * t - t;
        i = j + 1;
    }
    let w: f64 = ranks
        .iter()
        .zip(&a)
        .filter(|(_, x)| x.1 > 0.0)
        .map(|(r, _)| r)
        .sum();
    let nf = n as f64;
    let mu = nf * (nf + 1.0) / 4.0;
    let var = nf * (nf + 1.0) * (2.0 * nf + 1.0) / 24.0 - tie / 48.0;
    if var <= 0.0 {
        return 1.0;
    }
    let z = ((w - mu).abs() - 0.5).max(0.0) / var.sqrt();
    (2.0 * (1.0 - normal_cdf(z))).min(1.0)
}

pub(super) fn normal_cdf(z: f64) -> f64 {
    // Abramowitz–Stegun 7.1.26 for erf; error below 1.5e-7
    let x = z / std::f64::consts::SQRT_2;
    let t = 1.0 / (1.0 + 0.327_591_1 * x.abs());
    let y = 1.0
        - (((((1.061_405_429 * t - 1.453_152_027) * t) + 1.421_413_741) * t - 0.284_496_736) * t
            + 0.254_829_592)
            * t
            * (-x * x).exp();
    0.5 * (1.0 + if x >= 0.0 { y } else { -y })
}

pub(super) type CellKey = CellId;
