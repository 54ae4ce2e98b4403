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

/// `bytes` with the run directory, the binary's path and the checkout's host directory (the
/// sample's path is under it) replaced by `OUT`, `hexcal` and `HOST`, so that the digests do
/// not depend on where the repository is checked out.
fn normalised(bytes: &[u8], dir: &Path) -> Vec<u8> {
    let Ok(text) = std::str::from_utf8(bytes) else { return bytes.to_vec() };
    text.replace(&dir.to_string_lossy().into_owned(), "OUT")
        .replace(env!("CARGO_BIN_EXE_hexcal"), "hexcal")
        .replace(env!("CARGO_MANIFEST_DIR"), "HOST")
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
    acceptance.bin 9b83b63b5975bdb548237b8e790a02dd271305d6db895bf27957aa8849193093
    acceptance.csv 3f821efe70395eb2857e66452feb24c4f54e50da9bebd01cf3c4eac8ad4f3f6a
    correlation.csv f0bad833d48e1c01e6dbefe06bf1c56c45f91a436f4d2bb1cbb34ea1c5a2c814
    failures.json 37517e5f3dc66819f61f5a7bb8ace1921282415f10551d2defa5c3eb0985b570
    machine.toml 3542f88146c01d5c5fcd7cc23705267f6a9e144b1a3d60829b34b8dde614f3c7
    map.csv 1de3bc5ad16126c60136df942d655b109757cde071bf581742205462b06e9097
    parameters.csv c995419238d38fa6fe417732af6fe11767274238617b744a4ef8a88d6e383a1a
    residuals.bin 377dfd2a67da85466bd5582428ed6dd270383e76f152b5097dfc6a8f9ecdce47
    summary.json 35eb62a69703747cecbf9052430d28560f2c2d14440678171237fe784c5974a8
    trials.bin 05addc35543a2053ab3ee611f69d8a980d31f09de05c18f385808965ca363478
";
const BOTH: &str = "
    acceptance.bin 341197c65c8a637584cb548c943535d79c1e8517178b6dd73c1e2eb941c667da
    acceptance.csv d90935a44f068419f7e8524880c62bfa5f0cb15d407da2d9e67edf4b3c8976f2
    correlation.csv 91a7e897aae3a96f47bf5be5ea5a5afb614aa396d52786c7cf952b1a2cf9599b
    failures.json 37517e5f3dc66819f61f5a7bb8ace1921282415f10551d2defa5c3eb0985b570
    machine.toml 3542f88146c01d5c5fcd7cc23705267f6a9e144b1a3d60829b34b8dde614f3c7
    map.csv 8fb2ce1bec1e4a8a86b368f4c5857896bb9fdd75b35e37b5aa7a84411900b93a
    methods.csv 9364cb1276916ac115ff7ce3a988a2f149a273b71b7d6741770c2f5acfca8b16
    parameters.csv 5326b706e03249bcfb15925215569be8198a7bd18d469a06bad7aa2f6bc04bab
    residuals.bin a410be205ec417cc4316d2411f47c2712ca55d4e86473334dcd26f8629be897c
    simultaneous/acceptance.bin 3b2cd6322a6a056bd9f9006277dcd32e4b668599b19be43ca12ad56f4d4d8229
    simultaneous/acceptance.csv 6613c678065e10bfdd7756aea922685f9907a2c39c1e8bbb9f7a788b129886fa
    simultaneous/correlation.csv c33a9973d4c34a30fe4c0ec99df9b313f3acd2af1d8f7bfb77cf2d121b3cf9f1
    simultaneous/failures.json 37517e5f3dc66819f61f5a7bb8ace1921282415f10551d2defa5c3eb0985b570
    simultaneous/machine.toml 3542f88146c01d5c5fcd7cc23705267f6a9e144b1a3d60829b34b8dde614f3c7
    simultaneous/map.csv c6a4079c121192ae4ce63a9b1d5403ebb0f59d55da5ddf784cc957f8135e5362
    simultaneous/parameters.csv e517e776c9ab87b6f0eb44bfe1d9b98126eac99610589e526703cc5a93988695
    simultaneous/residuals.bin 8ee8120a8f51dcc23df6d8b9cdc46b215d914e51cdde7dba6a912d2b8b7f918b
    simultaneous/summary.json 434145acd0ca80e009ef1f948d395b71beb5e205d997693ece26550f37806e4e
    simultaneous/trials.bin fd8c0b44054d40a129aa5cbccbc6edf56da627094fa7a96735b90fac4480a7a0
    summary.json 65a1b8a36790e8de70e3ce332a0680e284f7b79da483685e1d28945fece35f9f
    trials.bin 1711fdb80ec42c878468efc937cc458d9b582d3562249268e25f8c7ffa5b9d77
";
const CALIBRATE: &str = "
    calibrated.toml 7abf81ffb98cd52c884bd23f0284d37a26d4d063533b9c81a60556fee77dda06
    calibration.json 94520342bd33d4e4f2fc36deaeb23517bf43faccf6420107aa1f99ef3ebcb95a
    machine.blk 32972dda52443a0c1d54f63efa98b0f016cb3915dfbc886c3ca0f27bf97bcb96
    measured.toml e4b90b4d73ffe72cfaa83117ed7f33dc31408e4c36c3f0599806d951c36ab55a
    montecarlo/acceptance.bin 9c17cc1ad3042d53ff559ef9f73ac70908e4a8e511145860a3f143e056cf1bc0
    montecarlo/acceptance.csv 3a8f158d29eddafab233ef5524bc25ebcb99e7d80aab957b14a70165f2bc07db
    montecarlo/correlation.csv 64bb35c3fd306f953819b805862dc6d50ac5c731920c4a732f62ef279bad269a
    montecarlo/failures.json 37517e5f3dc66819f61f5a7bb8ace1921282415f10551d2defa5c3eb0985b570
    montecarlo/machine.toml 8a20f4643592b119552619b5ba696ec08792d1c9a35ddf4b71c15370870cc54a
    montecarlo/map.csv b7a99c50faeb284b2b9285d029b163fa1a55641cb14eba9c4fc919eb6caf6a7c
    montecarlo/parameters.csv 3e9b2fa25025880a2d4ce08a23ce57b2646c6d6d4d2b6f804cc925b52ba4c3e2
    montecarlo/residuals.bin 7b9ecfbbcc68dde8a4f3aad5d9ada5fd7626dfdca979c1b231c547135b8693ac
    montecarlo/summary.json 3f1b24b6c05194ba583c114a6d719164b94115de2dcfc3125b9cdd9623aa77fc
    montecarlo/trials.bin ef77ce84a98658ff608fcfd04213860e4da3ab068a1db7ee2ffcfc3ad17d3da0
    parameters.csv 56e4cd1069895cb617b9bd48e486efedf6a32a94b0e843263583aede518c0c34
    residuals.csv 68c43bac64285beb43183e3070cdb25ca55ced879c6e64181cd40b08c38396c4
";
