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
acceptance.bin 2be1a12cf2c3003b1e590c4927fcfe650c45ee0ac4be3466af040e5d45ddfd50
acceptance.csv 91ca85dc01cb17e7f439496113c9e25c22a2508f38a58facb28934dd3dfe4ae0
correlation.csv f0bad833d48e1c01e6dbefe06bf1c56c45f91a436f4d2bb1cbb34ea1c5a2c814
failures.json 37517e5f3dc66819f61f5a7bb8ace1921282415f10551d2defa5c3eb0985b570
machine.toml c13e825ca849003e9f6c2da003af7c09e2a080ad5e607875c7b415b4020e01d9
map.csv c9a029130c913c987ccf58d55355ecd9b8688e308802e23aa0a0d9fdecc18481
parameters.csv cfc45992e3c3296ec73876f975e7b65efc4473c94f445d3e4f3524decbe14062
residuals.bin 9bcccf4814409fdbc1426ea613cb9300f4b85f5dbfb8b47a5fb35a9e901fd71d
summary.json 9ef0661267f38056cf351b4094bcfa32f2a9469558c4361e13d1b86bef38e608
trials.bin d1bf3ef35f343fea1eced8a8a8a5590ecd7bece14f9901e928036f1971f4aa1f
";
const BOTH: &str = "
acceptance.bin 00f2ddb4240805d46cbf860296dbd984894f3233d37f20ec9406463aceea2ec2
acceptance.csv c2cddbbf56215ac5aaeffe149b8cb5c4b72942320e598a0618a47e519f922720
correlation.csv 91a7e897aae3a96f47bf5be5ea5a5afb614aa396d52786c7cf952b1a2cf9599b
failures.json 37517e5f3dc66819f61f5a7bb8ace1921282415f10551d2defa5c3eb0985b570
machine.toml c13e825ca849003e9f6c2da003af7c09e2a080ad5e607875c7b415b4020e01d9
map.csv 751db077d2780d4388a835292f7c40107585403f429f47dce10f40edf8433049
methods.csv e7afd222f2bb55e085417f8d2bf60aaa52b1fcafdb970096ff1b9bf5eb489ae0
parameters.csv 429315bdce8b583e4a659c748ad22188ab7277df097393f8865f7503cec262dc
residuals.bin d78ea5dccac10e6cfcc1f968e1cd0ca8c4049c5595bef4048f2e97840643fafa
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
summary.json cd24165722339a5b07b05ee0607673489bb27af23f3b04d822c573ed07eca54b
trials.bin 60e26e9b9df28e2122f8a153b1391f6229fc6a01749a471cc1e394b3e3dbda4a
";
const CALIBRATE: &str = "
calibrated.toml 96f39766f6ff1d3e811a2639b8fb81b0840c90ba7392b766d001850e719d2f44
calibration.json c5c75f9b07fb2cfa827c52c2cd31fa457df5fbac8b7649b8e651552d6bbbe710
machine.blk 32972dda52443a0c1d54f63efa98b0f016cb3915dfbc886c3ca0f27bf97bcb96
measured.toml b5856b84e1d8fe4229f8667e96a8fd951a3e17120ed737e588e51900877d552e
montecarlo/acceptance.bin 7138220785d28f76b7c8077a1c857aaf9955cf82d942d4303e51805b01fdba74
montecarlo/acceptance.csv 9dff40bdb6ea7b36300629ce1c19651e1ba22de7ddd204707758d48bbe41595a
montecarlo/correlation.csv 64bb35c3fd306f953819b805862dc6d50ac5c731920c4a732f62ef279bad269a
montecarlo/failures.json 37517e5f3dc66819f61f5a7bb8ace1921282415f10551d2defa5c3eb0985b570
montecarlo/machine.toml af48503416679ec1ea8c36741021d0872a1969f5b1168bf94d60003ebef9b228
montecarlo/map.csv c25ec46b9e712c6231103d209369f29f70ae51f532a44f080adcffd73daef83e
montecarlo/parameters.csv 414a16823e2f7719fb444ef3b5a9268402d29becfacc52cb767124f62b294a22
montecarlo/residuals.bin d289c291db9a26874c1efa0848c3212bca98a45f3563f8a495d14fbcbf0140bd
montecarlo/summary.json 1a4785331cacecaccea74464318785cb9269f4ac9bb8b11eb5203fd433e11f29
montecarlo/trials.bin 35e191cd28b6254a69a031167063c37dde985350888abd8028b0560c6ea10cf9
parameters.csv e3c64245625ac87cb37393b9917d6ed0297b2c78a3fe495fd8b3f31b2b404131
residuals.csv 68c43bac64285beb43183e3070cdb25ca55ced879c6e64181cd40b08c38396c4
";

const PHYSICAL: &str = "
acceptance.bin f8e70abe30ee0e6b83e974962682d693cc12933d056f01e14e8017ff0f397306
acceptance.csv 465277f6baecf503f9d8820de80d9b67adef5081510caa7fbf9bcc68f298d879
correlation.csv 3a5234e66b9e3fed4b7223da4509109e1767d991bc1678d21b12c5775470d260
failures.json 37517e5f3dc66819f61f5a7bb8ace1921282415f10551d2defa5c3eb0985b570
machine.toml d0ee24c12f5dd16ca62f6b0af3e53eb0b3f21674dfc0a0343e26429fd9ff2a77
map.csv 1b128a211285fb3741bd555483dd010dd26378b1c12a5d9e4d1e6a385f43f76e
parameters.csv b9326ce9a5c4e010c2290c7e0d61b42767dce4434969c317086d228841e29779
residuals.bin 38bb3e2505095b39286942d6f1bcbd4437371bc97fca2b1dec0313563b410d1c
summary.json f12f0170d7bf9e41a4733aa0ca7fa59ad97b9785e76eb18103bc8b9e2c44361c
trials.bin 4d23ea5276675d349476c212392e1093abb72367188e67ef38e181e29dd0c49e
";
