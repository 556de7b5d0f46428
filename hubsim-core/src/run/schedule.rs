//! The run's conditions that change as it goes: surfaces under chosen wheels (by time or
//! distance) and the operator's load offsets (by time).

use crate::surface::{CornerSurfaces, Surface};
use crate::timeline::LoadOffsetChange;

/// Surface changes under chosen wheels, by time or distance, applied as the run reaches them.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SurfaceSchedule {
    changes: Vec<ScheduledSurface>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct ScheduledSurface {
    t_s: Option<f64>,
    at_m: Option<f64>,
    wheels: [bool; 4],
    surface: Surface,
}

impl SurfaceSchedule {
    /// Adds a change at time `t_s` or distance `at_m` (exactly one) for the wheels in `corners`.
    pub fn add(
        &mut self,
        t_s: Option<f64>,
        at_m: Option<f64>,
        corners: &[usize],
        surface: Surface,
    ) -> crate::error::Result<()> {
        if t_s.is_some() == at_m.is_some() {
            return Err(crate::Error::InvalidSetting {
                field: "surface_change".into(),
                reason: "give exactly one of t_s and at_m".into(),
            });
        }
        let mut wheels = [false; 4];
        for &c in corners {
            if c < 4 {
                wheels[c] = true;
            }
        }
        self.changes.push(ScheduledSurface {
            t_s,
            at_m,
            wheels,
            surface,
        });
        Ok(())
    }

    /// Applies every change whose time or distance has been reached and that is not applied yet.
    pub(crate) fn apply(
        &self,
        applied: &mut [bool],
        t_s: f64,
        x_m: f64,
        surfaces: &mut CornerSurfaces,
    ) {
        for (k, c) in self.changes.iter().enumerate() {
            if applied[k] {
                continue;
            }
            let due = c.t_s.is_some_and(|t| t_s >= t) || c.at_m.is_some_and(|x| x_m >= x);
            if due {
                for i in 0..4 {
                    if c.wheels[i] {
                        surfaces.set(i, c.surface);
                    }
                }
                applied[k] = true;
            }
        }
    }
}

/// The surfaces and load offsets in effect, advanced as the run reaches each change.
#[derive(Debug)]
pub(crate) struct Conditions<'a> {
    /// The surface under each wheel now.
    pub surfaces: CornerSurfaces,
    schedule: &'a SurfaceSchedule,
    applied: Vec<bool>,
    offsets_sorted: Vec<LoadOffsetChange>,
    /// The load offsets now \[N\].
    pub offsets_n: [f64; 4],
}

impl<'a> Conditions<'a> {
    /// The conditions at the start (nothing applied yet).
    pub fn new(
        surfaces: &CornerSurfaces,
        schedule: &'a SurfaceSchedule,
        load_offsets: &[LoadOffsetChange],
    ) -> Self {
        let mut offsets_sorted: Vec<LoadOffsetChange> = load_offsets.to_vec();
        offsets_sorted.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
        Self {
            surfaces: *surfaces,
            schedule,
            applied: vec![false; schedule.changes.len()],
            offsets_sorted,
            offsets_n: [0.0; 4],
        }
    }

    /// Applies what is due `t_s` after the start at distance `x_m`.
    pub fn advance(&mut self, t_s: f64, x_m: f64) {
        self.schedule
            .apply(&mut self.applied, t_s, x_m, &mut self.surfaces);
        for o in self.offsets_sorted.iter().take_while(|o| o.t_s <= t_s) {
            self.offsets_n = o.offsets_n;
        }
    }
}
