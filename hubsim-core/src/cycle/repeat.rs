//! A cycle driven several times back to back (a 24-hour durability or soak test of 48 WLTCs).

use super::{segment_slopes, uniform_interval, DriveCycle, Phase, MAX_DURATION_S};
use crate::error::{Error, Result};

/// Most repetitions asked for at once.
pub const MAX_REPEAT: u32 = 10_000;

impl DriveCycle {
    /// The cycle `n` times back to back: copy `i` (from 0) shifted by `i` times the cycle's
    /// duration, its first sample merged with the previous copy's last (so the cycle must end
    /// at the speed it starts at: the regulation cycles start and end at rest). Grade and gear
    /// columns repeat with it; the phases repeat as `NAME #2`, `NAME #3`, …; a stated distance is
    /// `n` times the cycle's. Errors: `n` outside 1…[`MAX_REPEAT`], a cycle that ends at another
    /// speed than it starts, or a result longer than [`MAX_DURATION_S`].
    ///
    /// ```
    /// use hubsim_core::cycle::DriveCycle;
    ///
    /// let cycle = DriveCycle::parse_csv("time_s,speed_kmh\n0,0\n10,36\n20,0\n", "c")?;
    /// let three = cycle.repeated(3)?;
    /// assert_eq!(three.duration_s(), 60.0);
    /// assert!((three.distance_m() - 3.0 * cycle.distance_m()).abs() < 1e-9);
    /// assert_eq!(three.speed_at(50.0), cycle.speed_at(10.0));
    /// # Ok::<(), hubsim_core::Error>(())
    /// ```
    pub fn repeated(&self, n: u32) -> Result<DriveCycle> {
        let error = |reason: String| Error::InvalidParameter {
            field: "cycle_repeat".into(),
            value: f64::from(n),
            reason,
        };
        if !(1..=MAX_REPEAT).contains(&n) {
            return Err(error(format!("must lie in [1, {MAX_REPEAT}]")));
        }
        if n == 1 {
            return Ok(self.clone());
        }
        let (first, last) = (self.speed_mps[0], self.speed_mps[self.speed_mps.len() - 1]);
        if (first - last).abs() > 1e-9 {
            return Err(error(format!(
                "cycle `{}` ends at {:.2} km/h but starts at {:.2} km/h: only a cycle that ends at its starting speed can be driven back to back",
                self.name,
                last * 3.6,
                first * 3.6
            )));
        }
        let period_s = self.duration_s();
        if f64::from(n) * period_s > MAX_DURATION_S {
            return Err(error(format!(
                "{n} × {period_s} s is longer than {MAX_DURATION_S} s"
            )));
        }
        let mut time_s = Vec::new();
        let mut speed_mps = Vec::new();
        let mut grade_rad = self.grade_rad.as_ref().map(|_| Vec::new());
        let mut gear = self.gear.as_ref().map(|_| Vec::new());
        let mut phases = Vec::new();
        for i in 0..n {
            let shift_s = f64::from(i) * period_s;
            for k in usize::from(i > 0)..self.time_s.len() {
                time_s.push(self.time_s[k] + shift_s);
                speed_mps.push(self.speed_mps[k]);
                if let (Some(out), Some(g)) = (grade_rad.as_mut(), self.grade_rad.as_ref()) {
                    out.push(g[k]);
                }
                if let (Some(out), Some(g)) = (gear.as_mut(), self.gear.as_ref()) {
                    out.push(g[k]);
                }
            }
            phases.extend(self.phases.iter().map(|p| Phase {
                name: if i == 0 {
                    p.name.clone()
                } else {
                    format!("{} #{}", p.name, i + 1)
                },
                start_s: p.start_s + shift_s,
                end_s: p.end_s + shift_s,
            }));
        }
        let uniform_dt_s = uniform_interval(&time_s);
        Ok(DriveCycle {
            name: format!("{} ×{n}", self.name),
            title: self.title.clone(),
            uniform_dt_s,
            inv_dt: uniform_dt_s.map_or(0.0, |dt| 1.0 / dt),
            slope_mps2: segment_slopes(&time_s, &speed_mps),
            time_s,
            speed_mps,
            grade_rad,
            gear,
            phases,
            stated_distance_m: self.stated_distance_m.map(|d| d * f64::from(n)),
            stated_max_kmh: self.stated_max_kmh,
        })
    }
}
