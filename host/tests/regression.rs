//! Byte-identical regression digests of four short runs: the default `simulate` (the paper's
//! error model, the built-in machine's default, named explicitly), a `--method both` run, a
//! `calibrate` of the shipped sample measurement, and a `simulate --error-model physical`.
//!
//! Every data file a run writes (raw streams, CSV, JSON, TOML, the parameter block) is hashed
//! with SHA-256 after the scratch directory, the binary's path and the workspace's path (the
//! sample's path names it) are replaced by fixed words, so the digests hold in any checkout;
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

/// `bytes` with the run directory, the binary's path and the checkout's path replaced by
/// `OUT`, `hexcal` and `REPO` (the digests do not depend on where the project is checked out).
fn normalised(bytes: &[u8], dir: &Path) -> Vec<u8> {
    let Ok(text) = std::str::from_utf8(bytes) else { return bytes.to_vec() };
    text.replace(&dir.to_string_lossy().into_owned(), "OUT")
        .replace(env!("CARGO_BIN_EXE_hexcal"), "hexcal")
        .replace(concat!(env!("CARGO_MANIFEST_DIR"), "/.."), "REPO")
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
acceptance.bin ef477679e65c43fbe9b2e06df87b4b40b78c13a02f4d436761fa365a834e66c1
acceptance.csv 5fa4839bbd8a73a07622bd033cb90d39cd923a9750d606e1a1a2e962cc13074c
correlation.csv f0bad833d48e1c01e6dbefe06bf1c56c45f91a436f4d2bb1cbb34ea1c5a2c814
failures.json 37517e5f3dc66819f61f5a7bb8ace1921282415f10551d2defa5c3eb0985b570
machine.toml c13e825ca849003e9f6c2da003af7c09e2a080ad5e607875c7b415b4020e01d9
map.csv bc7641e012806ef047c46067f114e3022c517e78cd82bee94fd35a7fb3036aa2
parameters.csv b56f7d532682690a259867f9ffafce7e7fc7b6cf8442f0731e2f7e366c0189aa
residuals.bin 4ea2d65d06908b03eef2555adef5344e06e11a201f9c6ae7148c6f1147ff2627
summary.json a4a21176c8b52e6f37341cdcaf6a0aaa472e37a98bce04eada61acfbcaf8876d
trials.bin 8d2256a6c32a7ea3ce952695f7ede10551f5318e1e11c338e7869ca2dd02858c
";
const BOTH: &str = "
acceptance.bin 59659e2c43add21540517f8c0b6c13a41b3b719e2bf925d6354b4fbb2d239498
acceptance.csv 41d71f7ae7bdb12f12fab42acc845c54928d696eae4209c451fd3af356f1fdfd
correlation.csv 91a7e897aae3a96f47bf5be5ea5a5afb614aa396d52786c7cf952b1a2cf9599b
failures.json 37517e5f3dc66819f61f5a7bb8ace1921282415f10551d2defa5c3eb0985b570
machine.toml c13e825ca849003e9f6c2da003af7c09e2a080ad5e607875c7b415b4020e01d9
map.csv 9085fc963ef04e37b22ff3a327c7cd937c38d397453a27feba30e131046d4fd8
methods.csv f5a44ce3299d0eef87fcf36e94a5cbe48ede370645a2c5a0dc8b3e2d5b9f0570
parameters.csv bf02575abf37af43281dc769080b56ba0fc71fd5f3257a8bb85b8f1ece130b41
residuals.bin 9f68732efebf82143e7a60816d9f7eb94d28d2c0705e00f8a3b31a8548ac3f9a
simultaneous/acceptance.bin 4ca516898d073a2af025b3724231b295f0bdc683a3c7599f0df88dc11b2dd763
simultaneous/acceptance.csv 80a756803622e636d63ec14ecbd41774f84b8b968222b8e44f001f8ac1f1b38a
simultaneous/correlation.csv f3dbf3beaebc6ee9e39a23b5e0226c2b812daeaea88788ff13e36c4bffff3109
simultaneous/failures.json 37517e5f3dc66819f61f5a7bb8ace1921282415f10551d2defa5c3eb0985b570
simultaneous/machine.toml c13e825ca849003e9f6c2da003af7c09e2a080ad5e607875c7b415b4020e01d9
simultaneous/map.csv 96214d848b24d7f8b2e5ff7a4a8d6b9b4367112017a7ee101e35559a8b30656b
simultaneous/parameters.csv 6a7b4621b1c60d157bf484cef16f6c01ee06fa463a4825c3948aa64b61e88ec2
simultaneous/residuals.bin cadd7b272edb647ba42b60284a32303495a2a6711bb18917a13b6588e5ac32d9
simultaneous/summary.json f23a6a37d55fecd49eb60133435e71a357d94b76e24d4dac9c8dc31fd29091cc
simultaneous/trials.bin 6c2dd3552f752192f4bb319d8f7409b047ab77c83439d59312571006f334278c
summary.json 9f2051ca95d8262e135152329109de5aa517d5daf42a7549feaedcc977e55b6d
trials.bin a6054433d67bac3350bcd1dd98729c42cdc24d52acdbac873adb020436cad6c1
";
const CALIBRATE: &str = "
calibrated.toml 96f39766f6ff1d3e811a2639b8fb81b0840c90ba7392b766d001850e719d2f44
calibration.json b1a23f9fdb6daf0ffa347ee72a8ceb501f4f4fb966baf9f610386a254befa85a
machine.blk 32972dda52443a0c1d54f63efa98b0f016cb3915dfbc886c3ca0f27bf97bcb96
measured.toml b5856b84e1d8fe4229f8667e96a8fd951a3e17120ed737e588e51900877d552e
montecarlo/acceptance.bin ce482b17c7048abc47611ac62ebb77787d63422a0ad4dac03e17c0381cae2900
montecarlo/acceptance.csv b8e145aec07850708d0a876587f4381064f8c1484c41a3a2a798f5443e48cd47
montecarlo/correlation.csv 64bb35c3fd306f953819b805862dc6d50ac5c731920c4a732f62ef279bad269a
montecarlo/failures.json 37517e5f3dc66819f61f5a7bb8ace1921282415f10551d2defa5c3eb0985b570
montecarlo/machine.toml af48503416679ec1ea8c36741021d0872a1969f5b1168bf94d60003ebef9b228
montecarlo/map.csv 4f3a6da2e2f5054634111711be1cd89168ddbfb7ab8556737ed82b7df899b3f4
montecarlo/parameters.csv 710c0d9f8c13e094fe4fb2ccd5340daeb27448da7520123cdfbb4507bff16b53
montecarlo/residuals.bin 945be6914be90cc58f86216f39b9cd4fe2fe8f1fc55f7a14470e33c5dc860904
montecarlo/summary.json 8cd3bb94a9f61101ce9e858bc7186eb5622dd50be72292b00f296576fd9d538f
montecarlo/trials.bin 397a864b225ecbbb2ffeb158a0581255acd78c91b2cf983128cd2996c2217ce6
parameters.csv 5643768f75a391480b70fd912deff77f7c4ae5b7e2f08ccc5bea53b3be388c51
residuals.csv 68c43bac64285beb43183e3070cdb25ca55ced879c6e64181cd40b08c38396c4
";

const PHYSICAL: &str = "
acceptance.bin 29bf8b75afc9512c5bb7707aeecfcd068e2430c33a058a31d90043461543ba49
acceptance.csv 5710c36a9884c1ba03994b777ddfcb238baae86d04ee6456b367a7db2aba0b4c
correlation.csv 3a5234e66b9e3fed4b7223da4509109e1767d991bc1678d21b12c5775470d260
failures.json 37517e5f3dc66819f61f5a7bb8ace1921282415f10551d2defa5c3eb0985b570
machine.toml d0ee24c12f5dd16ca62f6b0af3e53eb0b3f21674dfc0a0343e26429fd9ff2a77
map.csv 42199b4a83e976acd27a719ce20beb6800ac82ccaf374de7e830bb3a41916fd8
parameters.csv 16ef8d95a1b9c9a5b41592f53a7ad7ac80078cce7d2395c2538b05b0869e8ae5
residuals.bin 5a6c65feb792c4ee87cb5e1d3d44a2ff12f474abd5534bc83ff67566b6cdb770
summary.json 7b3299f6f9e1f5214a94b756e9e5c0f9de9dd0d732e2aec4090fae545b50ed17
trials.bin 4bd7f0f78ebc2be1d71abd8ab6d355109dcc56a2f7df3ea3762375a2499f6403
";
