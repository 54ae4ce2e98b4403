//! Fixed-length arrays in the machine file, read at their exact length.
//!
//! serde reads a TOML array into `[T; N]` from its first N values and ignores the rest, so a
//! file listing seven base-joint angles would silently lose one. These readers refuse any
//! other length, and toml names the key and line.

use serde::de::{Deserialize, Deserializer, Error};

/// Reads exactly `N` values.
///
/// # Errors
/// The deserializer's error for an array of another length (`invalid length 7, expected an
/// array of exactly 6 values`).
pub fn array<'de, D, T, const N: usize>(d: D) -> Result<[T; N], D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de>,
{
    let values: Vec<T> = Vec::deserialize(d)?;
    let len = values.len();
    values.try_into().map_err(|_| D::Error::invalid_length(len, &Expected(N)))
}

/// Reads exactly `N` rows of exactly `M` values each.
///
/// # Errors
/// As [`array`], for the outer array or any row.
pub fn rows<'de, D, const N: usize, const M: usize>(d: D) -> Result<[[f64; M]; N], D::Error>
where
    D: Deserializer<'de>,
{
    let rows: Vec<Vec<f64>> = Vec::deserialize(d)?;
    let len = rows.len();
    let mut out = [[0.0; M]; N];
    if len != N {
        return Err(D::Error::invalid_length(len, &Expected(N)));
    }
    for (slot, row) in out.iter_mut().zip(rows) {
        let row_len = row.len();
        *slot = row.try_into().map_err(|_| D::Error::invalid_length(row_len, &Expected(M)))?;
    }
    Ok(out)
}

struct Expected(usize);

impl serde::de::Expected for Expected {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "an array of exactly {} values", self.0)
    }
}
