//! The joint-form surface of the physical error model: a sum of Zernike polynomials of radial
//! order 2 to 4 over the joint's working cone (the disc of the cone's directions, radius 1 at
//! its edge), with a constant that centres the surface's range on zero. Zernike terms are the
//! usual basis of a form error over a circular aperture; orders 0 and 1 (a constant and a
//! tilt) are a change of the ball's size and centre, which the least-squares sphere of the
//! sphericity definition takes out, so the form starts at order 2.

/// Terms of a surface: the centring constant, then the twelve Zernike terms of orders 2–4.
pub const TERMS: usize = 13;

/// The terms at (x, y) of the unit disc: 1; 2ρ² − 1, x² − y², 2xy; (3ρ² − 2)x, (3ρ² − 2)y,
/// x³ − 3xy², 3x²y − y³; 6ρ⁴ − 6ρ² + 1, (4ρ² − 3)(x² − y²), (4ρ² − 3)·2xy,
/// (x² − y²)² − 4x²y², 4xy(x² − y²).
#[inline(always)]
#[must_use]
pub fn terms(x: f64, y: f64) -> [f64; TERMS] {
    let (x2, y2, xy) = (x * x, y * y, x * y);
    let r2 = x2 + y2;
    let d = x2 - y2;
    let c3 = 3.0 * r2 - 2.0;
    let c4 = 4.0 * r2 - 3.0;
    [
        1.0,
        2.0 * r2 - 1.0,
        d,
        2.0 * xy,
        c3 * x,
        c3 * y,
        x * (x2 - 3.0 * y2),
        y * (3.0 * x2 - y2),
        6.0 * r2 * r2 - 6.0 * r2 + 1.0,
        c4 * d,
        c4 * 2.0 * xy,
        d * d - 4.0 * x2 * y2,
        4.0 * xy * d,
    ]
}

/// The surface with coefficients `c` at (x, y), mm.
#[inline(always)]
#[must_use]
pub fn value(c: &[f64; TERMS], x: f64, y: f64) -> f64 {
    value_of_terms(c, &terms(x, y))
}

/// The surface with coefficients `c` at the point whose [`terms`] are `t`, mm: [`value`]
/// there bit for bit, for terms computed once per pose.
#[inline(always)]
#[must_use]
pub fn value_of_terms(c: &[f64; TERMS], t: &[f64; TERMS]) -> f64 {
    // Four independent partial sums rather than one chain: the trials' hot loop.
    let mut s = [0.0; 4];
    for (k, (a, b)) in c.iter().zip(t).enumerate() {
        s[k % 4] += a * b;
    }
    (s[0] + s[1]) + (s[2] + s[3])
}

/// The [`terms`] of the six struts' directions at one pose, per strut and half (0 base,
/// 1 platform), on a cone of 1 / sin of its half-angle `inv_sin_cone`: what the physical
/// model's joint form needs of a pose, the same in every trial.
pub type StrutTerms = [[[f64; TERMS]; 2]; 6];

/// The [`StrutTerms`] of the struts `at` (in strut order) on the cone of `inv_sin_cone`:
/// the points the surface is evaluated at are each direction's components times it, as the
/// physical model's draws form them.
#[must_use]
pub fn strut_terms(at: &[super::StrutAt; 6], inv_sin_cone: f64) -> StrutTerms {
    let k = inv_sin_cone;
    at.map(|a| [terms(a.base_dir[0] * k, a.base_dir[1] * k), terms(a.platform_dir[0] * k, a.platform_dir[1] * k)])
}

/// Rings of the grid over which a library surface's peak-to-valley is set.
pub const GRID_RINGS: usize = 20;

/// The terms at the grid's points: the centre and rings k = 1…[`GRID_RINGS`] of radius
/// k/[`GRID_RINGS`] with 6k points each (1,261 points, 0.05 of the disc's radius apart).
fn grid() -> Vec<[f64; TERMS]> {
    let mut points = vec![terms(0.0, 0.0)];
    for k in 1..=GRID_RINGS {
        let r = k as f64 / GRID_RINGS as f64;
        for j in 0..6 * k {
            let a = std::f64::consts::TAU * j as f64 / (6 * k) as f64;
            points.push(terms(r * a.cos(), r * a.sin()));
        }
    }
    points
}

/// Scales the raw coefficients `c` (constant term ignored) so that the surface's values over
/// `grid` span exactly [−1, +1]: peak-to-valley 2, range centred on zero. A surface flat on
/// the grid (probability zero) is set to zero.
fn scale_to_unit(grid: &[[f64; TERMS]], c: &mut [f64; TERMS]) {
    c[0] = 0.0;
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for t in grid {
        let v: f64 = c.iter().zip(t).map(|(a, b)| a * b).sum();
        lo = lo.min(v);
        hi = hi.max(v);
    }
    let pv = hi - lo;
    if !(pv > 0.0 && pv.is_finite()) {
        *c = [0.0; TERMS];
        return;
    }
    let s = 2.0 / pv;
    for a in c.iter_mut() {
        *a *= s;
    }
    c[0] = -(hi + lo) / pv;
}

/// Surfaces in the library ([`Library`]).
pub const LIBRARY_SURFACES: usize = 512;
/// The library's fixed seed: the same surfaces in every run.
const LIBRARY_SEED: u128 = 0x6a6f_696e_745f_666f_726d;

/// Coefficient pairs (cos mθ, sin mθ) of the terms, with their m: rotating a surface by α
/// turns each pair by m·α.
const PAIRS: [(usize, usize, f64); 5] = [(2, 3, 2.0), (4, 5, 1.0), (6, 7, 3.0), (9, 10, 2.0), (11, 12, 4.0)];

/// A fixed library of surfaces with peak-to-valley 2 over the disc (normal coefficients of
/// orders 2–4, scaled on a grid of 1,261 points), from which a realisation's joint surface is
/// taken: one at random, mirrored or not, turned by a uniform angle about the cone's axis and
/// given a random sign — operations that keep the peak-to-valley over the disc and the range's
/// centre — then scaled by the bound. Setting the peak-to-valley once per library surface
/// rather than once per trial keeps the trials' cost low (docs/ERROR_MODEL.md).
#[derive(Clone, Debug, PartialEq)]
pub struct Library {
    surfaces: Vec<[f64; TERMS]>,
}

impl Default for Library {
    fn default() -> Self {
        use rand_distr::{Distribution as _, StandardNormal};
        let grid = grid();
        let mut rng = rand_pcg::Pcg64::new(LIBRARY_SEED, 0);
        let surfaces = (0..LIBRARY_SURFACES)
            .map(|_| {
                let mut c = [0.0; TERMS];
                for a in c.iter_mut().skip(1) {
                    *a = StandardNormal.sample(&mut rng);
                }
                scale_to_unit(&grid, &mut c);
                c
            })
            .collect();
        Self { surfaces }
    }
}

impl Library {
    /// The surface of `pick` (low bits: which surface; the next two: mirror, sign) turned by
    /// `turn_rad`, scaled so that its peak-to-valley is 2·`bound_mm`.
    #[must_use]
    pub fn surface(&self, pick: u64, turn_rad: f64, bound_mm: f64) -> [f64; TERMS] {
        let index = (pick as usize) % LIBRARY_SURFACES.max(1);
        let mut c = self.surfaces.get(index).copied().unwrap_or([0.0; TERMS]);
        let mirror = (pick >> 32) & 1 == 1;
        let sign = if (pick >> 33) & 1 == 1 { -bound_mm } else { bound_mm };
        let turns = multiple_turns(turn_rad);
        for (a, b, m) in PAIRS {
            let (ca, sa) = (c[a], if mirror { -c[b] } else { c[b] });
            let (s, co) = turns[m as usize - 1];
            c[a] = ca * co - sa * s;
            c[b] = ca * s + sa * co;
        }
        c.map(|v| v * sign)
    }
}

/// (sin mθ, cos mθ) for m = 1…4, from one `sin_cos` by the angle-addition recurrence (within
/// a few units in the last place of the direct values; a turn is a uniform draw, so the
/// rounding is no bias).
fn multiple_turns(turn_rad: f64) -> [(f64, f64); 4] {
    let (s, c) = turn_rad.sin_cos();
    let mut out = [(s, c); 4];
    for m in 1..4 {
        let (sp, cp) = out[m - 1];
        out[m] = (sp * c + cp * s, cp * c - sp * s);
    }
    out
}

/// The library every realisation draws from, built on first use and shared by every run of
/// the process (its 512 surfaces are a fixed seed's).
#[must_use]
pub fn shared_library() -> &'static Library {
    static LIBRARY: std::sync::OnceLock<Library> = std::sync::OnceLock::new();
    LIBRARY.get_or_init(Library::default)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Smallest and largest value of `c` over a dense square grid of the disc.
    fn range_dense(c: &[f64; TERMS]) -> (f64, f64) {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for i in 0..=400 {
            for j in 0..=400 {
                let (x, y) = (i as f64 / 200.0 - 1.0, j as f64 / 200.0 - 1.0);
                if x * x + y * y <= 1.0 {
                    let v = value(c, x, y);
                    lo = lo.min(v);
                    hi = hi.max(v);
                }
            }
        }
        (lo, hi)
    }

    #[test]
    fn the_multiple_turns_are_the_direct_sines_and_cosines() {
        for turn in [0.0, 0.3, 1.9, 3.1, 5.7, 6.2] {
            for (m, (s, c)) in multiple_turns(turn).iter().enumerate() {
                let (ds, dc) = ((m as f64 + 1.0) * turn).sin_cos();
                assert!((s - ds).abs() < 1e-15 && (c - dc).abs() < 1e-15, "{turn} {m}");
            }
        }
    }

    #[test]
    fn a_library_surface_spans_the_bound_however_it_is_turned() {
        let library = Library::default();
        let mut worst: f64 = 0.0;
        for (k, pick) in [0u64, 1 << 32 | 7, 3 << 32 | 300, 2 << 32 | 511].into_iter().enumerate() {
            let c = library.surface(pick, 0.7 * k as f64 + 0.3, 0.013);
            let (lo, hi) = range_dense(&c);
            // Peak-to-valley 26 µm centred on zero, to the grids' resolution.
            assert!(((hi - lo) / 0.026 - 1.0).abs() < 0.01, "{lo} {hi}");
            worst = worst.max(hi.abs()).max(lo.abs());
        }
        println!("largest |form| over a dense grid of the cone: {:.3} µm (bound 13 µm)", worst * 1e3);
        assert!(worst < 0.013 * 1.01, "{worst}");
    }

    #[test]
    fn the_terms_of_orders_two_to_four_have_no_constant_or_tilt() {
        // Each term but the first averages to zero over the disc and is orthogonal to x and y
        // (a ring-weighted quadrature): a form surface moves neither the ball's size nor its
        // centre.
        let n = 400;
        let mut sums = [[0.0; 3]; TERMS];
        for i in 0..n {
            let r = (i as f64 + 0.5) / n as f64;
            for j in 0..n {
                let a = std::f64::consts::TAU * j as f64 / n as f64;
                let (x, y) = (r * a.cos(), r * a.sin());
                for (k, t) in terms(x, y).iter().enumerate() {
                    sums[k][0] += t * r;
                    sums[k][1] += t * x * r;
                    sums[k][2] += t * y * r;
                }
            }
        }
        for s in &sums[1..] {
            assert!(s.iter().all(|v| v.abs() / ((n * n) as f64) < 1e-5), "{s:?}");
        }
    }
}
