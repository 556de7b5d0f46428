//! `hubsim compare`: the same scenario on several mountings, side by side (issue 4): wheel work,
//! distance, slip loss, engine operating points, the driveline mode, with the differences to the
//! first stand named (the reference) and overlay plots.

use anyhow::{bail, Context, Result};
use clap::Args;
use hubsim_core::run::{RunResult, Sample};
use hubsim_core::scenario::Stand;
use serde_json::json;
use std::path::PathBuf;

use super::print_json;
use super::run::{series, setup, warn_limit_events, Overrides};
use crate::plot::{write_svg, LinePlot};
use crate::scenario_file::load_scenario;

/// Arguments of `compare`.
#[derive(Args)]
pub struct CompareArgs {
    /// Scenario file (default: the built-in WLTC class 3b with the reference vehicle).
    scenario: Option<PathBuf>,
    /// The mountings, comma-separated; the first is the reference the others are compared to.
    #[arg(long, default_value = "road,roller,hub", value_delimiter = ',')]
    stands: Vec<String>,
    /// Override a scenario value (repeatable), as for `run`.
    #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
    sets: Vec<String>,
    /// Directory for compare.json and the overlay plots.
    #[arg(long, default_value = "out/compare")]
    out: PathBuf,
    /// Print the comparison as JSON on stdout.
    #[arg(long)]
    json: bool,
}

/// The figures compared for one stand.
struct Figures {
    stand: Stand,
    result: RunResult,
    engine_positive_j: f64,
    mean_engine_rpm: f64,
    mean_engine_torque_nm: f64,
}

fn figures(stand: Stand, result: RunResult, dt_out_s: f64) -> Figures {
    let s = &result.samples;
    let n = s.len().max(1) as f64;
    let engine_positive_j = s
        .iter()
        .map(|x| {
            (x.engine_torque_nm * x.engine_rpm * std::f64::consts::PI / 30.0).max(0.0) * dt_out_s
        })
        .sum();
    Figures {
        stand,
        engine_positive_j,
        mean_engine_rpm: s.iter().map(|x| x.engine_rpm).sum::<f64>() / n,
        mean_engine_torque_nm: s.iter().map(|x| x.engine_torque_nm).sum::<f64>() / n,
        result,
    }
}

/// An overlay plot: file name, what, y label, the signal.
type Overlay = (&'static str, &'static str, &'static str, fn(&Sample) -> f64);

/// RMS of the difference of a signal between two runs, over their common samples.
fn rms_difference(a: &[Sample], b: &[Sample], f: impl Fn(&Sample) -> f64) -> f64 {
    let n = a.len().min(b.len());
    if n == 0 {
        return 0.0;
    }
    let sum: f64 = a[..n]
        .iter()
        .zip(&b[..n])
        .map(|(x, y)| (f(x) - f(y)).powi(2))
        .sum();
    (sum / n as f64).sqrt()
}

fn pct(x: f64, reference: f64) -> f64 {
    if reference.abs() > 0.0 {
        100.0 * (x - reference) / reference
    } else {
        0.0
    }
}

/// Runs `hubsim compare`.
pub fn run(a: CompareArgs) -> Result<()> {
    let mut stands = Vec::new();
    for name in &a.stands {
        let stand = Stand::parse(name).map_err(|e| anyhow::anyhow!("--stands: {e}"))?;
        if stands.contains(&stand) {
            bail!("--stands: `{name}` is given twice");
        }
        stands.push(stand);
    }
    if stands.len() < 2 {
        bail!("--stands: give at least two mountings to compare, e.g. road,hub");
    }
    let scenario = load_scenario(a.scenario.as_deref(), &a.sets)?;
    let mut setups = Vec::new();
    for &stand in &stands {
        let overrides = Overrides {
            stand: Some(stand),
            ..Overrides::default()
        };
        setups.push(
            setup(&scenario, a.scenario.as_deref(), &overrides)
                .with_context(|| format!("on the {}", stand.name()))?,
        );
    }
    // The runs are independent: one thread each.
    let results: Vec<RunResult> = std::thread::scope(|scope| {
        let handles: Vec<_> = setups.iter().map(|s| scope.spawn(|| s.run())).collect();
        handles
            .into_iter()
            .map(|h| h.join().map_err(|_| anyhow::anyhow!("a run panicked")))
            .collect::<Result<Vec<_>>>()
    })?;
    let dt_out = setups[0].settings.output_interval_s;
    let all: Vec<Figures> = stands
        .iter()
        .zip(results)
        .map(|(&st, r)| figures(st, r, dt_out))
        .collect();
    let reference = &all[0];
    let title = scenario
        .params
        .name
        .clone()
        .unwrap_or_else(|| "compare".into());

    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("cannot create {}", a.out.display()))?;
    let mut plots = Vec::new();
    let overlays: [Overlay; 4] = [
        ("speed.svg", "vehicle speed", "speed [km/h]", |x| x.v_kmh),
        (
            "engine_speed.svg",
            "engine speed",
            "engine speed [rpm]",
            |x| x.engine_rpm,
        ),
        (
            "engine_torque.svg",
            "engine torque",
            "engine torque [N·m]",
            |x| x.engine_torque_nm,
        ),
        (
            "hub_torque_fl.svg",
            "FL hub (shaft) torque",
            "hub torque [N·m]",
            |x| x.hub_torque_nm[0],
        ),
    ];
    for (file, what, y_label, f) in overlays {
        let plot = LinePlot {
            title: &format!("{title}: {what}"),
            x_label: "time [s]",
            y_label,
            series: all
                .iter()
                .map(|fig| series(fig.stand.name(), &fig.result.samples, f))
                .collect(),
        };
        let path = a.out.join(file);
        write_svg(&plot, &path)?;
        plots.push(path);
    }

    let rows: Vec<serde_json::Value> = all
        .iter()
        .map(|fig| {
            let s = &fig.result.summary;
            let r = &reference.result.summary;
            json!({
                "stand": fig.stand.name(),
                "wheel_work_positive_j": s.wheel_work_positive_j,
                "distance_m": s.distance_m,
                "slip_loss_j": s.slip_loss_j,
                "slip_loss_share": s.slip_loss_j / s.wheel_work_positive_j.max(1.0),
                "engine_positive_work_j": fig.engine_positive_j,
                "mean_engine_rpm": fig.mean_engine_rpm,
                "mean_engine_torque_nm": fig.mean_engine_torque_nm,
                "natural_frequency_hz": s.natural_frequency_hz,
                "damping_ratio": s.damping_ratio,
                "trace_violations": s.trace_violations.len(),
                "dyno_tracking_error_max_rpm": s.dyno_tracking_error_max_rpm,
                "dyno_limit_events": s.dyno_limit_events,
                "energy_balance_residual_share": s.energy_balance_residual_share,
                "fault": s.fault,
                "vs_reference": {
                    "wheel_work_pct": pct(s.wheel_work_positive_j, r.wheel_work_positive_j),
                    "distance_pct": pct(s.distance_m, r.distance_m),
                    "engine_positive_work_pct": pct(fig.engine_positive_j, reference.engine_positive_j),
                    "mean_engine_rpm_pct": pct(fig.mean_engine_rpm, reference.mean_engine_rpm),
                    "engine_speed_rms_difference_rpm": rms_difference(&fig.result.samples, &reference.result.samples, |x| x.engine_rpm),
                    "engine_torque_rms_difference_nm": rms_difference(&fig.result.samples, &reference.result.samples, |x| x.engine_torque_nm),
                    "natural_frequency_pct": match (s.natural_frequency_hz, r.natural_frequency_hz) {
                        (Some(x), Some(y)) => Some(pct(x, y)),
                        _ => None,
                    },
                    "damping_ratio_pct": match (s.damping_ratio, r.damping_ratio) {
                        (Some(x), Some(y)) => Some(pct(x, y)),
                        _ => None,
                    },
                },
            })
        })
        .collect();
    let report = json!({
        "scenario": scenario.source,
        "name": title,
        "reference": reference.stand.name(),
        "stands": rows,
        "files": { "plots": plots },
    });
    let path = a.out.join("compare.json");
    std::fs::write(&path, serde_json::to_string_pretty(&report)?)
        .with_context(|| format!("cannot write {}", path.display()))?;
    for fig in &all {
        if !fig.result.summary.dyno_limit_events.is_empty() {
            eprintln!("on the {}:", fig.stand.name());
            warn_limit_events(&fig.result.summary.dyno_limit_events);
        }
    }
    if a.json {
        return print_json(&report);
    }
    println!(
        "{title} ({}): {} against the {}",
        scenario.source,
        stands
            .iter()
            .map(|s| s.name())
            .collect::<Vec<_>>()
            .join(", "),
        reference.stand.name()
    );
    println!(
        "  {:<8} {:>14} {:>11} {:>10} {:>12} {:>11} {:>9} {:>8} {:>7}",
        "stand",
        "wheel work J",
        "distance m",
        "slip loss",
        "engine rpm",
        "Δ wheel %",
        "Δ dist %",
        "f Hz",
        "ζ"
    );
    for fig in &all {
        let s = &fig.result.summary;
        let r = &reference.result.summary;
        let opt =
            |x: Option<f64>, digits: usize| x.map_or("-".to_string(), |v| format!("{v:.digits$}"));
        println!(
            "  {:<8} {:>14.0} {:>11.1} {:>9.3}% {:>12.2} {:>+11.3} {:>+9.3} {:>8} {:>7}",
            fig.stand.name(),
            s.wheel_work_positive_j,
            s.distance_m,
            100.0 * s.slip_loss_j / s.wheel_work_positive_j.max(1.0),
            fig.mean_engine_rpm,
            pct(s.wheel_work_positive_j, r.wheel_work_positive_j),
            pct(s.distance_m, r.distance_m),
            opt(s.natural_frequency_hz, 3),
            opt(s.damping_ratio, 4)
        );
    }
    for fig in all.iter().skip(1) {
        println!(
            "  {} vs {}: engine speed RMS difference {:.2} rpm, engine torque {:.2} N·m",
            fig.stand.name(),
            reference.stand.name(),
            rms_difference(&fig.result.samples, &reference.result.samples, |x| x
                .engine_rpm),
            rms_difference(&fig.result.samples, &reference.result.samples, |x| {
                x.engine_torque_nm
            })
        );
    }
    println!("  wrote {} and {} plots", path.display(), plots.len());
    Ok(())
}
