//! The nominal and the simulated physical ("true") machine built from a [`MachineConfig`].

pub mod params;
pub mod plan;

use std::fmt;

use hexcal_core::correction::Stroke;
use hexcal_core::frame::frame_from_three_points;
use hexcal_core::hexapod::spindle_frame_in_pr;
use hexcal_core::kinematics::FkError;
use hexcal_core::{AssemblyMode, Hexapod, HexapodError, Pose};
use nalgebra::{Isometry3, Point3, Unit, Vector3};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

use crate::config::{Geometry, Kinematics, MachineConfig, TrueMachine};

/// Why a machine could not be built from its description.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum MachineError {
    /// The parameters are not a valid hexapod.
    Hexapod(HexapodError),
    /// The three platform gauge points are collinear, so PR cannot be built.
    GaugePoints,
    /// The home pose puts the platform on the other side of the base joints than the machine
    /// file's `geometry.assembly` says.
    AssemblyMismatch {
        /// What the file declares.
        declared: AssemblyMode,
        /// What the home pose shows.
        at_home: AssemblyMode,
    },
    /// Forward kinematics could not place the platform at the home lengths.
    Home(FkError<f64>),
    /// A `[true_machine]` tolerance is not finite, negative or beyond its limit.
    Tolerance {
        /// The key.
        key: &'static str,
        /// Its value.
        value: f64,
    },
}

impl fmt::Display for MachineError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Hexapod(e) => write!(f, "machine geometry: {e}"),
            Self::GaugePoints => write!(f, "geometry.platform_gauge_points_mm are collinear"),
            Self::AssemblyMismatch { declared, at_home } => write!(
                f,
                "geometry.assembly is {declared}, but the home pose puts the platform {at_home}: set geometry.assembly = \"{at_home}\""
            ),
            Self::Home(e) => write!(f, "home pose: {e}"),
            Self::Tolerance { key, value } => write!(f, "`{key}` = {value} is not a usable tolerance"),
        }
    }
}

impl std::error::Error for MachineError {}

impl From<HexapodError> for MachineError {
    fn from(e: HexapodError) -> Self {
        Self::Hexapod(e)
    }
}

/// A machine's geometry with the points the calibration measures on its platform.
#[derive(Clone, Debug, PartialEq)]
pub struct Machine {
    /// The 47 kinematic parameters.
    pub hexapod: Hexapod<f64>,
    /// The three platform gauge points in S, mm.
    pub platform_gauge_s: [Point3<f64>; 3],
    /// The stroke of each strut.
    pub stroke: [Stroke<f64>; 6],
    /// The home pose (S in M) that d = 0 commands on the nominal model.
    pub home: Pose<f64>,
}

fn circle(radius: f64, height: f64, angles_deg: &[f64; 6]) -> [Point3<f64>; 6] {
    angles_deg.map(|a| Point3::new(radius * a.to_radians().cos(), radius * a.to_radians().sin(), height))
}

/// A machine described in a platform "body" frame: the joints and platform points, the
/// length offsets at sensor zero and the home placement of the body. S is derived from it
/// by the frame convention of docs/ARCHITECTURE.md from the PR gauge points, the nose and
/// the axis, so that the parameters are exactly what a calibration recovers.
#[derive(Clone, Debug)]
struct Body {
    base_m: [Point3<f64>; 6],
    platform: [Point3<f64>; 6],
    gauge: [Point3<f64>; 3],
    nose: Point3<f64>,
    axis: Vector3<f64>,
    length_offsets_mm: [f64; 6],
    home: Isometry3<f64>,
    stroke: [Stroke<f64>; 6],
    declared: AssemblyMode,
}

impl Body {
    /// The circle geometry of `[geometry]`.
    fn from_geometry(g: &Geometry) -> Self {
        Self {
            base_m: circle(g.base_radius_mm, g.base_height_mm, &g.base_angles_deg),
            platform: circle(g.platform_radius_mm, g.platform_height_mm, &g.platform_angles_deg),
            gauge: g.platform_gauge_points_mm.map(|p| Point3::new(p[0], p[1], p[2])),
            nose: Point3::origin(),
            axis: Vector3::z(),
            length_offsets_mm: [0.0; 6],
            home: Isometry3::translation(0.0, 0.0, g.home_height_mm),
            stroke: stroke(g),
            declared: g.assembly.into(),
        }
    }

    /// A machine given by its parameters: the body frame is S itself, the home is where the
    /// initial lengths put the platform (forward kinematics from `home_guess`).
    fn from_kinematics(k: &Kinematics, g: &Geometry, home_guess: &Pose<f64>) -> Result<Self, MachineError> {
        let p = |v: [f64; 3]| Point3::new(v[0], v[1], v[2]);
        let declared: AssemblyMode = g.assembly.into();
        let hexapod = Hexapod::new(
            k.base_joints_mm.map(p),
            k.platform_joints_mm.map(p),
            k.initial_lengths_mm,
            p(k.spindle_nose_mm),
            Vector3::from(k.spindle_axis),
            declared,
        )?;
        let s_t_pr = hexapod.spindle_in_pr().inverse();
        let gauge = k.platform_gauge_points_mm.map(|g| s_t_pr * p(g));
        let home = hexcal_core::kinematics::forward(&hexapod, hexapod.initial_lengths_mm(), home_guess)
            .map_err(MachineError::Home)?
            .pose;
        let platform = *hexapod.platform_joints_s();
        let length_offsets_mm = core::array::from_fn(|i| {
            hexapod.initial_lengths_mm()[i] - (home.transform_point(&platform[i]) - hexapod.base_joints_m()[i]).norm()
        });
        Ok(Self {
            base_m: *hexapod.base_joints_m(),
            platform,
            gauge,
            nose: Point3::origin(),
            axis: Vector3::z(),
            length_offsets_mm,
            home: *home.isometry(),
            stroke: stroke(g),
            declared,
        })
    }

    /// The machine: S, the parameters and the physical home pose.
    fn assemble(&self) -> Result<Machine, MachineError> {
        let [g1, g2, g3] = self.gauge;
        let body_t_pr = frame_from_three_points(&g1, &g2, &g3).map_err(|_| MachineError::GaugePoints)?;
        let pr_t_body = body_t_pr.inverse();
        let nose_pr = pr_t_body * self.nose;
        let axis_pr = Unit::new_normalize(pr_t_body * self.axis);
        let pr_t_s = spindle_frame_in_pr(&nose_pr, &axis_pr).ok_or(HexapodError::DegenerateSpindleAxis)?;
        let s_t_body = pr_t_s.inverse() * pr_t_body;
        let platform_s = self.platform.map(|p| s_t_body * p);
        let gauge_s = self.gauge.map(|p| s_t_body * p);
        // The lengths at sensor zero are those with the body at `home`, plus the offsets; the
        // home pose is where those lengths physically put the platform.
        let home = Pose::new(self.home * s_t_body.inverse()).map_err(|_| HexapodError::NonFinite)?;
        let at_home = AssemblyMode::at_pose(&self.base_m, &platform_s, &home)?;
        if at_home != self.declared {
            return Err(MachineError::AssemblyMismatch { declared: self.declared, at_home });
        }
        let mut lengths = [0.0; 6];
        for (i, l) in lengths.iter_mut().enumerate() {
            *l = (home.transform_point(&platform_s[i]) - self.base_m[i]).norm() + self.length_offsets_mm[i];
        }
        let hexapod = Hexapod::new(self.base_m, platform_s, lengths, nose_pr, axis_pr.into_inner(), at_home)?;
        let home = hexcal_core::kinematics::forward(&hexapod, &lengths, &home).map_err(MachineError::Home)?.pose;
        Ok(Machine { hexapod, platform_gauge_s: gauge_s, stroke: self.stroke, home })
    }

    /// The body with every coordinate deviated within the tolerances of `t`, drawn from its
    /// seed in a fixed order.
    fn deviated(&self, t: &TrueMachine) -> Self {
        let mut rng = Pcg64::seed_from_u64(t.seed);
        let mut dev = |tol: f64| {
            if tol > 0.0 { rng.random_range(-tol..=tol) } else { 0.0 }
        };
        let mut jitter = |p: Point3<f64>, tol: f64| p + Vector3::new(dev(tol), dev(tol), dev(tol));
        let base_m = keep_shared(&self.base_m, self.base_m.map(|p| jitter(p, t.joint_tolerance_mm)));
        let platform = keep_shared(&self.platform, self.platform.map(|p| jitter(p, t.joint_tolerance_mm)));
        let gauge = self.gauge.map(|p| jitter(p, t.platform_point_tolerance_mm));
        let nose = jitter(self.nose, t.platform_point_tolerance_mm);
        let axis = self.axis + Vector3::new(dev(t.spindle_tilt_tolerance_rad), dev(t.spindle_tilt_tolerance_rad), 0.0);
        let length_offsets_mm = self.length_offsets_mm.map(|o| o + dev(t.length_tolerance_mm));
        Self { base_m, platform, gauge, nose, axis, length_offsets_mm, ..self.clone() }
    }
}

/// The deviated joints with every centre two nominal joints share kept shared: one joint
/// carries both struts, so both take the lower-numbered joint's deviation (the draws are
/// made for every joint all the same, so a machine without shared centres draws as before).
fn keep_shared(nominal: &[Point3<f64>; 6], deviated: [Point3<f64>; 6]) -> [Point3<f64>; 6] {
    let size = nominal.iter().map(|p| p.coords.norm()).fold(0.0, f64::max);
    let shared = (size + 1.0) * hexcal_core::hexapod::MIN_JOINT_SEPARATION_RATIO;
    let mut out = deviated;
    for i in 0..6 {
        if let Some(j) = (0..i).find(|&j| (nominal[i] - nominal[j]).norm() <= shared) {
            out[i] = nominal[i] + (deviated[j] - nominal[j]);
        }
    }
    out
}

fn stroke(g: &Geometry) -> [Stroke<f64>; 6] {
    [Stroke { min_mm: g.stroke_min_mm, max_mm: g.stroke_max_mm }; 6]
}

impl Machine {
    /// The nominal machine of `geometry` (its circle geometry).
    ///
    /// # Errors
    /// [`MachineError`] if the geometry is not a valid hexapod, its assembly mode is not the
    /// declared one, or the home pose cannot be placed.
    pub fn nominal(geometry: &Geometry) -> Result<Self, MachineError> {
        Body::from_geometry(geometry).assemble()
    }

    /// The controller's model of `config`: `[kinematics]` when the file gives it (a
    /// calibrated machine), else the circle geometry of `[geometry]`.
    ///
    /// # Errors
    /// [`MachineError`] as [`Machine::nominal`]; for `[kinematics]`, also a home pose that
    /// forward kinematics cannot place from the circle geometry's home height.
    pub fn controller(config: &MachineConfig) -> Result<Self, MachineError> {
        match &config.kinematics {
            None => Self::nominal(&config.geometry),
            Some(k) => {
                let guess = home_guess(&config.geometry)?;
                Body::from_kinematics(k, &config.geometry, &guess)?.assemble()
            }
        }
    }

    /// The simulated physical machine: `[true_machine.kinematics]` exactly when given, else
    /// the controller's model plus deviations drawn uniformly within the tolerances of
    /// `[true_machine]` from its own seed. Its home is where the nominal home command (every
    /// displacement 0) physically puts it.
    ///
    /// # Errors
    /// [`MachineError`] as [`Machine::controller`], for the deviated geometry.
    pub fn physical(config: &MachineConfig) -> Result<Self, MachineError> {
        let t: &TrueMachine = &config.true_machine;
        // Tolerances finite, ≥ 0 and bounded (the machine file's validation, checked again for
        // a configuration built in code); zero means no deviation.
        if let Some((key, value_mm, ..)) = t.invalid_tolerance() {
            return Err(MachineError::Tolerance { key, value: value_mm });
        }
        let controller = Self::controller(config)?;
        let body = match &t.kinematics {
            Some(k) => Body::from_kinematics(k, &config.geometry, &controller.home)?,
            None => match &config.kinematics {
                Some(k) => Body::from_kinematics(k, &config.geometry, &controller.home)?.deviated(t),
                None => Body::from_geometry(&config.geometry).deviated(t),
            },
        };
        body.assemble()
    }
}

/// The start of a `[kinematics]` machine's home forward kinematics: the circle geometry's
/// home pose when it builds, else the spindle nose at the home height with S parallel to M.
fn home_guess(g: &Geometry) -> Result<Pose<f64>, MachineError> {
    match Machine::nominal(g) {
        Ok(m) => Ok(m.home),
        Err(_) => Pose::new(Isometry3::translation(0.0, 0.0, g.home_height_mm))
            .map_err(|_| MachineError::Hexapod(HexapodError::NonFinite)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nominal_from_default_geometry_matches_core_nominal() {
        let m = Machine::nominal(&Geometry::default()).unwrap();
        let core = hexcal_core::nominal::hexapod::<f64>();
        let (a, b) = (m.hexapod.to_parameters(), core.to_parameters());
        for i in 0..47 {
            assert!((a[i] - b[i]).abs() < 1e-9, "parameter {i}: {} vs {}", a[i], b[i]);
        }
    }

    #[test]
    fn physical_machine_differs_by_its_tolerances() {
        let config = MachineConfig::default();
        let n = Machine::nominal(&config.geometry).unwrap();
        let p = Machine::physical(&config).unwrap();
        let d = (n.hexapod.base_joints_m()[0] - p.hexapod.base_joints_m()[0]).amax();
        assert!(d > 0.0 && d <= 0.5);
    }
}
