//! Bit bounce: lift-off and landing events of a bit that may leave the rock,
//! and the statistics of the bouncing over the steady part of a run —
//! fraction of time off bottom, bounces per second, flight durations, gaps,
//! landing velocities, impact forces, and the WOB it leaves.

use crate::statistics::SeriesStatistics;
use bitbounce_state::{scoped, Persist, StateError, StateVisitor, VisitorExt};

/// One flight of the bit: from lift-off to landing, and the impact after it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounce {
    /// s
    pub lift_off_time: f64,
    /// s (NaN while still in flight at the end of the run)
    pub landing_time: f64,
    /// Largest gap between bit and rock during the flight, m.
    pub max_gap: f64,
    /// Closing speed of bit and rock at landing, m/s (positive: bit moving into the rock).
    pub landing_velocity: f64,
    /// Largest contact force between this landing and the next lift-off, N.
    pub peak_impact_force: f64,
}

impl Bounce {
    /// s
    pub fn flight_duration(&self) -> f64 {
        self.landing_time - self.lift_off_time
    }
}

/// Off bottom and on bottom (issue 13): a flight is the bit *off bottom*,
/// not a bounce, when it lasts longer than `threshold` (s; the excitation
/// period at its lift-off — see [`off_bottom_threshold`]) — the block
/// hoisting it clear, or a drill-off; a bounce is shorter. One still in
/// flight at `end` (s) counts with its flight so far. Its landing, if any,
/// is the bit back *on bottom* (tagging bottom).
pub fn is_off_bottom(bounce: &Bounce, threshold: f64, end: f64) -> bool {
    let landed_or_end = if bounce.landing_time.is_finite() { bounce.landing_time } else { end };
    landed_or_end - bounce.lift_off_time > threshold
}

/// The flight an off-bottom spell outlasts at a lift-off with `lobes` and
/// `rpm` applied, s: one excitation period `60/(lobes · RPM)`, or 1 s
/// without rotation (no excitation to bounce on).
pub fn off_bottom_threshold(lobes: u32, rpm: f64) -> f64 {
    if rpm > 0.0 && lobes > 0 {
        60.0 / (f64::from(lobes) * rpm)
    } else {
        1.0
    }
}

/// The state of the bit–rock contact at one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactSample {
    /// s
    pub time: f64,
    /// Contact force, N (compression positive, 0 in flight).
    pub force: f64,
    /// Gap between bit and rock, m (0 in contact).
    pub gap: f64,
    /// Bit velocity minus rock velocity, m/s (positive: closing in).
    pub closing_velocity: f64,
    pub in_contact: bool,
    /// A bit with a step of its own: what its sub-steps saw between this
    /// sample and the next (`None`: the sample says all).
    pub substeps: Option<SubstepContact>,
}

/// The contact between two samples, at a sub-cycled bit's own steps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SubstepContact {
    /// Fraction of the interval in flight.
    pub flight_fraction: f64,
    /// Lift-offs in the interval.
    pub lift_offs: u32,
    /// Largest contact force in the interval, N.
    pub force_max: f64,
}

/// Follows the contact step by step, holding the flights not yet handed
/// on and the statistics of the steady part (`time ≥ steady_from`).
///
/// Memory stays flat when the caller streams the flights out: a flight is
/// *finished* once the next lift-off ends its impact (its peak force is
/// final), and [`Self::take_finished`] hands finished flights over a block
/// at a time. Without a caller (a sweep cell, a test) they all stay here.
#[derive(Debug, Clone)]
pub struct BounceTracker {
    steady_from: f64,
    /// Finished flights not yet taken, oldest first.
    finished: Vec<Bounce>,
    /// The latest flight, whose impact may still be going on.
    current: Option<Bounce>,
    /// Flights handed over by [`Self::take_finished`].
    taken: u64,
    /// Off-bottom spells among the flights taken (few: each outlasts an
    /// excitation period), for `/events/off_bottom_time`.
    off_bottom: Vec<Bounce>,
    in_contact: bool,
    /// Steps in the steady part, the steps' worth in flight there, and the
    /// lift-offs there (at a sub-cycled bit's own steps where given).
    steady_steps: u64,
    steady_flight_steps: f64,
    steady_lift_offs: u64,
    first_steady_time: Option<f64>,
    last_time: f64,
    /// Contact force (the WOB of a bit that can lift off) over the steady part.
    pub steady_wob: SeriesStatistics,
}

impl BounceTracker {
    pub fn new(steady_from: f64) -> Self {
        BounceTracker {
            steady_from,
            finished: Vec::new(),
            current: None,
            taken: 0,
            off_bottom: Vec::new(),
            in_contact: true,
            steady_steps: 0,
            steady_flight_steps: 0.0,
            steady_lift_offs: 0,
            first_steady_time: None,
            last_time: 0.0,
            steady_wob: SeriesStatistics::default(),
        }
    }

    pub fn push(&mut self, sample: ContactSample) {
        if self.in_contact && !sample.in_contact {
            let flight = Bounce {
                lift_off_time: sample.time,
                landing_time: f64::NAN,
                max_gap: sample.gap,
                landing_velocity: f64::NAN,
                peak_impact_force: f64::NAN,
            };
            if let Some(done) = self.current.replace(flight) {
                self.finished.push(done);
            }
        }
        if let Some(flight) = self.current.as_mut() {
            if !sample.in_contact {
                flight.max_gap = flight.max_gap.max(sample.gap);
            } else if !self.in_contact {
                flight.landing_time = sample.time;
                flight.landing_velocity = sample.closing_velocity;
                flight.peak_impact_force = sample.force;
            } else if flight.landing_time.is_finite() {
                flight.peak_impact_force = flight.peak_impact_force.max(sample.force);
            }
            if let Some(sub) = sample.substeps.filter(|_| flight.landing_time.is_finite()) {
                flight.peak_impact_force = flight.peak_impact_force.max(sub.force_max);
            }
        }
        let lifted = self.in_contact && !sample.in_contact;
        self.in_contact = sample.in_contact;
        self.last_time = sample.time;
        if sample.time >= self.steady_from {
            self.first_steady_time.get_or_insert(sample.time);
            self.steady_steps += 1;
            self.steady_wob.push(sample.force);
            match sample.substeps {
                Some(sub) => {
                    self.steady_flight_steps += sub.flight_fraction;
                    self.steady_lift_offs += u64::from(sub.lift_offs);
                    self.steady_wob.include(sub.force_max);
                }
                None => {
                    if !sample.in_contact {
                        self.steady_flight_steps += 1.0;
                    }
                    if lifted {
                        self.steady_lift_offs += 1;
                    }
                }
            }
        }
    }

    /// The oldest `block` finished flights, once that many are waiting
    /// (`None` before), handed over for good; the off-bottom spells among
    /// them (`is_spell`) are kept for [`Self::off_bottom_spells`].
    pub fn take_finished(&mut self, block: usize, is_spell: impl Fn(&Bounce) -> bool) -> Option<Vec<Bounce>> {
        let block = block.max(1);
        if self.finished.len() < block {
            return None;
        }
        let taken: Vec<Bounce> = self.finished.drain(..block).collect();
        self.off_bottom.extend(taken.iter().filter(|b| is_spell(b)).copied());
        self.taken += block as u64;
        Some(taken)
    }

    /// Flights handed over by [`Self::take_finished`] so far.
    pub fn taken(&self) -> u64 {
        self.taken
    }

    /// The flights not handed over: the finished ones, then the latest.
    pub fn bounces(&self) -> impl Iterator<Item = &Bounce> {
        self.finished.iter().chain(self.current.as_ref())
    }

    /// Off-bottom spells among the flights handed over.
    pub fn off_bottom_spells(&self) -> &[Bounce] {
        &self.off_bottom
    }

    /// Every lift-off of the run (handed over or not).
    pub fn lift_offs(&self) -> u64 {
        self.taken + self.bounces().count() as u64
    }

    /// Fraction of the steady part's steps spent off bottom.
    pub fn lift_off_fraction(&self) -> f64 {
        if self.steady_steps == 0 {
            return f64::NAN;
        }
        self.steady_flight_steps / self.steady_steps as f64
    }

    /// Lift-offs per second in the steady part.
    pub fn bounces_per_second(&self) -> f64 {
        let Some(start) = self.first_steady_time else { return f64::NAN };
        let span = self.last_time - start;
        if span <= 0.0 {
            return f64::NAN;
        }
        self.steady_lift_offs as f64 / span
    }

    /// Bounces not handed over that lifted off in the steady part (all of
    /// them when nothing streams them out).
    pub fn steady_bounces(&self) -> impl Iterator<Item = &Bounce> {
        let from = self.first_steady_time.unwrap_or(f64::INFINITY);
        self.bounces().filter(move |b| b.lift_off_time >= from)
    }
}

// ---- state persistence (checkpoints): the flights not handed over and the steady counts ----

impl BounceTracker {
    /// Moves the start of the steady part to `steady_from` (s) when no
    /// sample has reached it yet (a run continued to a longer duration
    /// whose second half is still ahead): then the steady statistics are
    /// exactly those of a run of that duration. Returns whether it could.
    pub fn restart_steady_part(&mut self, steady_from: f64) -> bool {
        if steady_from == self.steady_from {
            return true;
        }
        if self.last_time >= steady_from {
            return false;
        }
        self.steady_from = steady_from;
        (self.steady_steps, self.steady_flight_steps, self.steady_lift_offs, self.first_steady_time) =
            (0, 0.0, 0, None);
        self.steady_wob = SeriesStatistics::default();
        true
    }
}

impl Persist for BounceTracker {
    fn persist(&mut self, state: &mut dyn StateVisitor) -> Result<(), StateError> {
        persist_flights(state, "bounces", &mut self.finished)?;
        let mut current: Vec<Bounce> = self.current.into_iter().collect();
        persist_flights(state, "current", &mut current)?;
        self.current = current.first().copied();
        persist_flights(state, "off_bottom", &mut self.off_bottom)?;
        state.u64("taken", &mut self.taken)?;
        state.f64("steady_from", &mut self.steady_from)?;
        state.bool("in_contact", &mut self.in_contact)?;
        state.u64("steady_steps", &mut self.steady_steps)?;
        state.f64("steady_flight_steps", &mut self.steady_flight_steps)?;
        state.u64("steady_lift_offs", &mut self.steady_lift_offs)?;
        state.option_f64("first_steady_time", &mut self.first_steady_time)?;
        state.f64("last_time", &mut self.last_time)?;
        scoped(state, "steady_wob", &mut self.steady_wob)
    }
}

/// Saves or restores a list of flights as one flat `f64` array, five values each.
fn persist_flights(state: &mut dyn StateVisitor, name: &str, flights: &mut Vec<Bounce>) -> Result<(), StateError> {
    let mut flat: Vec<f64> = flights
        .iter()
        .flat_map(|b| [b.lift_off_time, b.landing_time, b.max_gap, b.landing_velocity, b.peak_impact_force])
        .collect();
    state.f64_vec(name, &mut flat)?;
    *flights = flat
        .chunks_exact(5)
        .map(|b| Bounce {
            lift_off_time: b[0],
            landing_time: b[1],
            max_gap: b[2],
            landing_velocity: b[3],
            peak_impact_force: b[4],
        })
        .collect();
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Off bottom: a flight longer than one excitation period (60/(3·120)
    /// = 1/6 s at 120 RPM, 3 lobes; 1 s without rotation), counted to the
    /// run's end while still in flight.
    #[test]
    fn off_bottom_is_a_flight_longer_than_an_excitation_period() {
        let flight = |lift_off_time: f64, landing_time: f64| Bounce {
            lift_off_time,
            landing_time,
            max_gap: 0.0,
            landing_velocity: 0.0,
            peak_impact_force: 0.0,
        };
        let period = off_bottom_threshold(3, 120.0);
        assert!((period - 1.0 / 6.0).abs() < 1e-15);
        assert_eq!(off_bottom_threshold(3, 0.0), 1.0);
        assert!(!is_off_bottom(&flight(10.0, 10.1), period, 60.0));
        assert!(is_off_bottom(&flight(10.0, 10.2), period, 60.0));
        assert!(is_off_bottom(&flight(59.9, f64::NAN), 0.05, 60.0));
        assert!(!is_off_bottom(&flight(59.9, f64::NAN), period, 60.0));
    }

    fn sample(time: f64, in_contact: bool, force: f64, gap: f64, closing_velocity: f64) -> ContactSample {
        ContactSample { time, force, gap, closing_velocity, in_contact, substeps: None }
    }

    /// A made-up contact history: contact, a flight with a peak gap, landing
    /// at 0.3 m/s with an impact peak, then a second flight into the steady part.
    #[test]
    fn bounces_are_recorded_with_their_extremes() {
        let mut tracker = BounceTracker::new(0.5);
        let history = [
            sample(0.0, true, 100.0, 0.0, 0.0),
            sample(0.1, false, 0.0, 0.001, -0.1),
            sample(0.2, false, 0.0, 0.004, 0.0),
            sample(0.3, false, 0.0, 0.002, 0.2),
            sample(0.4, true, 300.0, 0.0, 0.3),
            sample(0.5, true, 500.0, 0.0, 0.1),
            sample(0.6, true, 200.0, 0.0, 0.0),
            sample(0.7, false, 0.0, 0.001, -0.1),
            sample(0.8, false, 0.0, 0.002, -0.1),
            sample(0.9, true, 50.0, 0.0, 0.1),
        ];
        for s in history {
            tracker.push(s);
        }
        assert_eq!(tracker.lift_offs(), 2);
        let first = *tracker.bounces().next().expect("a flight");
        assert_eq!((first.lift_off_time, first.landing_time, first.max_gap), (0.1, 0.4, 0.004));
        assert_eq!((first.landing_velocity, first.peak_impact_force), (0.3, 500.0));
        assert!((first.flight_duration() - 0.3).abs() < 1e-15);
        // Steady part: 0.5 … 0.9, five steps, two of them in flight, one lift-off in 0.4 s.
        assert!((tracker.lift_off_fraction() - 0.4).abs() < 1e-15);
        assert!((tracker.bounces_per_second() - 2.5).abs() < 1e-12);
        assert_eq!(tracker.steady_wob.max, 500.0);
    }

    /// Streaming a block at a time hands over exactly the flights a tracker
    /// keeping them all holds, in order, each with its final impact peak
    /// (a flight is finished only at the next lift-off); the off-bottom
    /// spells are kept from the flights taken.
    #[test]
    fn flights_streamed_in_blocks_are_the_flights_kept() {
        let (mut kept, mut streamed) = (BounceTracker::new(0.0), BounceTracker::new(0.0));
        let mut taken = Vec::new();
        // 10 flights: lift-off at 1.0·i s, in flight 0.1 s (0.5 s for every
        // fourth: an off-bottom spell over a 0.3 s threshold), an impact
        // peak of 100·i N one step after landing.
        for i in 0..10 {
            let t = f64::from(i);
            let flight = if i % 4 == 3 { 0.5 } else { 0.1 };
            let history = [
                sample(t, true, 10.0, 0.0, 0.0),
                sample(t + 0.01, false, 0.0, 0.001 * t, -0.1),
                sample(t + flight, true, 50.0, 0.0, 0.2 + t),
                sample(t + flight + 0.01, true, 100.0 * t, 0.0, 0.0),
            ];
            for s in history {
                kept.push(s);
                streamed.push(s);
                if let Some(block) = streamed.take_finished(3, |b| b.flight_duration() > 0.3) {
                    taken.extend(block);
                }
            }
        }
        assert_eq!(streamed.taken(), 9, "three blocks of 3: the 10th flight is the current one");
        assert_eq!((kept.lift_offs(), streamed.lift_offs()), (10, 10));
        let all: Vec<Bounce> = kept.bounces().copied().collect();
        let joined: Vec<Bounce> = taken.iter().chain(streamed.bounces()).copied().collect();
        assert_eq!(all, joined);
        assert_eq!(all[5].peak_impact_force, 500.0);
        let spells: Vec<f64> = streamed.off_bottom_spells().iter().map(|b| b.lift_off_time).collect();
        assert_eq!(spells, [3.01, 7.01]);
    }
}
