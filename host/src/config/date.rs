//! Calendar dates as the certificate and the measurement file state them: ISO 8601's
//! extended calendar form `YYYY-MM-DD` (ISO 8601-1 §5.2.2.1), which also sorts as text.

/// Checks that `text` is a calendar date `YYYY-MM-DD` (years 1900–2999, a month 01–12, a day
/// that month has).
///
/// # Errors
/// What is wrong with it, as a sentence to follow the value in a message.
pub fn check_date(text: &str) -> Result<(), &'static str> {
    const FORM: &str = "not a date YYYY-MM-DD (ISO 8601)";
    let b = text.as_bytes();
    if b.len() != 10 || b[4] != b'-' || b[7] != b'-' {
        return Err(FORM);
    }
    let number = |range: std::ops::Range<usize>| -> Result<u32, &'static str> {
        let part = text.get(range).ok_or(FORM)?;
        if !part.bytes().all(|c| c.is_ascii_digit()) {
            return Err(FORM);
        }
        part.parse().map_err(|_| FORM)
    };
    let (year, month, day) = (number(0..4)?, number(5..7)?, number(8..10)?);
    if !(1900..=2999).contains(&year) {
        return Err("a year outside 1900–2999");
    }
    let leap = (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
    let days = match month {
        1 | 3 | 5 | 7 | 8 | 10 | 12 => 31,
        4 | 6 | 9 | 11 => 30,
        2 if leap => 29,
        2 => 28,
        _ => return Err("a month outside 01–12"),
    };
    if !(1..=days).contains(&day) {
        return Err("a day that month does not have");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn calendar_dates_are_checked_to_the_day() {
        assert_eq!(check_date("2026-12-17"), Ok(()));
        assert_eq!(check_date("2024-02-29"), Ok(()));
        assert_eq!(check_date("2000-02-29"), Ok(()));
        assert_eq!(check_date("1900-02-29"), Err("a day that month does not have"));
        assert_eq!(check_date("2026-02-29"), Err("a day that month does not have"));
        assert_eq!(check_date("2026-04-31"), Err("a day that month does not have"));
        assert_eq!(check_date("2026-13-01"), Err("a month outside 01–12"));
        assert_eq!(check_date("2026-00-10"), Err("a month outside 01–12"));
        assert_eq!(check_date("1850-01-01"), Err("a year outside 1900–2999"));
        for bad in ["17.12.2026", "2026-1-17", "2026-12-17T10:00", "2026-+1-17", "", "2026–12–17"] {
            assert_eq!(check_date(bad), Err("not a date YYYY-MM-DD (ISO 8601)"), "{bad}");
        }
    }
}
