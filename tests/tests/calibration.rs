//! The sequential calibration on data from the simulated procedure: perfect data gives back
//! the truth; degenerate plans give specific errors.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code: failures should stop loudly

use hexcal::config::MachineConfig;
use hexcal::procedure::budget::NoErrors;
use hexcal::procedure::dataset::PerfectDataset;
use hexcal_core::calibration::{
    CalibrationError, CalibrationInput, CalibrationOptions, DefaultCalibrationInput, HomeMeasurement, JointFit,
    Measured, SpindleCircle, Step, SweepPose, calibrate, calibrate_with,
};
use hexcal_core::fit::FitError;
use hexcal_core::frame::FrameError;
use nalgebra::Point3;

fn perfect() -> (PerfectDataset, DefaultCalibrationInput<f64>) {
    let data = PerfectDataset::build(&MachineConfig::default()).unwrap();
    let input = data.input(&mut NoErrors);
    (data, input)
}

fn worst_error(got: &[f64; 47], want: &[f64; 47]) -> (usize, f64) {
    got.iter()
        .zip(want)
        .map(|(a, b)| (a - b).abs())
        .enumerate()
        .fold((0, 0.0), |w, (i, e)| if e > w.1 { (i, e) } else { w })
}

#[test]
fn perfect_data_gives_every_parameter_to_rounding_in_f64() {
    let (data, input) = perfect();
    let cal = calibrate(&input).unwrap();
    let (i, e) = worst_error(&cal.hexapod.to_parameters(), &data.procedure.truth.hexapod.to_parameters());
    println!("f64: largest parameter error {e:e} ({})", hexcal::machine::params::name(i));
    assert!(e <= 1e-9, "parameter {i}: {e:e}");
    // Diagnostics reflect perfect data.
    assert!(cal.diagnostics.base_joints.iter().all(|s| s.rms_mm < 1e-9 && s.points == 48));
    assert!(cal.diagnostics.home_range_mm.iter().all(|r| *r < 1e-9));
}

#[test]
fn the_papers_separate_joint_fits_also_recover_perfect_data() {
    use hexcal_core::calibration::{CalibrationOptions, JointFit, calibrate_with};
    let (data, input) = perfect();
    let cal =
        calibrate_with(&input, &CalibrationOptions { joint_fit: JointFit::Separate, ..Default::default() }).unwrap();
    let (i, e) = worst_error(&cal.hexapod.to_parameters(), &data.procedure.truth.hexapod.to_parameters());
    assert!(e <= 1e-9, "parameter {i}: {e:e}");
}

fn to_f32(input: &DefaultCalibrationInput<f64>) -> DefaultCalibrationInput<f32> {
    let p = |q: &Point3<f64>| q.cast::<f32>();
    let m = |x: &Measured<f64>| Measured { station: x.station, point: p(&x.point) };
    let mut out = CalibrationInput::new();
    for s in &input.stations {
        out.stations.push(s.map(|q| p(&q))).unwrap();
    }
    for x in &input.table_points {
        out.table_points.push(m(x)).unwrap();
    }
    for x in &input.x_axis_points {
        out.x_axis_points.push(m(x)).unwrap();
    }
    out.origin = input.origin.as_ref().map(m);
    for (o, s) in out.sweeps.iter_mut().zip(&input.sweeps) {
        for x in s {
            o.push(SweepPose {
                station: x.station,
                strut_points: x.strut_points.map(|q| p(&q)),
                platform_points: x.platform_points.map(|q| p(&q)),
            })
            .unwrap();
        }
    }
    out.spindle = input.spindle.as_ref().map(|s| SpindleCircle {
        station: s.station,
        platform_points: s.platform_points.map(|q| p(&q)),
        gauge_points: s.gauge_points.iter().map(p).collect(),
        fixture_offset_mm: s.fixture_offset_mm as f32,
    });
    for h in &input.home {
        out.home
            .push(HomeMeasurement { station: h.station, platform_points: h.platform_points.map(|q| p(&q)) })
            .unwrap();
    }
    out
}

#[test]
fn perfect_data_in_f32_within_measured_bound() {
    let (data, input) = perfect();
    let cal = calibrate(&to_f32(&input)).unwrap();
    let got = cal.hexapod.to_parameters().map(f64::from);
    let (i, e) = worst_error(&got, &data.procedure.truth.hexapod.to_parameters());
    println!("f32: largest parameter error {e:e} ({})", hexcal::machine::params::name(i));
    // Measured 2.5e-3 mm (L0_1; docs/ACCURACY.md): f32 rounding of coordinates ~2 m from
    // the tracker (≈1e-4 mm) magnified by the small-cap sphere fits. Bound with 4× margin.
    assert!(e <= 0.015, "parameter {i}: {e:e}");
}

#[test]
fn a_sweep_too_short_to_fit_is_named() {
    let (_, mut input) = perfect();
    input.sweeps[2].truncate(1);
    assert_eq!(
        calibrate(&input).unwrap_err(),
        CalibrationError::Fit { step: Step::BaseJoint(2), error: FitError::TooFewPoints { needed: 5, got: 2 } }
    );
}

#[test]
fn identical_sweep_poses_are_degenerate() {
    let (_, mut input) = perfect();
    let first = input.sweeps[4][0];
    for pose in input.sweeps[4].iter_mut() {
        *pose = first;
    }
    let err = calibrate(&input).unwrap_err();
    assert!(
        matches!(err, CalibrationError::Fit { step: Step::BaseJoint(4), error: FitError::Degenerate { .. } }),
        "{err:?}"
    );
}

#[test]
fn collinear_platform_gauge_points_are_named() {
    let (_, mut input) = perfect();
    let pose = &mut input.sweeps[1][3];
    let [a, b, _] = pose.platform_points;
    pose.platform_points[2] = a + (b - a) * 2.0;
    let err = calibrate(&input).unwrap_err();
    assert!(
        matches!(err, CalibrationError::Frame { step: Step::PlatformJoint(1), error: FrameError::Collinear { .. } }),
        "{err:?}"
    );
}

#[test]
fn missing_steps_are_named() {
    let (_, input) = perfect();
    let mut no_origin = input.clone();
    no_origin.origin = None;
    assert_eq!(calibrate(&no_origin).unwrap_err(), CalibrationError::MissingStep(Step::Origin));
    let mut no_spindle = input.clone();
    no_spindle.spindle = None;
    assert_eq!(calibrate(&no_spindle).unwrap_err(), CalibrationError::MissingStep(Step::Spindle));
    let mut no_home = input.clone();
    no_home.home.clear();
    assert_eq!(calibrate(&no_home).unwrap_err(), CalibrationError::MissingStep(Step::Home));
    let mut no_station = input.clone();
    no_station.stations.clear();
    assert_eq!(calibrate(&no_station).unwrap_err(), CalibrationError::MissingStep(Step::Station(0)));
    let mut unknown = input;
    unknown.home[0].station = 3;
    assert_eq!(calibrate(&unknown).unwrap_err(), CalibrationError::UnknownStation { step: Step::Home, station: 3 });
}

#[test]
fn non_finite_measurement_is_named() {
    let (_, mut input) = perfect();
    input.table_points[5].point.y = f64::NAN;
    assert_eq!(
        calibrate(&input).unwrap_err(),
        CalibrationError::Fit { step: Step::TablePlane, error: FitError::NonFinite { index: 5 } }
    );
}

/// A genhexkins-style machine with the platform above its base (`hexcal_tests::machines`),
/// as a machine file would describe it: joints on circles, the base pairs split.
fn platform_above_config() -> MachineConfig {
    use hexcal::config::Assembly;
    let mut config =
        MachineConfig { name: "genhexkins-style, platform above the base".into(), ..MachineConfig::default() };
    let g = &mut config.geometry;
    g.base_radius_mm = 26.5 * 25.4;
    g.base_height_mm = 50.0;
    g.base_angles_deg = [148.72, 31.28, 28.72, 271.28, 268.72, 151.28];
    g.platform_radius_mm = 11.543 * 25.4;
    g.platform_height_mm = 100.0;
    g.platform_angles_deg = [94.97, 85.03, -25.03, -34.97, 214.97, 205.03];
    g.home_height_mm = 20.0 * 25.4 + 50.0 - 100.0;
    g.platform_gauge_points_mm = [[-150.0, -100.0, 120.0], [150.0, -100.0, 150.0], [0.0, 180.0, 130.0]];
    g.stroke_min_mm = -200.0;
    g.stroke_max_mm = 250.0;
    g.assembly = Assembly::PlatformAboveBase;
    config.plan.sweep_reach_mm = 120.0;
    config.plan.sweep_tilt_deg = 8.0;
    config
}

#[test]
fn perfect_data_calibrates_a_platform_above_machine() {
    let config = platform_above_config();
    config.validate().unwrap();
    let data = PerfectDataset::build(&config).unwrap();
    assert_eq!(data.procedure.truth.hexapod.assembly(), hexcal_core::AssemblyMode::PlatformAboveBase);
    let input = data.input(&mut NoErrors);
    for options in [JointFit::Concentric, JointFit::Separate] {
        let cal = calibrate_with(&input, &CalibrationOptions { joint_fit: options, ..Default::default() }).unwrap();
        assert_eq!(cal.hexapod.assembly(), hexcal_core::AssemblyMode::PlatformAboveBase);
        let (i, e) = worst_error(&cal.hexapod.to_parameters(), &data.procedure.truth.hexapod.to_parameters());
        println!("platform above, {options:?}: largest parameter error {e:e} ({})", hexcal::machine::params::name(i));
        assert!(e <= 1e-9, "parameter {i}: {e:e}");
    }
}

#[test]
fn a_machine_file_whose_assembly_contradicts_its_home_pose_is_refused() {
    let mut config = platform_above_config();
    config.geometry.assembly = hexcal::config::Assembly::PlatformBelowBase;
    let err = hexcal::machine::Machine::nominal(&config.geometry).unwrap_err();
    assert!(matches!(err, hexcal::machine::MachineError::AssemblyMismatch { .. }), "{err:?}");
    assert!(err.to_string().contains("platform-above-base"), "{err}");
}

/// [`platform_above_config`] with its base pairs unsplit (base joints 1 and 2, 3 and 4, 5 and
/// 0 at one centre, as LinuxCNC's sample has them) and, with `platform_pairs`, its platform
/// joints merged in pairs as well (2 and 3, 4 and 5, 0 and 1): a 3-6 or a 3-3 machine.
fn shared_centre_config(platform_pairs: bool) -> MachineConfig {
    let mut config = platform_above_config();
    config.geometry.base_angles_deg = [150.0, 30.0, 30.0, 270.0, 270.0, 150.0];
    if platform_pairs {
        config.geometry.platform_angles_deg = [90.0, 90.0, -30.0, -30.0, 210.0, 210.0];
    }
    config
}

#[test]
fn perfect_data_calibrates_machines_whose_joints_share_centres_either_way() {
    use hexcal_core::calibration::SharedCentres;
    for platform_pairs in [false, true] {
        let config = shared_centre_config(platform_pairs);
        let data = PerfectDataset::build(&config).unwrap();
        let truth = &data.procedure.truth.hexapod;
        // The simulated physical machine keeps each shared centre shared.
        assert_eq!(truth.base_joints_m()[1], truth.base_joints_m()[2]);
        let shared = SharedCentres::of(&data.procedure.nominal.hexapod);
        assert_eq!(shared.base, [Some(5), Some(2), Some(1), Some(4), Some(3), Some(0)]);
        assert_eq!(shared.platform.iter().filter(|p| p.is_some()).count(), if platform_pairs { 6 } else { 0 });
        let input = data.input(&mut NoErrors);
        for joint_fit in [JointFit::Concentric, JointFit::Separate] {
            for shared in [SharedCentres::default(), shared] {
                let cal = calibrate_with(&input, &CalibrationOptions { joint_fit, shared }).unwrap();
                let worst = cal
                    .hexapod
                    .to_parameters()
                    .iter()
                    .zip(&truth.to_parameters())
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0_f64, f64::max);
                println!(
                    "platform pairs {platform_pairs}, {joint_fit:?}, shared {}: {worst:e} mm",
                    shared.base[0].is_some()
                );
                assert!(worst <= 1e-9, "{worst:e}");
                if shared.base[0].is_some() {
                    // One centre, bit for bit, for both joints of a pair.
                    let b = cal.hexapod.base_joints_m();
                    assert_eq!((b[1], b[3], b[5]), (b[2], b[4], b[0]));
                }
            }
        }
    }
}

#[test]
fn a_shared_centre_must_pair_two_joints_naming_each_other() {
    use hexcal_core::calibration::{SharedCentres, Step};
    let data = PerfectDataset::build(&shared_centre_config(false)).unwrap();
    let input = data.input(&mut NoErrors);
    let mut shared = SharedCentres::default();
    shared.base[1] = Some(2);
    let err = calibrate_with(&input, &CalibrationOptions { shared, ..Default::default() }).unwrap_err();
    assert_eq!(err, CalibrationError::UnpairedSharedCentre { step: Step::BaseJoint(1) });
    shared.base[2] = Some(2);
    let err = calibrate_with(&input, &CalibrationOptions { shared, ..Default::default() }).unwrap_err();
    assert_eq!(err, CalibrationError::UnpairedSharedCentre { step: Step::BaseJoint(1) });
    shared.base = [None; 6];
    shared.platform[4] = Some(9);
    let err = calibrate_with(&input, &CalibrationOptions { shared, ..Default::default() }).unwrap_err();
    assert_eq!(err, CalibrationError::UnpairedSharedCentre { step: Step::PlatformJoint(4) });
    // A machine file asking for shared centres on a machine without any is refused.
    let mut config = MachineConfig::default();
    config.plan.shared_joint_centres = true;
    let err = PerfectDataset::build(&config).unwrap_err().to_string();
    assert!(err.contains("plan.shared_joint_centres = true, but no two joints"), "{err}");
}
