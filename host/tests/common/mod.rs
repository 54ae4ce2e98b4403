//! What the command-line tests share: running the `hexcal` binary and a scratch directory.
#![allow(dead_code)] // each test file uses its own part
#![allow(clippy::unwrap_used)] // test support: failures should stop loudly

pub mod hal;

use std::path::PathBuf;
use std::process::Command;

/// Runs `hexcal ARGS` with `env` added: (success, stdout, stderr).
pub fn hexcal_env(args: &[&str], env: &[(&str, &str)]) -> (bool, String, String) {
    let mut c = Command::new(env!("CARGO_BIN_EXE_hexcal"));
    c.args(args);
    for (k, v) in env {
        c.env(k, v);
    }
    let out = c.output().unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Runs `hexcal ARGS`: (success, stdout, stderr).
pub fn hexcal(args: &[&str]) -> (bool, String, String) {
    hexcal_env(args, &[])
}

/// A fresh path `name` in this process's scratch directory for `suite` (removed first if an
/// earlier run left it).
pub fn scratch(suite: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hexcal-{suite}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    let _ = std::fs::remove_dir_all(&path);
    path
}
