//! `hexcal import linuxcnc`: LinuxCNC's sample HAL and INI files read into a machine file
//! (its coincident base pairs, its `setp` values reproduced by the export), the values
//! hexcal's model cannot take refused by name, file and line, and hexcal's own export read
//! back as the same machine.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code: failures should stop loudly

mod common;

use common::hal::{home_offset, setp};
use hexcal::config::MachineConfig;
use hexcal::machine::Machine;
use hexcal::output::linuxcnc::{LinearUnits, export};

const SAMPLE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/linuxcnc");

fn sample(name: &str) -> std::path::PathBuf {
    std::path::Path::new(SAMPLE).join(name)
}

/// The sample's own `setp` values: pin name → value.
fn sample_setp() -> Vec<(String, f64)> {
    let hal = std::fs::read_to_string(sample("kinematics.hal")).unwrap();
    hal.lines()
        .filter_map(|l| {
            let mut w = l.strip_prefix("setp ")?.split_whitespace();
            Some((w.next()?.to_string(), w.next()?.parse().ok()?))
        })
        .collect()
}

fn import_sample() -> String {
    hexcal::cli::import::import(&sample("kinematics.hal"), &sample("hexapod.ini")).unwrap().text
}

#[test]
fn linuxcncs_sample_imports_with_its_coincident_base_pairs() {
    let text = import_sample();
    let config = MachineConfig::from_toml(&text).unwrap();
    let k = config.kinematics.as_ref().unwrap();
    // Base pairs (1, 2), (3, 4), (5, 0) share a centre, as the sample gives them.
    assert_eq!(k.base_joints_mm[1], k.base_joints_mm[2]);
    assert_eq!(k.base_joints_mm[3], k.base_joints_mm[4]);
    assert_eq!(k.base_joints_mm[5], k.base_joints_mm[0]);
    assert_eq!(k.base_joints_mm[0], [-22.95 * 25.4, 13.25 * 25.4, 0.0]);
    assert_eq!(k.platform_joints_mm[2], [10.459 * 25.4, -4.884 * 25.4, 0.0]);
    assert_eq!(k.initial_lengths_mm, [29.7466 * 25.4; 6]);
    // MIN_LIMIT = -1000 in is no strut length: the strut may shorten to 1 % of its home length.
    assert_eq!(config.geometry.stroke_min_mm, (0.01 * 29.7466 - 29.7466) * 25.4);
    assert_eq!(config.geometry.stroke_max_mm, (1000.0 - 29.7466) * 25.4);
    assert_eq!(config.geometry.assembly, hexcal::config::Assembly::PlatformAboveBase);
    let machine = Machine::controller(&config).unwrap();
    let p = machine.home.position_mm();
    assert!((p.z - 20.0 * 25.4).abs() < 0.01 && p.x.abs() < 0.01 && p.y.abs() < 0.01, "{p}");
    // The assumed values are said to be assumed, and the netted tool offset is named.
    for said in ["Assumed", "[plan]", "[budget]", "platform_gauge_points_mm", "tool-offset is connected"] {
        assert!(text.contains(said), "{said}");
    }
    // The plan is laid out for the machine's size, not the built-in machine's.
    assert!(config.plan.sweep_reach_mm < MachineConfig::default().plan.sweep_reach_mm);
}

#[test]
fn import_then_export_reproduces_the_samples_setp_values() {
    let config = MachineConfig::from_toml(&import_sample()).unwrap();
    let machine = Machine::controller(&config).unwrap();
    let e = export(&machine, LinearUnits::Inch, &["test".into()]);
    let values = sample_setp();
    assert_eq!(values.len(), 36);
    for (pin, want) in &values {
        let got = setp(&e.hal, pin);
        assert!((got - want).abs() <= 1e-12, "{pin}: exported {got}, sample {want}");
    }
    for i in 0..6 {
        assert!((home_offset(&e.ini, i) - 29.7466).abs() <= 1e-12);
    }
}

#[test]
fn simulate_runs_on_the_imported_sample() {
    let dir = std::env::temp_dir().join(format!("hexcal-lcnc-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("sample.toml");
    std::fs::write(&file, import_sample()).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_hexcal"))
        .args(["simulate", "--trials", "40", "--no-contributions", "--machine", file.to_str().unwrap()])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(stdout.contains("base0.x") && stdout.contains("circle_XY"), "{stdout}");
}

/// Imports the sample with `edit` applied to its HAL and INI texts.
fn import_files(
    edit: impl Fn(String, String) -> (String, String),
) -> Result<hexcal::cli::import::Imported, hexcal::config::linuxcnc::ImportError> {
    let hal = std::fs::read_to_string(sample("kinematics.hal")).unwrap();
    let ini = std::fs::read_to_string(sample("hexapod.ini")).unwrap();
    let (hal, ini) = edit(hal, ini);
    // One directory per call: the tests run at once.
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("hexcal-lcnc-bad-{}-{call}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (h, i) = (dir.join("k.hal"), dir.join("m.ini"));
    std::fs::write(&h, hal).unwrap();
    std::fs::write(&i, ini).unwrap();
    hexcal::cli::import::import(&h, &i)
}

/// Imports the sample with `edit` applied to its HAL and INI texts; the error text.
fn import_edited(edit: impl Fn(String, String) -> (String, String)) -> String {
    import_files(edit).unwrap_err().to_string()
}

#[test]
fn what_hexcals_model_cannot_take_is_refused_by_name() {
    let err = import_edited(|h, i| (h + "setp genhexkins.screw-lead 0.2\n", i));
    assert!(err.contains("genhexkins.screw-lead = 0.2") && err.contains("non-captive screw"), "{err}");
    let err = import_edited(|h, i| (h.replace("setp genhexkins.platform.4.y", "# removed"), i));
    assert!(err.contains("no setp genhexkins.platform.4.y"), "{err}");
    let err = import_edited(|h, i| (h.replace("genhexkins.base.3.x", "genhexkins.bsae.3.x"), i));
    assert!(err.contains("k.hal:") && err.contains("`genhexkins.bsae.3.x` is not an input pin"), "{err}");
    let err = import_edited(|h, i| (h, i.replacen("HOME = 29.7466", "HOME = 30.0", 1)));
    assert!(err.contains("[JOINT_0] HOME = 30") && err.contains("differs from HOME_OFFSET"), "{err}");
    let err = import_edited(|h, i| (h, i.replacen("MAX_LIMIT = 1000.0", "MAX_LIMIT = 40.0", 3)));
    assert!(err.contains("[JOINT_3] MIN_LIMIT, MAX_LIMIT") && err.contains("one stroke for every strut"), "{err}");
    let err = import_edited(|h, i| (h, i.replace("LINEAR_UNITS = inch", "LINEAR_UNITS = furlong")));
    assert!(err.contains("[TRAJ] LINEAR_UNITS = `furlong`"), "{err}");
    let err = import_edited(|h, i| (h, i.replace("HOME = 0 0 20 0 0 0", "HOME = 0 0 20 0 0")));
    assert!(err.contains("m.ini:") && err.contains("expected six numbers"), "{err}");
    // A third base joint on a shared centre is not a hexapod.
    let err = import_edited(|h, i| {
        (h.replace("base.3.x    0.000", "base.3.x   22.950").replace("base.3.y  -26.500", "base.3.y   13.250"), i)
    });
    assert!(err.contains("base joints 1, 2 and 3 share one centre"), "{err}");
}

#[test]
fn a_screw_lead_not_provably_zero_is_refused() {
    // Connected by net: its value is the signal's at run time.
    let err = import_edited(|h, i| (h + "net lead-signal genhexkins.screw-lead\n", i));
    assert!(err.contains("k.hal: genhexkins.screw-lead (line 62): connected to a signal by `net`"), "{err}");
    assert!(err.contains("non-captive screw") && err.contains("setp genhexkins.screw-lead 0"), "{err}");
    // Set to 0, or not set (the sample; genhexkins' default is 0): imported.
    assert!(import_files(|h, i| (h + "setp genhexkins.screw-lead 0.0\n", i)).is_ok());
    assert!(!std::fs::read_to_string(sample("kinematics.hal")).unwrap().contains("screw-lead"));
    // A netted spindle offset or joint is as unknown, and refused by name and line.
    let err = import_edited(|h, i| (h + "net offset genhexkins.spindle-offset\n", i));
    assert!(err.contains("genhexkins.spindle-offset: connected to a signal by `net` at line 62"), "{err}");
    let err = import_edited(|h, i| (h.replace("setp genhexkins.base.0.x  -22.950", "net bx genhexkins.base.0.x"), i));
    assert!(err.contains("genhexkins.base.0.x: connected to a signal by `net` at line 5"), "{err}");
}

#[test]
fn hal_and_ini_values_are_read_whole_or_refused_with_file_line_and_text() {
    let on_base_0_x = |value: &str| {
        let value = value.to_string();
        import_edited(move |h, i| {
            (h.replace("setp genhexkins.base.0.x  -22.950", &format!("setp genhexkins.base.0.x {value}")), i)
        })
    };
    let err = on_base_0_x("1.5 junk");
    assert!(err.contains("k.hal:5: setp genhexkins.base.0.x `1.5`: `junk` after the value"), "{err}");
    let err = on_base_0_x("1.5abc");
    assert!(err.contains("k.hal:5: setp genhexkins.base.0.x: `1.5abc` is not a number"), "{err}");
    let err = on_base_0_x("0x1p3");
    assert!(err.contains("k.hal:5: setp genhexkins.base.0.x: `0x1p3` is not a number"), "{err}");
    // 20+ digits: the count and why, the text echoed to 24 characters.
    let err = on_base_0_x("-22.95000000000000000001");
    assert!(
        err.contains(
            "k.hal:5: setp genhexkins.base.0.x: `-22.95000000000000000001`: 22 significant digits, more than the 17"
        ),
        "{err}"
    );
    let err = on_base_0_x(&"9".repeat(400));
    assert!(err.contains(&format!("`{}…` (400 characters): 400 significant digits", "9".repeat(24))), "{err}");
    assert!(err.len() < 300, "{err}");
    let err = on_base_0_x("1e7");
    assert!(err.contains("k.hal:5: setp genhexkins.base.0.x: `1e7`: out of range"), "{err}");
    // Trailing zeros after the point are no digits: the value is read.
    let zeros = std::fs::read_to_string(sample("kinematics.hal"))
        .unwrap()
        .replace("setp genhexkins.base.0.x  -22.950", "setp genhexkins.base.0.x -22.95000000000000000000000000");
    let hal = hexcal::config::linuxcnc::Hal::parse(std::path::Path::new("k.hal"), &zeros, None).unwrap();
    assert_eq!(hal.pin("base.0.x"), Some(-22.95));
    // The INI's numbers likewise.
    let err = import_edited(|h, i| (h, i.replacen("HOME_OFFSET= 29.7466", "HOME_OFFSET= 29.746600000000000000001", 1)));
    assert!(
        err.contains("m.ini:38: [JOINT_0] HOME_OFFSET: `29.746600000000000000001`: 23 significant digits"),
        "{err}"
    );
    let err = import_edited(|h, i| (h, i.replace("HOME = 0 0 20 0 0 0", "HOME = 0 0 20 0 0 0junk")));
    assert!(err.contains("[TRAJ] HOME: `0junk` is not a number"), "{err}");
}

#[test]
fn the_imports_notes_are_said_on_the_terminal_too() {
    let dir = std::env::temp_dir().join(format!("hexcal-lcnc-notes-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out_file = dir.join("sample.toml");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_hexcal"))
        .args(["import", "linuxcnc"])
        .args([sample("kinematics.hal"), sample("hexapod.ini")])
        .arg("-o")
        .arg(&out_file)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(stderr.contains("hexcal import: note: genhexkins.tool-offset is connected to a signal"), "{stderr}");
    assert!(stderr.contains("hexcal import: note: [JOINT_0] MIN_LIMIT = -1000 is no strut length"), "{stderr}");
    let file = std::fs::read_to_string(&out_file).unwrap();
    assert!(file.contains("# Note: genhexkins.tool-offset is connected to a signal"), "{file}");
}

/// Writes `e`'s HAL and INI into a directory of their own; their paths.
fn write_export(e: &hexcal::output::linuxcnc::Exported, name: &str) -> (std::path::PathBuf, std::path::PathBuf) {
    let dir = std::env::temp_dir().join(format!("hexcal-lcnc-roundtrip-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (hal, ini) = (dir.join("hexcal-genhexkins.hal"), dir.join("hexcal-genhexkins.ini"));
    std::fs::write(&hal, &e.hal).unwrap();
    std::fs::write(&ini, &e.ini).unwrap();
    (hal, ini)
}

#[test]
fn hexcals_own_export_imports_as_the_same_machine() {
    let config = MachineConfig::default();
    for (name, machine) in
        [("nominal", Machine::controller(&config).unwrap()), ("deviated", Machine::physical(&config).unwrap())]
    {
        for units in [LinearUnits::Mm, LinearUnits::Inch] {
            let e = export(&machine, units, &["test".into()]);
            assert!(e.ini.contains("[KINS]\n") && e.ini.contains("\nKINEMATICS = genhexkins\nJOINTS = 6\n"));
            let (hal, ini) = write_export(&e, &format!("{name}-{units:?}"));
            let imported =
                hexcal::cli::import::import(&hal, &ini).unwrap_or_else(|err| panic!("{name} {units:?}: {err}"));
            let back = Machine::controller(&MachineConfig::from_toml(&imported.text).unwrap()).unwrap();
            let (h, b) = (&machine.hexapod, &back.hexapod);
            let mut worst = 0.0_f64;
            for (p, q) in h
                .base_joints_m()
                .iter()
                .zip(b.base_joints_m())
                .chain(h.platform_joints_s().iter().zip(b.platform_joints_s()))
            {
                worst = worst.max((p - q).norm());
            }
            for (l, m) in h.initial_lengths_mm().iter().zip(b.initial_lengths_mm()) {
                worst = worst.max((l - m).abs());
            }
            for (s, t) in machine.stroke.iter().zip(&back.stroke) {
                worst = worst.max((s.min_mm - t.min_mm).abs()).max((s.max_mm - t.max_mm).abs());
            }
            let (dp, da) = machine.home.distance_to(&back.home);
            println!("{name} {units:?}: joints, home lengths, strokes to {worst:e} mm; home {dp:e} mm, {da:e} rad");
            // The printed decimals: 1e-11 mm, 1e-12 in (2.54e-11 mm) per coordinate.
            assert!(worst <= 1e-10, "{name} {units:?}: {worst:e} mm");
            assert!(dp <= 1e-9 && da <= 1e-12, "{name} {units:?}: {dp:e} mm, {da:e} rad");
            assert_eq!(h.assembly(), b.assembly());
        }
    }
}
