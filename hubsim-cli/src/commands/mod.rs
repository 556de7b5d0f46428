//! The `hubsim` subcommands, one module each.

pub mod align;
pub mod analyze;
pub mod coastdown;
pub mod compare;
pub mod cycle;
pub mod identify;
pub mod loadset;
pub mod run;
pub mod surface;
pub mod tire;

/// clap value parser: a finite number (NaN and infinities are bad input).
pub fn finite_f64(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(format!("`{s}` is not a finite number")),
        Err(_) => Err(format!("`{s}` is not a number")),
    }
}

/// clap value parser: a finite number ≥ 0.
pub fn non_negative_f64(s: &str) -> Result<f64, String> {
    let v = finite_f64(s)?;
    if v < 0.0 {
        return Err(format!("`{s}` must not be negative"));
    }
    Ok(v)
}

/// clap value parser: a finite number > 0.
pub fn positive_f64(s: &str) -> Result<f64, String> {
    let v = finite_f64(s)?;
    if v <= 0.0 {
        return Err(format!("`{s}` must be greater than zero"));
    }
    Ok(v)
}

/// Prints JSON to stdout.
pub fn print_json(value: &serde_json::Value) -> anyhow::Result<()> {
    println!("{}", serde_json::to_string_pretty(value)?);
    Ok(())
}
