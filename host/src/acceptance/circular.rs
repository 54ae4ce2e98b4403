//! Circular-test figures in the manner of ISO 230-4.

/// The names of a circular test's figures, in the order [`crate::acceptance::circle_row`]
/// returns them (all mm).
pub const CIRCLE_FIGURE_NAMES: [&str; 7] =
    ["G_cw", "G_ccw", "G_bidirectional", "mean_radial_deviation", "centre_offset", "F_max", "F_min"];

/// The figures of one circular test (both directions).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CircleFigures {
    /// Circular deviation G, clockwise: the radial band about the least-squares centre, mm.
    pub g_cw_mm: f64,
    /// Circular deviation G, counter-clockwise, mm.
    pub g_ccw_mm: f64,
    /// Bidirectional circular deviation: the band enclosing both traces about their common
    /// least-squares centre, mm.
    pub g_bidirectional_mm: f64,
    /// Mean radial deviation: mean least-squares radius of both traces minus nominal, mm.
    pub mean_radial_deviation_mm: f64,
    /// Distance of the least-squares centre (both traces) from the centre pivot, mm.
    pub centre_offset_mm: f64,
    /// Radial deviation F_max: the largest reading minus the nominal radius over both
    /// traces, about the centre the test sets (the ball bar's centre pivot), mm.
    pub f_max_mm: f64,
    /// Radial deviation F_min: the smallest reading minus the nominal radius over both
    /// traces, about the centre pivot, mm (negative when a reading falls inside the circle).
    pub f_min_mm: f64,
}

/// The sums Σ r, Σ r cos θ, Σ r sin θ of readings `r` at `angles` ((cos θ, sin θ)), added in
/// order to `sums`.
fn add_sums(sums: &mut (f64, f64, f64), angles: &[(f64, f64)], r: &[f64]) {
    for ((c, s), v) in angles.iter().zip(r) {
        sums.0 += v;
        sums.1 += v * c;
        sums.2 += v * s;
    }
}

/// Least-squares centre offset (a, b) and radius R of `n` readings r(θ) ≈ R + a·cos θ +
/// b·sin θ (the ball bar's small-offset model) from their [`add_sums`], for readings equally
/// spaced over whole turns, where the three functions are orthogonal: R = mean r,
/// a = (2/N)·Σ r cos θ, b = (2/N)·Σ r sin θ.
fn fit((s0, sc, ss): (f64, f64, f64), n: usize) -> (f64, f64, f64) {
    let n = n as f64;
    (s0 / n, 2.0 * sc / n, 2.0 * ss / n)
}

/// Smallest and largest radial deviation about the centre (a, b), folded into `(lo, hi)`.
fn band(angles: &[(f64, f64)], r: &[f64], a: f64, b: f64, lo_hi: (f64, f64)) -> (f64, f64) {
    angles.iter().zip(r).fold(lo_hi, |(lo, hi), ((c, s), v)| {
        let d = v - a * c - b * s;
        (lo.min(d), hi.max(d))
    })
}

/// The band's width hi − lo.
fn width((lo, hi): (f64, f64)) -> f64 {
    hi - lo
}

/// The ISO 230-4 figures from both directions' readings at their commanded angles, each
/// angle given as (cos θ, sin θ). Both traces' common fit continues the clockwise trace's
/// sums over the counter-clockwise one (their readings in that order, as one trace of both),
/// so no joined copy is formed.
#[must_use]
pub fn circle_figures(
    angles_cw: &[(f64, f64)],
    r_cw: &[f64],
    angles_ccw: &[(f64, f64)],
    r_ccw: &[f64],
    nominal_radius_mm: f64,
) -> CircleFigures {
    let empty = (f64::INFINITY, f64::NEG_INFINITY);
    let mut sums = (0.0, 0.0, 0.0);
    add_sums(&mut sums, angles_cw, r_cw);
    let (_, a1, b1) = fit(sums, r_cw.len());
    let mut sums_ccw = (0.0, 0.0, 0.0);
    add_sums(&mut sums_ccw, angles_ccw, r_ccw);
    let (_, a2, b2) = fit(sums_ccw, r_ccw.len());
    add_sums(&mut sums, angles_ccw, r_ccw);
    let (radius, a, b) = fit(sums, r_cw.len() + r_ccw.len());
    let (f_min_mm, f_max_mm) = r_cw.iter().chain(r_ccw).fold(empty, |(lo, hi), v| {
        let d = v - nominal_radius_mm;
        (lo.min(d), hi.max(d))
    });
    let both = band(angles_ccw, r_ccw, a, b, band(angles_cw, r_cw, a, b, empty));
    CircleFigures {
        g_cw_mm: width(band(angles_cw, r_cw, a1, b1, empty)),
        g_ccw_mm: width(band(angles_ccw, r_ccw, a2, b2, empty)),
        g_bidirectional_mm: width(both),
        mean_radial_deviation_mm: radius - nominal_radius_mm,
        centre_offset_mm: (a * a + b * b).sqrt(),
        f_max_mm,
        f_min_mm,
    }
}
