//! The figures of a finished run: stored as attributes of `/summary` and
//! printed as one screen. Both come from the same list.

use crate::recorder::STEADY_SERIES;
use crate::units;
use bitbounce_coupling::bounce::{Bounce, BounceTracker};
use bitbounce_coupling::rop::RopTracker;
use bitbounce_coupling::{RunStatistics, SeriesStatistics, StaticState, SteadyState, Verdict};
use bitbounce_integrator::StepPlan;
use bitbounce_model::display::LengthScale;
use bitbounce_model::STANDARD_GRAVITY;
use bitbounce_store::{AttrValue, RunWriter, StoreError};

/// `/summary` attributes (SI).
pub fn summary_attributes(stats: &RunStatistics, statics: &StaticState, plan: &StepPlan) -> Vec<(String, AttrValue)> {
    let mut attrs = vec![
        ("static_wob".to_string(), AttrValue::F64(statics.wob)),
        ("static_hook_load".to_string(), AttrValue::F64(statics.hook_load)),
        ("buoyed_weight".to_string(), AttrValue::F64(statics.buoyed_weight)),
        ("dt".to_string(), AttrValue::F64(plan.dt)),
        ("courant".to_string(), AttrValue::F64(plan.courant)),
        ("steps".to_string(), AttrValue::U64(plan.steps)),
    ];
    for (name, series, reference) in force_rows(stats, statics) {
        attrs.extend([
            (format!("{name}_min"), AttrValue::F64(series.min)),
            (format!("{name}_max"), AttrValue::F64(series.max)),
            (format!("{name}_mean"), AttrValue::F64(series.mean())),
            (format!("{name}_rms_fluctuation"), AttrValue::F64(series.rms_fluctuation())),
            (format!("{name}_fluctuation"), AttrValue::F64(series.half_range())),
            (format!("{name}_fluctuation_percent"), AttrValue::F64(percent(series.half_range(), reference))),
        ]);
    }
    for (probe, series) in acceleration_rows(stats) {
        attrs.push((format!("peak_acceleration_{probe}"), AttrValue::F64(series.peak_magnitude())));
    }
    attrs.extend([
        ("tensile_wob_steps".to_string(), AttrValue::U64(stats.tensile_wob_steps)),
        (
            "tensile_wob_fraction".to_string(),
            AttrValue::F64(stats.tensile_wob_steps as f64 / stats.wob.count.max(1) as f64),
        ),
        ("lift_off_count".to_string(), AttrValue::U64(stats.tensile_wob_spells)),
        ("first_tensile_wob_time".to_string(), AttrValue::F64(stats.first_tensile_wob_time.unwrap_or(f64::NAN))),
    ]);
    attrs
}

/// A figure of the printed summary: `value` to `decimals`, or "—" where
/// there is none (an empty window's NaN or ±inf is never printed).
fn figure(value: f64, decimals: usize) -> String {
    if value.is_finite() {
        format!("{value:.decimals$}")
    } else {
        "—".to_string()
    }
}

/// The statistic `f` of `series`, NaN when it saw no sample (its min and
/// max would be ±inf, its mean 0/0).
fn over(series: &SeriesStatistics, f: impl Fn(&SeriesStatistics) -> f64) -> f64 {
    if series.count == 0 {
        f64::NAN
    } else {
        f(series)
    }
}

fn percent(value: f64, reference: f64) -> f64 {
    if reference == 0.0 {
        f64::NAN
    } else {
        100.0 * value / reference.abs()
    }
}

/// (attribute stem, statistics, reference for %) of each force.
fn force_rows<'a>(stats: &'a RunStatistics, statics: &StaticState) -> [(&'static str, &'a SeriesStatistics, f64); 4] {
    [
        ("wob", &stats.wob, statics.wob),
        ("hook_load", &stats.hook_load, statics.hook_load),
        ("hook_load_scenario1", &stats.hook_load_scenario1, statics.hook_load),
        ("hook_load_scenario2", &stats.hook_load_scenario2, statics.hook_load),
    ]
}

fn acceleration_rows(stats: &RunStatistics) -> [(&'static str, &SeriesStatistics); 3] {
    [
        ("top", &stats.acceleration_top),
        ("collar_bottom", &stats.acceleration_collar_bottom),
        ("bit", &stats.acceleration_bit),
    ]
}

/// The one-screen summary, in the output's units (`--units`).
pub fn print_summary(stats: &RunStatistics, statics: &StaticState, simulated: f64) {
    let force = units::unit("N", LengthScale::Geometry);
    outln!(
        "static: buoyed weight {}, WOB0 {}, hook load HL0 {}",
        force.format(statics.buoyed_weight, 1),
        force.format(statics.wob, 1),
        force.format(statics.hook_load, 1)
    );
    outln!("over {simulated:.3} s, every step:");
    outln!("  {:<22} {:>10} {:>10} {:>10} {:>12} {:>9}", force.label, "min", "max", "mean", "fluctuation", "% static");
    let labels = ["WOB", "hook load (deadline)", "hook load scenario 1", "hook load scenario 2"];
    for (label, (_, series, reference)) in labels.iter().zip(force_rows(stats, statics)) {
        let shown = |f: fn(&SeriesStatistics) -> f64| figure(force.show(over(series, f)), 2);
        let share = percent(over(series, SeriesStatistics::half_range), reference);
        outln!(
            "  {:<22} {:>10} {:>10} {:>10} {:>12} {:>9}",
            label,
            shown(|s| s.min),
            shown(|s| s.max),
            shown(SeriesStatistics::mean),
            format!("±{}", shown(SeriesStatistics::half_range)),
            if share.is_finite() { format!("{share:.1}%") } else { "—".to_string() }
        );
    }
    let acceleration = units::unit("m/s^2", LengthScale::Geometry);
    let accelerations: Vec<String> = acceleration_rows(stats)
        .iter()
        .map(|(probe, s)| {
            format!(
                "{} {} ({:.2} g)",
                probe.replace('_', " "),
                acceleration.format(s.peak_magnitude(), 2),
                s.peak_magnitude() / STANDARD_GRAVITY
            )
        })
        .collect();
    outln!("peak acceleration: {}", accelerations.join(", "));
}

/// The bonded model's verdict on lift-off: where its WOB went tensile.
pub fn print_tensile_wob(stats: &RunStatistics) {
    if stats.tensile_wob_steps == 0 {
        outln!("lift-off: none (the WOB stayed compressive)");
    } else {
        outln!(
            "lift-off: linear model invalid: the bit would lift off — WOB tensile in {} spells, {:.1}% of steps, first at t = {:.4} s",
            stats.tensile_wob_spells,
            100.0 * stats.tensile_wob_steps as f64 / stats.wob.count.max(1) as f64,
            stats.first_tensile_wob_time.unwrap_or(f64::NAN)
        );
    }
}

/// `/summary` attributes of the steady state: `steady_settled`,
/// `steady_period_change`, `steady_periods`, `steady_verdict` (why (not)
/// settled, one sentence), and per series
/// `steady_<series>_{amplitude,phase,mean,peak}` (NaN where there is none).
pub fn steady_attributes(steady: &SteadyState) -> Vec<(String, AttrValue)> {
    let mut attrs = vec![
        ("steady_settled".to_string(), AttrValue::Bool(steady.settled)),
        ("steady_period_change".to_string(), AttrValue::F64(steady.period_change)),
        ("steady_periods".to_string(), AttrValue::U64(steady.periods as u64)),
        ("steady_verdict".to_string(), AttrValue::Str(steady.verdict.to_string())),
    ];
    for (name, harmonic) in STEADY_SERIES.iter().zip(&steady.harmonics) {
        let pick = |f: fn(&bitbounce_coupling::Harmonic) -> f64| harmonic.as_ref().map(f).unwrap_or(f64::NAN);
        attrs.extend([
            (format!("steady_{name}_amplitude"), AttrValue::F64(pick(|h| h.amplitude))),
            (format!("steady_{name}_phase"), AttrValue::F64(pick(|h| h.phase))),
            (format!("steady_{name}_mean"), AttrValue::F64(pick(|h| h.mean))),
            (format!("steady_{name}_peak"), AttrValue::F64(pick(|h| h.peak))),
        ]);
    }
    attrs
}

/// One line on the steady state, or why there is none; `from` (s) is where
/// the last constant stretch of a schedule begins (0: no schedule).
pub fn print_steady_state(steady: &SteadyState, window: usize, from: f64) {
    let amplitude = |name: &str| {
        STEADY_SERIES
            .iter()
            .position(|s| *s == name)
            .and_then(|i| steady.harmonics[i])
            .map(|h| h.amplitude)
            .unwrap_or(f64::NAN)
    };
    let stretch = if from > 0.0 {
        format!(" of the schedule's last constant stretch (t ≥ {from:.3} s)")
    } else {
        String::new()
    };
    match steady.verdict {
        Verdict::Undersampled { .. } | Verdict::TooShort { .. } if from <= 0.0 => {
            outln!("steady state: {}", steady.verdict);
            return;
        }
        _ => {}
    }
    if from > 0.0 && steady.periods < window.max(2) {
        outln!(
            "steady state: none — {} periods whole{stretch}, fewer than the {window} asked (simulation.steady_periods); run longer after the last change",
            steady.periods
        );
        return;
    }
    let (vibration, force) = (units::unit("m", LengthScale::Vibration), units::unit("N", LengthScale::Geometry));
    outln!(
        "steady state over the last {} of {window} periods{stretch} (change {:.1e} per period): amplitude top {}, \
         collar bottom {}, WOB ±{}, hook load ±{} — {}",
        steady.periods,
        steady.period_change,
        vibration.format(amplitude("displacement_top"), 3),
        vibration.format(amplitude("displacement_collar_bottom"), 3),
        force.format(amplitude("wob"), 2),
        force.format(amplitude("hook_load"), 2),
        steady.verdict
    );
}

/// `/summary` attributes of a unilateral run, over its steady part (the
/// second half of the run): `lift_off_fraction` (of the steps, 1),
/// `bounces_per_second` (1/s), `lift_offs` (all, count), and
/// `steady_contact_wob_{min,max,mean,rms}` (N; rms is the RMS fluctuation
/// about the mean) of the contact force.
pub fn bounce_attributes(bounce: &BounceTracker, contact_residual: Option<f64>) -> Vec<(String, AttrValue)> {
    let wob = &bounce.steady_wob;
    let residual = contact_residual.map(|r| ("contact_law_residual".to_string(), AttrValue::F64(r)));
    let mut attributes = vec![
        ("lift_off_fraction".into(), AttrValue::F64(bounce.lift_off_fraction())),
        ("bounces_per_second".into(), AttrValue::F64(bounce.bounces_per_second())),
        ("lift_offs".into(), AttrValue::U64(bounce.lift_offs())),
        // NaN, not ±inf or 0, when the steady part saw no sample.
        ("steady_contact_wob_min".into(), AttrValue::F64(over(wob, |s| s.min))),
        ("steady_contact_wob_max".into(), AttrValue::F64(over(wob, |s| s.max))),
        ("steady_contact_wob_mean".into(), AttrValue::F64(over(wob, SeriesStatistics::mean))),
        ("steady_contact_wob_rms".into(), AttrValue::F64(over(wob, SeriesStatistics::rms_fluctuation))),
    ];
    attributes.extend(residual);
    attributes
}

/// The `/events` table of a unilateral run: one entry per lift-off, as 1-D
/// datasets `lift_off_time`, `landing_time`, `flight_duration` (s),
/// `max_gap` (m), `landing_velocity` (m/s, closing), `peak_impact_force`
/// (N); NaN for a flight still going on at the end. Streamed: the
/// recorder appends finished flights a block at a time while running.
pub const EVENT_COLUMNS: [(&str, &str); 6] = [
    ("lift_off_time", "s"),
    ("landing_time", "s"),
    ("flight_duration", "s"),
    ("max_gap", "m"),
    ("landing_velocity", "m/s"),
    ("peak_impact_force", "N"),
];

/// One `/events` row of a flight, in [`EVENT_COLUMNS`] order.
pub fn event_row(b: &Bounce) -> [f64; 6] {
    [b.lift_off_time, b.landing_time, b.flight_duration(), b.max_gap, b.landing_velocity, b.peak_impact_force]
}

/// Appends the flights the tracker still holds (those the recorder has not
/// streamed, the last one possibly in flight) to `/events`; the tracker is
/// left as it is (its state is the run's end state).
pub fn write_events(writer: &mut RunWriter, bounce: &BounceTracker) -> Result<(), StoreError> {
    let rows: Vec<f64> = bounce.bounces().flat_map(event_row).collect();
    writer.push_events(&rows)
}

/// `/events/off_bottom_time` and `/events/on_bottom_time` (s): the
/// lift-offs that are the bit leaving bottom and the landings that bring it
/// back ([`bitbounce_coupling::bounce::is_off_bottom`]), `threshold(t)`
/// the flight (s) an off-bottom spell lifting off at t outlasts; the run
/// ended at `end` (s). Returns how many of each.
pub fn write_bottom_events(
    writer: &mut RunWriter,
    bounce: &BounceTracker,
    threshold: impl Fn(f64) -> f64,
    end: f64,
) -> Result<(usize, usize), StoreError> {
    // The spells among the flights streamed out were kept when they were
    // taken; the rest are classified here.
    let held =
        bounce.bounces().filter(|b| bitbounce_coupling::bounce::is_off_bottom(b, threshold(b.lift_off_time), end));
    let off: Vec<&Bounce> = bounce.off_bottom_spells().iter().chain(held).collect();
    let off_times: Vec<f64> = off.iter().map(|b| b.lift_off_time).collect();
    let on_times: Vec<f64> = off.iter().map(|b| b.landing_time).filter(|t| t.is_finite()).collect();
    writer.write_array("/events/off_bottom_time", "s", &off_times)?;
    writer.write_array("/events/on_bottom_time", "s", &on_times)?;
    Ok((off_times.len(), on_times.len()))
}

/// The steady part of a run's statistics in words (`from`, s, its start).
pub fn steady_part(from: f64, duration: f64) -> String {
    if from <= 0.5 * duration {
        "second half of the run".into()
    } else {
        format!("t ≥ {from:.3} s, the schedule's last constant stretch")
    }
}

/// The bounce lines of the printed summary; `part` says which part of the run.
pub fn print_bounce(bounce: &BounceTracker, contact_residual: Option<f64>, part: &str) {
    let wob = &bounce.steady_wob;
    if wob.count == 0 {
        outln!(
            "bit bounce (unilateral contact, {part}): no samples there — the run ended before it began; {} lift-offs in all",
            bounce.lift_offs()
        );
        return;
    }
    outln!(
        "bit bounce (unilateral contact, {part}): lift-off {}% of the time, {} bounces/s, {} lift-offs in all",
        figure(100.0 * bounce.lift_off_fraction(), 2),
        // NaN for a steady part of one sample (no span to count over).
        figure(bounce.bounces_per_second(), 3),
        bounce.lift_offs()
    );
    let force = units::unit("N", LengthScale::Geometry);
    outln!(
        "  contact WOB {}: min {}, max {}, mean {}, RMS fluctuation {}",
        force.label,
        figure(force.show(wob.min), 2),
        figure(force.show(wob.max), 2),
        figure(force.show(wob.mean()), 2),
        figure(force.show(wob.rms_fluctuation()), 2)
    );
    if let Some(residual) = contact_residual {
        outln!("  contact solved exactly each step (implicit): largest residual of the contact law {residual:.2e} N");
    }
}

/// `/summary` attributes of `[rop]`: `rop_mean` (m/s, over the steady part =
/// the second half of the run), `rop_static` (m/s, the law at WOB0, no
/// vibration), `rop_reduction_percent` (`100 (1 − rop_mean/rop_static)`),
/// `drilled_depth` (m, the whole run); under unilateral contact, where the
/// drilled depth advances the rock surface, `rop_feed_rate` (m/s, the
/// block's lowering speed `feed`).
pub fn rop_attributes(rop: &RopTracker, static_wob: f64, feed: Option<f64>) -> Vec<(String, AttrValue)> {
    let mut attributes = vec![
        ("rop_mean".into(), AttrValue::F64(steady_rop(rop).unwrap_or(f64::NAN))),
        ("rop_static".into(), AttrValue::F64(rop.rop_at(static_wob))),
        (
            "rop_reduction_percent".into(),
            AttrValue::F64(steady_rop(rop).map_or(f64::NAN, |_| rop.reduction_percent(static_wob))),
        ),
        ("drilled_depth".into(), AttrValue::F64(rop.total.depth)),
    ];
    if let Some(feed) = feed {
        attributes.push(("rop_feed_rate".into(), AttrValue::F64(feed)));
    }
    attributes
}

/// The mean ROP over the steady part (m/s), `None` when the run ended
/// before that part began (no time drilled there: a mean of 0 would claim
/// a 100 % reduction).
fn steady_rop(rop: &RopTracker) -> Option<f64> {
    (rop.steady.time > 0.0).then(|| rop.steady.mean_rop())
}

/// The ROP line of the printed summary (m/h or ft/h), with the block's feed
/// when the drilled depth advances the rock surface (unilateral contact).
pub fn print_rop(rop: &RopTracker, static_wob: f64, feed: Option<f64>, part: &str) {
    let speed = units::unit("m/s", LengthScale::Penetration);
    let feed = feed.map_or(String::new(), |f| {
        format!("; the rock surface advanced with it, the block fed at {}", speed.format(f, 3))
    });
    if steady_rop(rop).is_none() {
        outln!(
            "ROP ({part}): no samples there — the run ended before it began (the law gives {} at WOB0); drilled {} in all{feed}",
            speed.format(rop.rop_at(static_wob), 3),
            units::geometry(rop.total.depth, "m", 4)
        );
        return;
    }
    outln!(
        "ROP ({part}): mean {} against {} at WOB0 ({:+.2}% reduction); drilled {} in all{feed}",
        speed.format(rop.steady.mean_rop(), 3),
        speed.format(rop.rop_at(static_wob), 3),
        rop.reduction_percent(static_wob),
        units::geometry(rop.total.depth, "m", 4)
    );
}

/// The units of the `/summary` attribute `name` (SI, as the datasets'
/// `units`: `1` for counts, fractions and flags, `%`, `text` for
/// sentences); `None` for a name this list does not know.
pub fn summary_units(name: &str) -> Option<&'static str> {
    let series_units = |series: &str| match series {
        s if s.starts_with("displacement_") => Some("m"),
        s if s.starts_with("acceleration_") => Some("m/s^2"),
        "wob" | "hook_load" | "hook_load_scenario1" | "hook_load_scenario2" => Some("N"),
        _ => None,
    };
    if let Some(rest) = name.strip_prefix("steady_") {
        for (suffix, units) in [("_amplitude", None), ("_mean", None), ("_peak", None), ("_phase", Some("rad"))] {
            if let Some(series) = rest.strip_suffix(suffix).filter(|s| STEADY_SERIES.contains(s)) {
                return units.or_else(|| series_units(series));
            }
        }
        if rest.starts_with("contact_wob_") {
            return Some("N");
        }
    }
    for force in ["wob", "hook_load_scenario1", "hook_load_scenario2", "hook_load"] {
        if let Some(stat) = name.strip_prefix(force).and_then(|s| s.strip_prefix('_')) {
            match stat {
                "min" | "max" | "mean" | "rms_fluctuation" | "fluctuation" => return Some("N"),
                "fluctuation_percent" => return Some("%"),
                _ => {}
            }
        }
    }
    Some(match name {
        "static_wob" | "static_hook_load" | "buoyed_weight" | "contact_law_residual" => "N",
        "dt" | "simulated_time" | "first_tensile_wob_time" | "steady_state_from" | "steady_part_from" => "s",
        "courant"
        | "steps"
        | "tensile_wob_steps"
        | "tensile_wob_fraction"
        | "lift_off_count"
        | "steady_settled"
        | "steady_period_change"
        | "steady_periods"
        | "lift_off_fraction"
        | "lift_offs"
        | "off_bottom_events"
        | "on_bottom_events" => "1",
        "steady_verdict" | "failure" => "text",
        "steady_decay_rate" | "bounces_per_second" => "1/s",
        "rop_mean" | "rop_static" | "rop_feed_rate" | "rgd_rop_mean" => "m/s",
        "mse" => "Pa",
        "rop_reduction_percent" => "%",
        "drilled_depth" => "m",
        "stick_slip_severity" | "stick_fraction" | "bit_bounce_fraction" => "1",
        "bit_angular_velocity_min" | "bit_angular_velocity_max" | "bit_angular_velocity_mean" => "rad/s",
        n if n.starts_with("peak_acceleration_") => "m/s^2",
        _ => return None,
    })
}

/// `[torsion]`'s `/summary` attributes: the stick-slip severity
/// `(ω_max − ω_min)/(2 ω_mean)` at the bit, the stick fraction and the bit
/// speed's extremes and mean, over the steady part (the second half).
pub fn torsion_attributes(torsion: &crate::recorder::TorsionStatistics) -> Vec<(String, AttrValue)> {
    let mut attributes = vec![
        ("stick_slip_severity".into(), AttrValue::F64(torsion.severity())),
        ("stick_fraction".into(), AttrValue::F64(torsion.stick_fraction())),
        ("bit_angular_velocity_min".into(), AttrValue::F64(torsion.omega_min)),
        ("bit_angular_velocity_max".into(), AttrValue::F64(torsion.omega_max)),
        ("bit_angular_velocity_mean".into(), AttrValue::F64(torsion.omega_mean())),
    ];
    if let Some(rgd) = &torsion.rgd {
        let figures = rgd.figures(torsion.omega_mean());
        attributes.extend([
            ("rgd_rop_mean".into(), AttrValue::F64(figures.rop_mean)),
            ("mse".into(), AttrValue::F64(figures.mse)),
            ("bit_bounce_fraction".into(), AttrValue::F64(figures.bit_bounce_fraction)),
        ]);
    }
    attributes
}

/// The torsion lines of the printed summary.
pub fn print_torsion(torsion: &crate::recorder::TorsionStatistics, part: &str) {
    let rpm = 60.0 / std::f64::consts::TAU;
    outln!(
        "stick-slip ({part}): severity {:.3}, bit stuck {:.2}% of the time, bit RPM {:.1} … {:.1} (mean {:.1})",
        torsion.severity(),
        100.0 * torsion.stick_fraction(),
        torsion.omega_min * rpm,
        torsion.omega_max * rpm,
        torsion.omega_mean() * rpm
    );
    if let Some(rgd) = &torsion.rgd {
        let figures = rgd.figures(torsion.omega_mean());
        let mse = if figures.mse.is_nan() {
            crate::recorder::MSE_UNDEFINED.to_string()
        } else {
            format!("MSE {:.4e} Pa", figures.mse)
        };
        outln!(
            "RGD bit ({part}): mean ROP {:.4e} m/s ({:.1} m/h, the slope of the bit's advance), {mse}, off the rock {:.2}% of the time",
            figures.rop_mean,
            figures.rop_mean * 3600.0,
            100.0 * figures.bit_bounce_fraction
        );
    }
}

/// The `/summary/units` table: one string attribute per `/summary`
/// attribute, its units (`?` for one [`summary_units`] does not know, which
/// the tests refuse).
pub fn units_table(summary: &[(String, AttrValue)]) -> Vec<(String, AttrValue)> {
    summary
        .iter()
        .map(|(name, _)| (name.clone(), AttrValue::Str(summary_units(name).unwrap_or("?").to_string())))
        .collect()
}
