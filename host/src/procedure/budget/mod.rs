//! Error budgets (paper steps 1–3, §4) and the error model that samples them.

use nalgebra::Vector3;
use rand_core::RngCore;

use crate::config::{Budget, Component, Distribution, Preset, Tracker};
pub use crate::procedure::strut_state::StrutAt;

/// Root sum of squares of the components' bounds, mm (paper Tables 1 and 2).
#[must_use]
pub fn rss_mm(components: &[Component]) -> f64 {
    components.iter().map(|c| c.bound_mm * c.bound_mm).sum::<f64>().sqrt()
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
        let distance = self.distance_mpe_mm(beam.range_mm);
        let transverse = self.transverse_mpe_mm(beam.range_mm);
        // The same three draws as by `sample`, the bounds and the distribution checked once.
        let (d, a, b) = if self.distribution == Distribution::Uniform && distance > 0.0 && transverse > 0.0 {
            (uniform(distance, rng), uniform(transverse, rng), uniform(transverse, rng))
        } else {
            let d = sample(distance, self.distribution, rng);
            (d, sample(transverse, self.distribution, rng), sample(transverse, self.distribution, rng))
        };
        radial * d + t1 * a + t2 * b
    }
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
    base_half: Components,
    platform_half: Components,
    tracker: Option<Tracker>,
    /// Bounds of every component of both halves, for [`ErrorModel::strut_mm`].
    strut_bounds: Vec<f64>,
    /// Whether all of those components are uniform.
    strut_all_uniform: bool,
    /// The systematic effects of the methods comparison (none by default).
    pub effects: Effects,
    /// The physical model's components by character and the tracker's further terms; `None`
    /// under the paper's model.
    characters: Option<Characters>,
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
        let keep = |list: &[Component], on: &dyn Fn(usize) -> bool| -> Vec<Component> {
            list.iter().enumerate().filter(|(i, _)| on(*i)).map(|(_, c)| c.clone()).collect()
        };
        type Filter = Box<dyn Fn(usize) -> bool>;
        let (machine_base, machine_plat): (Filter, Filter) = match sources {
            Sources::All | Sources::MachineOnly => (Box::new(|_| true), Box::new(|_| true)),
            Sources::BaseComponent(k) => (Box::new(move |i| i == k), Box::new(|_| false)),
            Sources::PlatformComponent(k) => (Box::new(|_| false), Box::new(move |i| i == k)),
            Sources::InstrumentOnly => (Box::new(|_| false), Box::new(|_| false)),
        };
        let tracker = matches!(sources, Sources::All | Sources::InstrumentOnly).then(|| budget.tracker.clone());
        let base = keep(&budget.base_half, &*machine_base);
        let platform = keep(&budget.platform_half, &*machine_plat);
        let characters = (budget.error_model == Preset::Physical)
            .then(|| Characters::new(budget, &base, &platform, tracker.is_some()));
        let pairs = |list: &[Component]| list.iter().map(|c| (c.bound_mm, c.distribution)).collect::<Vec<_>>();
        let (base_half, platform_half) = (Components::new(pairs(&base)), Components::new(pairs(&platform)));
        let all = base_half.list().iter().chain(platform_half.list());
        let strut_all_uniform = all.clone().all(|(_, d)| *d == Distribution::Uniform);
        let strut_bounds = all.map(|(b, _)| b.max(0.0)).collect();
        Self {
            base_half,
            platform_half,
            tracker,
            strut_bounds,
            strut_all_uniform,
            effects: Effects::default(),
            characters,
        }
    }

    /// The error model the trials sample with.
    #[must_use]
    pub fn preset(&self) -> Preset {
        if self.characters.is_some() { Preset::Physical } else { Preset::Paper }
    }

    /// The physical model's components by character; `None` under the paper's model.
    #[must_use]
    pub fn characters(&self) -> Option<&Characters> {
        self.characters.as_ref()
    }

    /// One draw of the base-joint half-strut length error, mm (sum of its components).
    #[inline(always)]
    pub fn base_half_mm(&self, rng: &mut impl RngCore) -> f64 {
        self.base_half.sum_of_draws(rng)
    }

    /// One draw of the platform-joint half-strut length error, mm.
    #[inline(always)]
    pub fn platform_half_mm(&self, rng: &mut impl RngCore) -> f64 {
        self.platform_half.sum_of_draws(rng)
    }

    /// One draw of a whole strut's error (every component of both halves), mm. When every
    /// component is uniform (the paper's choice) each takes 32 bits, two from one `u64`
    /// (resolution 2⁻³² of the bound, far below anything measurable): this halves the
    /// generator calls of the acceptance tests' hot loop. Otherwise each is drawn by [`sample`].
    #[inline(always)]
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
    /// The measurement clock for the readings and strut errors that follow; draws nothing
    /// (the drift components and the tracker's drift follow it under the physical model).
    #[inline(always)]
    fn set_clock(&mut self, clock: Clock) {
        let _ = clock;
    }
    /// A contouring move begins (one direction of a ball-bar circle): the physical model draws
    /// the following components' path functions afresh ([`PathFollowing`]); the others draw
    /// nothing.
    #[inline(always)]
    fn begin_path(&mut self) {}
    /// The move is at path angle θ, given as (cos θ, sin θ), for the strut errors that follow.
    #[inline(always)]
    fn path_at(&mut self, cos_sin: (f64, f64)) {
        let _ = cos_sin;
    }
    /// The contouring move has ended: the strut errors that follow are at stops.
    #[inline(always)]
    fn end_path(&mut self) {}
    /// The tracker's error for a reading along `beam` from station `station`, mm: [`Draw::tracker`]
    /// unless the draw models the tracker's per-station terms.
    #[inline(always)]
    fn tracker_at(&mut self, beam: &Beam, station: usize) -> Vector3<f64> {
        let _ = station;
        self.tracker(beam)
    }
    /// The swept strut's (base-half, platform-half) length errors at a sweep pause where the
    /// strut is at `at`, mm: [`Draw::base_half_mm`] then [`Draw::platform_half_mm`] unless the
    /// draw models the repeatable and drifting components.
    #[inline(always)]
    fn sweep_halves_mm(&mut self, at: &StrutAt) -> (f64, f64) {
        let _ = at;
        let base = self.base_half_mm();
        (base, self.platform_half_mm())
    }
    /// A strut's whole length error at a calibration reading (home repeat, pose-set pose)
    /// with the strut at `at`, mm: base half then platform half.
    #[inline(always)]
    fn measured_strut_mm(&mut self, at: &StrutAt) -> f64 {
        let _ = at;
        self.base_half_mm() + self.platform_half_mm()
    }
    /// A strut's whole length error in operation (acceptance tests, map) with the strut at
    /// `at`, mm: [`Draw::strut_mm`] unless the draw models the repeatable and drifting
    /// components.
    #[inline(always)]
    fn operating_strut_mm(&mut self, at: &StrutAt) -> f64 {
        let _ = at;
        self.strut_mm()
    }
    /// The six struts' whole length errors in operation at one commanded pose, mm:
    /// [`Draw::operating_strut_mm`] of each strut in turn, the same draws in the same order.
    #[inline(always)]
    fn operating_struts_mm(&mut self, at: &[StrutAt; 6]) -> [f64; 6] {
        let mut out = [0.0; 6];
        for (e, s) in out.iter_mut().zip(at) {
            *e = self.operating_strut_mm(s);
        }
        out
    }
    /// [`Draw::operating_struts_mm`] with the joint-form terms of the struts' directions
    /// formed once per pose (`terms`, on the cone of 1 / sin of its half-angle
    /// `inv_sin_cone`: [`form::strut_terms`]): the same draws and the same values bit for bit.
    /// A draw whose cone is another forms the terms itself.
    #[inline(always)]
    fn operating_struts_formed_mm(
        &mut self,
        at: &[StrutAt; 6],
        inv_sin_cone: f64,
        terms: &form::StrutTerms,
    ) -> [f64; 6] {
        let _ = (inv_sin_cone, terms);
        self.operating_struts_mm(at)
    }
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
    #[inline(always)]
    fn operating_struts_mm(&mut self, at: &[StrutAt; 6]) -> [f64; 6] {
        let _ = at;
        self.model.six_struts_mm(self.rng)
    }
    fn drift_mm(&mut self, elapsed_s: f64) -> f64 {
        self.model.effects.drift_mm_per_s * elapsed_s
    }
    fn station_scale(&mut self, station: usize) -> f64 {
        self.model.effects.station_scale.get(station).copied().unwrap_or(0.0)
    }
}

mod beam;
mod draws;
pub use draws::sample;
use draws::{Components, uniform};
pub mod following;
mod phase;
mod struts;
pub use phase::{Clock, Phase};
pub mod form;
mod uncertainty;
pub use beam::Beam;
pub use following::PathFollowing;
pub use uncertainty::u_of;
pub mod physical;
mod render;
mod sampler;
pub use physical::{Characters, Realisation, machine_rng};
pub use render::render;
pub use sampler::PhysicalSampler;

/// Runs `$body` with `$d` bound to the draws of one trial under `$model`: the paper's
/// [`Sampler`], or the [`PhysicalSampler`] of the trial's machine realisation (drawn from
/// [`machine_rng`]`($seed, $index)`, the calibration ending at `$end_s`), the random
/// components from `$rng` either way. The body is compiled once per kind of draw, so each
/// keeps its own inlined hot loop.
macro_rules! with_draw {
    ($model:expr, $rng:expr, ($seed:expr, $index:expr, $end_s:expr), |$d:ident| $body:expr) => {{
        let model: &$crate::procedure::budget::ErrorModel = $model;
        match model.characters() {
            None => {
                let $d = &mut $crate::procedure::budget::Sampler { model, rng: $rng };
                $body
            }
            Some(characters) => {
                let machine = characters.realise(&mut $crate::procedure::budget::machine_rng($seed, $index));
                let $d =
                    &mut $crate::procedure::budget::PhysicalSampler::new(model, characters, &machine, $rng, $end_s);
                $body
            }
        }
    }};
}
pub(crate) use with_draw;

#[cfg(test)]
mod tests;
