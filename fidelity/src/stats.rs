//! Small order statistics and a least-squares line, for the aggregations.

/// The `q`-quantile (0..=1) of `x` by linear interpolation between order
/// statistics (numpy's default, type 7). `None` for an empty input. Infinite
/// values sort last (a partner that never turned counts as the slowest).
#[must_use]
pub fn quantile(x: &[f64], q: f64) -> Option<f64> {
    if x.is_empty() {
        return None;
    }
    let mut s = x.to_vec();
    s.sort_by(f64::total_cmp);
    let pos = q.clamp(0.0, 1.0) * (s.len() - 1) as f64;
    let lo = pos.floor() as usize;
    let hi = pos.ceil() as usize;
    if lo == hi || s[lo] == s[hi] {
        return Some(s[lo]);
    }
    if !s[hi].is_finite() {
        return Some(s[hi]);
    }
    let w = pos - lo as f64;
    Some(s[lo] + w * (s[hi] - s[lo]))
}

/// The median of `x`.
#[must_use]
pub fn median(x: &[f64]) -> Option<f64> {
    quantile(x, 0.5)
}

/// Fraction of `x` for which `pred` holds; `None` for an empty input.
#[must_use]
pub fn fraction(x: &[f64], pred: impl Fn(f64) -> bool) -> Option<f64> {
    if x.is_empty() {
        return None;
    }
    Some(x.iter().filter(|&&v| pred(v)).count() as f64 / x.len() as f64)
}

/// A least-squares line `y = intercept + slope x` with the standard error of
/// the slope.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineFit {
    /// Slope.
    pub slope: f64,
    /// Intercept.
    pub intercept: f64,
    /// Standard error of the slope (ordinary least squares, n - 2 degrees of
    /// freedom).
    pub slope_se: f64,
    /// Number of points.
    pub n: usize,
}

/// Ordinary least squares of `y` on `x`; `None` with fewer than 3 points or
/// no spread in `x`.
#[must_use]
pub fn line_fit(x: &[f64], y: &[f64]) -> Option<LineFit> {
    let n = x.len().min(y.len());
    if n < 3 {
        return None;
    }
    let nf = n as f64;
    let mx = x[..n].iter().sum::<f64>() / nf;
    let my = y[..n].iter().sum::<f64>() / nf;
    let sxx: f64 = x[..n].iter().map(|v| (v - mx).powi(2)).sum();
    if sxx.is_nan() || sxx <= 0.0 {
        return None;
    }
    let sxy: f64 = x[..n]
        .iter()
        .zip(&y[..n])
        .map(|(a, b)| (a - mx) * (b - my))
        .sum();
    let slope = sxy / sxx;
    let intercept = my - slope * mx;
    let rss: f64 = x[..n]
        .iter()
        .zip(&y[..n])
        .map(|(a, b)| (b - intercept - slope * a).powi(2))
        .sum();
    let slope_se = (rss / (nf - 2.0) / sxx).sqrt();
    Some(LineFit {
        slope,
        intercept,
        slope_se,
        n,
    })
}

/// Longest run of consecutive `true` in `mask` as (start, length).
#[must_use]
pub fn longest_run(mask: impl IntoIterator<Item = bool>) -> Option<(usize, usize)> {
    let mut best: Option<(usize, usize)> = None;
    let mut start = 0;
    let mut len = 0;
    for (i, m) in mask.into_iter().enumerate() {
        if m {
            if len == 0 {
                start = i;
            }
            len += 1;
            if best.is_none_or(|(_, l)| len > l) {
                best = Some((start, len));
            }
        } else {
            len = 0;
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_interpolate_and_sort_infinity_last() {
        let x = [3.0, 1.0, 2.0, 4.0];
        assert_eq!(median(&x), Some(2.5));
        assert_eq!(quantile(&x, 0.0), Some(1.0));
        assert_eq!(quantile(&x, 1.0), Some(4.0));
        assert_eq!(
            median(&[1.0, f64::INFINITY, f64::INFINITY]),
            Some(f64::INFINITY)
        );
        assert_eq!(median(&[]), None);
    }

    #[test]
    fn line_fit_recovers_a_known_line() {
        let x: Vec<f64> = (0..10).map(f64::from).collect();
        let y: Vec<f64> = x.iter().map(|v| 1.5 + 0.25 * v).collect();
        let f = line_fit(&x, &y).unwrap();
        assert!((f.slope - 0.25).abs() < 1e-12 && (f.intercept - 1.5).abs() < 1e-12);
        assert!(f.slope_se < 1e-12);
        assert!(line_fit(&[1.0, 1.0, 1.0], &[1.0, 2.0, 3.0]).is_none());
    }

    #[test]
    fn longest_run_finds_the_longest() {
        let m = [true, false, true, true, true, false, true, true];
        assert_eq!(longest_run(m), Some((2, 3)));
        assert_eq!(longest_run([false, false]), None);
    }
}
