//! The physical error model's draws ([`PhysicalSampler`]): a trial's [`Realisation`] evaluated
//! where the machine is and when, plus the random components drawn afresh at every reading
//! from the trial's generator (docs/ERROR_MODEL.md).

use hexcal_core::calibration::MAX_STATIONS;
use nalgebra::Vector3;
use rand_core::RngCore;

use super::following::PathFollowing;
use super::form;
use super::physical::{Characters, Realisation};
use super::{Beam, Clock, Draw, ErrorModel, StrutAt, sample};
use crate::config::Distribution;

/// Draws of one trial under the physical model.
pub struct PhysicalSampler<'a, R> {
    model: &'a ErrorModel,
    characters: &'a Characters,
    machine: &'a Realisation,
    rng: &'a mut R,
    calibration_end_s: f64,
    /// 1 − e^(−t/τ) at the clock's time.
    thermal: f64,
    /// The clock's time over the calibration's end (the tracker's drift is linear in it).
    tracker_share: f64,
    /// The following errors of the contouring move under way; `None` at stops.
    path: Option<PathFollowing>,
    /// The contouring moves begun so far.
    moves: u64,
}

impl<'a, R: RngCore> PhysicalSampler<'a, R> {
    /// The draws of `machine` (drawn from `characters`, the physical part of `model`) with the
    /// random components from `rng`; the calibration measurement ends `calibration_end_s`
    /// seconds after its sweeps begin (where the tests' clock starts). The clock starts at 0.
    pub fn new(
        model: &'a ErrorModel,
        characters: &'a Characters,
        machine: &'a Realisation,
        rng: &'a mut R,
        calibration_end_s: f64,
    ) -> Self {
        Self {
            model,
            characters,
            machine,
            rng,
            calibration_end_s,
            thermal: 0.0,
            tracker_share: 0.0,
            path: None,
            moves: 0,
        }
    }

    /// Half `h`'s random length error of the strut at `at`, mm: the random components (at a
    /// stop) or the random ones and the move's following error (on a path), in the file's order.
    #[inline(always)]
    fn random_mm(&mut self, h: usize, at: &StrutAt) -> f64 {
        let mut e = 0.0;
        if let Some(path) = &self.path {
            for (b, d) in &self.characters.path_random[h] {
                e += sample(*b, *d, self.rng);
            }
            e += path.error_mm(h, at.strut);
        } else {
            for (b, d) in &self.characters.random[h] {
                e += sample(*b, *d, self.rng);
            }
        }
        e
    }

    /// Half `h`'s (0 base, 1 platform) length error of the strut at `at`, mm: the random
    /// components (at a stop) or the random ones and the move's following error (on a path),
    /// the joint's form surface at the strut's direction, the flexibility at its load and the
    /// drift at the clock.
    #[inline(always)]
    fn half(&mut self, h: usize, at: &StrutAt) -> f64 {
        let e = self.random_mm(h, at);
        let dir = if h == 0 { at.base_dir } else { at.platform_dir };
        let k = self.characters.inv_sin_cone;
        let s = at.strut;
        e + form::value(&self.machine.form[h][s], dir[0] * k, dir[1] * k)
            + self.machine.load[h][s] * at.load
            + self.machine.drift[h][s] * self.thermal
    }

    /// [`PhysicalSampler::half`] with the form surface's terms at the strut's direction at
    /// that joint given (`terms`, formed on this model's cone): the same draws and value bit
    /// for bit.
    #[inline(always)]
    fn half_formed(&mut self, h: usize, at: &StrutAt, terms: &[f64; form::TERMS]) -> f64 {
        let e = self.random_mm(h, at);
        let s = at.strut;
        e + form::value_of_terms(&self.machine.form[h][s], terms)
            + self.machine.load[h][s] * at.load
            + self.machine.drift[h][s] * self.thermal
    }

    fn random_half(&mut self, h: usize) -> f64 {
        let mut e = 0.0;
        for (b, d) in &self.characters.random[h] {
            e += sample(*b, *d, self.rng);
        }
        e
    }
}

impl<R: RngCore> Draw for PhysicalSampler<'_, R> {
    #[inline(always)]
    fn tracker(&mut self, beam: &Beam) -> Vector3<f64> {
        match &self.model.tracker {
            Some(t) => t.sample_error(beam, self.rng),
            None => Vector3::zeros(),
        }
    }
    /// The base half's random components only (no configuration is known here).
    fn base_half_mm(&mut self) -> f64 {
        self.random_half(0)
    }
    /// The platform half's random components only.
    fn platform_half_mm(&mut self) -> f64 {
        self.random_half(1)
    }
    #[inline(always)]
    fn instrument_mm(&mut self, bound_mm: f64) -> f64 {
        if self.model.tracker.is_some() { sample(bound_mm, Distribution::Uniform, self.rng) } else { 0.0 }
    }
    fn strut_mm(&mut self) -> f64 {
        self.random_half(0) + self.random_half(1)
    }
    fn drift_mm(&mut self, elapsed_s: f64) -> f64 {
        self.model.effects.drift_mm_per_s * elapsed_s
    }
    fn station_scale(&mut self, station: usize) -> f64 {
        let effect = self.model.effects.station_scale.get(station).copied().unwrap_or(0.0);
        effect + self.machine.scale.get(station).copied().unwrap_or(0.0)
    }
    #[inline(always)]
    fn set_clock(&mut self, clock: Clock) {
        let t = match clock {
            Clock::Calibration(t) => t,
            Clock::Tests(t) => self.calibration_end_s + t,
        };
        let t = t.max(0.0);
        self.thermal = 1.0 - (-t / self.characters.tau_s).exp();
        self.tracker_share = if self.calibration_end_s > 0.0 { t / self.calibration_end_s } else { 0.0 };
    }
    /// The ± (a + b·L) draws along the beam, then across it twice, with the reflector's
    /// centring offset, the nest's reseating, the station's systematic encoder errors (all in
    /// the beam's frame) and the station's drift added. With any further term on and uniform
    /// draws, the three ± (a + b·L) fractions come from one `u64` and the nest's three from
    /// another (21 bits each: a resolution of 2⁻²⁰ of the bound, far below anything
    /// measurable); with every further term zero the draws are the paper's tracker's.
    #[inline(always)]
    fn tracker_at(&mut self, beam: &Beam, station: usize) -> Vector3<f64> {
        let Some(t) = &self.model.tracker else { return Vector3::zeros() };
        let [radial, t1, t2] = &beam.frame;
        let Some(terms) = self.characters.tracker else {
            let d = sample(t.distance_mpe_mm(beam.range_mm), t.distribution, self.rng);
            let transverse = t.transverse_mpe_mm(beam.range_mm);
            let a = sample(transverse, t.distribution, self.rng);
            let b = sample(transverse, t.distribution, self.rng);
            return radial * d + t1 * a + t2 * b;
        };
        let transverse = t.transverse_mpe_mm(beam.range_mm);
        let bounds = [t.distance_mpe_mm(beam.range_mm), transverse, transverse];
        let [mut d, mut a, mut b] = triple(bounds, t.distribution, self.rng);
        let c = &self.machine.smr_mm;
        d += c[0];
        a += c[1];
        b += c[2];
        if terms.nest_mm > 0.0 {
            let n = triple([terms.nest_mm; 3], terms.distribution, self.rng);
            d += n[0];
            a += n[1];
            b += n[2];
        }
        let mut e = Vector3::zeros();
        if station < MAX_STATIONS {
            let (az, el, exact) = encoder_error(beam, &self.machine.encoder[station]);
            a -= az;
            b -= el;
            e = exact + Vector3::from(self.machine.tracker_drift_mm[station]) * self.tracker_share;
        }
        radial * d + t1 * a + t2 * b + e
    }
    fn begin_path(&mut self) {
        let mut rng = rand_pcg::Pcg64::new(u128::from(self.machine.path_seed), u128::from(self.moves));
        self.moves += 1;
        self.path = Some(PathFollowing::draw(&self.characters.following, &mut rng));
    }
    #[inline(always)]
    fn path_at(&mut self, cos_sin: (f64, f64)) {
        if let Some(path) = &mut self.path {
            path.at(cos_sin);
        }
    }
    fn end_path(&mut self) {
        self.path = None;
    }
    #[inline(always)]
    fn sweep_halves_mm(&mut self, at: &StrutAt) -> (f64, f64) {
        let base = self.half(0, at);
        (base, self.half(1, at))
    }
    #[inline(always)]
    fn measured_strut_mm(&mut self, at: &StrutAt) -> f64 {
        self.half(0, at) + self.half(1, at)
    }
    #[inline(always)]
    fn operating_strut_mm(&mut self, at: &StrutAt) -> f64 {
        self.half(0, at) + self.half(1, at)
    }
    #[inline(always)]
    fn operating_struts_formed_mm(
        &mut self,
        at: &[StrutAt; 6],
        inv_sin_cone: f64,
        terms: &form::StrutTerms,
    ) -> [f64; 6] {
        if inv_sin_cone.to_bits() != self.characters.inv_sin_cone.to_bits() {
            return self.operating_struts_mm(at);
        }
        let mut out = [0.0; 6];
        for ((e, s), t) in out.iter_mut().zip(at).zip(terms) {
            *e = self.half_formed(0, s, &t[0]) + self.half_formed(1, s, &t[1]);
        }
        out
    }
}

/// Three draws within ± `bounds`: uniform as three 21-bit fractions of one `u64` (resolution
/// 2⁻²⁰ of the bound, far below anything measurable), or normal.
#[inline(always)]
fn triple(bounds: [f64; 3], distribution: Distribution, rng: &mut impl RngCore) -> [f64; 3] {
    match distribution {
        Distribution::Uniform => {
            let x = rng.next_u64();
            let scale = 1.0 / f64::from(1u32 << 21);
            let mut out = [0.0; 3];
            for (k, (v, bound)) in out.iter_mut().zip(bounds).enumerate() {
                let bits = ((x >> (21 * k)) & ((1 << 21) - 1)) as f64;
                *v = bound * (2.0 * bits * scale - 1.0);
            }
            out
        }
        Distribution::Normal => bounds.map(|bound| sample(bound, distribution, rng)),
    }
}

/// The displacement of a reading along `beam` by the station's systematic encoder errors
/// `[E·cos φ, E·sin φ, E'·cos ψ, E'·sin ψ]`: the azimuth reads E·sin(az + φ) too far, moving
/// the point by range·cos(el) times that across the beam horizontally; the elevation reads
/// E'·sin(el + ψ) too far, moving it by range times that across the beam vertically, mm.
/// For a beam more than about 26° from vertical the beam's own transverse axes are those two
/// directions (t₁ = −ê_az, t₂ = −ê_el) and the displacement is returned as its components
/// along them (az, el: the point moves by −az·t₁ − el·t₂), with sin az·cos el = r̂_y … and
/// no division; near vertical it is returned as a vector (the third value), the components
/// zero.
#[inline(always)]
fn encoder_error(beam: &Beam, e: &[f64; 4]) -> (f64, f64, Vector3<f64>) {
    let r = &beam.frame[0];
    if r.z.abs() < 0.9 {
        // range·cos(el)·E·sin(az + φ) = range·(r̂_y·E cos φ + r̂_x·E sin φ), the arms
        // precomputed with the beam.
        let arm = &beam.encoder_arms_mm;
        let az = arm[0] * e[0] + arm[1] * e[1];
        let el = arm[2] * e[2] + arm[3] * e[3];
        return (az, el, Vector3::zeros());
    }
    let rho = (r.x * r.x + r.y * r.y).sqrt();
    if rho <= 0.0 {
        return (0.0, 0.0, Vector3::zeros());
    }
    let (sin_az, cos_az) = (r.y / rho, r.x / rho);
    let (sin_el, cos_el) = (r.z, rho);
    let along_az = Vector3::new(-sin_az, cos_az, 0.0);
    let along_el = Vector3::new(-sin_el * cos_az, -sin_el * sin_az, cos_el);
    let v = along_az * (beam.range_mm * cos_el * (sin_az * e[0] + cos_az * e[1]))
        + along_el * (beam.range_mm * (sin_el * e[2] + cos_el * e[3]));
    (0.0, 0.0, v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_encoder_error_is_the_same_by_either_formula_and_across_the_beam() {
        let e = [3e-6, -1e-6, 2e-6, 0.5e-6];
        for p in [Vector3::new(2000.0, 500.0, 300.0), Vector3::new(-1500.0, 1200.0, -800.0)] {
            let beam = Beam::to(&p);
            let (az, el, rest) = encoder_error(&beam, &e);
            assert_eq!(rest, Vector3::zeros());
            let fast = -(beam.frame[1] * az) - beam.frame[2] * el;
            // The explicit formula (the near-vertical branch's), on the same beam.
            let r = beam.frame[0];
            let rho = (r.x * r.x + r.y * r.y).sqrt();
            let (sa, ca, se, ce) = (r.y / rho, r.x / rho, r.z, rho);
            let slow = Vector3::new(-sa, ca, 0.0) * (beam.range_mm * ce * (sa * e[0] + ca * e[1]))
                + Vector3::new(-se * ca, -se * sa, ce) * (beam.range_mm * (se * e[2] + ce * e[3]));
            assert!((fast - slow).norm() < 1e-14, "{fast} {slow}");
            assert!(fast.dot(&r).abs() < 1e-15 && fast.norm() > 1e-4);
        }
    }
}
