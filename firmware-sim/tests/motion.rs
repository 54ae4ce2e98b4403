//! Every commanded motion interpolated and checked (issue 25, part 1): each case through the
//! runner with its expected tick count or error, and the f32 strut commands within 0.25 µm
//! of the f64 computation on each.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code: failures should stop loudly

use std::process::Command;

use hexcal_core::correction::StrutCorrection;
use hexcal_core::nominal;
use hexcal_firmware_sim::ParameterBlock;

fn temp(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("firmware-sim-motion-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn block() -> std::path::PathBuf {
    // One file per call: the tests run at once and must not read a block half written.
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let path = temp(&format!("machine{call}.blk"));
    let b = ParameterBlock {
        hexapod: nominal::hexapod::<f32>(),
        correction: StrutCorrection::ideal(nominal::stroke()).unwrap(),
    };
    std::fs::write(&path, b.encode()).unwrap();
    path
}

/// What a run printed.
struct Out {
    ok: bool,
    stdout: String,
    stderr: String,
}

impl Out {
    fn number(&self, prefix: &str) -> f64 {
        let line = self.stdout.lines().find(|l| l.starts_with(prefix)).unwrap_or_else(|| panic!("{}", self.stdout));
        let after = line.split(':').nth(1).unwrap().trim();
        after.split(' ').next().unwrap().parse().unwrap()
    }

    fn ticks(&self) -> u64 {
        let first = self.stdout.lines().next().unwrap();
        let n = first.split(" moves, ").nth(1).unwrap().split(' ').next().unwrap();
        n.parse().unwrap()
    }

    fn f32_um(&self) -> f64 {
        self.number("largest f32 − f64 commanded strut length")
    }
}

fn run(program: &str) -> Out {
    // One file per call, as for the blocks.
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let path = temp(&format!("p{call}.ngc"));
    std::fs::write(&path, program).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_firmware-sim"))
        .args(["--block", block().to_str().unwrap(), "--program", path.to_str().unwrap()])
        .output()
        .unwrap();
    let o = Out {
        ok: out.status.success(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    };
    if o.ok {
        assert!(o.f32_um() <= 0.25, "{program}\n{}", o.stdout);
    }
    o
}

/// The ticks `case` adds after the exact start `G1 X10 Y0 Z400 F1000` (the block's home is
/// where its f32 initial lengths put it, a few µm from X0 Y0 Z400).
fn ticks_after_start(case: &str) -> (u64, Out) {
    let start = "G1 X10 Y0 Z400 F1000\n";
    let before = run(start);
    let after = run(&format!("{start}{case}"));
    assert!(before.ok && after.ok, "{case}\n{}{}", after.stdout, after.stderr);
    (after.ticks() - before.ticks(), after)
}

#[test]
fn rotations_are_interpolated_at_linuxcncs_feed() {
    // The line, straight from home: XYZ moves by the few µm home is off, so F is
    // along that path and the struts' speed limit slows the rotation to their limit.
    let o = run("G1 X0 Y0 Z400 A60 F1000\n");
    assert!(o.ok && o.ticks() > 1000, "{}{}", o.stdout, o.stderr);
    let speed = o.number("fastest strut command");
    assert!(speed > 100.0 && speed <= 200.0, "{}", o.stdout);
    assert!(o.stdout.contains("line 1: slowed to"), "{}", o.stdout);
    // A rotation alone: 60° at 1000 °/min is 3.6 s, plus (1000/60)/200 s of ramps.
    let (n, o) = ticks_after_start("G1 A60\n");
    assert_eq!(n, 3684, "{}", o.stdout);
    assert!(o.stdout.contains("segments slowed by the struts' limits: 0"), "{}", o.stdout);
    assert!(o.number("fastest strut command") > 10.0);
    // √(30² + 40²) = 50° of combined rotation at 1000 °/min: 3 s + 83.3 ms.
    assert_eq!(ticks_after_start("G1 A30 B40\n").0, 3084);
    // With X: F along the 10 mm of X (0.6 s + 16.7 ms), A coordinated with it.
    assert_eq!(ticks_after_start("G1 X20 A5\n").0, 617);
}

#[test]
fn strut_limits_bound_every_segment_whatever_its_feed() {
    // 300 mm at F10000000: the path's acceleration caps it at √(1000·300) = 548 mm/s, and the
    // struts' 200 mm/s slow it further; reported, never 100 mm in a tick.
    let o = run("G1 X-150 Y0 Z400 F3000\nG1 X150 F10000000\n");
    assert!(o.ok, "{}", o.stderr);
    assert!(o.stdout.contains("line 2: slowed to") && o.stdout.contains("speed limit"), "{}", o.stdout);
    assert!(o.number("fastest strut command") <= 200.0, "{}", o.stdout);
    // The 100 mm at F10000000 takes the triangle of the path's acceleration, 2·√(0.1 s²).
    let (n, o) = ticks_after_start("G1 X110 F10000000\n");
    assert_eq!(n, 633, "{}", o.stdout);
    // Shorter than one tick at its feed (1 µm at 10 m/s): still two ticks of the triangle,
    // each checked.
    assert_eq!(ticks_after_start("G1 X10.001 F600000\n").0, 2);
    // A tighter acceleration limit slows the rotation and says which limit.
    let path = temp("accel.ngc");
    std::fs::write(&path, "G1 X0 Y0 Z400 F1000\nG0 C30\n").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_firmware-sim"))
        .args(["--block", block().to_str().unwrap(), "--program", path.to_str().unwrap()])
        .args(["--max-strut-acceleration", "300"])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success() && stdout.contains("acceleration limit"), "{stdout}");
}

#[test]
fn full_circles_helices_and_r_arcs_run_their_length() {
    // 2π·10 mm at 1000/60 mm/s: 3,769.9 ticks, plus 16.7 of ramps.
    assert_eq!(ticks_after_start("G2 X10 Y0 I-10 J0\n").0, 3787);
    assert_eq!(ticks_after_start("G3 X10 Y0 I-10 J0\n").0, 3787);
    // Helices: the full turn and 5 mm along the plane's normal, in each plane.
    let helix = ((20.0 * std::f64::consts::PI).hypot(5.0) / (1000.0 / 60.0) + 1000.0 / 60.0 / 1000.0) * 1000.0;
    let helix = helix.ceil() as u64;
    assert_eq!(ticks_after_start("G2 X10 Y0 Z405 I-10 J0\n").0, helix);
    assert_eq!(ticks_after_start("G18 G2 X10 Y5 Z400 I0 K10\n").0, helix);
    assert_eq!(ticks_after_start("G19 G3 X15 Y0 Z400 J10 K0\n").0, helix);
    // R10 over a chord of 10: 60° (10.47 mm), R-10 the 300° the other way (52.36 mm).
    let arc = |mm: f64| ((mm / (1000.0 / 60.0) + 1000.0 / 60.0 / 1000.0) * 1000.0).ceil() as u64;
    assert_eq!(ticks_after_start("G2 X20 Y0 R10\n").0, arc(10.0 * std::f64::consts::PI / 3.0));
    assert_eq!(ticks_after_start("G2 X20 Y0 R-10\n").0, arc(50.0 * std::f64::consts::PI / 3.0));
    let o = run("G1 X10 Y0 Z400 F1000\nG2 X30 Y0 R5\n");
    assert!(!o.ok && o.stderr.contains("line 2: arc radius too small to reach end point"), "{}", o.stderr);
    let o = run("G1 X10 Y0 Z400 F1000\nG2 X10 Y0 R5\n");
    assert!(!o.ok && o.stderr.contains("line 2: current point same as end point"), "{}", o.stderr);
}

#[test]
fn linuxcncs_errors_for_repeated_words_and_modal_groups() {
    let o = run("G1 X10 X20 F100\n");
    assert!(!o.ok && o.stderr.contains("line 1: multiple X words on one line"), "{}", o.stderr);
    let o = run("G1 X0x10 F100\n");
    assert!(!o.ok && o.stderr.contains("line 1: multiple X words on one line"), "{}", o.stderr);
    let o = run("G1 X1 F100\nG0 G1 X2\n");
    assert!(!o.ok && o.stderr.contains("line 2: two G codes used from the same modal group"), "{}", o.stderr);
    // Refused before anything moves: no tick is reported.
    assert!(o.stdout.is_empty());
}

#[test]
fn the_program_ends_at_m2_and_the_lines_after_it_are_not_read() {
    let (n, o) = ticks_after_start("G1 X20 M2\nG1 X100\nQ5 (not read either)\n");
    assert_eq!(n, 617, "{}", o.stdout);
    let (n, _) = ticks_after_start("M30\nG1 X100\n");
    assert_eq!(n, 0);
}

#[test]
fn a_program_beyond_the_bound_is_refused_before_its_first_tick() {
    // 1 mm at 1e-6 mm/min: 6e10 ticks, after the 617 of the move to the start.
    let o = run("G1 X10 Y0 Z400 F1000\nG1 X11 F0.000001\n");
    assert!(!o.ok && o.stdout.is_empty(), "{}", o.stdout);
    assert!(o.stderr.contains("would take 60000000617 servo ticks"), "{}", o.stderr);
    assert!(o.stderr.contains("more than the bound of 16777216 ticks"), "{}", o.stderr);
    assert!(o.stderr.contains("refused before the first tick"), "{}", o.stderr);
    let o = run("G1 X10 Y0 Z400 F1000\nG4 P100000000\n");
    assert!(!o.ok && o.stderr.contains("would take 100000000617 servo ticks"), "{}", o.stderr);
    // Two halves, each within the bound, together beyond it.
    let o = run("G4 P9000\nG4 P9000\n");
    assert!(!o.ok && o.stderr.contains("would take 18000000 servo ticks"), "{}", o.stderr);
}
