//! The target of a plan search: a statistic of an acceptance figure and its limit, written
//! `circle_XY.G_bidirectional.p95<=100um`, or the largest standard uncertainty of a parameter
//! group, `u.platform_joints<=100um` (docs/PLANNING.md).

use std::str::FromStr;

use hexcal_core::hexapod::layout::{GROUPS, ParameterGroup, Quantity, group};

use crate::planning::error::{PlanningError, TargetProblem};
use crate::propagation::stats::Summary;

/// Which statistic of the figure across trials.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Statistic {
    /// The 95th percentile.
    P95,
    /// The mean.
    Mean,
    /// The standard deviation (standard uncertainty).
    U,
}

/// `figure.statistic <= limit`, or `u.group <= limit`.
#[derive(Clone, Debug, PartialEq)]
pub struct Target {
    /// The acceptance figure's name (`circle_XY.G_bidirectional`, `axis_X.A` …); empty for a
    /// parameter group's target.
    pub figure: String,
    /// For `u.GROUP`: the parameter group (`hexcal_core::hexapod::layout::GROUPS`), whose
    /// parameters' largest u is the target's value.
    pub group: Option<&'static ParameterGroup>,
    /// The statistic.
    pub statistic: Statistic,
    /// The limit in the figure's unit (mm, or rad for names ending `_rad`).
    pub limit: f64,
    /// The text the user gave.
    pub text: String,
}

impl Target {
    /// What the target's value is: the group's quantity, or the acceptance figure's.
    #[must_use]
    pub fn quantity(&self) -> Quantity {
        self.group.map_or_else(|| crate::acceptance::figure_quantity(&self.figure), ParameterGroup::quantity)
    }

    /// The scale and unit the figure is printed in: µrad for an angle (a `_rad` figure or the
    /// spindle axis's u), µm for a length.
    #[must_use]
    pub fn display_unit(&self) -> (f64, &'static str) {
        let q = self.quantity();
        (q.display_scale(), q.display_symbol())
    }

    /// The figure as the user wrote it: the target without its limit.
    #[must_use]
    pub fn figure_text(&self) -> &str {
        self.text.split("<=").next().unwrap_or("").trim()
    }

    /// The statistic of `s`.
    #[must_use]
    pub fn of(&self, s: &Summary) -> f64 {
        match self.statistic {
            Statistic::P95 => s.p95,
            Statistic::Mean => s.mean,
            Statistic::U => s.std,
        }
    }
}

impl FromStr for Target {
    type Err = PlanningError;

    fn from_str(text: &str) -> Result<Self, PlanningError> {
        let bad = |problem| PlanningError::Target { text: text.to_string(), problem };
        let (lhs, rhs) = text.split_once("<=").ok_or_else(|| bad(TargetProblem::Form))?;
        if let Some(name) = lhs.trim().strip_prefix("u.") {
            let g = group(name).ok_or_else(|| {
                let groups = GROUPS.iter().map(|g| g.key).collect::<Vec<_>>().join(", ");
                bad(TargetProblem::Group { name: name.to_string(), groups })
            })?;
            let limit = limit_of(name, g.quantity(), rhs).map_err(bad)?;
            return Ok(Self {
                figure: String::new(),
                group: Some(g),
                statistic: Statistic::U,
                limit,
                text: text.into(),
            });
        }
        let (figure, stat) = lhs.trim().rsplit_once('.').ok_or_else(|| bad(TargetProblem::NoStatistic))?;
        let statistic = match stat {
            "p95" => Statistic::P95,
            "mean" => Statistic::Mean,
            "u" => Statistic::U,
            other => return Err(bad(TargetProblem::Statistic(other.to_string()))),
        };
        let limit = limit_of(figure, crate::acceptance::figure_quantity(figure), rhs).map_err(bad)?;
        Ok(Self { figure: figure.to_string(), group: None, statistic, limit, text: text.to_string() })
    }
}

/// A specification limit on a figure itself, `FIGURE<=VALUE UNIT` (no statistic):
/// `circle_XY.G_bidirectional<=150um`, the form `hexcal verify --spec` takes; its errors
/// begin with `--spec` and the text given.
#[derive(Clone, Debug, PartialEq)]
pub struct Limit {
    /// The acceptance figure's name.
    pub figure: String,
    /// The upper limit in the figure's unit (mm, or rad for names ending `_rad`).
    pub limit: f64,
    /// The text the user gave.
    pub text: String,
}

impl FromStr for Limit {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, String> {
        let (lhs, rhs) = text.split_once("<=").ok_or_else(|| {
            format!("--spec `{text}`: write FIGURE<=VALUE UNIT, e.g. circle_XY.G_bidirectional<=150um")
        })?;
        let figure = lhs.trim();
        if figure.is_empty() {
            return Err(format!("--spec `{text}`: no figure"));
        }
        let limit = limit_of(figure, crate::acceptance::figure_quantity(figure), rhs)
            .map_err(|problem| format!("--spec `{text}`: {problem}"))?;
        Ok(Self { figure: figure.to_string(), limit, text: text.to_string() })
    }
}

/// The limit `rhs` (a number and its unit) in mm or rad, checked against what `what` is,
/// positive and finite.
fn limit_of(what: &str, quantity: Quantity, rhs: &str) -> Result<f64, TargetProblem> {
    let value = value_of(what, quantity, rhs)?;
    if !value.is_finite() {
        return Err(TargetProblem::NotFinite);
    }
    if value <= 0.0 {
        return Err(TargetProblem::NotPositive);
    }
    Ok(value)
}

/// Where the unit of `rhs` begins: its first letter (or `µ`) that is not the exponent of the
/// number (`1.5e2um`, `2E-3 mm`: an `e` after a digit or point, followed by a digit or a signed
/// digit).
fn unit_start(rhs: &str) -> usize {
    let bytes = rhs.as_bytes();
    let digit = |k: usize| bytes.get(k).is_some_and(u8::is_ascii_digit);
    for (k, c) in rhs.char_indices() {
        let exponent = matches!(c, 'e' | 'E')
            && k > 0
            && (digit(k - 1) || bytes[k - 1] == b'.')
            && (digit(k + 1) || (matches!(bytes.get(k + 1), Some(b'+' | b'-')) && digit(k + 2)));
        if (c.is_ascii_alphabetic() || c == 'µ') && !exponent {
            return k;
        }
    }
    rhs.len()
}

/// The value `rhs` (a number and its unit: um, mm, urad, rad) in mm or rad, checked against
/// what `what` is (a length or an angle, `quantity`); its sign and size are the caller's to
/// check.
///
/// # Errors
/// [`TargetProblem::Number`], [`TargetProblem::Unit`] or [`TargetProblem::Kind`].
pub fn value_of(what: &str, quantity: Quantity, rhs: &str) -> Result<f64, TargetProblem> {
    let rhs = rhs.trim();
    let split = unit_start(rhs);
    let (number, unit) = rhs.split_at(split);
    // With no digits before the unit, the whole value is what is not a number.
    let shown = if number.trim().is_empty() { rhs } else { number.trim() };
    let value: f64 = number.trim().parse().map_err(|_| TargetProblem::Number(shown.to_string()))?;
    // Divided, not multiplied by 1e-3: 100 µm is then exactly the double nearest 0.1 mm.
    let (per_unit, of) = match unit.trim() {
        "um" | "µm" => (1e3, Quantity::Length),
        "mm" => (1.0, Quantity::Length),
        "urad" | "µrad" => (1e6, Quantity::Angle),
        "rad" => (1.0, Quantity::Angle),
        other => return Err(TargetProblem::Unit(other.to_string())),
    };
    if of != quantity {
        let kind = if quantity == Quantity::Angle { "an angle" } else { "a length" };
        return Err(TargetProblem::Kind { what: what.to_string(), kind, unit: unit.trim().to_string() });
    }
    Ok(value / per_unit)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn targets_read_with_their_units_and_bad_ones_say_why() {
        let t: Target = "circle_XY.G_bidirectional.p95<=100um".parse().unwrap();
        assert_eq!((t.figure.as_str(), t.statistic, t.limit), ("circle_XY.G_bidirectional", Statistic::P95, 0.1));
        let t: Target = "circle_XY.G_bidirectional.p95<=1.5e2um".parse().unwrap();
        assert_eq!(t.limit, 0.15, "exponent notation");
        assert_eq!(value_of("x", Quantity::Length, "2E-3 mm"), Ok(0.002));
        assert_eq!(value_of("x", Quantity::Length, "1e+2um"), Ok(0.1));
        assert_eq!(value_of("x", Quantity::Length, "5e"), Err(TargetProblem::Unit("e".into())));
        assert_eq!(value_of("x", Quantity::Length, "5em"), Err(TargetProblem::Unit("em".into())));
        let t: Target = "pose_P1.AP_a_rad.u <= 50 µrad".parse().unwrap();
        assert_eq!((t.statistic, t.limit), (Statistic::U, 50e-6));
        let t: Target = "u.platform_joints<=100um".parse().unwrap();
        assert_eq!((t.figure_text(), t.display_unit()), ("u.platform_joints", (1e3, "µm")));
        assert_eq!((t.group.map(ParameterGroup::range), t.limit), (Some(18..36), 0.1));
        let t: Target = "u.spindle_axis <= 20 urad".parse().unwrap();
        assert_eq!((t.figure_text(), t.display_unit()), ("u.spindle_axis", (1e6, "µrad")));
        assert!("u.spindle_axis<=100um".parse::<Target>().unwrap_err().to_string().contains("is an angle"));
        let e = "u.struts<=1mm".parse::<Target>().unwrap_err().to_string();
        assert_eq!(
            e,
            "target `u.struts<=1mm`: group `struts` is not one of base_joints, platform_joints, initial_lengths, spindle_nose, spindle_axis"
        );
        for (bad, says) in [
            ("circle_XY.G_cw.p95", "write FIGURE.STATISTIC<=VALUE"),
            ("circle_XY.G_cw.max<=1mm", "statistic `max`"),
            ("circle_XY.G_cw.p95<=abc um", "is not a number"),
            ("circle_XY.G_cw.p95<=10furlong", "unit `furlong`"),
            ("circle_XY.G_cw.p95<=10urad", "is a length"),
            ("circle_XY.G_cw.p95<=-1um", "must be positive"),
        ] {
            let e = bad.parse::<Target>().unwrap_err().to_string();
            assert!(e.starts_with(&format!("target `{bad}`: ")) && e.contains(says), "{bad}: {e}");
        }
    }

    #[test]
    fn specification_limits_read_without_a_statistic() {
        let l: Limit = "circle_XY.G_bidirectional<=150um".parse().unwrap();
        assert_eq!((l.figure.as_str(), l.limit), ("circle_XY.G_bidirectional", 0.15));
        let l: Limit = "x<=1.5e2um".parse().unwrap();
        assert_eq!((l.figure.as_str(), l.limit), ("x", 0.15), "exponent notation");
        let l: Limit = "pose_P1.AP_a_rad <= 200 urad".parse().unwrap();
        assert_eq!(l.limit, 200e-6);
        assert!("circle_XY.G_cw".parse::<Limit>().unwrap_err().contains("write FIGURE<=VALUE UNIT"));
        assert!("axis_X.A<=1urad".parse::<Limit>().unwrap_err().contains("is a length"));
        assert!("<=1mm".parse::<Limit>().unwrap_err().contains("no figure"));
        assert_eq!("x<=1e400um".parse::<Limit>().unwrap_err(), "--spec `x<=1e400um`: the limit is not finite");
        assert_eq!("x<=-1e400um".parse::<Limit>().unwrap_err(), "--spec `x<=-1e400um`: the limit is not finite");
        assert_eq!(
            "x<=0.15".parse::<Limit>().unwrap_err(),
            "--spec `x<=0.15`: no unit after the value: give a unit: um, mm, urad or rad"
        );
        assert!("axis_X.A<=0um".parse::<Limit>().unwrap_err().starts_with("--spec `axis_X.A<=0um`: "));
    }
}
