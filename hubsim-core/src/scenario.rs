//! A scenario: what is tested, on which vehicle, how. Read from TOML by the binary; this module
//! holds its parameter types (DESIGN.md §3: serde, `deny_unknown_fields`, validated once).
//!
//! Every section but `[vehicle]` and `[tires]` has a default: the reference vehicle's
//! powertrain, brakes, tire dynamics and robot driver (DOMAIN.md §6), the WLTC class 3b, dry
//! asphalt under all wheels, a 1 ms step.

use serde::Deserialize;

use crate::brakes::BrakeParams;
use crate::driver::DriverParams;
use crate::error::{check_range, Result};
use crate::mounting::hub::HubStandParams;
use crate::mounting::roller::RollerStandParams;
use crate::powertrain::PowertrainParams;
use crate::surface::{CornerSurfaces, SurfaceLibrary};
use crate::timeline::{LoadOffsetChange, SurfaceChange, TimelineEvent};
use crate::vehicle::body::{BodyParams, Bump};
use crate::vehicle::VehicleParams;
use crate::wheel::TransientSlipParams;

/// Which mounting the test runs on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, serde::Serialize, Hash)]
#[serde(rename_all = "snake_case")]
pub enum Stand {
    /// On the road, with real wheels and tires.
    #[default]
    Road,
    /// On a roller dynamometer.
    Roller,
    /// On a hub dynamometer.
    Hub,
}

impl Stand {
    /// `road`, `roller` or `hub`.
    pub fn name(self) -> &'static str {
        match self {
            Stand::Road => "road",
            Stand::Roller => "roller",
            Stand::Hub => "hub",
        }
    }

    /// Parses `road`, `roller` or `hub`.
    pub fn parse(s: &str) -> Result<Stand> {
        match s.trim() {
            "road" => Ok(Stand::Road),
            "roller" => Ok(Stand::Roller),
            "hub" => Ok(Stand::Hub),
            other => Err(crate::Error::InvalidParameter {
                field: "stand".into(),
                value: f64::NAN,
                reason: format!("unknown stand `{other}`: road, roller or hub"),
            }),
        }
    }
}

/// The tires, per axle: each a `.tir` or TOML tire file (relative to the scenario file) or the
/// name of a bundled example tire (`linear-compact-car`, …).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TireChoice {
    /// Front tires.
    pub front: String,
    /// Rear tires.
    pub rear: String,
}

/// Surfaces: one name for all wheels, or `[FL, FR, RL, RR]`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(
    untagged,
    expecting = "a surface name, or an array of four names [FL, FR, RL, RR]"
)]
pub enum SurfaceChoice {
    /// The same surface under every wheel.
    All(String),
    /// One surface per wheel.
    Each([String; 4]),
}

impl Default for SurfaceChoice {
    fn default() -> Self {
        SurfaceChoice::All("dry_asphalt".into())
    }
}

impl SurfaceChoice {
    /// The surfaces under the wheels from the library.
    pub fn resolve(&self, lib: &SurfaceLibrary) -> Result<CornerSurfaces> {
        let names: [&str; 4] = match self {
            SurfaceChoice::All(n) => [n.as_str(); 4],
            SurfaceChoice::Each(ns) => [
                ns[0].as_str(),
                ns[1].as_str(),
                ns[2].as_str(),
                ns[3].as_str(),
            ],
        };
        let mut corners = [lib.get(names[0])?.surface; 4];
        for i in 1..4 {
            corners[i] = lib.get(names[i])?.surface;
        }
        Ok(CornerSurfaces(corners))
    }
}

/// Integration and output settings.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunParams {
    /// Integration step \[ms\] (0.1–10).
    #[serde(default = "default_dt_ms")]
    pub dt_ms: f64,
    /// Interval of the recorded time series \[ms\].
    #[serde(default = "default_output_ms")]
    pub output_interval_ms: f64,
}

fn default_dt_ms() -> f64 {
    1.0
}
fn default_output_ms() -> f64 {
    100.0
}

impl Default for RunParams {
    fn default() -> Self {
        Self {
            dt_ms: default_dt_ms(),
            output_interval_ms: default_output_ms(),
        }
    }
}

impl RunParams {
    /// Validates.
    pub fn validate(&self) -> Result<()> {
        check_range("run.dt_ms", self.dt_ms, 0.1, 10.0)?;
        check_range(
            "run.output_interval_ms",
            self.output_interval_ms,
            self.dt_ms,
            60_000.0,
        )
    }
}

fn default_cycle() -> String {
    "wltc_class3b".into()
}

/// Scenario parameters as written in a scenario file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioParams {
    /// A short name for listings and plot titles.
    #[serde(default)]
    pub name: Option<String>,
    /// Free text.
    #[serde(default)]
    pub description: Option<String>,
    /// The mounting (default `road`).
    #[serde(default)]
    pub stand: Stand,
    /// The hub stand, when `stand = "hub"` (default: the light 330 kW dyno on each hub).
    #[serde(default)]
    pub hub: HubStandParams,
    /// The roller stand, when `stand = "roller"` (default: a 48-inch roller, calculated set
    /// coefficients).
    #[serde(default)]
    pub roller: RollerStandParams,
    /// The drive cycle: a built-in name or a CSV file (default `wltc_class3b`).
    #[serde(default = "default_cycle")]
    pub cycle: String,
    /// The surface under each wheel (default `dry_asphalt`).
    #[serde(default)]
    pub surface: SurfaceChoice,
    /// The vehicle under test.
    pub vehicle: VehicleParams,
    /// Its tires.
    pub tires: TireChoice,
    /// Its powertrain (default: the reference powertrain).
    #[serde(default = "PowertrainParams::reference")]
    pub powertrain: PowertrainParams,
    /// Its brakes (default: the reference brakes).
    #[serde(default = "BrakeParams::reference")]
    pub brakes: BrakeParams,
    /// Tire dynamics (default: σ = 0.3 m).
    #[serde(default = "TransientSlipParams::reference")]
    pub tire_dynamics: TransientSlipParams,
    /// The robot driver (default: tuned for the reference vehicle).
    #[serde(default = "DriverParams::reference")]
    pub driver: DriverParams,
    /// Step and output.
    #[serde(default)]
    pub run: RunParams,
    /// Body on its suspension (default: pitch–heave with the reference suspension).
    #[serde(default = "BodyParams::reference")]
    pub body: BodyParams,
    /// Bumps on the road (`[[bump]]`).
    #[serde(default)]
    pub bump: Vec<Bump>,
    /// Operator commands instead of the robot and the cycle (`[[timeline]]`); needs
    /// `duration_s`.
    #[serde(default)]
    pub timeline: Vec<TimelineEvent>,
    /// Length of a timeline run \[s\].
    #[serde(default)]
    pub duration_s: Option<f64>,
    /// Speed at the start of a timeline run [km/h].
    #[serde(default)]
    pub initial_speed_kmh: f64,
    /// Gear at the start of a timeline run.
    #[serde(default)]
    pub initial_gear: u8,
    /// Clutch at the start of a timeline run (default 1, closed).
    #[serde(default = "one")]
    pub initial_clutch: f64,
    /// Constant road grade [%] (uphill positive), added to a cycle's own grade column.
    #[serde(default)]
    pub grade_pct: f64,
    /// Headwind [km/h] against the direction of travel (the aerodynamic part of the road load
    /// uses the air speed, D1).
    #[serde(default)]
    pub headwind_kmh: f64,
    /// Surface changes under chosen wheels (`[[surface_change]]`).
    #[serde(default)]
    pub surface_change: Vec<SurfaceChange>,
    /// Operator load offsets over time (`[[load_offset]]`).
    #[serde(default)]
    pub load_offset: Vec<LoadOffsetChange>,
}

fn one() -> f64 {
    1.0
}
