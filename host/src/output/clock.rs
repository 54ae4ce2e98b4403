//! Dates for the outputs that carry one (the report, the LinuxCNC export), from the system
//! clock, without a date crate: the civil calendar of a day count (Howard Hinnant's
//! days-to-civil algorithm, proleptic Gregorian).

/// The seconds since 1970-01-01 00:00 UTC now (0 if the clock is before it).
#[must_use]
pub fn now_s() -> u64 {
    std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_secs())
}

/// (year, month, day) of the UTC day `seconds` since 1970 falls in.
#[must_use]
pub fn civil_date(seconds: u64) -> (i64, i64, i64) {
    let z = (seconds / 86_400) as i64 + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1_460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    (yoe + era * 400 + i64::from(month <= 2), month, day)
}

/// `YYYY-MM-DD` of `seconds` since 1970.
#[must_use]
pub fn date(seconds: u64) -> String {
    let (y, m, d) = civil_date(seconds);
    format!("{y:04}-{m:02}-{d:02}")
}

/// `YYYY-MM-DD HH:MM UTC` of `seconds` since 1970.
#[must_use]
pub fn utc_minutes(seconds: u64) -> String {
    let rem = seconds % 86_400;
    format!("{} {:02}:{:02} UTC", date(seconds), rem / 3600, rem % 3600 / 60)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dates_of_known_instants() {
        assert_eq!(utc_minutes(0), "1970-01-01 00:00 UTC");
        assert_eq!(date(951_782_400), "2000-02-29");
        assert_eq!(utc_minutes(1_797_379_200 + 3_723), "2026-12-16 01:02 UTC");
        assert_eq!(date(4_107_542_400), "2100-03-01");
    }
}
