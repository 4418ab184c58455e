//! Running statistics of a run: extremes, mean and RMS fluctuation of each
//! force, peak accelerations, and where the linear (bonded) model breaks
//! down because the WOB would go tensile (the bit would lift off).

/// Min, max, mean and RMS of one series, accumulated without storing it.
use bitbounce_state::{scoped, Persist, StateError, StateVisitor, VisitorExt};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeriesStatistics {
    pub min: f64,
    pub max: f64,
    sum: f64,
    sum_sq: f64,
    pub count: u64,
}

impl Default for SeriesStatistics {
    fn default() -> Self {
        SeriesStatistics { min: f64::INFINITY, max: f64::NEG_INFINITY, sum: 0.0, sum_sq: 0.0, count: 0 }
    }
}

impl SeriesStatistics {
    pub fn push(&mut self, value: f64) {
        self.min = self.min.min(value);
        self.max = self.max.max(value);
        self.sum += value;
        self.sum_sq += value * value;
        self.count += 1;
    }

    /// Widens the extremes to `value` without counting it in the mean (a
    /// peak between samples, e.g. at a sub-cycled bit's own steps).
    pub fn include(&mut self, value: f64) {
        self.min = self.min.min(value);
        self.max = self.max.max(value);
    }

    pub fn mean(&self) -> f64 {
        self.sum / self.count as f64
    }

    /// Root-mean-square deviation from the mean.
    pub fn rms_fluctuation(&self) -> f64 {
        let mean = self.mean();
        (self.sum_sq / self.count as f64 - mean * mean).max(0.0).sqrt()
    }

    /// Half the peak-to-peak range: the fluctuation amplitude "±X".
    pub fn half_range(&self) -> f64 {
        0.5 * (self.max - self.min)
    }

    /// Largest |value|.
    pub fn peak_magnitude(&self) -> f64 {
        self.max.abs().max(self.min.abs())
    }
}

/// Statistics of a whole run, fed once per step.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RunStatistics {
    pub wob: SeriesStatistics,
    pub hook_load: SeriesStatistics,
    pub hook_load_scenario1: SeriesStatistics,
    pub hook_load_scenario2: SeriesStatistics,
    pub acceleration_top: SeriesStatistics,
    pub acceleration_collar_bottom: SeriesStatistics,
    pub acceleration_bit: SeriesStatistics,
    /// Steps at which the bonded WOB was tensile (the linear model is invalid there).
    pub tensile_wob_steps: u64,
    /// Separate spells of tensile WOB (would-be lift-offs).
    pub tensile_wob_spells: u64,
    /// Time of the first tensile WOB, s.
    pub first_tensile_wob_time: Option<f64>,
    in_spell: bool,
}

impl RunStatistics {
    /// Counts a step's WOB towards the tensile-WOB (lift-off) tally.
    pub fn push_wob(&mut self, time: f64, wob: f64) {
        self.wob.push(wob);
        if wob < 0.0 {
            self.tensile_wob_steps += 1;
            if !self.in_spell {
                self.tensile_wob_spells += 1;
                self.first_tensile_wob_time.get_or_insert(time);
            }
            self.in_spell = true;
        } else {
            self.in_spell = false;
        }
    }
}

// ---- state persistence (checkpoints): every accumulator, bit for bit ----

impl Persist for SeriesStatistics {
    fn persist(&mut self, state: &mut dyn StateVisitor) -> Result<(), StateError> {
        let mut sums = [self.min, self.max, self.sum, self.sum_sq];
        state.f64s("min_max_sum_sum_sq", &mut sums)?;
        [self.min, self.max, self.sum, self.sum_sq] = sums;
        state.u64("count", &mut self.count)
    }
}

impl Persist for RunStatistics {
    fn persist(&mut self, state: &mut dyn StateVisitor) -> Result<(), StateError> {
        for (name, series) in [
            ("wob", &mut self.wob),
            ("hook_load", &mut self.hook_load),
            ("hook_load_scenario1", &mut self.hook_load_scenario1),
            ("hook_load_scenario2", &mut self.hook_load_scenario2),
            ("acceleration_top", &mut self.acceleration_top),
            ("acceleration_collar_bottom", &mut self.acceleration_collar_bottom),
            ("acceleration_bit", &mut self.acceleration_bit),
        ] {
            scoped(state, name, series)?;
        }
        state.u64("tensile_wob_steps", &mut self.tensile_wob_steps)?;
        state.u64("tensile_wob_spells", &mut self.tensile_wob_spells)?;
        state.option_f64("first_tensile_wob_time", &mut self.first_tensile_wob_time)?;
        state.bool("in_spell", &mut self.in_spell)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// A sampled sine A·sin + c over whole periods: mean c, RMS A/√2,
    /// half range A.
    #[test]
    fn sine_statistics_match_closed_form() {
        let mut stats = SeriesStatistics::default();
        let n = 10_000;
        for i in 0..n {
            stats.push(3.0 + 2.0 * (std::f64::consts::TAU * i as f64 / n as f64 * 5.0).sin());
        }
        assert_relative_eq!(stats.mean(), 3.0, max_relative = 1e-12);
        assert_relative_eq!(stats.rms_fluctuation(), 2.0 / 2f64.sqrt(), max_relative = 1e-9);
        assert_relative_eq!(stats.half_range(), 2.0, max_relative = 1e-6);
    }

    #[test]
    fn tensile_spells_are_counted_once_each() {
        let mut stats = RunStatistics::default();
        for (i, wob) in [5.0, -1.0, -2.0, 3.0, -1.0, 4.0].iter().enumerate() {
            stats.push_wob(i as f64, *wob);
        }
        assert_eq!(stats.tensile_wob_steps, 3);
        assert_eq!(stats.tensile_wob_spells, 2);
        assert_eq!(stats.first_tensile_wob_time, Some(1.0));
    }
}
