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
acceptance.bin a7477f3e63c0829dc83c060351d92351a8088244f3e09319c8a9ae9527a7fa9f
acceptance.csv 151668754e429fc8847357ca86b2ad8ae21a7fdd67604e35c44845fa35485740
correlation.csv f0bad833d48e1c01e6dbefe06bf1c56c45f91a436f4d2bb1cbb34ea1c5a2c814
failures.json 37517e5f3dc66819f61f5a7bb8ace1921282415f10551d2defa5c3eb0985b570
machine.toml c13e825ca849003e9f6c2da003af7c09e2a080ad5e607875c7b415b4020e01d9
map.csv 1de3bc5ad16126c60136df942d655b109757cde071bf581742205462b06e9097
parameters.csv 9e1a21b827d606d3dade81b68059a2b2f5d96a1269863e60ede90916d2c37a18
residuals.bin 67725af533f35f0d5a8846d2d3901cef8fbd4c0d4eae90a1ef1b2f923c7b39a8
summary.json dceae1b2ea7285388249005b31d27e21ffe472b430148804b4e26bc6cdf8491b
trials.bin c9456176467b1491c102fa2c7bd1b7375ef7b2baa8dee6dd849894b085f73090
";
const BOTH: &str = "
acceptance.bin beb56b7fe624418717abd4064ad2291457ff7d8c864ebc754da247ef0ea2f4ce
acceptance.csv a529e356528070c54ec1bb96642c5da0f2462027f6a73ee9b330189e1cc1a047
correlation.csv 91a7e897aae3a96f47bf5be5ea5a5afb614aa396d52786c7cf952b1a2cf9599b
failures.json 37517e5f3dc66819f61f5a7bb8ace1921282415f10551d2defa5c3eb0985b570
machine.toml c13e825ca849003e9f6c2da003af7c09e2a080ad5e607875c7b415b4020e01d9
map.csv 8fb2ce1bec1e4a8a86b368f4c5857896bb9fdd75b35e37b5aa7a84411900b93a
methods.csv d8d604bfb121d0f8a10f3c68e4ee80420d1006e67f7aad17d42b2946efca0d8b
parameters.csv 42cb4da9648cfab4449b2f3802e698b2b612528d6cee0013d523002ddeea3680
residuals.bin 6725e388dc89c2f97060efa02ef7fcaafadb006667ee78cb6f22e1196b64140a
simultaneous/acceptance.bin b2331b2519982d73c628d21c6f902a89dca5cbc48a7564eaf715d7eba8f33d6a
simultaneous/acceptance.csv 4e2dfc41fd90b806f4ff161ce1e256a56779ab9cddc28bfb1433d07a840e2600
simultaneous/correlation.csv f3dbf3beaebc6ee9e39a23b5e0226c2b812daeaea88788ff13e36c4bffff3109
simultaneous/failures.json 37517e5f3dc66819f61f5a7bb8ace1921282415f10551d2defa5c3eb0985b570
simultaneous/machine.toml c13e825ca849003e9f6c2da003af7c09e2a080ad5e607875c7b415b4020e01d9
simultaneous/map.csv ae5b7662fce2d9277bf50cc184b94765b576b02e11224a1086d8afe213044ff9
simultaneous/parameters.csv cc9ad768a922aeb1f459c08b8f12dd3f76ace00e47668c20011caf870b309eb4
simultaneous/residuals.bin 6ad045c1762cce2951ba8383e828879959ba1519fcd886079626d79df304a6a4
simultaneous/summary.json 4bd2c42bb695768d397fb96631a28afcd1b1b64b11d403aebac35a2629371526
simultaneous/trials.bin 085e0317d2b77696235381d4230537429cfd6077bcc070838a7e9b4fa93db7eb
summary.json f9f872057a061461adc7056d0beac5459eaf1ed63f9c63ffa23d279b31716728
trials.bin 3a7daa16bb83ba1165f32ed213c7db9e064a76b13db3110afb00db0ca6c8e7cd
";
const CALIBRATE: &str = "
calibrated.toml d905176bf2894fd4eb6eab94fbed5096ada4a1a3620950107ffbc7124952e528
calibration.json c832acada0f6ceb635a880863864d6be1dad3aa924b8e4f5f1e715715e0d151b
machine.blk 32972dda52443a0c1d54f63efa98b0f016cb3915dfbc886c3ca0f27bf97bcb96
measured.toml 1e521c1d2402682df22b591caa6e3572510f5d45d3f5e2f84b393b22ca5c9b2d
montecarlo/acceptance.bin a4f1fbd99d96cdceddb2663eafb131a6fd02d413d98b2a02ea38f4cc7b620c1a
montecarlo/acceptance.csv 274eed4cab6d656dca912196c42636884eabf59a1c4767d80224617f5cee5bef
montecarlo/correlation.csv 64bb35c3fd306f953819b805862dc6d50ac5c731920c4a732f62ef279bad269a
montecarlo/failures.json 37517e5f3dc66819f61f5a7bb8ace1921282415f10551d2defa5c3eb0985b570
montecarlo/machine.toml bc76d6e0c8dbb7dbb468fceae5368e86128f10692e5e30856d5e890f00d4c03c
montecarlo/map.csv b7a99c50faeb284b2b9285d029b163fa1a55641cb14eba9c4fc919eb6caf6a7c
montecarlo/parameters.csv a0f4eee51bcfe79c171b22f30ac02a448994cb83816a50950ab504648c346fcc
montecarlo/residuals.bin de8e6c0e5f431ceff53049db6eee0db68513e08aad1ea517f313f4a44f53ac05
montecarlo/summary.json ef75b36582f5b7d3d562ef1ecaae7878c4b5681d30d16e8b87d108a10f819769
montecarlo/trials.bin 60fa3993ee9c10a4ca0e759dd6fe7ac4bb348adb3d3902e4ae86661b34834dc1
parameters.csv 56e4cd1069895cb617b9bd48e486efedf6a32a94b0e843263583aede518c0c34
residuals.csv 68c43bac64285beb43183e3070cdb25ca55ced879c6e64181cd40b08c38396c4
";

const PHYSICAL: &str = "
acceptance.bin bf5a196a4c14b3e0befef921f7e3728f6d11cedd7071d9a7df6cb5313f4fbcee
acceptance.csv 1c62eebe68a883ece400831e3385b99a25a6fdb12d726ee8c1d9b81ee3a1120f
correlation.csv 3a5234e66b9e3fed4b7223da4509109e1767d991bc1678d21b12c5775470d260
failures.json 37517e5f3dc66819f61f5a7bb8ace1921282415f10551d2defa5c3eb0985b570
machine.toml d0ee24c12f5dd16ca62f6b0af3e53eb0b3f21674dfc0a0343e26429fd9ff2a77
map.csv 046d82fd00267c0d2b8487eab09c8b5e65b69e5169b1ad04d63ca363d67c3026
parameters.csv 353e6e7ced696a38aaf4e9a6c271f4000889fb87102f969b398a57a9d0e4335e
residuals.bin 578e10797671d40d28599f40436ec8b77c75a0b270d2c0e6804409890ca7aef7
summary.json c59306b3837aa9f652e09adfa5bbfff5f38ccbccc64b6f0613f25ad4544de177
trials.bin 74a5bba9f8deac7a291e5c4aa4359cf532e5b81b4b37af383be86c2f3564f9ee
";
