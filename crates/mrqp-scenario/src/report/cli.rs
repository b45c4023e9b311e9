//! What the project's command lines (`mrqp` and `cargo xtask`) print and accept alike: an error with its
//! causes on one line, each said once ([`error_chain`]), and numbers bounded to a range that the message
//! states ([`Range`]).

use std::error::Error;
use std::fmt;

/// `e` and its causes on one line, `outer: cause: root cause`, leaving out a cause whose text the previous
/// one already contains (an error that prints its source, e.g. `cannot read f: No such file or directory
/// (os error 2)`, then that source itself).
///
/// ```
/// # use mrqp_scenario::report::{ReportError, error_chain};
/// let e = ReportError::Io {
///     action: "cannot read",
///     path: "take.mvnx".into(),
///     source: std::io::Error::new(std::io::ErrorKind::NotFound, "no such file"),
///     hint: "check the path",
/// };
/// // The I/O error is the source of `e` and is already in its text: said once.
/// assert_eq!(error_chain(&e), "cannot read take.mvnx: no such file (hint: check the path)");
/// ```
///
/// For an `anyhow::Error` `e`, pass `e.as_ref()`.
pub fn error_chain(e: &(dyn Error + 'static)) -> String {
    let mut line = e.to_string();
    let mut last = line.clone();
    let mut cause = e.source();
    while let Some(c) = cause {
        let text = c.to_string();
        if !text.is_empty() && !last.contains(&text) {
            line.push_str(": ");
            line.push_str(&text);
            last = text;
        }
        cause = c.source();
    }
    line
}

/// An interval of accepted values for a numeric option, with its unit, e.g. `(0, 10000] Hz`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    /// Lower end.
    pub min: f64,
    /// Whether `min` itself is accepted.
    pub min_included: bool,
    /// Upper end.
    pub max: f64,
    /// Whether `max` itself is accepted.
    pub max_included: bool,
    /// Unit printed after the interval (`"Hz"`, `"m"`, ...; empty for a pure number).
    pub unit: &'static str,
}

impl Range {
    /// `[min, max]`.
    pub const fn closed(min: f64, max: f64, unit: &'static str) -> Self {
        Self {
            min,
            min_included: true,
            max,
            max_included: true,
            unit,
        }
    }

    /// `(min, max]`.
    pub const fn above(min: f64, max: f64, unit: &'static str) -> Self {
        Self {
            min,
            min_included: false,
            max,
            max_included: true,
            unit,
        }
    }

    /// Whether `x` is in the interval (NaN never is).
    pub fn contains(&self, x: f64) -> bool {
        let lo = if self.min_included {
            x >= self.min
        } else {
            x > self.min
        };
        let hi = if self.max_included {
            x <= self.max
        } else {
            x < self.max
        };
        lo && hi
    }

    /// Parses `text` as a number in the interval; the error says the interval (for a command-line
    /// parser, which names the option and the value given).
    pub fn parse(&self, text: &str) -> Result<f64, String> {
        match text.trim().parse::<f64>() {
            Ok(x) if self.contains(x) => Ok(x),
            Ok(_) => Err(format!("must be in {self}")),
            Err(_) => Err(format!("not a number; give one in {self}")),
        }
    }

    /// Checks `x`, given for the option `flag`: the error reads `--rate must be in (0, 10000] Hz, got 1e9`.
    pub fn check(&self, flag: &str, x: f64) -> Result<f64, String> {
        if self.contains(x) {
            Ok(x)
        } else {
            Err(format!("{flag} must be in {self}, got {}", short(x)))
        }
    }
}

/// `x` as written by hand: plain for ordinary magnitudes, with an exponent for very large or small ones
/// (`1e9`, not `1000000000`).
fn short(x: f64) -> String {
    let a = x.abs();
    if a != 0.0 && a.is_finite() && !(1e-4..1e6).contains(&a) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

impl fmt::Display for Range {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}{}, {}{}",
            if self.min_included { '[' } else { '(' },
            self.min,
            self.max,
            if self.max_included { ']' } else { ')' }
        )?;
        if !self.unit.is_empty() {
            write!(f, " {}", self.unit)?;
        }
        Ok(())
    }
}
