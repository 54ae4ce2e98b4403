//! What the commands write, and when they refuse to: `plan export`, `export linuxcnc`,
//! `export block` and `import linuxcnc` over earlier files (refused before anything is
//! written, `--force` to replace; an import never onto its own HAL or INI file), `simulate --force` over an
//! earlier run (every file that run wrote removed, a user's own kept), and a closed stdout
//! (`hexcal simulate | head -1`: a quiet end, no panic).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code: failures should stop loudly

mod common;

use common::{hexcal, scratch};
use std::io::{BufRead as _, BufReader};
use std::path::Path;
use std::process::{Command, Stdio};

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn plan_export_refuses_an_earlier_program_unless_forced() {
    let out = scratch("outputs", "program");
    let (ok, _, err) = hexcal(&["plan", "export", "--out", s(&out)]);
    assert!(ok, "{err}");
    // A different program (inches) over it: refused, the files as they were.
    let before: Vec<Vec<u8>> =
        ["stops.csv", "points.csv", "program.ngc"].map(|n| std::fs::read(out.join(n)).unwrap()).into();
    let (ok, stdout, err) = hexcal(&["plan", "export", "--out", s(&out), "--units", "in"]);
    assert!(!ok && stdout.is_empty(), "{stdout}");
    assert_eq!(
        err,
        format!(
            "hexcal: {} holds an earlier measurement program (stops.csv, points.csv, program.ngc): give another directory, or --force to replace it\n",
            out.display()
        )
    );
    let after: Vec<Vec<u8>> =
        ["stops.csv", "points.csv", "program.ngc"].map(|n| std::fs::read(out.join(n)).unwrap()).into();
    assert_eq!(after, before);
    assert!(std::fs::read_dir(&out).unwrap().count() == 3, "a partial file was left");
    // --force replaces it.
    let (ok, _, err) = hexcal(&["plan", "export", "--out", s(&out), "--units", "in", "--force"]);
    assert!(ok, "{err}");
    assert!(std::fs::read_to_string(out.join("program.ngc")).unwrap().contains("G20"));
}

#[test]
fn plan_export_refuses_metres_which_g_code_cannot_state() {
    let out = scratch("outputs", "program_m");
    let (ok, stdout, err) = hexcal(&["plan", "export", "--out", s(&out), "--units", "m"]);
    assert!(!ok && stdout.is_empty(), "{stdout}");
    assert_eq!(
        err,
        "hexcal: --units m: G-code has no metre mode (G21 millimetres, G20 inches): give --units mm or --units in; nothing written\n"
    );
    assert!(!out.exists(), "the refused export created {}", out.display());
}

/// hexcal's exit status and stderr for `args`.
fn status(args: &[&str]) -> (Option<i32>, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_hexcal")).args(args).output().unwrap();
    (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned())
}

#[test]
fn exports_refuse_an_existing_output_unless_forced() {
    let dir = scratch("outputs", "exports");
    let lcnc = dir.join("lcnc");
    let (ok, _, err) = hexcal(&["export", "linuxcnc", "-o", s(&lcnc)]);
    assert!(ok, "{err}");
    let hal = lcnc.join("hexcal-genhexkins.hal");
    std::fs::write(&hal, std::fs::read_to_string(&hal).unwrap() + "# the user's line\n").unwrap();
    let before = std::fs::read(&hal).unwrap();
    let (code, err) = status(&["export", "linuxcnc", "--units", "mm", "-o", s(&lcnc)]);
    assert_eq!(code, Some(1));
    assert_eq!(
        err,
        format!(
            "hexcal: -o {} holds an earlier export (hexcal-genhexkins.hal, hexcal-genhexkins.ini): give another directory, or --force to replace it; nothing written\n",
            lcnc.display()
        )
    );
    assert_eq!(std::fs::read(&hal).unwrap(), before);
    assert_eq!(std::fs::read_dir(&lcnc).unwrap().count(), 2, "a partial file was left");
    let (ok, _, err) = hexcal(&["export", "linuxcnc", "--units", "mm", "-o", s(&lcnc), "--force"]);
    assert!(ok, "{err}");
    assert!(!std::fs::read_to_string(&hal).unwrap().contains("the user's line"));
    // A block over an unrelated file.
    let blk = dir.join("notes.txt");
    std::fs::write(&blk, "the user's notes\n").unwrap();
    let (code, err) = status(&["export", "block", "-o", s(&blk)]);
    assert_eq!(code, Some(1));
    let expected = "give another file, or --force to replace it; nothing written\n";
    assert_eq!(err, format!("hexcal: -o {} exists: {expected}", blk.display()));
    assert_eq!(std::fs::read_to_string(&blk).unwrap(), "the user's notes\n");
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 2, "a partial file was left");
    let (ok, _, err) = hexcal(&["export", "block", "-o", s(&blk), "--force"]);
    assert!(ok, "{err}");
}

#[test]
fn import_refuses_its_own_inputs_and_an_existing_output_unless_forced() {
    let dir = scratch("outputs", "import");
    std::fs::create_dir_all(&dir).unwrap();
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/linuxcnc");
    let (hal, ini) = (dir.join("k.hal"), dir.join("h.ini"));
    std::fs::copy(data.join("kinematics.hal"), &hal).unwrap();
    std::fs::copy(data.join("hexapod.ini"), &ini).unwrap();
    std::fs::hard_link(&ini, dir.join("link.ini")).unwrap();
    let inputs = || [std::fs::read(&hal).unwrap(), std::fs::read(&ini).unwrap()];
    let before = inputs();
    for (out, what) in [(&ini, "the INI file"), (&hal, "the HAL file"), (&dir.join("link.ini"), "the INI file")] {
        let (code, err) = status(&["import", "linuxcnc", s(&hal), s(&ini), "-o", s(out)]);
        assert_eq!(code, Some(1), "{err}");
        let named = if what == "the HAL file" { &hal } else { &ini };
        let expected = format!(
            "hexcal: -o {} is {what}'s {} as well: writing it would destroy the input; choose another path\n",
            out.display(),
            named.display()
        );
        assert_eq!(err, expected);
        assert_eq!(inputs(), before);
    }
    let toml = dir.join("machine.toml");
    std::fs::write(&toml, "the user's machine\n").unwrap();
    let (code, err) = status(&["import", "linuxcnc", s(&hal), s(&ini), "-o", s(&toml)]);
    assert_eq!(code, Some(1));
    let expected = "give another file, or --force to replace it; nothing written\n";
    assert_eq!(err, format!("hexcal: -o {} exists: {expected}", toml.display()));
    assert_eq!(std::fs::read_to_string(&toml).unwrap(), "the user's machine\n");
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 4, "a partial file was left");
    let (ok, _, err) = hexcal(&["import", "linuxcnc", s(&hal), s(&ini), "-o", s(&toml), "--force"]);
    assert!(ok, "{err}");
    assert!(std::fs::read_to_string(&toml).unwrap().contains("[kinematics]"));
    assert_eq!(inputs(), before);
}

#[test]
fn simulate_force_removes_every_file_of_the_earlier_run_and_keeps_the_users() {
    let out = scratch("outputs", "force");
    let run = ["simulate", "--trials", "40", "--no-contributions", "--no-acceptance", "--out", s(&out)];
    let (ok, _, err) = hexcal(&run);
    assert!(ok, "{err}");
    // What an earlier run with other options left (the workspace map, which a run without
    // the acceptance tests does not draw; --method both; --error-model both), and the user's
    // own files.
    let stale = ["map.csv", "map_A30_B0_C0.svg", "methods.csv", "methods.svg", "error_models.csv", "map.csv.partial"];
    for name in stale {
        std::fs::write(out.join(name), "earlier").unwrap();
    }
    for sub in ["simultaneous", "physical"] {
        std::fs::create_dir_all(out.join(sub)).unwrap();
        std::fs::write(out.join(sub).join("summary.json"), "{}").unwrap();
        std::fs::write(out.join(sub).join("run-state.json"), "{}").unwrap();
    }
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    std::fs::create_dir_all(out.join("physical-notes")).unwrap();
    std::fs::write(out.join("physical/mine.txt"), "mine").unwrap();
    // Without --force: refused.
    let (ok, _, err) = hexcal(&run);
    assert!(!ok && err.contains("--force"), "{err}");
    let (ok, _, err) = hexcal(&[&run[..], &["--force"]].concat());
    assert!(ok, "{err}");
    for name in stale {
        assert!(!out.join(name).exists(), "{name} of the earlier run stayed");
    }
    assert!(!out.join("simultaneous").exists(), "the earlier simultaneous/ stayed");
    assert!(!out.join("physical/summary.json").exists() && !out.join("physical/run-state.json").exists());
    assert_eq!(std::fs::read_to_string(out.join("physical/mine.txt")).unwrap(), "mine");
    assert_eq!(std::fs::read_to_string(out.join("notes.txt")).unwrap(), "mine");
    assert!(out.join("physical-notes").is_dir());
    assert!(out.join("summary.json").exists() && out.join("trials.bin").exists(), "this run's own outputs");
}

#[test]
fn a_closed_stdout_ends_the_program_quietly() {
    // `hexcal simulate | head -1`: the reader goes away after the first line, while the run
    // still has its summary to print.
    let mut child = Command::new(env!("CARGO_BIN_EXE_hexcal"))
        .args(["simulate", "--trials", "200", "--no-contributions", "--no-acceptance"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = String::new();
    BufReader::new(child.stdout.take().unwrap()).read_line(&mut first).unwrap();
    assert_eq!(first, "Summary\n", "the summary's heading is printed as the run starts");
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked") && !err.contains("Broken pipe"), "{err}");
    assert_eq!(out.status.code(), Some(hexcal::EXIT_CLOSED_STDOUT), "{err}");
}
