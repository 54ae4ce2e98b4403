//! The verification report (`hexcal verify --report`): its sections' numbers are
//! verification.json's, and its summary states every verdict and decision.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code: failures should stop loudly

mod common;
mod report_support;

use report_support::*;

#[test]
fn the_verification_report_has_the_verification_and_conformity_sections_with_their_numbers() {
    let run = temp("verify-run");
    let (ok, _, err) = hexcal(&["simulate", "--trials", "300", "--out", run.to_str().unwrap()], &[]);
    assert!(ok, "{err}");
    let out = temp("verify-out");
    let html = std::fs::read_to_string(verify_report(&run, &out, None)).unwrap();
    let sources = [
        ("summary", json(&run.join("summary.json"))),
        ("machine", machine_json(&run.join("machine.toml"))),
        ("verification", json(&out.join("verification.json"))),
    ];
    let n = check_numbers(&html, &sources);
    for id in ["acceptance", "worse", "verification", "conformity", "reproduce"] {
        assert!(html.contains(&format!("<section id=\"{id}\">")), "section {id}");
    }
    // 130 figures × 7 numbers, 2 limits × 6, and the 2 limits' P(meets) in the summary.
    assert_eq!(html.matches("data-src=\"verification\"").count(), 130 * 7 + 2 * 6 + 2, "the verification's numbers");
    assert!(html.contains("Decision rule (ISO/IEC 17025 §7.1.3): ISO 14253-1 guarded acceptance"), "the rule stated");
    assert!(html.contains("/acceptance/worse_than_nominal/0/share"), "the comparison with the nominal model");
    println!("{n} numbers checked");
}

#[test]
fn the_summary_states_every_figures_verdict_and_each_limits_decision_and_the_docs_its_sections() {
    let run = temp("summary-run");
    let (ok, _, err) = hexcal(&["simulate", "--trials", "300", "--out", run.to_str().unwrap()], &[]);
    assert!(ok, "{err}");
    let out = temp("summary-out");
    let html = std::fs::read_to_string(verify_report(&run, &out, None)).unwrap();
    let v = json(&out.join("verification.json"));
    let summary = html.split("<section id=\"summary\">").nth(1).unwrap().split("</section>").next().unwrap();
    assert!(summary.contains(v["overall"]["statement"].as_str().unwrap()), "the overall verdict");
    let verdicts = summary.split("<caption>Verdicts of the measured figures</caption>").nth(1).unwrap();
    let verdicts = verdicts.split("</table>").next().unwrap();
    let figures = v["figures"].as_array().unwrap();
    let mut counted = 0;
    for (verdict, text) in [
        ("worse", "worse than predicted"),
        ("better", "better than predicted"),
        ("consistent", "consistent with the budget"),
    ] {
        let named: Vec<&str> =
            figures.iter().filter(|f| f["verdict"] == verdict).map(|f| f["name"].as_str().unwrap()).collect();
        if named.is_empty() {
            assert!(!verdicts.contains(text), "{text}");
            continue;
        }
        let row = verdicts.split(&format!("<td>{text}</td>")).nth(1).unwrap().split("</tr>").next().unwrap();
        assert!(row.starts_with(&format!("<td>{}</td>", named.len())), "{text}: {row}");
        if verdict != "consistent" {
            assert!(row.contains(&named.join(", ")), "{text}: every figure named: {row}");
        }
        counted += named.len();
    }
    assert_eq!(counted, figures.len(), "every figure's verdict");
    let limits = summary.split("<caption>Conformity with the specification</caption>").nth(1).unwrap();
    for c in v["conformity"].as_array().unwrap() {
        let spec = c["spec"].as_str().unwrap().replace('<', "&lt;");
        let row = limits.split(&format!("<td>{spec}</td>")).nth(1).unwrap().split("</tr>").next().unwrap();
        assert!(row.starts_with(&format!("<td>{}</td>", c["decision"].as_str().unwrap())), "{spec}: {row}");
    }
    // The low-trial warning of a 300-trial prediction, in the report and verification.json.
    let warning = v["warnings"][0].as_str().unwrap();
    assert!(warning.starts_with("the prediction has 300 trials: its 95 % intervals need at least"), "{warning}");
    assert!(summary.contains(&format!("Warning: {warning}")), "the warning in the summary");
    docs_number_the_sections_as(&html);
}

/// Checks that docs/REPORT.md numbers the sections as the report `html` does.
fn docs_number_the_sections_as(html: &str) {
    let doc = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/REPORT.md")).unwrap();
    let listed: Vec<String> = doc
        .lines()
        .filter_map(|l| {
            let (n, rest) = l.split_once(". **")?;
            n.parse::<u32>().ok()?;
            Some(format!("{n}. {}", rest.split("**").next()?))
        })
        .collect();
    let numbered: Vec<String> = html
        .split("<h2>")
        .skip(1)
        .filter_map(|h| h.split("</h2>").next())
        .filter(|t| t.starts_with(|c: char| c.is_ascii_digit()))
        .map(String::from)
        .collect();
    assert_eq!(listed, numbered, "docs/REPORT.md's numbered sections against the report's");
}
