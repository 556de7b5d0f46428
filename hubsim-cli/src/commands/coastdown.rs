//! `hubsim coastdown simulate`: a road coast-down in neutral with the WLTP interval times and
//! forces (D12).

use anyhow::Result;
use clap::{Args, Subcommand};
use hubsim_core::procedures::coastdown::{
    analytic_interval_s, simulate_road_coastdown, DELTA_V_KMH,
};
use serde_json::json;
use std::path::PathBuf;

use super::{finite_f64, print_json};
use crate::scenario_file::load_scenario;

/// `hubsim coastdown …`
#[derive(Subcommand)]
pub enum CoastdownCommand {
    /// Coast the scenario's vehicle down in neutral on the road mounting (wheels, tires,
    /// driveline), flat and in still air, and report the WLTP interval times Δt_j and forces F_j
    /// (D12) for 20 km/h … the highest reference speed.
    Simulate(SimulateArgs),
    /// Fit f0, f1, f2 from a table of WLTP interval times (CSV columns
    /// reference_speed_kmh,direction,dt_s; direction a or b; one row per run and reference
    /// speed): harmonic means of paired runs, forces F_j (D12), least squares, and the precision
    /// criterion per reference speed. (Raw speed logs and the correction to reference
    /// conditions follow.)
    Fit(FitArgs),
}

/// Arguments of `coastdown fit`.
#[derive(Args)]
pub struct FitArgs {
    /// The interval-time table (CSV).
    file: PathBuf,
    /// Test mass TM [kg].
    #[arg(long, value_parser = finite_f64, allow_negative_numbers = true)]
    test_mass_kg: f64,
    /// Rotational mass m_r [kg] (default: the WLTP 3 % of the test mass as a stand-in for
    /// 3 % of (mass in running order + 25 kg)).
    #[arg(long, value_parser = finite_f64, allow_negative_numbers = true)]
    rotational_mass_kg: Option<f64>,
    /// Machine-readable output on stdout.
    #[arg(long)]
    json: bool,
}

fn fit(a: FitArgs) -> Result<()> {
    use hubsim_core::procedures::coastdown_fit::{fit_interval_times, IntervalTime};
    if !(50.0..=100_000.0).contains(&a.test_mass_kg) {
        anyhow::bail!(
            "--test-mass-kg {}: must lie in [50, 100000] kg",
            a.test_mass_kg
        );
    }
    let m_r = a.rotational_mass_kg.unwrap_or(0.03 * a.test_mass_kg);
    if !(0.0..=0.5 * a.test_mass_kg).contains(&m_r) {
        anyhow::bail!("--rotational-mass-kg {m_r}: must lie in [0, half the test mass]");
    }
    let name = a.file.display().to_string();
    let text = crate::tire_file::read_text(&a.file)?;
    let mut reader = crate::tire_file::csv_reader(&text);
    let headers = reader
        .headers()
        .map_err(|e| anyhow::anyhow!("{name}: cannot read the header: {e}"))?
        .clone();
    let col = |n: &str| {
        headers.iter().position(|h| h == n).ok_or_else(|| {
            anyhow::anyhow!(
                "{name}:1: missing column `{n}` (needs reference_speed_kmh,direction,dt_s)"
            )
        })
    };
    let (iv, id, it) = (col("reference_speed_kmh")?, col("direction")?, col("dt_s")?);
    let mut times = Vec::new();
    for rec in reader.records() {
        let rec = rec.map_err(|e| anyhow::anyhow!("{name}: {e}"))?;
        let line = rec.position().map_or(0, |p| p.line());
        let num = |i: usize, n: &str| -> Result<f64> {
            let cell = rec.get(i).unwrap_or("");
            cell.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    anyhow::anyhow!("{name}:{line}: column `{n}`: `{cell}` is not a finite number")
                })
        };
        let direction_b = match rec.get(id).unwrap_or("").to_ascii_lowercase().as_str() {
            "a" => false,
            "b" => true,
            other => {
                anyhow::bail!("{name}:{line}: column `direction`: `{other}` is neither a nor b")
            }
        };
        times.push(IntervalTime {
            reference_kmh: num(iv, "reference_speed_kmh")?,
            direction_b,
            dt_s: num(it, "dt_s")?,
        });
    }
    let result = fit_interval_times(&times, a.test_mass_kg + m_r, DELTA_V_KMH)
        .map_err(|e| anyhow::anyhow!("{name}: {e}"))?;
    if a.json {
        return print_json(&json!({
            "file": name,
            "test_mass_kg": a.test_mass_kg,
            "rotational_mass_kg": m_r,
            "f0_n": result.f0_n,
            "f1_n_per_kmh": result.f1_n_per_kmh,
            "f2_n_per_kmh2": result.f2_n_per_kmh2,
            "std_error": {"f0_n": result.std_error[0], "f1_n_per_kmh": result.std_error[1], "f2_n_per_kmh2": result.std_error[2]},
            "precision_pass": result.precision_pass,
            "rows": result.rows,
        }));
    }
    println!(
        "{name}: test mass {} kg + rotational mass {m_r:.1} kg",
        a.test_mass_kg
    );
    println!(
        "  f0 = {:.2} ± {:.2} N, f1 = {:.4} ± {:.4} N/(km/h), f2 = {:.5} ± {:.5} N/(km/h)²",
        result.f0_n,
        result.std_error[0],
        result.f1_n_per_kmh,
        result.std_error[1],
        result.f2_n_per_kmh2,
        result.std_error[2]
    );
    println!(
        "{:>10} {:>6} {:>10} {:>10} {:>10} {:>6} {:>12}",
        "v_j km/h", "pairs", "dt_j s", "F_j N", "p_j", "pass", "more pairs"
    );
    for r in &result.rows {
        println!(
            "{:>10.0} {:>6} {:>10.3} {:>10.2} {:>10.4} {:>6} {:>12}",
            r.speed_kmh,
            r.pairs,
            r.dt_s,
            r.force_n,
            r.precision,
            if r.pass { "yes" } else { "no" },
            r.more_pairs_needed
        );
    }
    Ok(())
}

/// Arguments of `coastdown simulate`.
#[derive(Args)]
pub struct SimulateArgs {
    /// Scenario file (TOML); default: the built-in reference vehicle (DOMAIN.md §6).
    scenario: Option<PathBuf>,
    /// Highest reference speed v_j [km/h]; the run starts 10 km/h above it (WLTP: 10–15 km/h).
    #[arg(long, default_value_t = 130.0, value_parser = finite_f64, allow_negative_numbers = true)]
    from_kmh: f64,
    /// Integration step [ms] (0.1–10).
    #[arg(long, default_value_t = 1.0, value_parser = finite_f64, allow_negative_numbers = true)]
    dt_ms: f64,
    /// Override a scenario value, e.g. `--set vehicle.test_mass_kg=1600` (repeatable).
    #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
    sets: Vec<String>,
    /// Machine-readable output on stdout.
    #[arg(long)]
    json: bool,
}

/// Runs `hubsim coastdown …`.
pub fn run(cmd: CoastdownCommand) -> Result<()> {
    let a = match cmd {
        CoastdownCommand::Simulate(a) => a,
        CoastdownCommand::Fit(f) => return fit(f),
    };
    if !(25.0..=300.0).contains(&a.from_kmh) {
        anyhow::bail!(
            "--from-kmh {}: must lie in [25, 300] km/h (the lowest reference speed is 20 km/h)",
            a.from_kmh
        );
    }
    if !(0.1..=10.0).contains(&a.dt_ms) {
        anyhow::bail!("--dt-ms {}: must lie in [0.1, 10] ms", a.dt_ms);
    }
    let scenario = load_scenario(a.scenario.as_deref(), &a.sets)?;
    let setup = super::run::setup(
        &scenario,
        a.scenario.as_deref(),
        &super::run::Overrides {
            stand: Some(hubsim_core::scenario::Stand::Road),
            ..super::run::Overrides::default()
        },
    )?;
    let road = &setup.vehicle;
    let vehicle = &road.vehicle;
    // F_j uses the rotational mass the procedure assumes (the vehicle's parameter); the exact
    // times for comparison use the inertia that actually rotates in the simulation.
    let m = vehicle.effective_mass_kg();
    let m_physical = vehicle.test_mass_kg + road.rotating_mass_in_neutral_kg();
    let (rows, steps) =
        simulate_road_coastdown(road, &setup.surfaces, a.from_kmh, m, a.dt_ms / 1000.0);
    let (f0, f1, f2) = vehicle.road_load.wltp();
    let exact = |v: f64| {
        analytic_interval_s(
            &vehicle.road_load,
            m_physical,
            (v + DELTA_V_KMH) / 3.6,
            (v - DELTA_V_KMH) / 3.6,
        )
    };
    if a.json {
        let list: Vec<_> = rows
            .iter()
            .map(|r| json!({"speed_kmh": r.speed_kmh, "dt_s": r.dt_s, "force_n": r.force_n, "dt_analytic_s": exact(r.speed_kmh)}))
            .collect();
        return print_json(&json!({
            "scenario": scenario.source,
            "test_mass_kg": vehicle.test_mass_kg,
            "rotational_mass_kg": vehicle.rotational_mass_kg,
            "rotational_mass_source": vehicle.rotational_mass_source,
            "rotating_mass_simulated_kg": m_physical - vehicle.test_mass_kg,
            "mounting": "road",
            "f0_n": f0,
            "f1_n_per_kmh": f1,
            "f2_n_per_kmh2": f2,
            "delta_v_kmh": DELTA_V_KMH,
            "start_kmh": a.from_kmh + 10.0,
            "dt_ms": a.dt_ms,
            "steps": steps,
            "rows": list,
        }));
    }
    println!(
        "coast-down of {} ({}): test mass {} kg + rotational mass {:.1} kg ({}), f0 {f0} N, f1 {f1} N/(km/h), f2 {f2} N/(km/h)²",
        scenario.params.name.as_deref().unwrap_or("vehicle"),
        scenario.source,
        vehicle.test_mass_kg,
        vehicle.rotational_mass_kg,
        vehicle.rotational_mass_source
    );
    println!(
        "{:>10} {:>10} {:>12} {:>14}",
        "v_j km/h", "dt_j s", "F_j N", "dt exact s"
    );
    for r in &rows {
        println!(
            "{:>10.0} {:>10.3} {:>12.2} {:>14.3}",
            r.speed_kmh,
            r.dt_s,
            r.force_n,
            exact(r.speed_kmh)
        );
    }
    Ok(())
}
