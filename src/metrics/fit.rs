//! Ordinary least-squares straight lines, shared by the bulk metrics (discharge rate, Beverloo
//! fit, free-surface angle).

/// A fitted line y = intercept + slope·x.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Line {
    /// Value at x = 0.
    pub intercept: f64,
    /// dy/dx.
    pub slope: f64,
    /// Coefficient of determination 1 − SS_res/SS_tot; 1 where the y values do not vary and the
    /// line passes through all of them.
    pub r2: f64,
}

impl Line {
    /// y at `x`.
    pub fn at(&self, x: f64) -> f64 {
        self.intercept + self.slope * x
    }
}

/// Fits y = a + b·x to `points` by least squares.
///
/// `None` for fewer than two points, non-finite values, or x values that do not vary (no slope
/// is defined). Sums are taken about the means, which keeps the fit accurate for data far from
/// the origin (times late in a run, say).
pub fn fit_line(points: &[(f64, f64)]) -> Option<Line> {
    if points.len() < 2 || points.iter().any(|(x, y)| !x.is_finite() || !y.is_finite()) {
        return None;
    }
    let n = points.len() as f64;
    let mx = points.iter().map(|p| p.0).sum::<f64>() / n;
    let my = points.iter().map(|p| p.1).sum::<f64>() / n;
    let (sxx, sxy, syy) = points.iter().fold((0.0, 0.0, 0.0), |(a, b, c), &(x, y)| {
        let (dx, dy) = (x - mx, y - my);
        (a + dx * dx, b + dx * dy, c + dy * dy)
    });
    if sxx <= 0.0 {
        return None;
    }
    let slope = sxy / sxx;
    let intercept = my - slope * mx;
    let ss_res: f64 = points
        .iter()
        .map(|&(x, y)| (y - intercept - slope * x).powi(2))
        .sum();
    let r2 = if syy > 0.0 { 1.0 - ss_res / syy } else { 1.0 };
    Some(Line {
        intercept,
        slope,
        r2,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_line_is_recovered() {
        let pts: Vec<(f64, f64)> = (0..10)
            .map(|k| (1e3 + k as f64, 2.0 - 0.5 * k as f64))
            .collect();
        let l = fit_line(&pts).unwrap();
        assert!((l.slope + 0.5).abs() < 1e-12);
        assert!((l.at(1e3) - 2.0).abs() < 1e-9);
        assert!((l.r2 - 1.0).abs() < 1e-12);
    }

    #[test]
    fn scatter_lowers_r2() {
        let l = fit_line(&[(0.0, 0.0), (1.0, 1.0), (2.0, 0.0), (3.0, 1.0)]).unwrap();
        assert!(l.r2 < 0.5 && l.r2 > 0.0, "{}", l.r2);
    }

    #[test]
    fn degenerate_input_has_no_line() {
        assert!(fit_line(&[]).is_none());
        assert!(fit_line(&[(1.0, 2.0)]).is_none());
        assert!(fit_line(&[(1.0, 2.0), (1.0, 3.0)]).is_none());
        assert!(fit_line(&[(0.0, 2.0), (1.0, f64::NAN)]).is_none());
        let flat = fit_line(&[(0.0, 2.0), (1.0, 2.0)]).unwrap();
        assert_eq!((flat.slope, flat.r2), (0.0, 1.0));
    }
}
