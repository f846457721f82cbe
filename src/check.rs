//! Range checks for parameter structs: every model's `validate()` reports the
//! first offending key with what was expected, and the scene layer adds the
//! file and line.

use std::fmt;

/// A parameter value outside its allowed range.
#[derive(Clone, Debug, PartialEq)]
pub struct Invalid {
    /// Key relative to the model's table, e.g. `"alpha"` or `"tube.radius"`.
    pub key: String,
    /// What was found, formatted for a human.
    pub found: String,
    /// What was expected, e.g. `"a number > 0"`.
    pub expected: String,
}

impl Invalid {
    /// A new error for `key`.
    pub fn new(key: impl Into<String>, found: impl fmt::Display, expected: impl Into<String>) -> Self {
        Self { key: key.into(), found: found.to_string(), expected: expected.into() }
    }

    /// The same error with `prefix.` prepended to the key (for nested tables).
    pub fn within(mut self, prefix: &str) -> Self {
        if !prefix.is_empty() {
            self.key = format!("{prefix}.{}", self.key);
        }
        self
    }
}

impl fmt::Display for Invalid {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "`{}` = {}: expected {}", self.key, self.found, self.expected)
    }
}

impl std::error::Error for Invalid {}

/// A number as a person reads it: plain between 1e-4 and 1e6 (and 0),
/// scientific outside (`1e-14`, not `0.00000000000001`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let a = self.0.abs();
        if a == 0.0 || !a.is_finite() || (1e-4..1e6).contains(&a) {
            write!(f, "{}", self.0)
        } else {
            write!(f, "{:e}", self.0)
        }
    }
}

/// `v` must be finite and strictly positive.
pub fn positive(key: &str, v: f64) -> Result<(), Invalid> {
    if v.is_finite() && v > 0.0 { Ok(()) } else { Err(Invalid::new(key, Num(v), "a finite number > 0")) }
}

/// `v` must be finite and non-negative.
pub fn non_negative(key: &str, v: f64) -> Result<(), Invalid> {
    if v.is_finite() && v >= 0.0 { Ok(()) } else { Err(Invalid::new(key, Num(v), "a finite number >= 0")) }
}

/// `v` must be finite.
pub fn finite(key: &str, v: f64) -> Result<(), Invalid> {
    if v.is_finite() { Ok(()) } else { Err(Invalid::new(key, Num(v), "a finite number")) }
}

/// `v` must lie in the closed interval `[lo, hi]`.
pub fn in_range(key: &str, v: f64, lo: f64, hi: f64) -> Result<(), Invalid> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(Invalid::new(key, Num(v), format!("a number in [{}, {}]", Num(lo), Num(hi))))
    }
}

/// `v` must lie in the open interval `(lo, hi)`.
pub fn in_open_range(key: &str, v: f64, lo: f64, hi: f64) -> Result<(), Invalid> {
    if v.is_finite() && v > lo && v < hi {
        Ok(())
    } else {
        Err(Invalid::new(key, Num(v), format!("a number in ({}, {})", Num(lo), Num(hi))))
    }
}

/// An integer count in `[lo, hi]`.
pub fn count_in(key: &str, v: usize, lo: usize, hi: usize) -> Result<(), Invalid> {
    if (lo..=hi).contains(&v) { Ok(()) } else { Err(Invalid::new(key, v, format!("an integer in [{lo}, {hi}]"))) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_and_large_numbers_are_printed_in_scientific_notation() {
        let e = in_range("tol", 1e-300, 1e-14, 1.0).unwrap_err();
        assert_eq!(e.to_string(), "`tol` = 1e-300: expected a number in [1e-14, 1]");
        assert_eq!(Num(0.25).to_string(), "0.25");
        assert_eq!(Num(2.5e7).to_string(), "2.5e7");
        assert_eq!(Num(0.0).to_string(), "0");
        assert_eq!(positive("dt", -3.0).unwrap_err().found, "-3");
    }
}
