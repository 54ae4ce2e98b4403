//! Error budgets (paper steps 1–3, §4) and the error model that samples them.

use std::fmt::Write as _;

use nalgebra::Vector3;
use rand_core::RngCore;
use rand_distr::{Distribution as _, StandardNormal};

use crate::config::{Budget, Component, Distribution, Tracker};

/// Root sum of squares of the components' bounds, mm (paper Tables 1 and 2).
#[must_use]
pub fn rss_mm(components: &[Component]) -> f64 {
    components.iter().map(|c| c.bound_mm * c.bound_mm).sum::<f64>().sqrt()
}

/// Draws one error within `bound` from `distribution`. Uniform draws take the top 53 bits of
/// one `u64` (x = bound·(2u − 1), u in [0, 1) on the 2⁻⁵³ grid). Always inlined: it is the
/// trials' innermost call, and out of line it costs a calibration trial about 15 % more
/// instructions (callgrind).
#[inline(always)]
pub fn sample(bound: f64, distribution: Distribution, rng: &mut impl RngCore) -> f64 {
    if bound <= 0.0 {
        return 0.0;
    }
    match distribution {
        Distribution::Uniform => {
            let u = (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
            bound * (2.0 * u - 1.0)
        }
        Distribution::Normal => {
            let z: f64 = StandardNormal.sample(rng);
            z * bound / 2.0
        }
    }
}

impl Tracker {
    /// Distance (along-beam) MPE at `range_mm`, mm: a + b·L.
    #[must_use]
    pub fn distance_mpe_mm(&self, range_mm: f64) -> f64 {
        self.distance_a_mm + self.distance_b_mm_per_m * range_mm / 1000.0
    }

    /// Transverse MPE at `range_mm`, mm: a + b·L.
    #[must_use]
    pub fn transverse_mpe_mm(&self, range_mm: f64) -> f64 {
        self.transverse_a_mm + self.transverse_b_mm_per_m * range_mm / 1000.0
    }

    /// One measurement error along `beam`, mm: along the beam within the distance MPE, and in
    /// the two transverse directions within the transverse MPE, each drawn independently
    /// (a tracker's error is anisotropic: docs/BUDGET.md).
    #[inline(always)]
    pub fn sample_error(&self, beam: &Beam, rng: &mut impl RngCore) -> Vector3<f64> {
        let [radial, t1, t2] = &beam.frame;
        let d = sample(self.distance_mpe_mm(beam.range_mm), self.distribution, rng);
        let transverse = self.transverse_mpe_mm(beam.range_mm);
        let a = sample(transverse, self.distribution, rng);
        let b = sample(transverse, self.distribution, rng);
        radial * d + t1 * a + t2 * b
    }
}

/// The sum of one draw of each component, in order, from 0.0 (a loop the trials' hot path
/// inlines; the iterator's `sum` was left out of line).
#[inline(always)]
fn sum_of_draws(components: &[(f64, Distribution)], rng: &mut impl RngCore) -> f64 {
    let mut total = 0.0;
    for (b, d) in components {
        total += sample(*b, *d, rng);
    }
    total
}

/// Which error sources a simulation turns on (paper §2, last paragraph).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sources {
    /// Instrument and machine.
    All,
    /// The tracker only.
    InstrumentOnly,
    /// The machine only (both half-strut budgets).
    MachineOnly,
    /// One component of the base-joint half-strut budget alone.
    BaseComponent(usize),
    /// One component of the platform-joint half-strut budget alone.
    PlatformComponent(usize),
}

/// The budget with a choice of sources switched on: what a trial samples from.
#[derive(Clone, Debug, PartialEq)]
pub struct ErrorModel {
    base_half: Vec<(f64, Distribution)>,
    platform_half: Vec<(f64, Distribution)>,
    tracker: Option<Tracker>,
    /// Bounds of every component of both halves, for [`ErrorModel::strut_mm`].
    strut_bounds: Vec<f64>,
    /// Whether all of those components are uniform.
    strut_all_uniform: bool,
    /// The systematic effects of the methods comparison (none by default).
    pub effects: Effects,
}

/// Systematic effects the methods comparison studies (docs/METHODS.md): fixed values, not
/// drawn, so that each figure's degradation with the effect's size can be read off. With all
/// zero (the default) every reading is bit for bit what it is without them.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Effects {
    /// Every strut's length grows at this rate during the calibration measurement (thermal
    /// drift), mm per second from its start; the acceptance tests run in the starting state.
    pub drift_mm_per_s: f64,
    /// Each station's distance scale error (a ranging bias): station k reads every position
    /// in its frame times (1 + this), dimensionless.
    pub station_scale: [f64; hexcal_core::calibration::MAX_STATIONS],
}

impl ErrorModel {
    /// The error model of `budget` with `sources` on.
    #[must_use]
    pub fn new(budget: &Budget, sources: Sources) -> Self {
        let keep = |list: &[Component], on: &dyn Fn(usize) -> bool| {
            list.iter().enumerate().filter(|(i, _)| on(*i)).map(|(_, c)| (c.bound_mm, c.distribution)).collect()
        };
        type Filter = Box<dyn Fn(usize) -> bool>;
        let (machine_base, machine_plat): (Filter, Filter) = match sources {
            Sources::All | Sources::MachineOnly => (Box::new(|_| true), Box::new(|_| true)),
            Sources::BaseComponent(k) => (Box::new(move |i| i == k), Box::new(|_| false)),
            Sources::PlatformComponent(k) => (Box::new(|_| false), Box::new(move |i| i == k)),
            Sources::InstrumentOnly => (Box::new(|_| false), Box::new(|_| false)),
        };
        let tracker = matches!(sources, Sources::All | Sources::InstrumentOnly).then(|| budget.tracker.clone());
        let base_half: Vec<(f64, Distribution)> = keep(&budget.base_half, &*machine_base);
        let platform_half: Vec<(f64, Distribution)> = keep(&budget.platform_half, &*machine_plat);
        let all = base_half.iter().chain(&platform_half);
        let strut_all_uniform = all.clone().all(|(_, d)| *d == Distribution::Uniform);
        let strut_bounds = all.map(|(b, _)| b.max(0.0)).collect();
        Self { base_half, platform_half, tracker, strut_bounds, strut_all_uniform, effects: Effects::default() }
    }

    /// One draw of the base-joint half-strut length error, mm (sum of its components).
    #[inline(always)]
    pub fn base_half_mm(&self, rng: &mut impl RngCore) -> f64 {
        sum_of_draws(&self.base_half, rng)
    }

    /// One draw of the platform-joint half-strut length error, mm.
    #[inline(always)]
    pub fn platform_half_mm(&self, rng: &mut impl RngCore) -> f64 {
        sum_of_draws(&self.platform_half, rng)
    }

    /// One draw of a whole strut's error (every component of both halves), mm. When every
    /// component is uniform (the paper's choice) each takes 32 bits, two from one `u64`
    /// (resolution 2⁻³² of the bound, far below anything measurable): this halves the
    /// generator calls of the acceptance tests' hot loop. Otherwise each is drawn by [`sample`].
    pub fn strut_mm(&self, rng: &mut impl RngCore) -> f64 {
        if !self.strut_all_uniform {
            return self.base_half_mm(rng) + self.platform_half_mm(rng);
        }
        let scale = 1.0 / 4_294_967_296.0;
        let mut total = 0.0;
        for pair in self.strut_bounds.chunks(2) {
            let x = rng.next_u64();
            let halves = [x as u32, (x >> 32) as u32];
            for (bound, bits) in pair.iter().zip(halves) {
                total += bound * (2.0 * f64::from(bits) * scale - 1.0);
            }
        }
        total
    }
}

/// The source of every error a simulated calibration contains, drawn in a fixed order.
pub trait Draw {
    /// The tracker's error for a reading along `beam`, mm.
    fn tracker(&mut self, beam: &Beam) -> Vector3<f64>;
    /// The fixed strut's base-half length error at one pause, mm.
    fn base_half_mm(&mut self) -> f64;
    /// The fixed strut's platform-half length error at one pause, mm.
    fn platform_half_mm(&mut self) -> f64;
    /// One reading error of an acceptance-test instrument (ball bar, interferometer) within
    /// ± `bound_mm` (uniform), mm; zero when the instrument's errors are off.
    fn instrument_mm(&mut self, bound_mm: f64) -> f64 {
        let _ = bound_mm;
        0.0
    }
    /// One whole strut's length error in operation (both half-strut budgets), mm.
    fn strut_mm(&mut self) -> f64 {
        self.base_half_mm() + self.platform_half_mm()
    }
    /// A strut's thermal growth `elapsed_s` seconds into the calibration measurement, mm
    /// ([`Effects::drift_mm_per_s`]; zero without effects).
    fn drift_mm(&mut self, elapsed_s: f64) -> f64 {
        let _ = elapsed_s;
        0.0
    }
    /// Station `station`'s distance scale error ([`Effects::station_scale`]; zero without
    /// effects).
    fn station_scale(&mut self, station: usize) -> f64 {
        let _ = station;
        0.0
    }
    /// The procedure's step whose readings follow, announced before them; draws nothing (the
    /// linearised propagation labels its inputs with it).
    fn phase(&mut self, phase: Phase) {
        let _ = phase;
    }
}

/// A step of the sequential procedure, as the measurement announces it to a [`Draw`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// The R gauge points measured from a station (step 1; each station's tie).
    Frame {
        /// The station.
        station: usize,
    },
    /// The worktable points, the X-axis points and the origin (step 1, from station 0).
    Worktable,
    /// The fixed-length sweep of one strut (step 2).
    Sweep {
        /// The strut, 0–5.
        strut: usize,
        /// The station that measures it.
        station: usize,
    },
    /// The spindle circle and the platform points beside it (step 3, station 0).
    Spindle,
    /// The home repeats (step 4, station 0).
    Home,
}

/// No errors: the perfect dataset.
pub struct NoErrors;

impl Draw for NoErrors {
    fn tracker(&mut self, _: &Beam) -> Vector3<f64> {
        Vector3::zeros()
    }
    fn base_half_mm(&mut self) -> f64 {
        0.0
    }
    fn platform_half_mm(&mut self) -> f64 {
        0.0
    }
}

/// Random draws from an [`ErrorModel`] with the caller's generator.
pub struct Sampler<'a, R> {
    /// The model.
    pub model: &'a ErrorModel,
    /// The generator (one per trial).
    pub rng: &'a mut R,
}

impl<R: RngCore> Draw for Sampler<'_, R> {
    // Forced inline into the measurement's fill, the trials' hot loop, as is what they call:
    // left to the compiler these calls went out of line and a calibration trial cost 5 % more
    // instructions (callgrind, docs/BENCHMARKS.md).
    #[inline(always)]
    fn tracker(&mut self, beam: &Beam) -> Vector3<f64> {
        match &self.model.tracker {
            Some(t) => t.sample_error(beam, self.rng),
            None => Vector3::zeros(),
        }
    }
    #[inline(always)]
    fn base_half_mm(&mut self) -> f64 {
        self.model.base_half_mm(self.rng)
    }
    #[inline(always)]
    fn platform_half_mm(&mut self) -> f64 {
        self.model.platform_half_mm(self.rng)
    }
    #[inline(always)]
    fn instrument_mm(&mut self, bound_mm: f64) -> f64 {
        if self.model.tracker.is_some() { sample(bound_mm, Distribution::Uniform, self.rng) } else { 0.0 }
    }
    #[inline(always)]
    fn strut_mm(&mut self) -> f64 {
        self.model.strut_mm(self.rng)
    }
    fn drift_mm(&mut self, elapsed_s: f64) -> f64 {
        self.model.effects.drift_mm_per_s * elapsed_s
    }
    fn station_scale(&mut self, station: usize) -> f64 {
        self.model.effects.station_scale.get(station).copied().unwrap_or(0.0)
    }
}

/// The geometry of one tracker reading: the range and the unit vectors along the beam and
/// across it. Computed once from the perfect position: the errors move a point by
/// micrometres, which changes the range and directions by parts in 10⁶ at most.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Beam {
    /// Distance from the tracker, mm.
    pub range_mm: f64,
    /// Along the beam, then two transverse directions.
    pub frame: [Vector3<f64>; 3],
}

impl Beam {
    /// The beam to `p_meas` (tracker frame, the tracker at its origin).
    #[must_use]
    pub fn to(p_meas: &Vector3<f64>) -> Self {
        let range_mm = p_meas.norm();
        let radial = p_meas / range_mm;
        let helper = if radial.z.abs() < 0.9 { Vector3::z() } else { Vector3::x() };
        let t1 = radial.cross(&helper).normalize();
        let t2 = radial.cross(&t1);
        Self { range_mm, frame: [radial, t1, t2] }
    }
}

impl ErrorModel {
    /// Standard uncertainty of the base-half error (RSS of its components' standard
    /// uncertainties), mm.
    #[must_use]
    pub fn base_half_u_mm(&self) -> f64 {
        self.base_half.iter().map(|(b, d)| u_of(*b, *d).powi(2)).sum::<f64>().sqrt()
    }

    /// Standard uncertainty of the platform-half error, mm.
    #[must_use]
    pub fn platform_half_u_mm(&self) -> f64 {
        self.platform_half.iter().map(|(b, d)| u_of(*b, *d).powi(2)).sum::<f64>().sqrt()
    }

    /// Standard uncertainties (along the beam, across it) of a tracker reading at `range_mm`.
    #[must_use]
    pub fn tracker_u_mm(&self, range_mm: f64) -> (f64, f64) {
        match &self.tracker {
            Some(t) => {
                (u_of(t.distance_mpe_mm(range_mm), t.distribution), u_of(t.transverse_mpe_mm(range_mm), t.distribution))
            }
            None => (0.0, 0.0),
        }
    }
}

/// The standard uncertainty of an error within ± `bound` (mm) from `d`: bound/√3 for a
/// uniform one, bound/2 for a normal one (its bound is 2σ).
#[must_use]
pub fn u_of(bound: f64, d: Distribution) -> f64 {
    match d {
        Distribution::Uniform => bound / 3f64.sqrt(),
        Distribution::Normal => bound / 2.0,
    }
}

/// The budget tables as text: Tables 1 and 2 with their RSS, and the tracker terms.
#[must_use]
pub fn render(budget: &Budget) -> String {
    let mut out = String::new();
    for (title, list) in [
        ("Table 1. Base joint half strut uncertainty", &budget.base_half),
        ("Table 2. Platform joint half strut uncertainty", &budget.platform_half),
    ] {
        let _ = writeln!(out, "{title}\n  {:<28} {:>10}  distribution", "Uncertainty component", "Value (mm)");
        for c in list.iter() {
            let _ = writeln!(out, "  {:<28} {:>10.3}  {:?}", c.name, c.bound_mm, c.distribution);
        }
        let _ = writeln!(out, "  {:<28} {:>10.3}\n", "RSS", rss_mm(list));
    }
    let t = &budget.tracker;
    let _ = writeln!(
        out,
        "Laser tracker MPE (assumption, docs/BUDGET.md), {:?} within each bound\n  distance   ±({:.4} mm + {:.4} mm/m · L)\n  transverse ±({:.4} mm + {:.4} mm/m · L)",
        t.distribution, t.distance_a_mm, t.distance_b_mm_per_m, t.transverse_a_mm, t.transverse_b_mm_per_m
    );
    for range_m in [1.0, 2.0, 3.0, 4.0] {
        let r = range_m * 1000.0;
        let _ = writeln!(
            out,
            "  at {range_m:.0} m: distance ±{:.4} mm, transverse ±{:.4} mm, combined per point (RSS of 3 axes) {:.4} mm",
            t.distance_mpe_mm(r),
            t.transverse_mpe_mm(r),
            (t.distance_mpe_mm(r).powi(2) + 2.0 * t.transverse_mpe_mm(r).powi(2)).sqrt()
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_tables_come_out_as_printed() {
        let b = Budget::default();
        assert_eq!(format!("{:.3}", rss_mm(&b.base_half)), "0.016");
        assert_eq!(format!("{:.3}", rss_mm(&b.platform_half)), "0.015");
        // sqrt(0.013² + 0.003² + 0.007² + 0.005² + 0.001²) = sqrt(253e-6)
        assert!((rss_mm(&b.base_half) - 253e-6_f64.sqrt()).abs() < 1e-15);
        assert!((rss_mm(&b.platform_half) - 227e-6_f64.sqrt()).abs() < 1e-15);
        let text = render(&b);
        assert!(text.contains("RSS                               0.016"), "{text}");
        assert!(text.contains("RSS                               0.015"), "{text}");
    }

    #[test]
    fn whole_strut_draws_have_the_budgets_variance() {
        let b = Budget::default();
        let model = ErrorModel::new(&b, Sources::All);
        let mut rng = rand_pcg::Pcg64::new(7, 7);
        let bound: f64 = b.base_half.iter().chain(&b.platform_half).map(|c| c.bound_mm).sum();
        let draws: Vec<f64> = (0..200_000).map(|_| model.strut_mm(&mut rng)).collect();
        assert!(draws.iter().all(|d| d.abs() <= bound));
        let (mean, std) = crate::propagation::stats::mean_std(&draws);
        // Σ b²/3 over both halves: (253 + 227)e-6 / 3 mm².
        let expected = (480e-6_f64 / 3.0).sqrt();
        assert!(mean.abs() < 1e-4, "{mean}");
        assert!((std / expected - 1.0).abs() < 0.01, "{std} vs {expected}");
        assert_eq!(ErrorModel::new(&b, Sources::InstrumentOnly).strut_mm(&mut rng), 0.0);
    }

    #[test]
    fn samples_stay_within_bounds_and_sources_switch() {
        let b = Budget::default();
        let mut rng = rand_pcg::Pcg64::new(1, 1);
        let all = ErrorModel::new(&b, Sources::All);
        let total: f64 = b.base_half.iter().map(|c| c.bound_mm).sum();
        for _ in 0..1000 {
            assert!(all.base_half_mm(&mut rng).abs() <= total);
        }
        let inst = ErrorModel::new(&b, Sources::InstrumentOnly);
        assert_eq!(inst.base_half_mm(&mut rng), 0.0);
        let p = Vector3::new(2000.0, 500.0, 300.0);
        assert_ne!(Sampler { model: &inst, rng: &mut rng }.tracker(&Beam::to(&p)), Vector3::zeros());
        let mach = ErrorModel::new(&b, Sources::MachineOnly);
        assert_eq!(Sampler { model: &mach, rng: &mut rng }.tracker(&Beam::to(&p)), Vector3::zeros());
        let one = ErrorModel::new(&b, Sources::BaseComponent(0));
        for _ in 0..100 {
            assert!(one.base_half_mm(&mut rng).abs() <= 0.013);
            assert_eq!(one.platform_half_mm(&mut rng), 0.0);
        }
    }
}
