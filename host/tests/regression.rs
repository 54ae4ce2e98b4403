//! Byte-identical regression digests of three short runs: the default `simulate`, a
//! `--method both` run and a `calibrate` of the shipped sample measurement.
//!
//! Every data file a run writes (raw streams, CSV, JSON, TOML, the parameter block) is hashed
//! with SHA-256 after the scratch directory and the binary's path are replaced by fixed words;
//! the plots (SVG) and `run-state.json` are left out. A change that moves any digest changes
//! what hexcal computes or writes for the same seed and options: it must say why in its
//! commit, and the table below is then replaced by the one the failing test prints.
#![allow(clippy::unwrap_used, clippy::expect_used)] // test code: failures should stop loudly

mod common;

use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::Path;

/// The digest of every data file under `dir`, by its path relative to `dir`.
fn digests(dir: &Path) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
                continue;
            }
            let name = path.strip_prefix(dir).unwrap().to_string_lossy().replace('\\', "/");
            if name.ends_with(".svg") || name.ends_with("run-state.json") {
                continue;
            }
            let bytes = normalised(&std::fs::read(&path).unwrap(), dir);
            out.insert(name, format!("{:x}", Sha256::digest(&bytes)));
        }
    }
    out
}

/// `bytes` with the run directory and the binary's path replaced by `OUT` and `hexcal`.
fn normalised(bytes: &[u8], dir: &Path) -> Vec<u8> {
    let Ok(text) = std::str::from_utf8(bytes) else { return bytes.to_vec() };
    text.replace(&dir.to_string_lossy().into_owned(), "OUT")
        .replace(env!("CARGO_BIN_EXE_hexcal"), "hexcal")
        .into_bytes()
}

/// Runs `hexcal ARGS --out DIR` and compares the digests with `expected` (`file digest` lines).
fn assert_digests(name: &str, args: &[&str], expected: &str) {
    let dir = common::scratch("regression", name);
    let dir_text = dir.to_string_lossy().into_owned();
    let mut full: Vec<&str> = args.to_vec();
    full.extend(["--out", &dir_text]);
    let (ok, _, err) = common::hexcal(&full);
    assert!(ok, "hexcal {args:?} failed: {err}");
    let got = digests(&dir);
    let want: BTreeMap<String, String> = expected
        .lines()
        .filter_map(|l| l.trim().split_once(' '))
        .map(|(f, d)| (f.to_string(), d.trim().to_string()))
        .collect();
    let table: String = got.iter().map(|(f, d)| format!("{f} {d}\n")).collect();
    assert_eq!(got, want, "{name}: the outputs changed; the digests now are:\n{table}");
}

#[test]
fn a_short_default_simulation_is_byte_identical() {
    assert_digests("simulate", &["simulate", "--trials", "300", "--threads", "2"], SIMULATE);
}

#[test]
fn a_short_method_comparison_is_byte_identical() {
    assert_digests("both", &["simulate", "--trials", "200", "--method", "both"], BOTH);
}

#[test]
fn a_short_calibration_is_byte_identical() {
    let sample = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/samples/measured.csv");
    let args = ["calibrate", sample, "--trials", "300", "--judge-trials", "200"];
    assert_digests("calibrate", &args, CALIBRATE);
}

const SIMULATE: &str = "
    acceptance.bin 42668906d379231e5cc61666da246c92c84e0dd59da771266e12c9a3691af02d
    acceptance.csv 3f821efe70395eb2857e66452feb24c4f54e50da9bebd01cf3c4eac8ad4f3f6a
    correlation.csv f0bad833d48e1c01e6dbefe06bf1c56c45f91a436f4d2bb1cbb34ea1c5a2c814
    failures.json 37517e5f3dc66819f61f5a7bb8ace1921282415f10551d2defa5c3eb0985b570
    machine.toml 3542f88146c01d5c5fcd7cc23705267f6a9e144b1a3d60829b34b8dde614f3c7
    map.csv 1de3bc5ad16126c60136df942d655b109757cde071bf581742205462b06e9097
    parameters.csv c995419238d38fa6fe417732af6fe11767274238617b744a4ef8a88d6e383a1a
    residuals.bin 67725af533f35f0d5a8846d2d3901cef8fbd4c0d4eae90a1ef1b2f923c7b39a8
    summary.json 35eb62a69703747cecbf9052430d28560f2c2d14440678171237fe784c5974a8
    trials.bin c9456176467b1491c102fa2c7bd1b7375ef7b2baa8dee6dd849894b085f73090
";
const BOTH: &str = "
    acceptance.bin 28e2471d3fac0506f629ebb7cce92d5f0ee4a43b432b127b3271b08a7974660e
    acceptance.csv d90935a44f068419f7e8524880c62bfa5f0cb15d407da2d9e67edf4b3c8976f2
    correlation.csv 91a7e897aae3a96f47bf5be5ea5a5afb614aa396d52786c7cf952b1a2cf9599b
    failures.json 37517e5f3dc66819f61f5a7bb8ace1921282415f10551d2defa5c3eb0985b570
    machine.toml 3542f88146c01d5c5fcd7cc23705267f6a9e144b1a3d60829b34b8dde614f3c7
    map.csv 8fb2ce1bec1e4a8a86b368f4c5857896bb9fdd75b35e37b5aa7a84411900b93a
    methods.csv 9364cb1276916ac115ff7ce3a988a2f149a273b71b7d6741770c2f5acfca8b16
    parameters.csv 5326b706e03249bcfb15925215569be8198a7bd18d469a06bad7aa2f6bc04bab
    residuals.bin 6725e388dc89c2f97060efa02ef7fcaafadb006667ee78cb6f22e1196b64140a
    simultaneous/acceptance.bin 6fad19a85826ea5138fab7ae5c5bfe0636f2a9a1721fad90eb71e4c39d575d69
    simultaneous/acceptance.csv 6613c678065e10bfdd7756aea922685f9907a2c39c1e8bbb9f7a788b129886fa
    simultaneous/correlation.csv c33a9973d4c34a30fe4c0ec99df9b313f3acd2af1d8f7bfb77cf2d121b3cf9f1
    simultaneous/failures.json 37517e5f3dc66819f61f5a7bb8ace1921282415f10551d2defa5c3eb0985b570
    simultaneous/machine.toml 3542f88146c01d5c5fcd7cc23705267f6a9e144b1a3d60829b34b8dde614f3c7
    simultaneous/map.csv c6a4079c121192ae4ce63a9b1d5403ebb0f59d55da5ddf784cc957f8135e5362
    simultaneous/parameters.csv e517e776c9ab87b6f0eb44bfe1d9b98126eac99610589e526703cc5a93988695
    simultaneous/residuals.bin 6ad045c1762cce2951ba8383e828879959ba1519fcd886079626d79df304a6a4
    simultaneous/summary.json 434145acd0ca80e009ef1f948d395b71beb5e205d997693ece26550f37806e4e
    simultaneous/trials.bin 3e51fcfa6442886d07e27e6b2a8e4d2f148aaa95982257ac1d02a3aeae3587fb
    summary.json 65a1b8a36790e8de70e3ce332a0680e284f7b79da483685e1d28945fece35f9f
    trials.bin 3a7daa16bb83ba1165f32ed213c7db9e064a76b13db3110afb00db0ca6c8e7cd
";
const CALIBRATE: &str = "
    calibrated.toml 7a177722de8c189a5e56c024b5bd41e960632a3c3eaee35e9993a27f636a5804
    calibration.json 5a3b981fd300d192d8d10f68d289fa9bb1fc589360fa5b968491701bdee2d9c9
    machine.blk 32972dda52443a0c1d54f63efa98b0f016cb3915dfbc886c3ca0f27bf97bcb96
    measured.toml e4b90b4d73ffe72cfaa83117ed7f33dc31408e4c36c3f0599806d951c36ab55a
    montecarlo/acceptance.bin 8e7c1758ec21d1e56d214ca0fcf46a1ad379785c7da6ce01c1af6b4665353200
    montecarlo/acceptance.csv 3a8f158d29eddafab233ef5524bc25ebcb99e7d80aab957b14a70165f2bc07db
    montecarlo/correlation.csv 64bb35c3fd306f953819b805862dc6d50ac5c731920c4a732f62ef279bad269a
    montecarlo/failures.json 37517e5f3dc66819f61f5a7bb8ace1921282415f10551d2defa5c3eb0985b570
    montecarlo/machine.toml 8a20f4643592b119552619b5ba696ec08792d1c9a35ddf4b71c15370870cc54a
    montecarlo/map.csv b7a99c50faeb284b2b9285d029b163fa1a55641cb14eba9c4fc919eb6caf6a7c
    montecarlo/parameters.csv 3e9b2fa25025880a2d4ce08a23ce57b2646c6d6d4d2b6f804cc925b52ba4c3e2
    montecarlo/residuals.bin de8e6c0e5f431ceff53049db6eee0db68513e08aad1ea517f313f4a44f53ac05
    montecarlo/summary.json 3f1b24b6c05194ba583c114a6d719164b94115de2dcfc3125b9cdd9623aa77fc
    montecarlo/trials.bin 60fa3993ee9c10a4ca0e759dd6fe7ac4bb348adb3d3902e4ae86661b34834dc1
    parameters.csv 56e4cd1069895cb617b9bd48e486efedf6a32a94b0e843263583aede518c0c34
    residuals.csv 68c43bac64285beb43183e3070cdb25ca55ced879c6e64181cd40b08c38396c4
";
