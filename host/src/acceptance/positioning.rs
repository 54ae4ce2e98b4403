//! Linear positioning figures in the manner of ISO 230-2.

/// The figures of one axis.
#[derive(Clone, Debug, PartialEq)]
pub struct AxisFigures {
    /// Accuracy A: max(x̄↑ + 2s↑, x̄↓ + 2s↓) − min(x̄↑ − 2s↑, x̄↓ − 2s↓) over the targets, mm.
    pub accuracy_mm: f64,
    /// Repeatability R: max over targets of max(2s↑ + 2s↓ + |B|, 4s↑, 4s↓), mm.
    pub repeatability_mm: f64,
    /// Reversal value B: max over targets of |x̄↑ − x̄↓|, mm.
    pub reversal_mm: f64,
    /// Systematic positioning error E: max(x̄↑, x̄↓) − min(x̄↑, x̄↓), mm.
    pub systematic_mm: f64,
    /// Mean positioning error M: max x̄ − min x̄ of the bidirectional means, mm.
    pub mean_error_range_mm: f64,
    /// Bidirectional mean positioning error x̄ = (x̄↑ + x̄↓)/2 at each target, mm.
    pub mean_error_mm: Vec<f64>,
}

fn mean_std(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let s = if v.len() > 1 { (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt() } else { 0.0 };
    (m, s)
}

/// The figures from the measured positions of a bidirectional cycle: `targets` targets run up
/// then down, `runs` times, in the order of `target_mm` and `measured_mm`.
#[must_use]
pub fn axis_figures(target_mm: &[f64], measured_mm: &[f64], targets: usize, runs: usize) -> AxisFigures {
    // errors[target][direction] over runs; direction 0 = up, 1 = down.
    let mut errors = vec![[Vec::with_capacity(runs), Vec::with_capacity(runs)]; targets];
    for run in 0..runs {
        for k in 0..2 * targets {
            let at = run * 2 * targets + k;
            let (target, direction) = if k < targets { (k, 0) } else { (2 * targets - 1 - k, 1) };
            errors[target][direction].push(measured_mm[at] - target_mm[at]);
        }
    }
    let (mut hi, mut lo, mut r, mut b, mut e_hi, mut e_lo) =
        (f64::NEG_INFINITY, f64::INFINITY, 0.0_f64, 0.0_f64, f64::NEG_INFINITY, f64::INFINITY);
    let mut mean_error_mm = Vec::with_capacity(targets);
    for e in &errors {
        let (mu, su) = mean_std(&e[0]);
        let (md, sd) = mean_std(&e[1]);
        let bi = mu - md;
        hi = hi.max((mu + 2.0 * su).max(md + 2.0 * sd));
        lo = lo.min((mu - 2.0 * su).min(md - 2.0 * sd));
        r = r.max((2.0 * su + 2.0 * sd + bi.abs()).max(4.0 * su).max(4.0 * sd));
        b = b.max(bi.abs());
        e_hi = e_hi.max(mu.max(md));
        e_lo = e_lo.min(mu.min(md));
        mean_error_mm.push((mu + md) / 2.0);
    }
    let m_hi = mean_error_mm.iter().fold(f64::NEG_INFINITY, |a, b| a.max(*b));
    let m_lo = mean_error_mm.iter().fold(f64::INFINITY, |a, b| a.min(*b));
    AxisFigures {
        accuracy_mm: hi - lo,
        repeatability_mm: r,
        reversal_mm: b,
        systematic_mm: e_hi - e_lo,
        mean_error_range_mm: m_hi - m_lo,
        mean_error_mm,
    }
}
