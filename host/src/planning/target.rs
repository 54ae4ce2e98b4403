//! The target of a plan search: a statistic of an acceptance figure and its limit, written
//! `circle_XY.G_bidirectional.p95<=100um` (docs/PLANNING.md).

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

/// `figure.statistic <= limit`.
#[derive(Clone, Debug, PartialEq)]
pub struct Target {
    /// The acceptance figure's name (`circle_XY.G_bidirectional`, `axis_X.A` …).
    pub figure: String,
    /// The statistic.
    pub statistic: Statistic,
    /// The limit in the figure's unit (mm, or rad for names ending `_rad`).
    pub limit: f64,
    /// The text the user gave.
    pub text: String,
}

impl Target {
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
            format!("target `{text}`: write FIGURE.STATISTIC<=VALUE UNIT, e.g. circle_XY.G_bidirectional.p95<=100um")
        })?;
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
        let angular = figure.ends_with("_rad");
        if angular != matches!(unit.trim(), "urad" | "µrad" | "rad") {
            return Err(format!(
                "target `{text}`: {figure} is {}, not {}",
                if angular { "an angle" } else { "a length" },
                unit.trim()
            ));
        }
        if !(value.is_finite() && value > 0.0) {
            return Err(format!("target `{text}`: the limit must be positive"));
        }
        Ok(Self { figure: figure.to_string(), statistic, limit: value / per_unit, text: text.to_string() })
    }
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
}
