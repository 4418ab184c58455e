//! `bitbounce stability CONFIG [--vary KEY=SPEC] [--json] [-o OUT.h5]`:
//! the linear stability of steady drilling. With `bit.model = "rgd"` the
//! rightmost roots of the distributed axial–torsional characteristic
//! function with the regenerative delay
//! ([`bitbounce_analytic::distributed_roots`]); otherwise, for a
//! `[torsion]` config with `bit.torque_law = "coulomb_stribeck"`, the
//! torsional modes with the law's slope as a dashpot at the bit
//! ([`bitbounce_analytic::linear_stability`]). Along `--vary` each value is
//! judged, and wherever the rightmost growth rate changes sign between two
//! neighbours the critical value is found by bisection on that sign.

use crate::commands::rgd_report::rgd_bit;
use crate::commands::torsion_report::{set_speed, stribeck_law, torsion_of};
use crate::failure::{Classify, Failure};
use crate::sweep::spec::parse_vary;
use anyhow::anyhow;
use bitbounce_analytic::{distributed_roots, linear_stability, steady_drilling, Linearised};
use bitbounce_model::{load_file, LoadedConfig};
use bitbounce_store::{write_table, AttrValue, Column};
use serde_json::json;
use std::f64::consts::TAU;
use std::path::{Path, PathBuf};

/// Rightmost roots listed.
const LISTED_ROOTS: usize = 5;

/// Bisection halvings: 2⁻⁴⁰ of the bracket, far below any physical
/// tolerance on a critical WOB or RPM.
const HALVINGS: u32 = 40;

/// One root `s = growth_rate + iω`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Root {
    /// 1/s; positive grows.
    pub growth_rate: f64,
    /// Hz.
    pub frequency: f64,
}

/// The verdict at one configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct Verdict {
    /// "rgd" (axial–torsional with delay) or "torsional" (Stribeck law).
    pub model: &'static str,
    pub stable: bool,
    /// Rightmost first.
    pub roots: Vec<Root>,
}

impl Verdict {
    pub fn json(&self) -> serde_json::Value {
        let roots: Vec<_> = self
            .roots
            .iter()
            .map(|r| json!({ "growth_rate_1_s": r.growth_rate, "frequency_hz": r.frequency }))
            .collect();
        json!({ "model": self.model, "stable": self.stable, "roots": roots })
    }

    pub fn growth_rate(&self) -> f64 {
        self.roots.first().map_or(f64::NEG_INFINITY, |r| r.growth_rate)
    }
}

/// The verdict of one loaded config.
pub fn verdict(mut loaded: LoadedConfig) -> Result<Verdict, Failure> {
    bitbounce_analytic::resolve_soft_speed(&mut loaded.model).bad_input()?;
    let model = &loaded.model;
    let torsion = torsion_of(model)?
        .ok_or_else(|| {
            anyhow!(
                "stability needs a [torsion] table (and bit.model = \"rgd\" or bit.torque_law = \"coulomb_stribeck\")"
            )
        })
        .bad_input()?;
    let omega = set_speed(model);
    if omega <= 0.0 {
        return Err(anyhow!("bit.rpm = {}: steady drilling needs the bit to turn", model.bit.rpm)).bad_input();
    }
    if let Some(bit) = rgd_bit(model) {
        let steady = steady_drilling(&bit, model.bit.wob, omega).bad_input()?;
        let law = Linearised::new(&bit, &steady);
        // The delay's harmonics 2π k/τ and the lowest torsional modes are
        // what destabilise; two delay harmonics and ten torsional modes cover them.
        let lowest = torsion.natural_frequencies(1).bad_input()?[0].angular_frequency;
        let max_frequency = (2.0 * TAU / law.delay).max(10.0 * lowest);
        let (roots, check) = distributed_roots(model, &torsion, &law, max_frequency).bad_input()?;
        match check {
            Some(check) if check.found < check.counted => {
                return Err(anyhow!(
                    "the argument principle counts {} growing roots (0 < Re s < {:.4} 1/s, |Im s| < {max_frequency:.4} rad/s) but the search found {}: the verdict is unresolved",
                    check.counted,
                    check.re_max,
                    check.found
                ))
                .runtime();
            }
            Some(_) => {}
            None => eprintln!(
                "warning: the argument-principle check of the roots could not resolve its box boundary; the verdict rests on the root search alone"
            ),
        }
        if roots.is_empty() {
            return Err(anyhow!("no root of the characteristic function found below {max_frequency:.4} rad/s"))
                .runtime();
        }
        let roots: Vec<Root> = roots
            .iter()
            .take(LISTED_ROOTS)
            .map(|r| Root { growth_rate: r.growth_rate, frequency: r.angular_frequency / TAU })
            .collect();
        return Ok(Verdict { model: "rgd", stable: roots[0].growth_rate < 0.0, roots });
    }
    let law = stribeck_law(model)
        .ok_or_else(|| anyhow!("stability needs bit.model = \"rgd\" or bit.torque_law = \"coulomb_stribeck\" (a constant bit torque cannot destabilise)"))
        .bad_input()?;
    let check = linear_stability(&torsion, law.slope(omega)).bad_input()?;
    let mut roots: Vec<Root> = check
        .modes
        .iter()
        .map(|m| Root { growth_rate: -m.decay_rate, frequency: m.angular_frequency.abs() / TAU })
        .collect();
    roots.sort_by(|a, b| b.growth_rate.total_cmp(&a.growth_rate));
    roots.truncate(LISTED_ROOTS);
    Ok(Verdict { model: "torsional", stable: check.stable, roots })
}

/// A config value as `--set` text: SI with its unit, or a plain number.
fn value_text(value: f64, unit: &str) -> String {
    if unit.is_empty() || unit == "1" || unit == "rpm" {
        format!("{value:e}")
    } else {
        format!("{value:e} {unit}")
    }
}

/// A critical value between two judged points.
#[derive(Debug, Clone, PartialEq)]
pub struct Critical {
    /// In the varied key's SI unit.
    pub value: f64,
    /// Frequency of the rightmost root there, Hz.
    pub frequency: f64,
    /// Stable below (true) or above (false) the critical value.
    pub stable_below: bool,
}

/// Bisection for the sign change of the rightmost growth rate between
/// `lo` (growth `g_lo`) and `hi`.
fn bisect(
    judge: &dyn Fn(f64) -> Result<Verdict, Failure>,
    mut lo: f64,
    mut hi: f64,
    g_lo: f64,
) -> Result<Critical, Failure> {
    let stable_below = g_lo < 0.0;
    let mut frequency = f64::NAN;
    for _ in 0..HALVINGS {
        let mid = 0.5 * (lo + hi);
        let v = judge(mid)?;
        frequency = v.roots.first().map_or(f64::NAN, |r| r.frequency);
        if (v.growth_rate() < 0.0) == stable_below {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(Critical { value: 0.5 * (lo + hi), frequency, stable_below })
}

pub fn stability(
    config: &Path,
    overrides: &[String],
    vary: Option<&str>,
    output: Option<PathBuf>,
    json: bool,
    overwrite: bool,
) -> Result<(), Failure> {
    if let Some(output) = &output {
        crate::output_file::check_output(output, &crate::output_file::config_inputs(config), overwrite)?;
    }
    let load = |extra: Option<String>| {
        let mut sets = overrides.to_vec();
        sets.extend(extra);
        load_file(config, &sets).bad_input()
    };
    let base = load(None)?;
    let resolved = base.resolved.clone();
    let Some(vary) = vary else {
        let v = verdict(base)?;
        if let Some(output) = output {
            write(&output, &resolved, None, &[(f64::NAN, v.clone())], &[], overwrite)?;
        }
        if json {
            outln!("{}", serde_json::to_string_pretty(&v.json()).runtime()?);
        } else {
            print_verdict(&v);
        }
        return Ok(());
    };
    let varied = parse_vary(vary)?;
    let (values, unit) = varied.si_values();
    if values.iter().any(|v| !v.is_finite()) {
        return Err(anyhow!("--vary {vary:?}: stability needs numeric values")).bad_input();
    }
    let key = varied.key.clone();
    let judge = |value: f64| verdict(load(Some(format!("{key}={}", value_text(value, &unit))))?);
    let mut points = Vec::with_capacity(values.len());
    for (value, text) in values.iter().zip(&varied.values) {
        points.push((*value, verdict(load(Some(format!("{key}={text}")))?)?));
    }
    let mut critical = Vec::new();
    for pair in points.windows(2) {
        let ((lo, a), (hi, b)) = (&pair[0], &pair[1]);
        if (a.growth_rate() < 0.0) != (b.growth_rate() < 0.0) {
            critical.push(bisect(&judge, *lo, *hi, a.growth_rate())?);
        }
    }
    if let Some(output) = output {
        write(&output, &resolved, Some((&key, &unit)), &points, &critical, overwrite)?;
    }
    if json {
        let list: Vec<_> = points.iter().map(|(value, v)| json!({ "value": value, "verdict": v.json() })).collect();
        let critical: Vec<_> = critical
            .iter()
            .map(|c| json!({ "value": c.value, "frequency_hz": c.frequency, "stable_below": c.stable_below }))
            .collect();
        let doc = json!({ "key": key, "unit": unit, "points": list, "critical": critical });
        outln!("{}", serde_json::to_string_pretty(&doc).runtime()?);
    } else {
        outln!("{key} ({unit}): rightmost root of each value");
        outln!("  {:>14} {:>10} {:>16} {:>12}", "value", "verdict", "growth 1/s", "f Hz");
        for (value, v) in &points {
            let r = v.roots.first().copied().unwrap_or(Root { growth_rate: f64::NAN, frequency: f64::NAN });
            let verdict = if v.stable { "stable" } else { "unstable" };
            outln!("  {value:>14.6e} {verdict:>10} {:>16.6e} {:>12.6}", r.growth_rate, r.frequency);
        }
        if critical.is_empty() {
            outln!("no critical value in the range (the verdict does not change)");
        }
        for c in &critical {
            outln!(
                "critical {key} = {:.8e} {unit} ({} below, {} above; growing mode at {:.6} Hz)",
                c.value,
                if c.stable_below { "stable" } else { "unstable" },
                if c.stable_below { "unstable" } else { "stable" },
                c.frequency
            );
        }
    }
    Ok(())
}

fn print_verdict(v: &Verdict) {
    let what = match v.model {
        "rgd" => "steady drilling (RGD law, axial–torsional with the regenerative delay)",
        _ => "steady rotation (torsional, Coulomb–Stribeck law)",
    };
    outln!("{what}: {}", if v.stable { "stable" } else { "UNSTABLE" });
    outln!("  rightmost roots s = growth + i·2πf:");
    outln!("  {:>16} {:>12}", "growth 1/s", "f Hz");
    for r in &v.roots {
        outln!("  {:>16.6e} {:>12.6}", r.growth_rate, r.frequency);
    }
}

/// `/stability/{value, growth_rate, frequency, stable}` (the rightmost root
/// per value) and `/stability/critical/{value, frequency}`.
fn write(
    output: &Path,
    config: &str,
    key: Option<(&str, &str)>,
    points: &[(f64, Verdict)],
    critical: &[Critical],
    overwrite: bool,
) -> Result<(), Failure> {
    let column = |name: &str, units: &str, values: Vec<f64>| Column {
        path: format!("/stability/{name}"),
        units: units.into(),
        values,
    };
    let first = |v: &Verdict, f: fn(&Root) -> f64| v.roots.first().map_or(f64::NAN, f);
    let unit = key.map_or("1", |(_, u)| u);
    let columns = vec![
        column("value", unit, points.iter().map(|(x, _)| *x).collect()),
        column("growth_rate", "1/s", points.iter().map(|(_, v)| first(v, |r| r.growth_rate)).collect()),
        column("frequency", "Hz", points.iter().map(|(_, v)| first(v, |r| r.frequency)).collect()),
        column("stable", "1", points.iter().map(|(_, v)| f64::from(u8::from(v.stable))).collect()),
        column("critical/value", unit, critical.iter().map(|c| c.value).collect()),
        column("critical/frequency", "Hz", critical.iter().map(|c| c.frequency).collect()),
    ];
    let mut attrs = vec![("kind".to_string(), AttrValue::Str("stability".into()))];
    if let Some((key, _)) = key {
        attrs.push(("varied".to_string(), AttrValue::Str(key.into())));
    }
    let group_attrs = [("/".to_string(), attrs)];
    let root = crate::root_attributes(config);
    let writing = crate::interrupt::writing();
    write_table(output, &root, &columns, &group_attrs, overwrite)
        .map_err(|e| crate::output_file::store_failure(e, output))?;
    writing.done();
    Ok(())
}
