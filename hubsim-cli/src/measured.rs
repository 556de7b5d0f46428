//! Measured data in: a CSV log (or the simulator's own `timeseries.csv`) with the columns named
//! on the command line or in a small TOML file (`--columns FILE`), each optionally with a unit
//! (`v:km/h`, `n_fl:rpm`, `t:ms`), converted to SI once.
//!
//! What real logs contain and how it is met: lines before the header (the header is the first
//! line that has the time column), `;` or tab as the separator, NaN, `-` or empty cells (the
//! sample is left out of that signal only), repeated time stamps (the first is kept), time
//! stamps out of order (sorted), and signals sampled at different rates in one file (each
//! signal keeps its own valid samples and is interpolated onto the time base the procedure
//! uses). Each of these is counted and reported, never silently.

use anyhow::{anyhow, bail, Context, Result};
use serde::Deserialize;
use std::path::Path;

/// A unit a column may be given in, with its factor (and offset) to SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unit {
    factor: f64,
    offset: f64,
    /// How it is written.
    pub name: &'static str,
}

const UNITS: [(&str, f64, f64); 17] = [
    ("s", 1.0, 0.0),
    ("ms", 1e-3, 0.0),
    ("m/s", 1.0, 0.0),
    ("km/h", 1.0 / 3.6, 0.0),
    ("mph", 0.44704, 0.0),
    ("rad/s", 1.0, 0.0),
    ("rpm", std::f64::consts::PI / 30.0, 0.0),
    ("rev/s", 2.0 * std::f64::consts::PI, 0.0),
    ("N", 1.0, 0.0),
    ("kN", 1e3, 0.0),
    ("Nm", 1.0, 0.0),
    ("N·m", 1.0, 0.0),
    ("m", 1.0, 0.0),
    ("mm", 1e-3, 0.0),
    ("K", 1.0, 0.0),
    ("degC", 1.0, 273.15),
    ("°C", 1.0, 273.15),
];

impl Unit {
    /// The SI value of `x` given in this unit.
    pub fn to_si(self, x: f64) -> f64 {
        x * self.factor + self.offset
    }

    fn parse(s: &str) -> Result<Unit> {
        UNITS
            .iter()
            .find(|(n, _, _)| *n == s)
            .map(|&(name, factor, offset)| Unit {
                factor,
                offset,
                name,
            })
            .ok_or_else(|| {
                anyhow!(
                    "unknown unit `{s}`; known: {}",
                    UNITS.iter().map(|u| u.0).collect::<Vec<_>>().join(", ")
                )
            })
    }
}

/// A column and its unit.
#[derive(Debug, Clone, PartialEq)]
pub struct ColumnSpec {
    /// The header name.
    pub name: String,
    /// Its unit (`None`: already SI for what it is, or as the role's default).
    pub unit: Option<Unit>,
}

impl ColumnSpec {
    /// Parses `NAME` or `NAME:UNIT`.
    pub fn parse(s: &str) -> Result<ColumnSpec> {
        let (name, unit) = match s.rsplit_once(':') {
            Some((n, u)) => (n.trim(), Some(Unit::parse(u.trim())?)),
            None => (s.trim(), None),
        };
        if name.is_empty() {
            bail!("empty column name in `{s}`");
        }
        Ok(ColumnSpec {
            name: name.to_string(),
            unit,
        })
    }
}

/// The column mapping as written in a `--columns` TOML file (each value `NAME` or
/// `NAME:UNIT`).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ColumnsFile {
    /// Time.
    pub time: Option<String>,
    /// Vehicle or ground speed.
    pub speed: Option<String>,
    /// Wheel speeds, one per wheel.
    #[serde(default)]
    pub wheel_speed: Vec<String>,
    /// Hub torque.
    #[serde(default)]
    pub torque: Vec<String>,
    /// Longitudinal force.
    pub force: Option<String>,
    /// Normal load.
    pub normal_load: Option<String>,
    /// Temperature.
    pub temperature: Option<String>,
    /// Run name (coast-down).
    pub run: Option<String>,
    /// Direction (coast-down).
    pub direction: Option<String>,
}

impl ColumnsFile {
    /// Reads a `--columns` file.
    pub fn read(path: &Path) -> Result<ColumnsFile> {
        let text = crate::tire_file::read_text(path)?;
        toml::from_str(&text).map_err(|e| {
            anyhow!(
                "{}: not a valid column mapping: {}",
                path.display(),
                e.message()
            )
        })
    }
}

/// One signal: its valid samples.
#[derive(Debug, Clone, PartialEq)]
pub struct Signal {
    /// `NAME` as in the file (for messages).
    pub name: String,
    /// Time stamps \[s\], increasing, unique.
    pub t: Vec<f64>,
    /// Values in SI.
    pub x: Vec<f64>,
}

impl Signal {
    /// The value at each of `times` (linear interpolation; NaN outside the signal's span).
    pub fn at(&self, times: &[f64]) -> Vec<f64> {
        times
            .iter()
            .map(|&t| {
                if self.t.is_empty() || t < self.t[0] || t > self.t[self.t.len() - 1] {
                    f64::NAN
                } else {
                    hubsim_core::procedures::align::interpolate(&self.t, &self.x, t)
                }
            })
            .collect()
    }
}

/// A log read from a file: named signals on their own time stamps, plus the text columns
/// asked for.
#[derive(Debug, Clone)]
pub struct Log {
    /// The file, for messages.
    pub source: String,
    /// Signals by the spec they were asked as.
    pub signals: Vec<Signal>,
    /// Text columns (run, direction) per row, with the row's time.
    pub text: Vec<(String, Vec<(f64, String)>)>,
    /// What was left out or repaired, for the user.
    pub notes: Vec<String>,
}

impl Log {
    /// The signal asked as `name`.
    pub fn signal(&self, name: &str) -> Result<&Signal> {
        self.signals
            .iter()
            .find(|s| s.name == name)
            .ok_or_else(|| anyhow!("{}: no signal `{name}`", self.source))
    }
}

fn split_line(line: &str, sep: char) -> Vec<&str> {
    line.split(sep)
        .map(|c| c.trim().trim_matches('"'))
        .collect()
}

/// Reads `path`: the time column `time`, the numeric columns `numeric` (each with its unit;
/// `default_units[i]` when none is given) and the text columns `text`. Needs at least
/// `min_points` valid samples per numeric signal.
pub fn read_log(
    path: &Path,
    time: &ColumnSpec,
    numeric: &[(ColumnSpec, Unit)],
    text: &[String],
    min_points: usize,
) -> Result<Log> {
    let source = path.display().to_string();
    let raw = crate::tire_file::read_text(path)?;
    let lines: Vec<&str> = raw.lines().collect();
    // The header: the first line that has the time column, with `,`, `;` or tab.
    let mut header = None;
    for (i, line) in lines.iter().enumerate() {
        for sep in [',', ';', '\t'] {
            let cells = split_line(line, sep);
            if cells.len() > 1 && cells.contains(&time.name.as_str()) {
                header = Some((i, sep, cells));
                break;
            }
        }
        if header.is_some() {
            break;
        }
    }
    let Some((header_line, sep, names)) = header else {
        bail!(
            "{source}: no header line with the time column `{}` (looked for `,`, `;` and tab separated headers)",
            time.name
        );
    };
    let index = |name: &str| -> Result<usize> {
        names.iter().position(|n| *n == name).ok_or_else(|| {
            anyhow!(
                "{source}:{}: missing column `{name}`; the header has: {}",
                header_line + 1,
                names.join(", ")
            )
        })
    };
    let it = index(&time.name)?;
    let numeric_idx: Vec<usize> = numeric
        .iter()
        .map(|(c, _)| index(&c.name))
        .collect::<Result<_>>()?;
    let text_idx: Vec<usize> = text.iter().map(|n| index(n)).collect::<Result<_>>()?;
    let time_unit = time.unit.unwrap_or(Unit {
        factor: 1.0,
        offset: 0.0,
        name: "s",
    });
    let mut rows: Vec<(f64, usize)> = Vec::new(); // (time, line index)
    let mut bad_time = 0;
    for (k, line) in lines.iter().enumerate().skip(header_line + 1) {
        if line.trim().is_empty() || line.trim_start().starts_with('#') {
            continue;
        }
        let cells = split_line(line, sep);
        match cells.get(it).and_then(|c| c.parse::<f64>().ok()) {
            Some(t) if t.is_finite() => rows.push((time_unit.to_si(t), k)),
            _ => bad_time += 1,
        }
    }
    let mut notes = Vec::new();
    if bad_time > 0 {
        notes.push(format!(
            "{bad_time} row(s) without a valid time stamp left out"
        ));
    }
    // Time order, then one row per time stamp.
    let unsorted = rows.windows(2).filter(|w| w[1].0 < w[0].0).count();
    if unsorted > 0 {
        notes.push(format!("{unsorted} time stamp(s) out of order: sorted"));
    }
    rows.sort_by(|a, b| a.0.total_cmp(&b.0));
    let before = rows.len();
    rows.dedup_by(|b, a| a.0 == b.0);
    if rows.len() < before {
        notes.push(format!(
            "{} repeated time stamp(s): the first row of each kept",
            before - rows.len()
        ));
    }
    let mut signals = Vec::new();
    for ((spec, default_unit), &col) in numeric.iter().zip(&numeric_idx) {
        let unit = spec.unit.unwrap_or(*default_unit);
        let (mut t, mut x) = (Vec::new(), Vec::new());
        let mut missing = 0;
        for &(time, k) in &rows {
            let cells = split_line(lines[k], sep);
            match cells.get(col).and_then(|c| c.parse::<f64>().ok()) {
                Some(v) if v.is_finite() => {
                    t.push(time);
                    x.push(unit.to_si(v));
                }
                _ => missing += 1,
            }
        }
        if missing > 0 {
            notes.push(format!(
                "`{}`: {missing} empty or non-numeric cell(s) left out",
                spec.name
            ));
        }
        if t.len() < min_points {
            bail!(
                "{source}: column `{}` has {} valid sample(s); at least {min_points} are needed",
                spec.name,
                t.len()
            );
        }
        signals.push(Signal {
            name: spec.name.clone(),
            t,
            x,
        });
    }
    let texts = text
        .iter()
        .zip(&text_idx)
        .map(|(name, &col)| {
            let values = rows
                .iter()
                .filter_map(|&(time, k)| {
                    split_line(lines[k], sep)
                        .get(col)
                        .filter(|c| !c.is_empty())
                        .map(|c| (time, c.to_string()))
                })
                .collect();
            (name.clone(), values)
        })
        .collect();
    Ok(Log {
        source,
        signals,
        text: texts,
        notes,
    })
}

/// The SI unit of a role when the column gives none.
pub fn si(name: &'static str) -> Unit {
    Unit {
        factor: 1.0,
        offset: 0.0,
        name,
    }
}

/// Parses a list of `--wheel-speed` style specs, with a message naming the option.
pub fn specs(option: &str, values: &[String]) -> Result<Vec<ColumnSpec>> {
    values
        .iter()
        .map(|v| ColumnSpec::parse(v).with_context(|| format!("--{option} {v}")))
        .collect()
}

/// Prints the log's notes as warnings on stderr.
pub fn warn_notes(log: &Log) {
    for n in &log.notes {
        eprintln!("warning: {}: {n}", log.source);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_and_specs() {
        let c = ColumnSpec::parse("v:km/h").expect("spec");
        assert_eq!(c.name, "v");
        assert!((c.unit.expect("unit").to_si(36.0) - 10.0).abs() < 1e-12);
        let c = ColumnSpec::parse("n_fl:rpm").expect("spec");
        assert!((c.unit.expect("unit").to_si(60.0) - 2.0 * std::f64::consts::PI).abs() < 1e-12);
        assert!(ColumnSpec::parse("x:furlongs").is_err());
        assert!(ColumnSpec::parse(":rpm").is_err());
        let c = ColumnSpec::parse("T:°C").expect("spec");
        assert!((c.unit.expect("unit").to_si(20.0) - 293.15).abs() < 1e-12);
    }
}
