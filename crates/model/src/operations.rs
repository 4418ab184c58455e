//! The operation of a run as config: `rig.top`, `[autodriller]`, and the
//! cross-checks between `[schedule]` and the rest of the config (a moving
//! block needs a bit that can leave the rock, a WOB target needs an
//! autodriller, a set point is given in one place only); and the schedule
//! embedded in the resolved config when it came from a file.

use crate::problem::{Autodriller, Contact, Model, TopBoundary};
use crate::reader::TableReader;
use crate::schedule::{Schedule, ScheduleKey};
use crate::units::Dimension as D;
use crate::ConfigError;

/// (m/s)/N: the proportional gain's dimension.
const GAIN_P: D = D::new(0, -1, 1);
/// (m/s)/(N·s): the integral gain's dimension.
const GAIN_I: D = D::new(0, -1, 0);

/// `rig.top = "drawworks" | "fixed" | "velocity"` (default drawworks).
pub(crate) fn read_top(t: &mut TableReader) -> Result<TopBoundary, ConfigError> {
    Ok(match t.optional_choice("top", &["drawworks", "fixed", "velocity"])? {
        None | Some("drawworks") => TopBoundary::Drawworks,
        Some("fixed") => TopBoundary::Fixed,
        Some(_) => TopBoundary::Velocity,
    })
}

/// `[autodriller]`: `gain_p` ("m/s/kN" etc.), `gain_i` ("m/s/kN/s"),
/// `max_velocity`, optional `wob` (the target without a scheduled one).
pub(crate) fn read_autodriller(t: &mut TableReader, static_wob: f64) -> Result<Autodriller, ConfigError> {
    // Every key read and every problem kept, so that all are reported at once.
    let found = crate::Problems::default();
    let gain_p = found.keep(t.non_negative_quantity("gain_p", GAIN_P, 0.0));
    let gain_i = found.keep(t.non_negative_quantity("gain_i", GAIN_I, 0.0));
    if let (Some(gain_p), Some(gain_i)) = (gain_p, gain_i) {
        found.keep(t.require(
            "gain_p",
            gain_p > 0.0 || gain_i > 0.0,
            "give gain_p (e.g. \"2e-7 m/s/N\") or gain_i (e.g. \"1e-7 m/s/N/s\"), at least one positive",
        ));
    }
    let max_velocity = found.keep(t.positive_quantity("max_velocity", D::VELOCITY));
    let wob = found.keep(t.non_negative_quantity("wob", D::FORCE, static_wob));
    let autodriller = match (gain_p, gain_i, max_velocity, wob) {
        (Some(gain_p), Some(gain_i), Some(max_velocity), Some(wob)) => {
            Some(Autodriller { gain_p, gain_i, max_velocity, wob })
        }
        _ => None,
    };
    found.finish(autodriller, &t.key_path("max_velocity"))
}

/// A `[bit]` constant or the schedule's value of the same key: one of them,
/// not both, not neither. Without the constant the model carries the
/// schedule's last value (the stretch a steady state is looked for in).
pub(crate) fn scheduled_or_constant(
    constant: Option<f64>,
    key_path: &str,
    schedule: Option<&Schedule>,
    key: ScheduleKey,
    hint: &str,
) -> Result<f64, ConfigError> {
    let track = schedule.and_then(|s| s.track(key).map(|t| (s.origin(key), t)));
    match (constant, track) {
        (Some(_), Some((origin, _))) => Err(ConfigError::Invalid {
            key: key_path.to_string(),
            reason: format!("the schedule sets {} too (at `{origin}`): give it in one place", key.name()),
        }),
        (Some(value), None) => Ok(value),
        (None, Some((_, track))) => Ok(*track.values().last().expect("a track has points")),
        (None, None) => Err(ConfigError::Missing { key: key_path.to_string(), hint: hint.to_string() }),
    }
}

/// The cross-checks of the operation against the rest of the model.
pub(crate) fn check_operations(model: &Model) -> Result<(), ConfigError> {
    let schedule = model.schedule.as_ref();
    let block =
        schedule.and_then(|s| s.track(ScheduleKey::BlockVelocity).map(|_| s.origin(ScheduleKey::BlockVelocity)));
    let bonded = model.bit.contact == Contact::Bonded;
    if let (Some(origin), true) = (&block, bonded) {
        return Err(ConfigError::Invalid {
            key: origin.clone(),
            reason: "a moving block needs bit.contact = \"unilateral\" (a bonded bit cannot leave the rock or be pushed into it)".into(),
        });
    }
    if model.autodriller.is_some() && bonded {
        return Err(ConfigError::Invalid {
            key: "autodriller".into(),
            reason: "the autodriller moves the block: it needs bit.contact = \"unilateral\"".into(),
        });
    }
    if let (Some(s), None) = (schedule, &model.autodriller) {
        if s.track(ScheduleKey::Wob).is_some() {
            return Err(ConfigError::Invalid {
                key: s.origin(ScheduleKey::Wob),
                reason: "a WOB target needs an [autodriller] to hold it (gain_p, gain_i, max_velocity)".into(),
            });
        }
    }
    if let (Some(origin), Some(_)) = (&block, &model.autodriller) {
        return Err(ConfigError::Invalid {
            key: origin.clone(),
            reason: "the [autodriller] sets the block velocity: schedule wob targets instead".into(),
        });
    }
    if model.block_moves() && model.rop_feed_rate.is_some() {
        return Err(ConfigError::Invalid {
            key: "rop.feed_rate".into(),
            reason: "the drawworks block moves (schedule block_velocity or [autodriller]): it is the feed; remove rop.feed_rate".into(),
        });
    }
    if model.autodriller.is_some() && model.rig.top != TopBoundary::Drawworks {
        return Err(ConfigError::Invalid {
            key: "rig.top".into(),
            reason: "the [autodriller] drives the drawworks: it needs rig.top = \"drawworks\"".into(),
        });
    }
    if model.rig.top == TopBoundary::Fixed && model.block_moves() {
        return Err(ConfigError::Invalid {
            key: "rig.top".into(),
            reason: "a fixed top does not move: drop the block velocity / [autodriller] or use rig.top = \"velocity\""
                .into(),
        });
    }
    Ok(())
}

/// `bit.rpm`, RPM: required unless the schedule gives it.
pub(crate) fn bit_rpm(t: &mut TableReader, schedule: Option<&Schedule>) -> Result<f64, ConfigError> {
    let scheduled = |key| schedule.is_some_and(|s| s.track(key).is_some());
    // Without the schedule's value the key is required: `number`/`quantity`
    // report it missing, or the typo that looks like it.
    let rpm = if scheduled(ScheduleKey::Rpm) {
        t.optional_rpm("rpm")?
    } else {
        Some(t.rpm("rpm", "the rotary speed in RPM, e.g. rpm = 126 or \"126 rpm\" (or rpm set points in [schedule])")?)
    };
    if let Some(rpm) = rpm {
        t.require("rpm", rpm >= 0.0, "must not be negative")?;
    }
    scheduled_or_constant(
        rpm,
        &t.key_path("rpm"),
        schedule,
        ScheduleKey::Rpm,
        "the rotary speed in RPM, e.g. rpm = 126 (or rpm set points in [schedule])",
    )
}

/// `bit.amplitude` (a0), m: required unless the schedule gives it; read on
/// its own so a bad `bit.rpm` does not hide it (every problem at once).
pub(crate) fn bit_amplitude(t: &mut TableReader, schedule: Option<&Schedule>) -> Result<f64, ConfigError> {
    let scheduled = |key| schedule.is_some_and(|s| s.track(key).is_some());
    let amplitude = if scheduled(ScheduleKey::Amplitude) {
        t.optional_quantity("amplitude", D::LENGTH)?
    } else {
        Some(t.quantity("amplitude", D::LENGTH)?)
    };
    if let Some(a) = amplitude {
        t.require("amplitude", a >= 0.0, "must not be negative")?;
    }
    scheduled_or_constant(
        amplitude,
        &t.key_path("amplitude"),
        schedule,
        ScheduleKey::Amplitude,
        "the rock-surface amplitude a0, e.g. amplitude = \"1 in\" (or amplitude set points in [schedule])",
    )
}

/// The schedule's points in place of `file = …` in the resolved config, so
/// the run file alone says what was applied (like an embedded survey).
pub(crate) fn embed_schedule(root: &mut toml::Table, schedule: &Schedule) {
    let Some(toml::Value::Table(table)) = root.get_mut("schedule") else { return };
    if table.remove("file").is_none() {
        return;
    }
    table.insert(
        "points".into(),
        toml::Value::Array(schedule.to_points().into_iter().map(toml::Value::Table).collect()),
    );
}
