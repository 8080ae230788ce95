//! Checks of a configuration's numbers, shared by every stage's `validate()`: each names the
//! field (relative to the stage's own section) and quotes the value.
//!
//! ```
//! use habitbot::checks::{FieldProblem, positive};
//! assert!(positive("rate_hz", 5.0).is_ok());
//! let problem = positive("rate_hz", f64::NAN).unwrap_err();
//! assert_eq!(problem, FieldProblem::new("rate_hz", "must be > 0, got NaN"));
//! assert_eq!(problem.within("lidar").field, "lidar.rate_hz");
//! ```

/// A field of a configuration whose value cannot be used.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FieldProblem {
    /// The field, dotted (`controller.min_lookahead_m`).
    pub field: String,
    /// What is wrong, quoting the value.
    pub problem: String,
}

impl FieldProblem {
    /// A problem with `field`.
    pub fn new(field: &str, problem: impl Into<String>) -> Self {
        Self { field: field.to_string(), problem: problem.into() }
    }

    /// The same problem, its field inside `section`.
    #[must_use]
    pub fn within(self, section: &str) -> Self {
        Self { field: format!("{section}.{}", self.field), problem: self.problem }
    }
}

/// The value must be a number above 0 (not NaN, not infinite).
pub fn positive(field: &str, value: f64) -> Result<(), FieldProblem> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(FieldProblem::new(field, format!("must be > 0, got {value}")))
    }
}

/// The value must be a finite number, 0 or more.
pub fn non_negative(field: &str, value: f64) -> Result<(), FieldProblem> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(FieldProblem::new(field, format!("must be >= 0, got {value}")))
    }
}

/// The value must lie in `low ..= high`.
pub fn within(field: &str, value: f64, low: f64, high: f64) -> Result<(), FieldProblem> {
    if (low..=high).contains(&value) {
        Ok(())
    } else {
        Err(FieldProblem::new(field, format!("must be in {low}..{high}, got {value}")))
    }
}
