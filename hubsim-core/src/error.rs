//! The error type of the core library: one structured variant per kind of mistake, each naming
//! where (file, line, section, key or field) and what.

use thiserror::Error;

/// Everything that can go wrong while building models from parameters or parsing data.
///
/// Errors arise only when something is built or parsed; a model's per-step evaluation is
/// infallible.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum Error {
    /// A parameter is out of its physical or numerical range.
    #[error("parameter `{field}` = {}: {reason}", compact(*value))]
    InvalidParameter {
        /// The parameter's name as the user writes it.
        field: String,
        /// The offending value.
        value: f64,
        /// Why it is rejected.
        reason: String,
    },

    /// A setting that is not a number (a name, a choice, a combination of keys) is wrong; the
    /// message never shows a value that was not given.
    #[error("parameter `{field}`: {reason}")]
    InvalidSetting {
        /// The parameter's name as the user writes it.
        field: String,
        /// What is wrong and what is allowed.
        reason: String,
    },

    /// Measured data that a procedure cannot use, or a fit they do not determine.
    #[error("{what}: {reason}")]
    Data {
        /// The procedure or estimate (`inertia`, `coast-down log`, `align`).
        what: String,
        /// What is wrong with the data.
        reason: String,
    },

    /// A problem in a TYDEX / MF-Tyre property file (`.tir`).
    #[error("{file}:{line}: {location}: {reason}")]
    Tir {
        /// File name as given by the caller.
        file: String,
        /// 1-based line number (the section header's line when a key is missing).
        line: usize,
        /// `[SECTION] KEY`, `[SECTION]` or `syntax`.
        location: String,
        /// What is wrong.
        reason: String,
    },

    /// A hub stand whose loop is unstable where it was checked (see
    /// [`crate::analysis::stand_margin::check_stand`]).
    #[error("{reason}")]
    UnstableStand {
        /// Where and how, and what to check.
        reason: String,
    },
    /// A problem in a tire table (Fx over slip and load).
    #[error("tire table: {reason}")]
    Table {
        /// What is wrong.
        reason: String,
    },

    /// A problem in a drive-cycle file.
    #[error("{file}:{line}: {reason}")]
    Cycle {
        /// File name as given by the caller.
        file: String,
        /// 1-based line.
        line: usize,
        /// What is wrong.
        reason: String,
    },

    /// A cycle name that is not built in.
    #[error("unknown cycle `{name}` (built in: {known}; or give a CSV file)")]
    UnknownCycle {
        /// The name asked for.
        name: String,
        /// The built-in names.
        known: String,
    },

    /// A surface name that is not known.
    #[error("unknown surface `{name}` (known: {known})")]
    UnknownSurface {
        /// The name asked for.
        name: String,
        /// The known names, comma-separated.
        known: String,
    },
}

/// Result with the core [`enum@Error`].
pub type Result<T> = std::result::Result<T, Error>;

/// A number as an error message shows it: plain when that is short (`0.3`, `1450`, `-100`),
/// in exponent form when it is huge or tiny (`1e308`, `2.5e-9`), never 309 digits.
pub fn compact(value: f64) -> String {
    let a = value.abs();
    if value == 0.0 || !value.is_finite() || (1e-4..1e6).contains(&a) {
        format!("{value}")
    } else {
        format!("{value:e}")
    }
}

/// Checks that `value` is finite and inside `[min, max]` (in `unit`, empty for none); the
/// error names the field, the value, the range and the unit.
pub(crate) fn check_range_unit(
    field: &str,
    value: f64,
    min: f64,
    max: f64,
    unit: &str,
) -> Result<()> {
    let range = match unit {
        "" | "-" => format!("[{}, {}]", compact(min), compact(max)),
        u => format!("[{}, {}] {u}", compact(min), compact(max)),
    };
    if !value.is_finite() {
        return Err(Error::InvalidParameter {
            field: field.to_string(),
            value,
            reason: format!("must be a finite number in {range}"),
        });
    }
    if value < min || value > max {
        return Err(Error::InvalidParameter {
            field: field.to_string(),
            value,
            reason: format!("must lie in {range}"),
        });
    }
    Ok(())
}

/// Checks that `value` is finite and inside `[min, max]`; names the field otherwise.
pub(crate) fn check_range(field: &str, value: f64, min: f64, max: f64) -> Result<()> {
    if !value.is_finite() {
        return Err(Error::InvalidParameter {
            field: field.to_string(),
            value,
            reason: "must be a finite number".to_string(),
        });
    }
    if value < min || value > max {
        return Err(Error::InvalidParameter {
            field: field.to_string(),
            value,
            reason: format!("must lie in [{}, {}]", compact(min), compact(max)),
        });
    }
    Ok(())
}
/// Checks that `value` is finite and strictly positive.
pub(crate) fn check_positive(field: &str, value: f64) -> Result<()> {
    if !value.is_finite() || value <= 0.0 {
        return Err(Error::InvalidParameter {
            field: field.to_string(),
            value,
            reason: "must be a finite number greater than zero".to_string(),
        });
    }
    Ok(())
}

/// Checks that `value` is finite.
pub(crate) fn check_finite(field: &str, value: f64) -> Result<()> {
    check_range(field, value, f64::NEG_INFINITY, f64::INFINITY)
}
