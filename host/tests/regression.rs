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
acceptance.bin 30676f23ae1e0658cef1ca3ae331ec01d700037f13df4a930eb61a5e05fa0454
acceptance.csv ea81bee0dcfbd395121c5229621622675b64d51f9c2391232ba36ae19c59ebdc
correlation.csv f0bad833d48e1c01e6dbefe06bf1c56c45f91a436f4d2bb1cbb34ea1c5a2c814
failures.json 37517e5f3dc66819f61f5a7bb8ace1921282415f10551d2defa5c3eb0985b570
machine.toml c13e825ca849003e9f6c2da003af7c09e2a080ad5e607875c7b415b4020e01d9
map.csv faadcce6c7598f68aaf00c1d21c70589ef326da98d6bff0b5a86a88408fc24f1
parameters.csv ae5af6fa50834a7162b9c711649a5d5510b08d4d7900b36e81a8661cf55f65f4
residuals.bin 4dea51c96c6114d08ce64668e6cab577502811aa9f5e0ccd60b7855407006bf7
summary.json 0555cfa821fbcdc3bbf4dabc38da102109a065724f5278b35e59bb373146b264
trials.bin 118e8d40fea9ed248a467ad7b8873ee0f5d661501f4172c2693bc7553f3f433c
";
const BOTH: &str = "
acceptance.bin f3dcef960925735a30dc388af70f6b8a67b769097e265710bf393639767ca896
acceptance.csv 91189d35cbe101bce9d9a5a7a8a42de07128a8113c2f74e0c4a0b37b174eec49
correlation.csv 91a7e897aae3a96f47bf5be5ea5a5afb614aa396d52786c7cf952b1a2cf9599b
failures.json 37517e5f3dc66819f61f5a7bb8ace1921282415f10551d2defa5c3eb0985b570
machine.toml c13e825ca849003e9f6c2da003af7c09e2a080ad5e607875c7b415b4020e01d9
map.csv 1263f8dd18b1c493b8349b8737c44070d873b36301e285d9ea102c6dac3cb56e
methods.csv 279f30506a69f6ea9b1db97ffbca6736bad67c7a4c035c7bb78c716a04609420
parameters.csv b1aee7609a5de4a5226c3b50237f4bd31364f3e20227750fb2abde56008486de
residuals.bin 054bc503eafe8eddb6182510ca58c76b04825d7be4677313cce198f7e04a6dc9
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
summary.json abc11582206f033a9e3319c7c2efd10916e311432665a1cf9b5e42139b48f8c3
trials.bin 9f17e0e0be0ed486c550b723b9284212606f3d91b1af3af5eb035fa9ab9837e8
";
const CALIBRATE: &str = "
calibrated.toml d905176bf2894fd4eb6eab94fbed5096ada4a1a3620950107ffbc7124952e528
calibration.json 8ad7ae6f19defb7b7fed88e7161c960a634652dfabf7346ee450e0da35bebbc5
machine.blk 32972dda52443a0c1d54f63efa98b0f016cb3915dfbc886c3ca0f27bf97bcb96
measured.toml 1e521c1d2402682df22b591caa6e3572510f5d45d3f5e2f84b393b22ca5c9b2d
montecarlo/acceptance.bin c5a9af8c52f8d5a20d7eef20acab8664bc402808ab453618c41efe9582c2d492
montecarlo/acceptance.csv 1e4e19d181fb6bf72e3f6bd87c157401b3b3633b993fb87737229efac2fe2804
montecarlo/correlation.csv 64bb35c3fd306f953819b805862dc6d50ac5c731920c4a732f62ef279bad269a
montecarlo/failures.json 37517e5f3dc66819f61f5a7bb8ace1921282415f10551d2defa5c3eb0985b570
montecarlo/machine.toml bc76d6e0c8dbb7dbb468fceae5368e86128f10692e5e30856d5e890f00d4c03c
montecarlo/map.csv 0e523e5beeb92739d0bea5f37b715c5c4d9482db6461301411ea503905718468
montecarlo/parameters.csv e129e45df05bccb0ce32e0b7e164100d6d7a17c4d56c15ef741889d390c43a04
montecarlo/residuals.bin 273951ebe6fceb147ed2c08650d1c7bca88f8da7742cf2bd83f5b608c53fc74c
montecarlo/summary.json 16f3dc4b37586f4211f01ce097737544a820cf511ed8305afdb70f693e51034b
montecarlo/trials.bin 5270c025c3458df40255635146db52512a7c9a7ad5306a557f71aec8f61bd183
parameters.csv 796ab6431b3ee2398d8864975fbde0a84df00f51a67af3d8f1ec67c206d31323
residuals.csv 68c43bac64285beb43183e3070cdb25ca55ced879c6e64181cd40b08c38396c4
";

const PHYSICAL: &str = "
acceptance.bin de1e8e693e316fa56e2d6a8daef5201972812dc90bec7b3bceeaae8191d06621
acceptance.csv ea4334fc71ae6f150c0416f8c19ef4cada253b123b9392e5a3fb2ee25dbe92da
correlation.csv 3a5234e66b9e3fed4b7223da4509109e1767d991bc1678d21b12c5775470d260
failures.json 37517e5f3dc66819f61f5a7bb8ace1921282415f10551d2defa5c3eb0985b570
machine.toml d0ee24c12f5dd16ca62f6b0af3e53eb0b3f21674dfc0a0343e26429fd9ff2a77
map.csv 64d7523764cccf64c76513b81ca88bb4fa08ee4ee95fc924364b03e2bc14055e
parameters.csv fd66a3e15f9d911d5e69dc881cf98fa3fe2eba28d602c5f8417fed7d53f92041
residuals.bin 0782323562c121846b76cbce43c0732d17276669edcaf1f412906364dae78b58
summary.json cb9bca0c35b2759411b8cff4842a02096401251b5be69d5a048e77912b3d245f
trials.bin de6d120306d16ba74d4b038233661ba111404242341926271904b76594d44ce0
";
