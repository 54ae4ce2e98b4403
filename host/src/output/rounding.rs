//! Results rounded as GUM 7.2.6 and GUM S1 §9 ask: the standard uncertainty to two
//! significant digits, the value and the ends of its coverage interval to the same decimal
//! place. Only what is printed or typeset is rounded; the CSV and JSON files keep full
//! precision.

/// Significant digits of a stated standard uncertainty.
pub const U_DIGITS: u32 = 2;

/// The number of decimals at which `u` shows `digits` significant digits (negative: rounded
/// to tens, hundreds …), after rounding: 0.0996 with two digits is 0.10 (two decimals), not
/// 0.100. `None` for a u that is zero, negative or not finite.
#[must_use]
pub fn decimals(u: f64, digits: u32) -> Option<i32> {
    if !u.is_finite() || u <= 0.0 || digits == 0 {
        return None;
    }
    let mut d = digits as i32 - 1 - u.log10().floor() as i32;
    // The rounded u may gain a digit (0.0996 → 0.100): one decimal fewer then.
    if round_to(u, d) >= 10f64.powi(digits as i32 - d) {
        d -= 1;
    }
    Some(d)
}

/// `x` rounded half away from zero to `d` decimals (`d` < 0 rounds to 10^−d).
#[must_use]
pub fn round_to(x: f64, d: i32) -> f64 {
    if d >= 0 {
        let s = 10f64.powi(d);
        (x * s).round() / s
    } else {
        let s = 10f64.powi(-d);
        (x / s).round() * s
    }
}

/// `x` rounded to `d` decimals and written with exactly max(d, 0) of them.
#[must_use]
pub fn fixed(x: f64, d: i32) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    let r = round_to(x, d);
    // −0 prints as 0: a rounded value carries no sign of its own.
    let r = if r == 0.0 { 0.0 } else { r };
    format!("{r:.prec$}", prec = d.max(0) as usize)
}

/// A value stated with its standard uncertainty, both as text at the uncertainty's decimal
/// place.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Stated {
    /// The value, rounded to u's decimal place.
    pub value: String,
    /// u to [`U_DIGITS`] significant digits.
    pub u: String,
    /// The decimals both carry (the interval ends are rounded to it too).
    pub decimals: i32,
}

/// `value` and `u` in one unit, rounded together ([`U_DIGITS`] digits of u). A u of zero or
/// one that is not finite leaves the decimals at `fallback`.
#[must_use]
pub fn stated(value: f64, u: f64, fallback: i32) -> Stated {
    let d = decimals(u, U_DIGITS).unwrap_or(fallback);
    Stated { value: fixed(value, d), u: fixed(u, d), decimals: d }
}

/// "[low, high]" rounded to `d` decimals.
#[must_use]
pub fn interval(low: f64, high: f64, d: i32) -> String {
    format!("[{}, {}]", fixed(low, d), fixed(high, d))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_significant_digits_of_u_set_the_decimal_place() {
        // u = 124.00 µm: 120 µm, the value to tens.
        let s = stated(416.77, 124.0, 2);
        assert_eq!((s.value.as_str(), s.u.as_str(), s.decimals), ("420", "120", -1));
        // u = 0.0123 mm: 0.012, three decimals.
        let s = stated(689.782_196_5, 0.0123, 6);
        assert_eq!((s.value.as_str(), s.u.as_str()), ("689.782", "0.012"));
        // u = 14.06 µm: 14 µm.
        assert_eq!(stated(0.09, 14.06, 2).u, "14");
    }

    #[test]
    fn a_u_that_rounds_up_a_decade_keeps_two_digits() {
        assert_eq!(decimals(0.0996, 2), Some(2));
        assert_eq!(stated(1.23456, 0.0996, 6).u, "0.10");
        assert_eq!(stated(5.0, 99.7, 2).u, "100");
        assert_eq!(decimals(99.7, 2), Some(-1));
    }

    #[test]
    fn interval_ends_take_the_value_s_decimal_place() {
        let s = stated(689.782_197, 0.124_04, 6);
        assert_eq!(s.decimals, 2);
        assert_eq!(interval(689.538_103, 690.025_397, s.decimals), "[689.54, 690.03]");
    }

    #[test]
    fn zero_and_non_finite_u_fall_back() {
        assert_eq!(decimals(0.0, 2), None);
        assert_eq!(decimals(f64::NAN, 2), None);
        assert_eq!(stated(1.5, 0.0, 1).value, "1.5");
        assert_eq!(fixed(-0.0001, 2), "0.00");
        assert_eq!(fixed(f64::NAN, 2), "NaN");
    }
}
