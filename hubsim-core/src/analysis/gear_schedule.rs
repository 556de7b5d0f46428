//! A prescribed gear schedule for a cycle from the gears a run drove it in.
//!
//! The regulation cycles built in carry no gears: the robot driver shifts on engine speed
//! (`driver.upshift_rpm`, `driver.downshift_rpm`). For a manual car WLTP prescribes the gears
//! instead (GTR 15 Annex 2 computes them once per vehicle from its rated data), and they stay
//! the same whatever a stand is set to. [`with_gears_of_run`] gives that situation: the gears
//! the robot chose in one run, one per second of the trace, as the cycle's `gear` column, so
//! that other runs drive the same trace in the same gears at the same times.

use crate::cycle::DriveCycle;
use crate::error::Result;
use crate::run::Sample;

/// The gears a run drove in, as runs of samples in one gear (kept as the run streams its
/// samples: a few hundred entries over a cycle, not a sample each).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct GearRuns {
    /// Each run's gear and the time of its last sample \[s\], in order.
    runs: Vec<(f64, u8)>,
}

impl GearRuns {
    /// The runs of `samples` (ordered by time).
    pub fn of_samples(samples: &[Sample]) -> Self {
        let mut runs = Self::default();
        for s in samples {
            runs.record(s);
        }
        runs
    }

    /// Adds the next sample.
    pub fn record(&mut self, s: &Sample) {
        match self.runs.last_mut() {
            Some((t_end_s, gear)) if *gear == s.gear => *t_end_s = s.t_s,
            _ => self.runs.push((s.t_s, s.gear)),
        }
    }

    /// The gear engaged at `t_s`: the one of the first sample at or after `t_s` (the last
    /// one's beyond the end; 0 without samples).
    fn gear_at(&self, t_s: f64) -> u8 {
        let k = self.runs.partition_point(|&(t_end_s, _)| t_end_s < t_s);
        self.runs.get(k).or(self.runs.last()).map_or(0, |&(_, g)| g)
    }

    /// The gear for the trace's segment from `t0_s` to `t1_s`: the one engaged at its
    /// middle, or, if the gearbox was between gears (or in neutral) then, the one engaged at
    /// its end.
    fn segment_gear(&self, t0_s: f64, t1_s: f64) -> u8 {
        match self.gear_at(0.5 * (t0_s + t1_s)) {
            0 => self.gear_at(t1_s),
            g => g,
        }
    }
}

/// `cycle` with a prescribed gear per sample: for each segment of the trace the gear the run
/// of `samples` drove it in — the one engaged in the middle of the segment, or at its end if
/// the gearbox was between gears then; 0 (the robot's own choice) where the run stood in
/// neutral. Speeds (and grades) are the cycle's; the name says where the gears come
/// from.
///
/// ```
/// use hubsim_core::analysis::gear_schedule::with_gears_of_run;
/// use hubsim_core::cycle::DriveCycle;
/// use hubsim_core::run::Sample;
///
/// let cycle = DriveCycle::parse_csv("time_s,speed_kmh\n0,0\n1,10\n2,20\n3,20\n", "c")?;
/// // A run in 1st gear until 1.4 s, in neutral shifting until 1.6 s, then in 2nd.
/// let samples: Vec<Sample> = (1..=30)
///     .map(|k| {
///         let t_s = 0.1 * f64::from(k);
///         let gear = if t_s < 1.4 { 1 } else if t_s < 1.6 { 0 } else { 2 };
///         Sample { t_s, gear, ..Sample::default() }
///     })
///     .collect();
/// let geared = with_gears_of_run(&cycle, &samples)?;
/// assert!(geared.has_gears());
/// assert_eq!(geared.gear_at(0.2), Some(1));
/// // The middle of the second segment falls into the shift: its end's gear.
/// assert_eq!(geared.gear_at(1.2), Some(2));
/// assert_eq!(geared.speed_at(1.5), cycle.speed_at(1.5));
/// # Ok::<(), hubsim_core::Error>(())
/// ```
pub fn with_gears_of_run(cycle: &DriveCycle, samples: &[Sample]) -> Result<DriveCycle> {
    with_gears(cycle, &GearRuns::of_samples(samples))
}

/// `cycle` with the gears of `gears` prescribed, as [`with_gears_of_run`] does.
pub fn with_gears(cycle: &DriveCycle, gears: &GearRuns) -> Result<DriveCycle> {
    let points: Vec<(f64, f64)> = cycle.samples().collect();
    let mut csv = String::with_capacity(32 * points.len());
    csv.push_str(if cycle.has_grade() {
        "time_s,speed_mps,gear,grade_pct\n"
    } else {
        "time_s,speed_mps,gear\n"
    });
    for (k, &(t_s, v_mps)) in points.iter().enumerate() {
        let t_next = points.get(k + 1).map_or(t_s, |p| p.0);
        let gear = gears.segment_gear(t_s, t_next);
        csv.push_str(&format!("{t_s},{v_mps},{gear}"));
        if cycle.has_grade() {
            csv.push_str(&format!(",{}", 100.0 * cycle.grade_at(t_s).tan()));
        }
        csv.push('\n');
    }
    DriveCycle::parse_csv(&csv, &format!("{} (prescribed gears)", cycle.name))
}
