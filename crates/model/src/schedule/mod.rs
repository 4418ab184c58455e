//! Operations that change in time: the `[schedule]` of set points (RPM, the
//! rock-surface amplitude a0, the drawworks block velocity, the
//! autodriller's WOB target, the eq. 2 pressure gradient), each key a
//! [`Track`] of its own, interpolated linearly or held in steps between the
//! points that give it and held before the first and after the last.
//!
//! Everything the steppers need from a schedule is a closed form of time —
//! the value, its slope and its integral from t = 0 (the block position and
//! the excitation phase) — so a run's schedule has no state to carry from step
//! to step, and a checkpointed run resumes it exactly.
//!
//! Signs: `block_velocity` is positive **downward**, like u and the ROP
//! (lowering the block > 0, hoisting < 0). SI throughout (rpm for RPM).

mod read;
#[cfg(test)]
mod tests;

pub use read::read_schedule;

/// How a track goes from one of its points to the next.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interpolation {
    /// Straight lines between points (`hold = true` on a point makes the
    /// segment after it a step).
    Linear,
    /// Every value is held until the next point of its key.
    Step,
}

impl Interpolation {
    pub fn as_str(self) -> &'static str {
        match self {
            Interpolation::Linear => "linear",
            Interpolation::Step => "step",
        }
    }
}

/// The quantities a schedule may set, in the config's spelling.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ScheduleKey {
    /// Rotary speed, rpm.
    Rpm,
    /// Rock-surface amplitude a0, m.
    Amplitude,
    /// Drawworks block velocity, m/s, positive downward.
    BlockVelocity,
    /// Autodriller target (surface) WOB, N.
    Wob,
    /// Fluid pressure gradient of seed eq. 2, Pa/m.
    PressureGradient,
}

impl ScheduleKey {
    pub const ALL: [ScheduleKey; 5] = [
        ScheduleKey::Rpm,
        ScheduleKey::Amplitude,
        ScheduleKey::BlockVelocity,
        ScheduleKey::Wob,
        ScheduleKey::PressureGradient,
    ];

    pub fn name(self) -> &'static str {
        match self {
            ScheduleKey::Rpm => "rpm",
            ScheduleKey::Amplitude => "amplitude",
            ScheduleKey::BlockVelocity => "block_velocity",
            ScheduleKey::Wob => "wob",
            ScheduleKey::PressureGradient => "pressure_gradient",
        }
    }

    fn index(self) -> usize {
        self as usize
    }
}

/// One key's set points: strictly increasing times (s) and SI values; a
/// `hold` point keeps its value until the next point of the same key.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    times: Vec<f64>,
    values: Vec<f64>,
    /// Segment i (from point i to i + 1) is a step at `values[i]`.
    steps: Vec<bool>,
    /// `cumulative[i]` = ∫₀^{times[i]} value dt, so integrals are closed forms.
    cumulative: Vec<f64>,
}

impl Track {
    /// A track through `(time, value, hold)` points with strictly increasing
    /// times ≥ 0 (the reader checks that and names the point otherwise).
    pub fn new(points: &[(f64, f64, bool)], interpolation: Interpolation) -> Self {
        let times: Vec<f64> = points.iter().map(|p| p.0).collect();
        let values: Vec<f64> = points.iter().map(|p| p.1).collect();
        // The last point starts no segment: its flag is kept false so equal
        // tracks compare equal however their last point was written.
        let last = points.len().saturating_sub(1);
        let steps: Vec<bool> =
            points.iter().enumerate().map(|(i, p)| i < last && (p.2 || interpolation == Interpolation::Step)).collect();
        let mut cumulative = Vec::with_capacity(points.len());
        let mut area = values.first().map_or(0.0, |v| v * times[0]);
        for i in 0..points.len() {
            if i > 0 {
                area += segment_area(times[i - 1], times[i], values[i - 1], values[i], steps[i - 1]);
            }
            cumulative.push(area);
        }
        Track { times, values, steps, cumulative }
    }

    pub fn times(&self) -> &[f64] {
        &self.times
    }

    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The segment holding `t`: `None` before the first point or after the last.
    fn segment(&self, t: f64) -> Option<usize> {
        let n = self.times.len();
        if n < 2 || t < self.times[0] || t >= self.times[n - 1] {
            return None;
        }
        // The last point at or before t.
        Some(self.times.partition_point(|&ti| ti <= t) - 1)
    }

    /// The set point at time `t` (s), SI.
    pub fn value(&self, t: f64) -> f64 {
        match self.segment(t) {
            None if t < self.times[0] => self.values[0],
            None => *self.values.last().expect("a track has at least one point"),
            Some(i) if self.steps[i] => self.values[i],
            Some(i) => {
                let w = (t - self.times[i]) / (self.times[i + 1] - self.times[i]);
                self.values[i] + w * (self.values[i + 1] - self.values[i])
            }
        }
    }

    /// The slope d(value)/dt at `t`, SI per second (0 on steps and outside the
    /// points; at a point, the slope of the segment that starts there).
    pub fn slope(&self, t: f64) -> f64 {
        match self.segment(t) {
            Some(i) if !self.steps[i] => (self.values[i + 1] - self.values[i]) / (self.times[i + 1] - self.times[i]),
            _ => 0.0,
        }
    }

    /// `∫₀ᵗ value dt`, in closed form (the block position from the block
    /// velocity, the integrated RPM of the excitation phase).
    pub fn integral(&self, t: f64) -> f64 {
        let n = self.times.len();
        if t <= self.times[0] {
            return self.values[0] * t;
        }
        if t >= self.times[n - 1] {
            return self.cumulative[n - 1] + self.values[n - 1] * (t - self.times[n - 1]);
        }
        let i = self.segment(t).expect("t lies inside the points");
        let value_at_t = self.value(t);
        self.cumulative[i] + segment_area(self.times[i], t, self.values[i], value_at_t, self.steps[i])
    }
}

impl Track {
    /// `(value, slope, ∫₀ᵗ value dt)` at `t` with one segment search: what
    /// a stepper needs of a track each step.
    pub fn evaluate(&self, t: f64) -> (f64, f64, f64) {
        let n = self.times.len();
        match self.segment(t) {
            Some(i) => {
                let (t0, v0) = (self.times[i], self.values[i]);
                let (value, slope) = if self.steps[i] {
                    (v0, 0.0)
                } else {
                    let slope = (self.values[i + 1] - v0) / (self.times[i + 1] - t0);
                    let w = (t - t0) / (self.times[i + 1] - t0);
                    (v0 + w * (self.values[i + 1] - v0), slope)
                };
                (value, slope, self.cumulative[i] + segment_area(t0, t, v0, value, self.steps[i]))
            }
            None if t < self.times[0] => (self.values[0], 0.0, self.integral(t)),
            None => (self.values[n - 1], 0.0, self.integral(t)),
        }
    }
}

/// Area under one segment from `(t0, v0)` to `(t1, v1)`: a trapezoid, or a
/// rectangle at `v0` for a step.
fn segment_area(t0: f64, t1: f64, v0: f64, v1: f64, step: bool) -> f64 {
    if step {
        v0 * (t1 - t0)
    } else {
        0.5 * (v0 + v1) * (t1 - t0)
    }
}

/// The `[schedule]` table: one optional track per key.
#[derive(Debug, Clone, PartialEq)]
pub struct Schedule {
    pub interpolation: Interpolation,
    tracks: [Option<Track>; 5],
    /// Where each key was first given (`schedule.points.2.block_velocity`), for errors.
    origins: [Option<String>; 5],
    /// Where the points came from, for messages (`[schedule] points` or a file).
    pub source: String,
}

impl Schedule {
    pub fn new(interpolation: Interpolation, source: impl Into<String>) -> Self {
        Schedule { interpolation, tracks: Default::default(), origins: Default::default(), source: source.into() }
    }

    /// Sets `key`'s track.
    pub fn set(&mut self, key: ScheduleKey, track: Track) {
        self.tracks[key.index()] = Some(track);
    }

    /// Sets `key`'s track, remembering the config key it was first given at.
    pub fn set_with_origin(&mut self, key: ScheduleKey, track: Track, origin: String) {
        self.set(key, track);
        self.origins[key.index()] = Some(origin);
    }

    /// Where `key` was first given, for errors (`schedule.block_velocity` if unknown).
    pub fn origin(&self, key: ScheduleKey) -> String {
        self.origins[key.index()].clone().unwrap_or_else(|| format!("schedule.{}", key.name()))
    }

    /// The points again as inline TOML tables (SI values, exact), merged by
    /// time: what the resolved config stores in place of a schedule file.
    pub fn to_points(&self) -> Vec<toml::Table> {
        let mut times: Vec<f64> = self.tracks.iter().flatten().flat_map(|t| t.times.iter().copied()).collect();
        times.sort_by(f64::total_cmp);
        times.dedup();
        times
            .into_iter()
            .map(|time| {
                let mut point = toml::Table::new();
                point.insert("time".into(), format!("{time} s").into());
                let mut hold = false;
                for key in ScheduleKey::ALL {
                    let Some(track) = self.track(key) else { continue };
                    let Some(i) = track.times.iter().position(|&t| t == time) else { continue };
                    let value = track.values[i];
                    let text: toml::Value = match key {
                        ScheduleKey::Rpm => value.into(),
                        ScheduleKey::Amplitude => format!("{value} m").into(),
                        ScheduleKey::BlockVelocity => format!("{value} m/s").into(),
                        ScheduleKey::Wob => format!("{value} N").into(),
                        ScheduleKey::PressureGradient => format!("{value} Pa/m").into(),
                    };
                    point.insert(key.name().into(), text);
                    hold |= track.steps[i] && self.interpolation == Interpolation::Linear && i + 1 < track.times.len();
                }
                if hold {
                    point.insert("hold".into(), true.into());
                }
                point
            })
            .collect()
    }

    /// `key`'s track, if the schedule gives that key at all.
    pub fn track(&self, key: ScheduleKey) -> Option<&Track> {
        self.tracks[key.index()].as_ref()
    }

    /// The keys the schedule gives.
    pub fn keys(&self) -> impl Iterator<Item = ScheduleKey> + '_ {
        ScheduleKey::ALL.into_iter().filter(|k| self.track(*k).is_some())
    }

    /// The time of the last point of any key, s: after it every set point is
    /// constant (the stretch a steady state can be looked for in).
    pub fn last_change(&self) -> f64 {
        self.tracks.iter().flatten().filter_map(|t| t.times.last().copied()).fold(0.0, f64::max)
    }

    /// `key` at time `t`, or `constant` when the schedule does not give it.
    pub fn value_or(&self, key: ScheduleKey, t: f64, constant: f64) -> f64 {
        self.track(key).map_or(constant, |track| track.value(t))
    }

    /// Drawworks block position `z_d(t) = ∫₀ᵗ block_velocity dt`, m, positive
    /// downward; 0 when the schedule does not move the block.
    pub fn block_position(&self, t: f64) -> f64 {
        self.track(ScheduleKey::BlockVelocity).map_or(0.0, |track| track.integral(t))
    }

    /// Excitation phase `φ(t) = lobes · 2π/60 · ∫₀ᵗ RPM dt`, rad, with a
    /// constant `rpm` where the schedule gives none: integrated so that a
    /// change of RPM never jumps the rock surface.
    pub fn excitation_phase(&self, lobes: u32, rpm: f64, t: f64) -> f64 {
        let revolutions_per_minute_times_s = self.track(ScheduleKey::Rpm).map_or(rpm * t, |track| track.integral(t));
        f64::from(lobes) * std::f64::consts::TAU / 60.0 * revolutions_per_minute_times_s
    }
}
