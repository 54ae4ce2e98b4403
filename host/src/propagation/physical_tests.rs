//! The acceptance figures under the physical error model behave like the standards' figures
//! (docs/ERROR_MODEL.md): G does not grow with the points read, the repeatability figures come
//! from the non-repeatable terms only, and the accuracy figures carry the repeatable part.

use crate::acceptance::*;
use crate::config::{Character, MachineConfig, Preset};
use crate::procedure::budget::{ErrorModel, Sources};
use crate::procedure::dataset::PerfectDataset;
use crate::propagation::montecarlo::{Job, run_range};

/// The default machine under the physical model, with `edit` applied to its configuration.
fn physical(edit: impl Fn(&mut MachineConfig)) -> MachineConfig {
    let mut config = MachineConfig::default();
    config.budget.error_model = Preset::Physical;
    edit(&mut config);
    config
}

/// Every trial's figures of `config` (by name) over `trials` trials of seed 11, with the
/// error sources `sources`.
fn figures(config: &MachineConfig, sources: Sources, trials: u64, circles_only: bool) -> Vec<(String, Vec<f64>)> {
    let data = PerfectDataset::build(config).unwrap();
    let model = ErrorModel::new(&config.budget, sources);
    let mut acceptance = Acceptance::new(&config.tests, &data.procedure.truth).unwrap();
    if circles_only {
        acceptance = acceptance.circles_only();
    }
    let job = Job { data: &data, model: &model, acceptance: Some(&acceptance), simultaneous: None, seed: 11 };
    let results = run_range(&job, 0..trials, |_| {});
    let names = figure_names(&config.tests);
    (0..acceptance.figure_count())
        .map(|k| (names[k].clone(), results.iter().map(|r| r.as_ref().unwrap().figures[k]).collect()))
        .collect()
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

#[test]
fn circular_deviation_does_not_grow_with_the_points_read() {
    // The machine's repeatable, drifting and following terms (no random component, no
    // instrument): the trace is a smooth function sampled more or less densely, and G the
    // same within 1 %.
    let smooth = |c: &mut MachineConfig| {
        for comp in c.budget.base_half.iter_mut().chain(c.budget.platform_half.iter_mut()) {
            if comp.character == Character::Random {
                comp.bound_mm = 0.0;
            }
        }
    };
    let points = [90, 360, 1440];
    let g_of = |edit: &dyn Fn(&mut MachineConfig), sources, n: usize| {
        figures(
            &physical(|c| {
                edit(c);
                c.tests.ball_bar_points = n;
            }),
            sources,
            200,
            true,
        )
    };
    let machine: Vec<_> = points.iter().map(|n| g_of(&smooth, Sources::MachineOnly, *n)).collect();
    let full: Vec<_> = points.iter().map(|n| g_of(&|_| {}, Sources::All, *n)).collect();
    for (k, (name, _)) in full[1].iter().enumerate().filter(|(_, (n, _))| n.contains(".G_")) {
        let m: Vec<f64> = machine.iter().map(|r| mean(&r[k].1)).collect();
        let g: Vec<f64> = full.iter().map(|r| mean(&r[k].1)).collect();
        println!(
            "{name}: mean of 200 trials at 90, 360, 1440 points: machine's repeatable and drift terms {:.2?} µm, all terms {:.2?} µm",
            m.iter().map(|v| v * 1e3).collect::<Vec<_>>(),
            g.iter().map(|v| v * 1e3).collect::<Vec<_>>()
        );
        for v in [m[0], m[2]] {
            assert!((v / m[1] - 1.0).abs() <= 0.01, "{name}: {m:?}");
        }
        // With every term on, the least count (±1 µm a strut, drawn at every reading) and the
        // ball bar's own reading error still grow the band's extremes a little, within 3 %
        // (docs/ERROR_MODEL.md gives the figures).
        for v in [g[0], g[2]] {
            assert!((v / g[1] - 1.0).abs() <= 0.03, "{name}: {g:?}");
        }
    }
    // Under the paper's model the same figure grows with the points read far more.
    let paper = |n| {
        let mut c = MachineConfig::default();
        c.tests.ball_bar_points = n;
        figures(&c, Sources::All, 200, true)
    };
    let (few, many) = (paper(90), paper(1440));
    assert!(mean(&many[2].1) > 1.1 * mean(&few[2].1), "{} {}", mean(&many[2].1), mean(&few[2].1));
}

#[test]
fn repeatability_comes_from_the_non_repeatable_terms_and_accuracy_carries_the_repeatable_part() {
    let no_repeatable = |c: &mut MachineConfig| {
        for comp in c.budget.base_half.iter_mut().chain(c.budget.platform_half.iter_mut()) {
            if matches!(comp.character, Character::JointForm | Character::StrutLoad) {
                comp.bound_mm = 0.0;
            }
        }
    };
    let full = figures(&physical(|_| {}), Sources::All, 60, false);
    let without = figures(&physical(no_repeatable), Sources::All, 60, false);
    let is = |name: &str, f: &str| name.ends_with(f) && (name.starts_with("axis_") || name.starts_with("pose_"));
    let mut carried = Vec::new();
    for ((name, a), (_, b)) in full.iter().zip(&without) {
        let largest = a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
        if is(name, ".R") || is(name, ".B") || is(name, ".RP") || name.contains(".RP_") {
            // The same random and drifting draws, the repeatable part a constant per target
            // and pose: R, B and RP do not see it (the interferometer's bound moves with the
            // travel by parts in 10⁷).
            assert!(largest < 1e-6, "{name}: differs by {largest:e} mm with the repeatable terms off");
        }
        // P1 is the home pose, where the calibration's home lengths absorb the repeatable
        // errors exactly: the repeatable part calibrates out there and nowhere else.
        if is(name, ".A") || is(name, ".E") || is(name, ".M") || (is(name, ".AP") && name != "pose_P1.AP") {
            carried.push((name.clone(), mean(a) - mean(b)));
            assert!(largest > 1e-3, "{name}: the repeatable part does not reach it ({largest:e} mm)");
        }
    }
    println!(
        "mean change of A, E, M, AP with the repeatable terms on (µm): {:?}",
        carried.iter().map(|(n, d)| format!("{n} {:+.1}", d * 1e3)).collect::<Vec<_>>()
    );
    // The machine's repeatable terms alone (no random component, no drift, no instrument):
    // every repeatability figure is zero to rounding, every accuracy figure is not.
    let only = figures(
        &physical(|c| {
            for comp in c.budget.base_half.iter_mut().chain(c.budget.platform_half.iter_mut()) {
                if matches!(comp.character, Character::Random | Character::Following | Character::Drift) {
                    comp.bound_mm = 0.0;
                }
            }
        }),
        Sources::MachineOnly,
        20,
        false,
    );
    for (name, v) in &only {
        let largest = v.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
        if is(name, ".R") || is(name, ".B") || is(name, ".RP") {
            assert!(largest < 1e-9, "{name}: {largest:e} mm from repeatable terms alone");
        }
        if is(name, ".A") || (is(name, ".AP") && name != "pose_P1.AP") {
            assert!(v.iter().all(|x| *x > 1e-6), "{name}: {v:?}");
        }
    }
}

#[test]
fn a_drift_already_complete_in_the_calibration_calibrates_out_in_the_tests() {
    // Drift only, with a time constant of a millisecond: every strut is its drift amplitude
    // longer at every reading after the first pause. The calibration absorbs it into the
    // initial lengths only because the tests run on the same machine realisation.
    let drift_only = physical(|c| {
        c.budget.physical.drift_time_constant_s = 1e-3;
        for comp in c.budget.base_half.iter_mut().chain(c.budget.platform_half.iter_mut()) {
            if comp.character != Character::Drift {
                comp.bound_mm = 0.0;
            }
        }
    });
    let f = figures(&drift_only, Sources::MachineOnly, 20, false);
    let ap = f.iter().find(|(n, _)| n == "pose_P1.AP").unwrap();
    let worst = ap.1.iter().fold(0.0_f64, |a, x| a.max(*x));
    println!("drift-only machine, ±14 µm a strut: calibrated pose_P1.AP at most {:.2} µm", worst * 1e3);
    assert!(worst < 0.004, "{worst}");
}

#[test]
fn tests_with_the_joint_form_formed_once_give_the_same_figures_bit_for_bit() {
    let config = physical(|_| {});
    let data = PerfectDataset::build(&config).unwrap();
    let model = ErrorModel::new(&config.budget, Sources::All);
    let plain = Acceptance::new(&config.tests, &data.procedure.truth).unwrap();
    let formed = plain.clone().formed_for(&model);
    assert_ne!(plain, formed, "the physical model forms the terms");
    let run = |acceptance: &Acceptance| {
        let job = Job { data: &data, model: &model, acceptance: Some(acceptance), simultaneous: None, seed: 5 };
        run_range(&job, 0..6, |_| {}).into_iter().flat_map(|r| r.unwrap().figures).map(f64::to_bits).collect::<Vec<_>>()
    };
    let want = run(&plain);
    assert!(want.iter().any(|b| f64::from_bits(*b).is_finite() && *b != 0));
    assert_eq!(run(&formed), want);
    // Terms formed for another cone are not used: the draws form their own.
    let mut other = config.clone();
    other.budget.physical.joint_cone_half_angle_deg *= 0.5;
    let stale = plain.clone().formed_for(&ErrorModel::new(&other.budget, Sources::All));
    assert_eq!(run(&stale), want);
    // The paper's model forms nothing.
    let paper = ErrorModel::new(&MachineConfig::default().budget, Sources::All);
    assert_eq!(plain.clone().formed_for(&paper), plain);
}
