//! The groups of error inputs the sensitivity removes one at a time: the tracker's terms, each
//! station, each step of the procedure, each component of the machine's budget, and the
//! acceptance test's own errors.

use super::Category;
use crate::config::Budget;
use crate::procedure::budget::{ErrorModel, Phase, Sources, u_of};
use crate::propagation::linear::{InputKind, InputLabel};

/// A group of error inputs.
#[derive(Clone, Debug)]
pub(super) struct InputGroup {
    pub(super) name: String,
    pub(super) category: Category,
    /// (calibration input, fraction of its variance the group holds).
    pub(super) weights: Vec<(usize, f64)>,
    /// The acceptance test's draws without the group, when it has some there.
    pub(super) test_model: Option<ErrorModel>,
}

fn where_of(label: &InputLabel) -> (usize, Option<usize>) {
    match label.phase {
        Phase::Frame { station } => (station, None),
        Phase::Sweep { strut, station } => (station, Some(strut)),
        Phase::Worktable | Phase::Spindle | Phase::Home => (0, None),
    }
}

pub(super) fn is_tracker(kind: InputKind) -> bool {
    matches!(kind, InputKind::TrackerAlong | InputKind::TrackerTransverse)
}

fn group(
    name: String,
    category: Category,
    labels: &[InputLabel],
    weight: impl Fn(&InputLabel) -> f64,
    test_model: Option<ErrorModel>,
) -> InputGroup {
    let weights = labels.iter().enumerate().map(|(i, l)| (i, weight(l))).filter(|(_, w)| *w > 0.0).collect();
    InputGroup { name, category, weights, test_model }
}

/// `budget` with one component of one half zeroed.
fn without_component(budget: &Budget, base: bool, j: usize) -> Budget {
    let mut b = budget.clone();
    let half = if base { &mut b.base_half } else { &mut b.platform_half };
    if let Some(c) = half.get_mut(j) {
        c.bound_mm = 0.0;
    }
    b
}

/// The machine budget's component groups of one half.
fn component_groups(budget: &Budget, labels: &[InputLabel], base: bool, in_test: bool) -> Vec<InputGroup> {
    let (half, kind, side) = if base {
        (&budget.base_half, InputKind::BaseHalf, "base-joint half")
    } else {
        (&budget.platform_half, InputKind::PlatformHalf, "platform-joint half")
    };
    let var: f64 = half.iter().map(|c| u_of(c.bound_mm, c.distribution).powi(2)).sum();
    half.iter()
        .enumerate()
        .filter(|(_, c)| c.bound_mm > 0.0)
        .map(|(j, c)| {
            let w = u_of(c.bound_mm, c.distribution).powi(2) / var;
            let test = in_test.then(|| ErrorModel::new(&without_component(budget, base, j), Sources::All));
            group(
                format!("{side}: {}", c.name),
                Category::Machine,
                labels,
                |l| if l.kind == kind { w } else { 0.0 },
                test,
            )
        })
        .collect()
}

/// Every group of `labels`' inputs; `in_test` adds the acceptance test's own errors.
pub(super) fn groups(budget: &Budget, labels: &[InputLabel], in_test: bool) -> Vec<InputGroup> {
    let one = |b: bool| if b { 1.0 } else { 0.0 };
    let mut out = vec![
        group(
            "tracker, along the beam".into(),
            Category::Instrument,
            labels,
            |l| one(l.kind == InputKind::TrackerAlong),
            None,
        ),
        group(
            "tracker, across the beam".into(),
            Category::Instrument,
            labels,
            |l| one(l.kind == InputKind::TrackerTransverse),
            None,
        ),
    ];
    if in_test {
        let test = Some(ErrorModel::new(budget, Sources::MachineOnly));
        out.push(group(
            "test instrument (ball bar, interferometer)".into(),
            Category::Instrument,
            labels,
            |_| 0.0,
            test,
        ));
    }
    out.extend(component_groups(budget, labels, true, in_test));
    out.extend(component_groups(budget, labels, false, in_test));
    let stations = labels.iter().map(|l| where_of(l).0).max().unwrap_or(0) + 1;
    for s in 0..stations {
        let name = format!("station {s}'s readings");
        out.push(group(name, Category::Station, labels, |l| one(is_tracker(l.kind) && where_of(l).0 == s), None));
    }
    let step =
        |name: &str, f: &dyn Fn(&InputLabel) -> bool| group(name.into(), Category::Step, labels, |l| one(f(l)), None);
    out.push(step("frames: R gauge points of every station", &|l| matches!(l.phase, Phase::Frame { .. })));
    out.push(step("frames: worktable, X axis and origin", &|l| l.phase == Phase::Worktable));
    for strut in 0..6 {
        out.push(step(&format!("strut {strut}'s sweep"), &|l| where_of(l).1 == Some(strut)));
    }
    out.push(step("spindle circle", &|l| l.phase == Phase::Spindle));
    out.push(step("home repeats", &|l| l.phase == Phase::Home));
    if in_test {
        let test = Some(ErrorModel::new(budget, Sources::InstrumentOnly));
        out.push(group("machine repeatability during the test".into(), Category::Machine, labels, |_| 0.0, test));
    }
    out
}
