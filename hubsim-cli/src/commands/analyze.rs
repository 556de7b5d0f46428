//! `hubsim analyze`: analyses over a scenario's cycle.
//!
//! `slip-loss`: the share of the positive wheel work lost to slip (D18) for tires of several
//! slip slopes (linear model, D5) over the scenario's cycle. A rigid tire loses nothing to
//! slip, so the D18 loss is the energy a rigid tire would not need:
//! `lost_energy_pct = 100·∫Fx·(ω·r − v)dt / ∫max(0, ΣT_hub·ω)dt`.
//!
//! Why not the difference of wheel work to a run with a rigid tire (the hub stand's `rigid`
//! mode): without the tire's compliance and relaxation the driveline mode loses its main
//! damping, the robot's shifts and throttle keep it ringing, and the ringing alone changes the
//! *positive* wheel work by tens of percent (measured: +38 % over the WLTC class 3b, with 5 %
//! more engine work) — a difference of oscillation, not of slip.

use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand};
use hubsim_core::run::RunResult;
use hubsim_core::tire::{LinearParams, Tire};
use serde_json::json;
use std::path::PathBuf;

use super::print_json;
use super::run::{setup, Overrides, Setup};
use crate::scenario_file::load_scenario;

/// `analyze` subcommands.
#[derive(Subcommand)]
pub enum AnalyzeCommand {
    /// Slip loss over the scenario's cycle for several slip slopes, against a rigid tire.
    SlipLoss(SlipLossArgs),
    /// How +1 % radius, +10 % slip and +10 % rotational mass change coast-down forces, engine
    /// operating points and axle revolutions over the scenario's cycle.
    Sensitivity(SensitivityArgs),
}

/// Arguments of `analyze sensitivity`.
#[derive(Args)]
pub struct SensitivityArgs {
    /// Scenario file (default: the built-in WLTC class 3b with the reference vehicle).
    scenario: Option<PathBuf>,
    /// Override a scenario value (repeatable), as for `run`.
    #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
    sets: Vec<String>,
    /// Print the table as JSON on stdout.
    #[arg(long)]
    json: bool,
}

/// Arguments of `analyze slip-loss`.
#[derive(Args)]
pub struct SlipLossArgs {
    /// Scenario file (default: the built-in WLTC class 3b with the reference vehicle).
    scenario: Option<PathBuf>,
    /// Slip slopes Cx to compare (linear tire, D5: 23–40 dry, 17–28 wet).
    #[arg(long, value_delimiter = ',', default_value = "40,34,23,17", value_parser = super::finite_f64)]
    slip_slope: Vec<f64>,
    /// Peak friction of the linear tires [-].
    #[arg(long, default_value_t = 1.0, value_parser = super::finite_f64)]
    mu_peak: f64,
    /// Override a scenario value (repeatable), as for `run`.
    #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
    sets: Vec<String>,
    /// Print the rows as JSON on stdout.
    #[arg(long)]
    json: bool,
}

/// Runs `hubsim analyze …`.
pub fn run(cmd: AnalyzeCommand) -> Result<()> {
    match cmd {
        AnalyzeCommand::SlipLoss(a) => slip_loss(a),
        AnalyzeCommand::Sensitivity(a) => sensitivity(a),
    }
}

fn sensitivity(a: SensitivityArgs) -> Result<()> {
    let scenario = load_scenario(a.scenario.as_deref(), &a.sets)?;
    let s = setup(
        &scenario,
        a.scenario.as_deref(),
        &Overrides {
            stand: Some(hubsim_core::scenario::Stand::Road),
            ..Overrides::default()
        },
    )?;
    let rows = hubsim_core::analysis::sensitivity::sensitivity(
        &s.vehicle,
        *s.driver.params(),
        &s.cycle,
        &s.surfaces,
        &s.settings,
    )
    .map_err(|e| anyhow::anyhow!("{}: {e}", scenario.source))?;
    let report = json!({ "scenario": scenario.source, "cycle": s.cycle.name, "rows": rows });
    if a.json {
        return print_json(&report);
    }
    println!(
        "sensitivity over the {} ({}), changes against the base run:",
        s.cycle.name, scenario.source
    );
    println!(
        "  {:<16} {:>7} {:>14} {:>14} {:>12} {:>12} {:>12}",
        "parameter",
        "change",
        "F_j 20 km/h %",
        "F_j 130 km/h %",
        "engine rpm %",
        "torque %",
        "axle rev %"
    );
    for r in &rows {
        let at = |v: f64| {
            r.coastdown_force_pct
                .iter()
                .find(|x| x.0 == v)
                .map_or(f64::NAN, |x| x.1)
        };
        println!(
            "  {:<16} {:>7} {:>+14.3} {:>+14.3} {:>+12.3} {:>+12.3} {:>+12.3}",
            r.parameter,
            r.change,
            at(20.0),
            at(130.0),
            r.mean_engine_speed_pct,
            r.mean_engine_torque_pct,
            r.axle_revolutions_pct
        );
    }
    Ok(())
}

fn slip_loss(a: SlipLossArgs) -> Result<()> {
    if a.slip_slope.is_empty() {
        bail!("--slip-slope: give at least one slip slope");
    }
    let scenario = load_scenario(a.scenario.as_deref(), &a.sets)?;
    let mut setups: Vec<(f64, Setup)> = Vec::new();
    for &cx in &a.slip_slope {
        let tire = LinearParams {
            cx,
            mu_peak: a.mu_peak,
        }
        .build()
        .map_err(|e| anyhow::anyhow!("--slip-slope {cx}: {e}"))?;
        let overrides = Overrides {
            tire: Some(Tire::Linear(tire)),
            ..Overrides::default()
        };
        setups.push((
            cx,
            setup(&scenario, a.scenario.as_deref(), &overrides)
                .with_context(|| format!("slip slope {cx}"))?,
        ));
    }
    let results: Vec<RunResult> = std::thread::scope(|scope| {
        let handles: Vec<_> = setups
            .iter()
            .map(|(_, s)| scope.spawn(|| s.run()))
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().map_err(|_| anyhow::anyhow!("a run panicked")))
            .collect::<Result<Vec<_>>>()
    })?;
    let slopes = &results;
    let stand = setups[0].1.stand;
    let rows: Vec<serde_json::Value> = a
        .slip_slope
        .iter()
        .zip(slopes)
        .map(|(&cx, r)| {
            let s = &r.summary;
            json!({
                "slip_slope": cx,
                "lost_energy_pct": 100.0 * s.slip_loss_j / s.wheel_work_positive_j.max(1.0),
                "slip_loss_j": s.slip_loss_j,
                "wheel_work_positive_j": s.wheel_work_positive_j,
                "max_abs_slip": s.max_abs_slip,
                "trace_violations": s.trace_violations.len(),
            })
        })
        .collect();
    let report = json!({
        "scenario": scenario.source,
        "stand": stand.name(),
        "rows": rows,
    });
    if a.json {
        return print_json(&report);
    }
    println!(
        "slip loss over the {} ({}), {} mounting, linear tires with peak friction {} (a rigid tire loses 0)",
        setups[0].1.cycle.name,
        scenario.source,
        stand.name(),
        a.mu_peak
    );
    println!(
        "  {:>10} {:>16} {:>14} {:>16} {:>10}",
        "slip slope", "lost energy %", "slip loss J", "wheel work J", "max |κ|"
    );
    for (&cx, r) in a.slip_slope.iter().zip(slopes) {
        let s = &r.summary;
        println!(
            "  {:>10.1} {:>16.3} {:>14.0} {:>16.0} {:>10.4}",
            cx,
            100.0 * s.slip_loss_j / s.wheel_work_positive_j.max(1.0),
            s.slip_loss_j,
            s.wheel_work_positive_j,
            s.max_abs_slip
        );
    }
    Ok(())
}
