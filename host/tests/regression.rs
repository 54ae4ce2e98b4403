//! Byte-identical regression digests of four short runs: the default `simulate` (the paper's
//! error model, the built-in machine's default, named explicitly), a `--method both` run, a
//! `calibrate` of the shipped sample measurement, and a `simulate --error-model physical`.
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
    assert_digests("simulate", &["simulate", "--trials", "300", "--threads", "2", "--error-model", "paper"], SIMULATE);
}

#[test]
fn a_short_physical_simulation_is_byte_identical() {
    let args = ["simulate", "--trials", "300", "--threads", "2", "--error-model", "physical"];
    assert_digests("physical", &args, PHYSICAL);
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
machine.toml 4d6ea53ac1e2a72c4b814374d4e96808f3cb57e60f1054222b358e177fdf34f0
map.csv 1de3bc5ad16126c60136df942d655b109757cde071bf581742205462b06e9097
parameters.csv c995419238d38fa6fe417732af6fe11767274238617b744a4ef8a88d6e383a1a
residuals.bin 377dfd2a67da85466bd5582428ed6dd270383e76f152b5097dfc6a8f9ecdce47
summary.json ba4c5e9369ccaebee03867b1729ba3011ee714b00eb76261a2ccef95648a7b77
trials.bin 05addc35543a2053ab3ee611f69d8a980d31f09de05c18f385808965ca363478
";
const BOTH: &str = "
acceptance.bin 341197c65c8a637584cb548c943535d79c1e8517178b6dd73c1e2eb941c667da
acceptance.csv d90935a44f068419f7e8524880c62bfa5f0cb15d407da2d9e67edf4b3c8976f2
correlation.csv 91a7e897aae3a96f47bf5be5ea5a5afb614aa396d52786c7cf952b1a2cf9599b
failures.json 37517e5f3dc66819f61f5a7bb8ace1921282415f10551d2defa5c3eb0985b570
machine.toml 4d6ea53ac1e2a72c4b814374d4e96808f3cb57e60f1054222b358e177fdf34f0
map.csv 8fb2ce1bec1e4a8a86b368f4c5857896bb9fdd75b35e37b5aa7a84411900b93a
methods.csv 9364cb1276916ac115ff7ce3a988a2f149a273b71b7d6741770c2f5acfca8b16
parameters.csv 5326b706e03249bcfb15925215569be8198a7bd18d469a06bad7aa2f6bc04bab
residuals.bin a410be205ec417cc4316d2411f47c2712ca55d4e86473334dcd26f8629be897c
simultaneous/acceptance.bin 3b2cd6322a6a056bd9f9006277dcd32e4b668599b19be43ca12ad56f4d4d8229
simultaneous/acceptance.csv 6613c678065e10bfdd7756aea922685f9907a2c39c1e8bbb9f7a788b129886fa
simultaneous/correlation.csv c33a9973d4c34a30fe4c0ec99df9b313f3acd2af1d8f7bfb77cf2d121b3cf9f1
simultaneous/failures.json 37517e5f3dc66819f61f5a7bb8ace1921282415f10551d2defa5c3eb0985b570
simultaneous/machine.toml 4d6ea53ac1e2a72c4b814374d4e96808f3cb57e60f1054222b358e177fdf34f0
simultaneous/map.csv c6a4079c121192ae4ce63a9b1d5403ebb0f59d55da5ddf784cc957f8135e5362
simultaneous/parameters.csv e517e776c9ab87b6f0eb44bfe1d9b98126eac99610589e526703cc5a93988695
simultaneous/residuals.bin 8ee8120a8f51dcc23df6d8b9cdc46b215d914e51cdde7dba6a912d2b8b7f918b
simultaneous/summary.json 5013e752b8932fde1bc1c6618c83d1ad938bb65aa9717541eb247f403f901012
simultaneous/trials.bin fd8c0b44054d40a129aa5cbccbc6edf56da627094fa7a96735b90fac4480a7a0
summary.json 7d47b17bcbf6fff78b19ba8489d50aba107594c2c525c7c22c4d1d8855493803
trials.bin 1711fdb80ec42c878468efc937cc458d9b582d3562249268e25f8c7ffa5b9d77
";
const CALIBRATE: &str = "
calibrated.toml 7710c83a4492007e4126cfe0fc0b1247547d60519c5082511eb8d0408f19dcf2
calibration.json 1ca8d465b5582f0189a430f90c238d793fab6e7a98b10a0d1e9ffb1cfb2e10e8
machine.blk 32972dda52443a0c1d54f63efa98b0f016cb3915dfbc886c3ca0f27bf97bcb96
measured.toml 46ba3531ca19580f8984339032d22450e26c5df4fcb8e004ecc6ab500ba84863
montecarlo/acceptance.bin 9c17cc1ad3042d53ff559ef9f73ac70908e4a8e511145860a3f143e056cf1bc0
montecarlo/acceptance.csv 3a8f158d29eddafab233ef5524bc25ebcb99e7d80aab957b14a70165f2bc07db
montecarlo/correlation.csv 64bb35c3fd306f953819b805862dc6d50ac5c731920c4a732f62ef279bad269a
montecarlo/failures.json 37517e5f3dc66819f61f5a7bb8ace1921282415f10551d2defa5c3eb0985b570
montecarlo/machine.toml 9db252b1bee21c1acfd5396eb0a90c8810644d73fc3bc07ec71eaa794c3e6cb3
montecarlo/map.csv b7a99c50faeb284b2b9285d029b163fa1a55641cb14eba9c4fc919eb6caf6a7c
montecarlo/parameters.csv 3e9b2fa25025880a2d4ce08a23ce57b2646c6d6d4d2b6f804cc925b52ba4c3e2
montecarlo/residuals.bin 7b9ecfbbcc68dde8a4f3aad5d9ada5fd7626dfdca979c1b231c547135b8693ac
montecarlo/summary.json a93b954f013bfc31464e0d007f99800b73b3259082666c42467729e96e8fa335
montecarlo/trials.bin ef77ce84a98658ff608fcfd04213860e4da3ab068a1db7ee2ffcfc3ad17d3da0
parameters.csv 56e4cd1069895cb617b9bd48e486efedf6a32a94b0e843263583aede518c0c34
residuals.csv 68c43bac64285beb43183e3070cdb25ca55ced879c6e64181cd40b08c38396c4
";

const PHYSICAL: &str = "
acceptance.bin bf2079b31cde66bca54e85a3ea61686981306a35effe7731d475270fef628869
acceptance.csv 79e4c7b093487d611c116baebbd5149a68da00ec6543358348be3bc9d9c22ec1
correlation.csv 10b1d894c2877cd0344b9d4d5799c604be13815846d0dd90ee8f38e5821293a5
failures.json 37517e5f3dc66819f61f5a7bb8ace1921282415f10551d2defa5c3eb0985b570
machine.toml af27de1cce7d1f2d0fe836b94837b1286a09ee9fff26e66d9999fa4d1b2df7f5
map.csv b16ae5f20572d199b8f6048d0df5c13512f4f12aae3cc30d6cba6edb5ac04363
parameters.csv 59fa3030496eebcbf9432e3aef5568a537ab02a7abd4c3d310f638fbaee39e3d
residuals.bin 2d3905e6cc3a1248daa226768ef2c5a59d5f128f316f4e05b9267d3c8f559cb4
summary.json de641fc27aee83159742bda919037ecf474c39d7d9179dfc71ea9947b9e3bbb2
trials.bin ae999815bd510a52c7de1f4310b222e859a39385bc7f427bf04b2cc5d393a35d
";
