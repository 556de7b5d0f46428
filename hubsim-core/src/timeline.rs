//! A timeline of operator commands instead of a robot following a cycle: throttle, brake,
//! clutch and gear events (a tip-in, a clutch drop, a brake release), each a step or a linear
//! ramp, plus surface changes under chosen wheels and load offsets, by time or by distance.

use serde::Deserialize;

use crate::error::{check_range, Error, Result};
use crate::parameter_ranges::check_at;

/// One event as written in `[[timeline]]` entries.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimelineEvent {
    /// When \[s\].
    pub t_s: f64,
    /// Throttle from then on [0–1].
    #[serde(default)]
    pub throttle: Option<f64>,
    /// Brake demand from then on [0–1].
    #[serde(default)]
    pub brake: Option<f64>,
    /// Brake demand as a master-cylinder pressure \[bar\] (instead of `brake`).
    #[serde(default)]
    pub brake_pressure_bar: Option<f64>,
    /// Brake demand as the torque of each front brake [N·m] (instead of `brake`).
    #[serde(default)]
    pub brake_torque_nm: Option<f64>,
    /// Clutch engagement from then on [0 open – 1 closed].
    #[serde(default)]
    pub clutch: Option<f64>,
    /// Gear from then on (0 = neutral).
    #[serde(default)]
    pub gear: Option<u8>,
    /// Ramp to the new throttle, brake and clutch values over this time \[s\] (default 0: a step).
    #[serde(default)]
    pub ramp_s: f64,
}

impl TimelineEvent {
    /// Checks entry `i` of `[[timeline]]` against the ranges of `timeline[].*`; a brake
    /// pressure or torque also against `brakes`' full demand. Gears are checked against the
    /// gearbox by [`crate::scenario::ScenarioParams::validate`].
    pub fn validate(&self, i: usize, brakes: &crate::brakes::BrakeParams) -> Result<()> {
        let given = [
            self.brake.is_some(),
            self.brake_pressure_bar.is_some(),
            self.brake_torque_nm.is_some(),
        ];
        if given.iter().filter(|&&g| g).count() > 1 {
            return Err(Error::InvalidSetting {
                field: format!("timeline[{i}]"),
                reason: "give one of brake, brake_pressure_bar, brake_torque_nm".into(),
            });
        }
        let check = |key: &str, v: f64| {
            check_at(
                &format!("timeline[].{key}"),
                &format!("timeline[{i}].{key}"),
                v,
            )
        };
        check("t_s", self.t_s)?;
        check("ramp_s", self.ramp_s)?;
        for (key, v) in [
            ("throttle", self.throttle),
            ("brake", self.brake),
            ("clutch", self.clutch),
            ("brake_pressure_bar", self.brake_pressure_bar),
            ("brake_torque_nm", self.brake_torque_nm),
            ("gear", self.gear.map(f64::from)),
        ] {
            if let Some(v) = v {
                check(key, v)?;
            }
        }
        if let Some(p) = self.brake_pressure_bar {
            let field = format!("timeline[{i}].brake_pressure_bar");
            check_range(&field, p, 0.0, brakes.max_pressure_bar)?;
        }
        if let Some(t) = self.brake_torque_nm {
            let field = format!("timeline[{i}].brake_torque_nm");
            check_range(&field, t, 0.0, brakes.front_max_torque_nm)?;
        }
        Ok(())
    }
}

/// Commands in effect at a time.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TimelineCommand {
    /// Throttle.
    pub throttle: f64,
    /// Brake.
    pub brake: f64,
    /// Clutch.
    pub clutch: f64,
    /// Gear.
    pub gear: u8,
}

/// A validated timeline.
#[derive(Debug, Clone, PartialEq)]
pub struct Timeline {
    events: Vec<TimelineEvent>,
    initial: TimelineCommand,
}

impl Timeline {
    /// Validates events (named in the order given: `timeline[0]` is the first entry) and sorts
    /// them by time, starting from `initial`; a brake pressure or torque becomes a demand
    /// through `brakes`.
    pub fn new(
        mut events: Vec<TimelineEvent>,
        initial: TimelineCommand,
        brakes: &crate::brakes::BrakeParams,
    ) -> Result<Self> {
        for (i, e) in events.iter_mut().enumerate() {
            e.validate(i, brakes)?;
            if let Some(p) = e.brake_pressure_bar {
                e.brake = Some(brakes.demand_of_pressure(p));
            }
            if let Some(t) = e.brake_torque_nm {
                e.brake = Some(brakes.demand_of_front_torque(t));
            }
        }
        events.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
        Ok(Self { events, initial })
    }

    /// The commands at `t_s`: each channel follows its latest event, ramping linearly from the
    /// value before it when the event has a ramp.
    pub fn command_at(&self, t_s: f64) -> TimelineCommand {
        let mut c = self.initial;
        for e in self.events.iter().take_while(|e| e.t_s <= t_s) {
            let w = if e.ramp_s > 0.0 {
                ((t_s - e.t_s) / e.ramp_s).min(1.0)
            } else {
                1.0
            };
            let blend = |from: f64, to: Option<f64>| to.map_or(from, |v| from + (v - from) * w);
            c.throttle = blend(c.throttle, e.throttle);
            c.brake = blend(c.brake, e.brake);
            c.clutch = blend(c.clutch, e.clutch);
            if let Some(g) = e.gear {
                c.gear = g;
            }
        }
        c
    }

    /// Times of the events that change throttle or clutch (the excitations of the driveline).
    pub fn excitation_times_s(&self) -> impl Iterator<Item = f64> + '_ {
        self.events
            .iter()
            .filter(|e| e.throttle.is_some() || e.clutch.is_some())
            .map(|e| e.t_s)
    }
}

/// A change of surface under some wheels, at a time or a distance, as written in
/// `[[surface_change]]` entries.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SurfaceChange {
    /// At this time \[s\] …
    #[serde(default)]
    pub t_s: Option<f64>,
    /// … or at this distance \[m\].
    #[serde(default)]
    pub at_m: Option<f64>,
    /// The wheels (`"FL"`, `"FR"`, `"RL"`, `"RR"`, or `"all"`).
    pub wheels: Vec<String>,
    /// The new surface's name.
    pub surface: String,
}

/// A change of the per-wheel load offsets at a time (`[[load_offset]]`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadOffsetChange {
    /// When \[s\].
    pub t_s: f64,
    /// Offsets \[N\] added to the normal loads, FL, FR, RL, RR (body roll, cornering).
    pub offsets_n: [f64; 4],
}

impl SurfaceChange {
    /// Checks entry `i` of `[[surface_change]]`: exactly one of `t_s` and `at_m`, in its
    /// range, and at least one known wheel.
    pub fn validate(&self, i: usize) -> Result<()> {
        let field = format!("surface_change[{i}]");
        match (self.t_s, self.at_m) {
            (Some(t), None) => check_at("surface_change[].t_s", &format!("{field}.t_s"), t)?,
            (None, Some(x)) => check_at("surface_change[].at_m", &format!("{field}.at_m"), x)?,
            _ => {
                return Err(Error::InvalidSetting {
                    field,
                    reason: "give exactly one of t_s and at_m".into(),
                })
            }
        }
        if self.wheels.is_empty() {
            return Err(Error::InvalidSetting {
                field: format!("{field}.wheels"),
                reason: "no wheel given: name at least one of FL, FR, RL, RR or all".into(),
            });
        }
        corner_indices(&self.wheels).map_err(|e| match e {
            Error::InvalidSetting { reason, .. } => Error::InvalidSetting {
                field: format!("{field}.wheels"),
                reason,
            },
            other => other,
        })?;
        Ok(())
    }
}

impl LoadOffsetChange {
    /// Checks entry `i` of `[[load_offset]]`: its time, and each offset finite and no larger in
    /// size than the wheel's static load `static_loads_n` (FL, FR, RL, RR) \[N\] — a wheel
    /// cannot carry less than nothing, and rolling or cornering moves at most a wheel's whole
    /// static load to the other side.
    pub fn validate(&self, i: usize, static_loads_n: &[f64; 4]) -> Result<()> {
        let field = format!("load_offset[{i}]");
        check_at("load_offset[].t_s", &format!("{field}.t_s"), self.t_s)?;
        for (c, corner) in ["FL", "FR", "RL", "RR"].iter().enumerate() {
            let f = format!("{field}.offsets_n[{corner}]");
            let v = self.offsets_n[c];
            check_at("load_offset[].offsets_n", &f, v)?;
            let fz = static_loads_n[c];
            if v.abs() > fz {
                return Err(Error::InvalidParameter {
                    field: f,
                    value: v,
                    reason: format!(
                        "must lie in [{}, {}] N, the wheel's static load either way (a larger negative offset lifts the wheel off the ground)",
                        crate::error::compact((-fz).round()),
                        crate::error::compact(fz.round())
                    ),
                });
            }
        }
        Ok(())
    }
}

/// Corner indices of wheel names.
pub fn corner_indices(names: &[String]) -> Result<Vec<usize>> {
    let mut out = Vec::new();
    for n in names {
        match n.to_ascii_uppercase().as_str() {
            "FL" => out.push(0),
            "FR" => out.push(1),
            "RL" => out.push(2),
            "RR" => out.push(3),
            "ALL" => out.extend([0, 1, 2, 3]),
            other => {
                return Err(Error::InvalidSetting {
                    field: "wheels".into(),
                    reason: format!("`{other}` is not a wheel (FL, FR, RL, RR or all)"),
                })
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ev(
        t_s: f64,
        throttle: Option<f64>,
        gear: Option<u8>,
        ramp_s: f64,
        brake_pressure_bar: Option<f64>,
    ) -> TimelineEvent {
        TimelineEvent {
            t_s,
            throttle,
            brake: None,
            brake_pressure_bar,
            brake_torque_nm: None,
            clutch: None,
            gear,
            ramp_s,
        }
    }

    #[test]
    fn steps_and_ramps() {
        let events = vec![
            ev(1.0, Some(0.8), Some(2), 0.0, None),
            ev(2.0, Some(0.0), None, 1.0, Some(60.0)),
        ];
        let brakes = crate::brakes::BrakeParams::reference();
        let tl = Timeline::new(
            events,
            TimelineCommand {
                clutch: 1.0,
                gear: 1,
                ..TimelineCommand::default()
            },
            &brakes,
        )
        .expect("valid");
        assert_eq!(tl.command_at(0.5).throttle, 0.0);
        assert_eq!(tl.command_at(0.5).gear, 1);
        assert_eq!(tl.command_at(1.5).throttle, 0.8);
        assert_eq!(tl.command_at(1.5).gear, 2);
        assert!((tl.command_at(2.5).throttle - 0.4).abs() < 1e-12);
        assert_eq!(tl.command_at(9.0).throttle, 0.0);
        // 60 bar of the 120 bar full demand: half demand, ramped in over 1 s.
        assert!((tl.command_at(2.5).brake - 0.25).abs() < 1e-12);
        assert!((tl.command_at(3.5).brake - 0.5).abs() < 1e-12);
        assert!(corner_indices(&["fl".into(), "RR".into()]).expect("ok") == vec![0, 3]);
        assert!(corner_indices(&["XX".into()]).is_err());
        let mut both = ev(1.0, None, None, 0.0, Some(10.0));
        both.brake = Some(0.2);
        assert!(Timeline::new(vec![both], TimelineCommand::default(), &brakes).is_err());
    }
}
