//! `hexcal export linuxcnc`: the HAL and INI text, read back as LinuxCNC would read it and
//! run through genhexkins' inverse kinematics (reimplemented here from its definition:
//! joint = |t + Rz(C)·Ry(B)·Rx(A)·a − b|), gives hexcal's strut lengths at 1,000 poses; its
//! forward kinematics converges from home; an export with no pose inside the strokes is an
//! error. `linuxcnc_import.rs` reads LinuxCNC's files into a machine file.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code: failures should stop loudly

mod common;

use common::hal::{home_offset, setp};
use hexcal::config::MachineConfig;
use hexcal::machine::Machine;
use hexcal::output::linuxcnc::{LinearUnits, export};
use hexcal_core::Pose;
use hexcal_core::kinematics::strut_lengths_mm;
use rand::{Rng, SeedableRng};

/// genhexkins' inverse kinematics from its definition, in the file's units.
fn genhexkins(hal: &str, xyz: [f64; 3], abc_deg: [f64; 3]) -> [f64; 6] {
    let [a, b, c] = abc_deg.map(f64::to_radians);
    let rx = [[1.0, 0.0, 0.0], [0.0, a.cos(), -a.sin()], [0.0, a.sin(), a.cos()]];
    let ry = [[b.cos(), 0.0, b.sin()], [0.0, 1.0, 0.0], [-b.sin(), 0.0, b.cos()]];
    let rz = [[c.cos(), -c.sin(), 0.0], [c.sin(), c.cos(), 0.0], [0.0, 0.0, 1.0]];
    let mul = |p: [[f64; 3]; 3], q: [[f64; 3]; 3]| -> [[f64; 3]; 3] {
        core::array::from_fn(|i| core::array::from_fn(|j| (0..3).map(|k| p[i][k] * q[k][j]).sum()))
    };
    let r = mul(rz, mul(ry, rx));
    core::array::from_fn(|i| {
        let get = |body: &str, axis: &str| setp(hal, &format!("genhexkins.{body}.{i}.{axis}"));
        let pa = [get("platform", "x"), get("platform", "y"), get("platform", "z")];
        let pb = [get("base", "x"), get("base", "y"), get("base", "z")];
        let d: Vec<f64> = (0..3).map(|k| xyz[k] + (0..3).map(|j| r[k][j] * pa[j]).sum::<f64>() - pb[k]).collect();
        d.iter().map(|v| v * v).sum::<f64>().sqrt()
    })
}

fn check(machine: &Machine, units: LinearUnits, tolerance_mm: f64) {
    let e = export(machine, units, &["test".into()]);
    let k = units.mm();
    let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
    let home = machine.home.position_mm();
    let mut worst = 0.0_f64;
    for _ in 0..1000 {
        let mut u = |h: f64| rng.random_range(-h..=h);
        let (x, y, z) = (home.x + u(200.0), home.y + u(200.0), home.z + u(150.0));
        let abc = [u(15.0), u(15.0), u(30.0)];
        let pose = Pose::from_xyz_abc_deg(x, y, z, abc[0], abc[1], abc[2]).unwrap();
        let want = strut_lengths_mm(&machine.hexapod, &pose);
        let got = genhexkins(&e.hal, [x / k, y / k, z / k], abc);
        for (g, w) in got.iter().zip(&want) {
            worst = worst.max((g * k - w).abs());
        }
    }
    for i in 0..6 {
        worst = worst.max((home_offset(&e.ini, i) * k - machine.hexapod.initial_lengths_mm()[i]).abs());
    }
    println!("{units:?}: largest strut-length difference {worst:e} mm");
    assert!(worst <= tolerance_mm, "{worst:e}");
}

#[test]
fn genhexkins_reading_the_export_gives_hexcals_strut_lengths() {
    let config = MachineConfig::default();
    // The nominal machine, and the physical one (deviated as a calibration would find it:
    // no symmetry, tilted spindle axis).
    for machine in [Machine::controller(&config).unwrap(), Machine::physical(&config).unwrap()] {
        check(&machine, LinearUnits::Inch, 1e-9);
        check(&machine, LinearUnits::Mm, 1e-9);
    }
}

/// genhexkins' forward kinematics from its description (docs/LINUXCNC.md): Newton steps on
/// X Y Z and the roll, pitch, yaw angles, each step solving J·δ = l(q) − joints with the rows
/// [nᵢ, (R·aᵢ) × nᵢ] and subtracting δ; it gives up when the sum of |l(q) − joints| exceeds
/// `max_error` or after `limit` steps, and stops when every |l(q) − joints| ≤ `criterion`.
/// Returns the pose (units, radians) and the steps taken.
fn genhexkins_forward(
    base: &[[f64; 3]; 6],
    platform: &[[f64; 3]; 6],
    joints: &[f64; 6],
    start: [f64; 6],
    (max_error, criterion, limit): (f64, f64, usize),
) -> Result<([f64; 6], usize), &'static str> {
    use nalgebra::{Matrix6, Rotation3, Vector3, Vector6};
    let mut q = Vector6::from(start);
    let mut conv_err = 1.0_f64;
    for step in 1.. {
        if conv_err.abs() > max_error {
            return Err("max-error exceeded");
        }
        if step > limit {
            return Err("limit-iterations exceeded");
        }
        let r = Rotation3::from_euler_angles(q[3], q[4], q[5]);
        let mut jac = Matrix6::zeros();
        let mut diff = Vector6::zeros();
        for i in 0..6 {
            let ra = r * Vector3::from(platform[i]);
            let v = Vector3::new(q[0], q[1], q[2]) + ra - Vector3::from(base[i]);
            let n = v.normalize();
            diff[i] = v.norm() - joints[i];
            let m = ra.cross(&n);
            jac.row_mut(i).copy_from_slice(&[n.x, n.y, n.z, m.x, m.y, m.z]);
        }
        q -= jac.lu().solve(&diff).ok_or("singular")?;
        conv_err = diff.iter().map(|d| d.abs()).sum();
        if diff.iter().all(|d| d.abs() <= criterion) {
            return Ok((q.into(), step));
        }
    }
    Err("unreachable")
}

/// The INI's `[TRAJ] HOME` values.
fn traj_home(ini: &str) -> [f64; 6] {
    let line = ini.lines().find_map(|l| l.strip_prefix("HOME = ")).unwrap();
    let v: Vec<f64> = line.split_whitespace().map(|w| w.parse().unwrap()).collect();
    [v[0], v[1], v[2], v[3], v[4], v[5]]
}

/// Cold starts from `[TRAJ] HOME` over workspace poses within the strokes, run as genhexkins
/// runs them with `max_error` (units): failures, most steps.
fn cold_starts(machine: &Machine, units: LinearUnits, max_error: f64, poses: usize) -> (usize, usize) {
    let e = export(machine, units, &["test".into()]);
    let k = units.mm();
    let pins = |body: &str| -> [[f64; 3]; 6] {
        core::array::from_fn(|i| {
            core::array::from_fn(|c| setp(&e.hal, &format!("genhexkins.{body}.{i}.{}", ["x", "y", "z"][c])))
        })
    };
    let (base, platform) = (pins("base"), pins("platform"));
    let h = traj_home(&e.ini);
    let start = [h[0], h[1], h[2], h[3].to_radians(), h[4].to_radians(), h[5].to_radians()];
    let mut rng = rand_pcg::Pcg64::seed_from_u64(11);
    let home = machine.home.position_mm();
    let (mut failures, mut most, mut done) = (0, 0, 0);
    while done < poses {
        let mut u = |h: f64| rng.random_range(-h..=h);
        let pose =
            Pose::from_xyz_abc_deg(home.x + u(200.0), home.y + u(200.0), home.z + u(150.0), u(15.0), u(15.0), u(30.0))
                .unwrap();
        let lengths = strut_lengths_mm(&machine.hexapod, &pose);
        let inside = lengths
            .iter()
            .zip(machine.hexapod.initial_lengths_mm())
            .zip(&machine.stroke)
            .all(|((l, l0), s)| (s.min_mm..=s.max_mm).contains(&(l - l0)));
        if !inside {
            continue;
        }
        done += 1;
        let joints = lengths.map(|l| l / k);
        match genhexkins_forward(&base, &platform, &joints, start, (max_error, 1e-9, 120)) {
            Ok((_, steps)) => most = most.max(steps),
            Err(_) => failures += 1,
        }
    }
    (failures, most)
}

#[test]
fn the_exported_max_error_lets_every_cold_start_from_home_converge() {
    let machine = Machine::controller(&MachineConfig::default()).unwrap();
    for units in [LinearUnits::Mm, LinearUnits::Inch] {
        let e = export(&machine, units, &["test".into()]);
        let max_error = setp(&e.hal, "genhexkins.max-error");
        // 500 inches in the export's units: 12700 mm, 500 in.
        assert_eq!(max_error, 500.0 * 25.4 / units.mm(), "{units:?}");
        let (failures, most) = cold_starts(&machine, units, max_error, 2000);
        println!("{units:?}: max-error {max_error}: {failures} of 2000 cold starts fail, at most {most} steps");
        assert_eq!(failures, 0, "{units:?}");
    }
    // genhexkins' default of 500 read as millimetres refuses cold starts the export's value solves.
    let (failures, _) = cold_starts(&machine, LinearUnits::Mm, 500.0, 2000);
    println!("Mm: max-error 500: {failures} of 2000 cold starts fail");
    assert!(failures > 0);
}

#[test]
fn traj_home_is_printed_at_full_precision() {
    let config = MachineConfig::default();
    for machine in [Machine::controller(&config).unwrap(), Machine::physical(&config).unwrap()] {
        for units in [LinearUnits::Mm, LinearUnits::Inch] {
            let e = export(&machine, units, &["test".into()]);
            let h = traj_home(&e.ini);
            let k = units.mm();
            let p = machine.home.position_mm();
            let (a, b, c) = machine.home.abc_rad();
            // Bit for bit what the export divided and converted.
            assert_eq!(h, [p.x / k, p.y / k, p.z / k, a.to_degrees(), b.to_degrees(), c.to_degrees()]);
            let home = Pose::from_xyz_abc_deg(h[0] * k, h[1] * k, h[2] * k, h[3], h[4], h[5]).unwrap();
            let lengths = genhexkins(&e.hal, [h[0], h[1], h[2]], [h[3], h[4], h[5]]);
            let worst = (0..6).map(|i| (lengths[i] - home_offset(&e.ini, i)).abs() * k).fold(0.0_f64, f64::max);
            println!("{units:?}: IK at [TRAJ] HOME against HOME_OFFSET: {worst:e} mm");
            assert!(worst <= 1e-10, "{units:?}: {worst:e} mm");
            assert!(home.distance_to(&machine.home).0 <= 1e-12);
        }
    }
}

#[test]
fn an_export_with_no_pose_inside_the_strokes_is_an_error() {
    let (ok, text) = {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_hexcal")).arg("machine").output().unwrap();
        (out.status.success(), String::from_utf8_lossy(&out.stdout).into_owned())
    };
    assert!(ok);
    let dir = std::env::temp_dir().join(format!("hexcal-lcnc-stroke-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("tiny-stroke.toml");
    std::fs::write(
        &file,
        text.replace("stroke_min_mm = -330.0", "stroke_min_mm = -0.001")
            .replace("stroke_max_mm = 480.0", "stroke_max_mm = 0.001"),
    )
    .unwrap();
    let out_dir = dir.join("cnc");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_hexcal"))
        .args([
            "export",
            "linuxcnc",
            "--poses",
            "50",
            "--machine",
            file.to_str().unwrap(),
            "-o",
            out_dir.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(err.contains("none of 1000 workspace poses") && err.contains("nothing written"), "{err}");
    assert!(!out_dir.join("hexcal-genhexkins.hal").exists());
}
