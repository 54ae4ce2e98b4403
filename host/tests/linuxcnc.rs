//! `hexcal export linuxcnc`: the HAL and INI text, read back as LinuxCNC would read it and
//! run through genhexkins' inverse kinematics (reimplemented here from its definition:
//! joint = |t + Rz(C)·Ry(B)·Rx(A)·a − b|), gives hexcal's strut lengths at 1,000 poses.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code: failures should stop loudly

use hexcal::config::MachineConfig;
use hexcal::machine::Machine;
use hexcal::output::linuxcnc::{LinearUnits, export};
use hexcal_core::Pose;
use hexcal_core::kinematics::strut_lengths_mm;
use rand::{Rng, SeedableRng};

/// The value of HAL `setp NAME VALUE` lines.
fn setp(hal: &str, name: &str) -> f64 {
    hal.lines()
        .find_map(|l| l.strip_prefix("setp ")?.strip_prefix(name)?.strip_prefix(' ')?.trim().parse().ok())
        .unwrap_or_else(|| panic!("no setp {name}"))
}

/// The joint's `HOME_OFFSET` from the INI text.
fn home_offset(ini: &str, joint: usize) -> f64 {
    let section = ini.split(&format!("[JOINT_{joint}]")).nth(1).unwrap();
    section.lines().find_map(|l| l.strip_prefix("HOME_OFFSET = ")?.trim().parse().ok()).unwrap()
}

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
