//! The target of a plan search: a statistic of an acceptance figure and its limit, written
//! `circle_XY.G_bidirectional.p95<=100um`, or the largest standard uncertainty of a parameter
//! group, `u.platform_joints<=100um` (docs/PLANNING.md).

use std::str::FromStr;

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

/// The parameter groups a target can name, with their parameters (`output::report::GROUPS`).
pub const GROUP_NAMES: [(&str, usize); 5] =
    [("base_joints", 0), ("platform_joints", 1), ("initial_lengths", 2), ("spindle_nose", 3), ("spindle_axis", 4)];

/// `figure.statistic <= limit`, or `u.group <= limit`.
#[derive(Clone, Debug, PartialEq)]
pub struct Target {
    /// The acceptance figure's name (`circle_XY.G_bidirectional`, `axis_X.A` …); empty for a
    /// parameter group's target.
    pub figure: String,
    /// For `u.GROUP`: the parameters of the group (indices into the 47), whose largest u is
    /// the target's value.
    pub group: Option<(String, std::ops::Range<usize>)>,
    /// The statistic.
    pub statistic: Statistic,
    /// The limit in the figure's unit (mm, or rad for names ending `_rad`).
    pub limit: f64,
    /// The text the user gave.
    pub text: String,
}

impl Target {
    /// The scale and unit the figure is printed in: µrad for an angle (a `_rad` figure or the
    /// spindle axis's u), µm for a length.
    #[must_use]
    pub fn display_unit(&self) -> (f64, &'static str) {
        let angular = self.figure.ends_with("_rad") || self.group.as_ref().is_some_and(|(g, _)| g == "spindle_axis");
        if angular { (1e6, "µrad") } else { (1e3, "µm") }
    }

    /// The figure as the user wrote it: the target without its limit.
    #[must_use]
    pub fn figure_text(&self) -> &str {
        self.text.split("<=").next().unwrap_or("").trim()
    }

    /// The statistic of `s`.
    #[must_use]
    pub fn of(&self, s: &crate::propagation::stats::Summary) -> f64 {
        match self.statistic {
            Statistic::P95 => s.p95,
            Statistic::Mean => s.mean,
            Statistic::U => s.std,
        }
    }
}

impl FromStr for Target {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, String> {
        let (lhs, rhs) = text.split_once("<=").ok_or_else(|| {
            format!(
                "target `{text}`: write FIGURE.STATISTIC<=VALUE UNIT, e.g. circle_XY.G_bidirectional.p95<=100um, or u.GROUP<=VALUE UNIT"
            )
        })?;
        if let Some(name) = lhs.trim().strip_prefix("u.") {
            return group_target(text, name, rhs);
        }
        let (figure, stat) = lhs
            .trim()
            .rsplit_once('.')
            .ok_or_else(|| format!("target `{text}`: the figure needs a statistic, .p95, .mean or .u"))?;
        let statistic = match stat {
            "p95" => Statistic::P95,
            "mean" => Statistic::Mean,
            "u" => Statistic::U,
            other => return Err(format!("target `{text}`: statistic `{other}` is not p95, mean or u")),
        };
        let limit = limit_of(text, figure, figure.ends_with("_rad"), rhs)?;
        Ok(Self { figure: figure.to_string(), group: None, statistic, limit, text: text.to_string() })
    }
}

/// `u.GROUP<=VALUE UNIT`.
fn group_target(text: &str, name: &str, rhs: &str) -> Result<Target, String> {
    let names: Vec<&str> = GROUP_NAMES.iter().map(|(n, _)| *n).collect();
    let (_, k) = GROUP_NAMES
        .iter()
        .find(|(n, _)| *n == name)
        .ok_or_else(|| format!("target `{text}`: group `{name}` is not one of {}", names.join(", ")))?;
    let (_, range) = crate::output::report::GROUPS.get(*k).cloned().ok_or("group")?;
    let limit = limit_of(text, name, name == "spindle_axis", rhs)?;
    Ok(Target {
        figure: String::new(),
        group: Some((name.to_string(), range)),
        statistic: Statistic::U,
        limit,
        text: text.to_string(),
    })
}

/// A specification limit on a figure itself, `FIGURE<=VALUE UNIT` (no statistic):
/// `circle_XY.G_bidirectional<=150um`, the form `hexcal verify --spec` takes.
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
            format!("specification `{text}`: write FIGURE<=VALUE UNIT, e.g. circle_XY.G_bidirectional<=150um")
        })?;
        let figure = lhs.trim();
        if figure.is_empty() {
            return Err(format!("specification `{text}`: no figure"));
        }
        let limit = limit_of(text, figure, figure.ends_with("_rad"), rhs)?;
        Ok(Self { figure: figure.to_string(), limit, text: text.to_string() })
    }
}

/// The limit `rhs` (a number and its unit) in mm or rad, checked against what `what` is.
fn limit_of(text: &str, what: &str, angular: bool, rhs: &str) -> Result<f64, String> {
    let rhs = rhs.trim();
    let split = rhs.find(|c: char| c.is_ascii_alphabetic() || c == 'µ').unwrap_or(rhs.len());
    let (number, unit) = rhs.split_at(split);
    let value: f64 =
        number.trim().parse().map_err(|_| format!("target `{text}`: `{}` is not a number", number.trim()))?;
    // Divided, not multiplied by 1e-3: 100 µm is then exactly the double nearest 0.1 mm.
    let per_unit = match unit.trim() {
        "um" | "µm" => 1e3,
        "mm" => 1.0,
        "urad" | "µrad" => 1e6,
        "rad" => 1.0,
        other => return Err(format!("target `{text}`: unit `{other}` is not um, mm, urad or rad")),
    };
    if angular != matches!(unit.trim(), "urad" | "µrad" | "rad") {
        let kind = if angular { "an angle" } else { "a length" };
        return Err(format!("target `{text}`: {what} is {kind}, not {}", unit.trim()));
    }
    if !(value.is_finite() && value > 0.0) {
        return Err(format!("target `{text}`: the limit must be positive"));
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
        let t: Target = "pose_P1.AP_a_rad.u <= 50 µrad".parse().unwrap();
        assert_eq!((t.statistic, t.limit), (Statistic::U, 50e-6));
        let t: Target = "u.platform_joints<=100um".parse().unwrap();
        assert_eq!((t.figure_text(), t.display_unit()), ("u.platform_joints", (1e3, "µm")));
        assert_eq!((t.group, t.limit), (Some(("platform_joints".to_string(), 18..36)), 0.1));
        let t: Target = "u.spindle_axis <= 20 urad".parse().unwrap();
        assert_eq!((t.figure_text(), t.display_unit()), ("u.spindle_axis", (1e6, "µrad")));
        assert!("u.spindle_axis<=100um".parse::<Target>().unwrap_err().contains("is an angle"));
        assert!("u.struts<=1mm".parse::<Target>().unwrap_err().contains("group `struts` is not one of"));
        for (bad, says) in [
            ("circle_XY.G_cw.p95", "write FIGURE.STATISTIC<=VALUE"),
            ("circle_XY.G_cw.max<=1mm", "statistic `max`"),
            ("circle_XY.G_cw.p95<=abc um", "is not a number"),
            ("circle_XY.G_cw.p95<=10furlong", "unit `furlong`"),
            ("circle_XY.G_cw.p95<=10urad", "is a length"),
            ("circle_XY.G_cw.p95<=-1um", "must be positive"),
        ] {
            let e = bad.parse::<Target>().unwrap_err();
            assert!(e.contains(says), "{bad}: {e}");
        }
    }

    #[test]
    fn specification_limits_read_without_a_statistic() {
        let l: Limit = "circle_XY.G_bidirectional<=150um".parse().unwrap();
        assert_eq!((l.figure.as_str(), l.limit), ("circle_XY.G_bidirectional", 0.15));
        let l: Limit = "pose_P1.AP_a_rad <= 200 urad".parse().unwrap();
        assert_eq!(l.limit, 200e-6);
        assert!("circle_XY.G_cw".parse::<Limit>().unwrap_err().contains("write FIGURE<=VALUE UNIT"));
        assert!("axis_X.A<=1urad".parse::<Limit>().unwrap_err().contains("is a length"));
        assert!("<=1mm".parse::<Limit>().unwrap_err().contains("no figure"));
    }
}
