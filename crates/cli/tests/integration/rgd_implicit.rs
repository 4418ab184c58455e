//! The RGD bit–rock law on the implicit scheme (issue 19), on
//! configs/rgd-vertical.toml and configs/rgd-torsional.toml: steady
//! drilling stays at the law's closed form; a perturbed run converges to
//! the explicit scheme's at generalized-α's order when dt is halved, in the
//! linear regime and through bit bounce and stick; the onset of
//! self-excited oscillation agrees with `bitbounce stability`'s critical
//! values on both shipped cases; `run` drives the law end to end and a
//! step the delay cannot be read with is refused.

use super::{bitbounce, config};
use bitbounce::prepare::prepare;
use bitbounce::simulation::{explicit_stepper, implicit_stepper};
use bitbounce_integrator::rgd::Contact;
use bitbounce_integrator::{ExplicitStepper, ImplicitStepper, Stepper};
use std::f64::consts::TAU;

fn stability(name: &str, args: &[&str]) -> serde_json::Value {
    let out = bitbounce().arg("stability").args(args).arg("--json").arg(config(name)).assert().success();
    serde_json::from_slice(&out.get_output().stdout).unwrap()
}

/// The implicit stepper of a shipped RGD config at step `dt` (s) with
/// `sets`, the whole string given the downward velocity `kick` (m/s) at t = 0.
fn implicit(name: &str, sets: &[String], dt: f64, kick: f64) -> ImplicitStepper {
    let mut all = vec![
        "simulation.scheme=implicit".to_string(),
        format!("simulation.time_step={dt} s"),
        format!("simulation.output_interval={} s", dt.max(1e-3)),
    ];
    all.extend(sets.iter().cloned());
    let prepared = prepare(&config(name), &all).expect("valid config");
    let mut stepper = implicit_stepper(&prepared).expect("factorised");
    let displacement = stepper.displacement().to_vec();
    stepper.set_initial_state(&displacement, &vec![kick; displacement.len()]);
    stepper
}

/// The explicit stepper at step `dt` (s; through `simulation.courant`)
/// with the same start as [`implicit`]: uⁿ⁻¹ set so that the centred
/// velocity at t = 0 is `kick` to O(dt³) (u⁻¹ = −kick·dt + dt² ü⁰/2, ü⁰
/// from the step itself, three fixed-point passes).
fn explicit(name: &str, sets: &[String], dt: f64, kick: f64) -> ExplicitStepper {
    let probe = prepare(&config(name), sets).expect("valid config");
    let courant = probe.model().simulation.courant * dt / probe.plan.dt;
    let mut all = sets.to_vec();
    all.push(format!("simulation.courant={courant}"));
    let prepared = prepare(&config(name), &all).expect("valid config");
    let mut stepper = explicit_stepper(&prepared);
    assert!((stepper.dt() / dt - 1.0).abs() < 1e-12, "{} vs {dt}", stepper.dt());
    let current = stepper.displacement().to_vec();
    let mut previous: Vec<f64> = current.iter().map(|u| u - kick * dt).collect();
    for _ in 0..3 {
        stepper.set_initial_levels(&previous, &current);
        stepper.compute_next();
        let next = stepper.newest().1.to_vec();
        previous = (0..current.len())
            .map(|i| current[i] - kick * dt + 0.5 * (next[i] - 2.0 * current[i] + previous[i]))
            .collect();
    }
    stepper.set_initial_levels(&previous, &current);
    stepper
}

/// The bit at a level: string-frame displacement u_L (m), angle φ_b (rad),
/// the law's WOB (N), contact, stick.
#[derive(Debug, Clone, Copy)]
struct Bit {
    displacement: f64,
    angle: f64,
    wob: f64,
    contact: Contact,
    stick: bool,
}

fn bit_of<S: Stepper>(stepper: &S) -> Bit {
    let view = stepper.view();
    let rgd = view.rgd.expect("rgd run");
    let torsion = view.torsion.expect("torsion");
    Bit {
        displacement: view.u[view.u.len() - 1],
        angle: torsion.phi[torsion.phi.len() - 1],
        wob: rgd.step.wob,
        contact: rgd.step.contact,
        stick: rgd.step.stick,
    }
}

/// The bit every `every` s over `duration` s (levels at k·every).
fn sampled<S: Stepper>(stepper: &mut S, duration: f64, every: f64) -> Vec<Bit> {
    let stride = (every / stepper.dt()).round() as u64;
    let steps = (duration / stepper.dt()).round() as u64;
    let mut out = Vec::new();
    for step in 0..=steps {
        stepper.prepare();
        if step % stride == 0 {
            let bit = bit_of(stepper);
            assert!(bit.wob.is_finite(), "step {step}: {bit:?} ({:?})", stepper.failure());
            out.push(bit);
        }
        stepper.complete();
    }
    out
}

/// Largest difference of u_L (relative to its largest excursion) and of
/// φ_b (relative to its largest excursion from the steady rotation ω₀t).
fn difference(a: &[Bit], b: &[Bit], omega: f64, every: f64) -> f64 {
    let spread_u = a.iter().map(|x| x.displacement.abs()).fold(0.0, f64::max);
    let swing = |k: usize, x: &Bit| (x.angle - a[0].angle - omega * every * k as f64).abs();
    let spread_phi = a.iter().enumerate().map(|(k, x)| swing(k, x)).fold(0.0, f64::max);
    a.iter()
        .zip(b)
        .map(|(x, y)| ((x.displacement - y.displacement).abs() / spread_u).max((x.angle - y.angle).abs() / spread_phi))
        .fold(0.0, f64::max)
}

/// Steady drilling at 170 rpm (inside the stable band), not perturbed:
/// the implicit run stays at the law's closed form (`check`'s W₀, T₀, V₀
/// and the set speed). The state is the scheme's fixed point exactly (the
/// string frame at rest, the bit's past the line V₀t, ω₀t, which the Hermite
/// history reproduces), so only rounding moves it: φ_b reaches ω₀t ≈ 360
/// rad in 20 s, whose rounding (≈ 6e-14 rad) moves the delay by 3e-15 s and
/// the cutting force by k V₀ δt ≈ 1e-8 N; 1e-9 of each quantity is 10⁴
/// times that and far below any scheme error (an O(dt²) error would show
/// at 1e-6).
#[test]
fn steady_drilling_stays_at_the_closed_form_on_the_implicit_scheme() {
    let rpm = 170.0;
    let out = bitbounce()
        .args(["check", "--json", "--set", &format!("bit.rpm={rpm}")])
        .arg(config("rgd-vertical.toml"))
        .assert()
        .success();
    let doc: serde_json::Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
    let steady = &doc["torsion"]["rgd"]["steady_drilling"];
    let number = |key: &str| steady[key].as_f64().unwrap_or_else(|| panic!("{key} in {steady}"));
    let (wob, tob, rop) = (number("wob_n"), number("tob_n_m"), number("rop_m_s"));
    let omega = rpm * TAU / 60.0;
    let mut stepper = implicit("rgd-vertical.toml", &[format!("bit.rpm={rpm}")], 2e-3, 0.0);
    let mut worst: f64 = 0.0;
    for _ in 0..10_000 {
        stepper.prepare();
        let view = stepper.view();
        let (rgd, torsion) = (view.rgd.unwrap(), view.torsion.unwrap());
        assert_eq!((rgd.step.contact, rgd.step.stick), (Contact::Cutting, false));
        let rop_now = rgd.advance / view.time.max(1e-300);
        for (got, want) in [(rgd.step.wob, wob), (rgd.step.tob, tob), (torsion.bit_angular_velocity(), omega)] {
            worst = worst.max((got - want).abs() / want);
        }
        if view.time > 1.0 {
            worst = worst.max((rop_now - rop).abs() / rop);
        }
        stepper.complete();
    }
    eprintln!("largest relative departure from the closed form over 20 s: {worst:e}");
    // Measured 5.2e-12 (the closed form is `check`'s, printed in full).
    assert!(worst < 1e-9, "{worst}");
}

/// A perturbed run against the explicit scheme's at a quarter of the
/// finest implicit step, both from the same start (rgd-vertical.toml at
/// 120 rpm, axially unstable): the largest difference over 3 s of u_L and
/// φ_b, relative to their excursions, at implicit steps of 2, 1 and 0.5 ms.
/// Returns the differences and the implicit runs' own successive
/// differences (self-convergence, free of the explicit run's error).
fn convergence(rpm: f64, kick: f64) -> ([f64; 3], [f64; 2], Vec<Bit>) {
    let (duration, every) = (3.0, 0.01);
    let sets = [format!("bit.rpm={rpm}")];
    let omega = rpm * TAU / 60.0;
    let reference = sampled(&mut explicit("rgd-vertical.toml", &sets, 6.25e-5, kick), duration, every);
    let runs: Vec<Vec<Bit>> = [2e-3, 1e-3, 5e-4]
        .iter()
        .map(|dt| sampled(&mut implicit("rgd-vertical.toml", &sets, *dt, kick), duration, every))
        .collect();
    let against = [0, 1, 2].map(|k| difference(&reference, &runs[k], omega, every));
    let own = [difference(&runs[1], &runs[0], omega, every), difference(&runs[2], &runs[1], omega, every)];
    (against, own, reference)
}

/// In the linear regime (a 1 mm/s kick against V₀ ≈ 0.05 m/s: always
/// cutting, never stuck) the implicit run approaches the explicit one at
/// second order: each halving of dt divides the difference by about 4
/// (observed order in [1.8, 2.3]; measured 1.98 and 1.88, the implicit
/// runs' own successive differences 1.97 — the explicit reference, at
/// 1/32 of the coarsest step, keeps a rest of ~2e-4 of the swing from its
/// own start and history, which the finest difference, 2.3e-3, begins to
/// feel).
#[test]
fn the_implicit_run_converges_to_the_explicit_one_at_second_order() {
    let (against, own, reference) = convergence(120.0, 1e-3);
    assert!(reference.iter().all(|b| b.contact == Contact::Cutting && !b.stick));
    let orders = [(against[0] / against[1]).log2(), (against[1] / against[2]).log2()];
    let own_order = (own[0] / own[1]).log2();
    eprintln!("linear: differences to explicit {against:?}, orders {orders:?}; self-convergence {own:?}, order {own_order:.3}");
    for order in orders.iter().chain([&own_order]) {
        assert!((1.8..2.3).contains(order), "orders {orders:?}, {own_order}");
    }
}

/// Through bit bounce and stick (a kick that makes the bit leave the rock
/// and sticks within the 3 s, at 60 rpm and 1 m/s): the difference still
/// falls with dt, at least at the first order the nonsmooth transitions
/// allow in any scheme (observed order ≥ 0.8 over each halving; measured
/// 1.95 and 2.16 against the explicit run, 1.54 between implicit runs).
#[test]
fn the_implicit_run_converges_through_bit_bounce_and_stick() {
    let (against, own, reference) = convergence(60.0, 1.0);
    let off = reference.iter().filter(|b| b.contact != Contact::Cutting).count();
    let stuck = reference.iter().filter(|b| b.stick).count();
    let orders = [(against[0] / against[1]).log2(), (against[1] / against[2]).log2()];
    let own_order = (own[0] / own[1]).log2();
    eprintln!("nonsmooth ({off} samples off the rock, {stuck} stuck): differences to explicit {against:?}, orders {orders:?}; self-convergence {own:?}, order {own_order:.3}");
    assert!(off > 0 && stuck > 0, "off {off}, stuck {stuck}");
    for order in orders.iter().chain([&own_order]) {
        assert!(*order > 0.8, "orders {orders:?}, {own_order}");
    }
}

/// Root-mean-square fluctuation about its mean of `series(stepper)` over
/// each window `[from, from + length)` of an implicit run.
fn fluctuations(
    stepper: &mut ImplicitStepper,
    windows: &[f64],
    length: f64,
    series: impl Fn(&ImplicitStepper) -> f64,
) -> Vec<f64> {
    let dt = stepper.dt();
    let end = windows.iter().cloned().fold(0.0, f64::max) + length;
    let mut picked: Vec<Vec<f64>> = vec![vec![]; windows.len()];
    for _ in 0..(end / dt).ceil() as u64 {
        stepper.prepare();
        let time = stepper.view().time;
        let value = series(stepper);
        assert!(value.is_finite(), "t = {time}: {:?}", stepper.failure());
        for (w, from) in windows.iter().enumerate() {
            if time >= *from && time < from + length {
                picked[w].push(value);
            }
        }
        stepper.complete();
    }
    picked
        .iter()
        .map(|p| {
            let mean = p.iter().sum::<f64>() / p.len() as f64;
            (p.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / p.len() as f64).sqrt()
        })
        .collect()
}

/// The axial-first case (rgd-vertical.toml along bit.rpm), as the explicit
/// scheme's onset test (crates/cli/tests/integration/rgd.rs) at the
/// implicit step of 1 ms: at 0.98 and 1.02 of both critical speeds a
/// 10 µm/s kick's WOB fluctuation at 70–80 s is below / above its 30–40 s
/// level (the onset on the right side of both critical speeds), and the
/// ratio of the two is e^{40σ} of the rightmost root within a factor 2.5.
/// Why so loose: the implicit run's growth rate converges to the linear
/// one at second order in dt but with a large constant — measured at
/// 140.13 rpm the ratio is 0.193, 0.126, 0.115 at dt = 1, 0.5, 0.25 ms
/// (linear 0.094; σ off by 0.018, 0.0073, 0.0052 1/s: a dt² term of
/// 0.014 (dt/1 ms)² 1/s over a 0.004 1/s rest, the windows' other slow
/// roots, which the explicit test meets too); at 1 ms that is a factor
/// e^{40·0.018} ≈ 2.1. The sign of the growth, which is the onset, is
/// unaffected: 2 % of the speed moves σ by ±0.04–0.09 1/s.
#[test]
fn implicit_onset_agrees_with_the_linear_critical_speeds() {
    let doc = stability("rgd-vertical.toml", &["--vary", "bit.rpm=100:240:20"]);
    let critical = doc["critical"].as_array().unwrap();
    assert_eq!(critical.len(), 2, "{doc}");
    for c in critical {
        let (value, stable_below) = (c["value"].as_f64().unwrap(), c["stable_below"].as_bool().unwrap());
        for (factor, below) in [(0.98, true), (1.02, false)] {
            let rpm = value * factor;
            let stable = below == stable_below;
            let single = stability("rgd-vertical.toml", &["--set", &format!("bit.rpm={rpm}")]);
            assert_eq!(single["stable"], stable, "{rpm} rpm: {single}");
            let growth = single["roots"][0]["growth_rate_1_s"].as_f64().unwrap();
            let mut stepper = implicit("rgd-vertical.toml", &[format!("bit.rpm={rpm}")], 1e-3, 1e-5);
            let levels = fluctuations(&mut stepper, &[30.0, 70.0], 10.0, |s| s.view().rgd.unwrap().step.wob);
            let ratio = levels[1] / levels[0];
            let predicted = (growth * 40.0).exp();
            eprintln!(
                "{rpm:.2} rpm: σ = {growth:.4e} 1/s, WOB rms {:.3e} → {:.3e} N: {ratio:.3} (linear {predicted:.3})",
                levels[0], levels[1]
            );
            assert_eq!(ratio < 1.0, stable, "{rpm:.2} rpm: rms {levels:?} N (σ = {growth})");
            assert!((ratio / predicted).ln().abs() < 2.5f64.ln(), "{rpm:.2} rpm: ratio {ratio} vs e^(σΔt) {predicted}");
        }
    }
}

/// The torsional-first case (rgd-torsional.toml along bit.wob), as
/// crates/cli/tests/integration/rgd_torsional.rs at the implicit step of
/// 4 ms (under a twentieth of the 88 ms delay): 2 % below the critical WOB
/// a 1 mm/s kick's ω_b trace decays, 2 % above it grows, and the ratio of
/// its rms over six periods at 150 s and 350 s is e^{200σ} of the
/// rightmost root to 3 % (the explicit test's tolerance; the 0.12 Hz mode
/// has ω dt = 3e-3 at 4 ms: the scheme's errors on it, ~(ω dt)², are nil
/// against σ ≈ 3e-3 1/s; measured at 2 ms: 0.5305 vs 0.5318 and 1.8959 vs
/// 1.8954).
#[test]
fn implicit_torsional_onset_agrees_with_the_linear_critical_wob() {
    let doc = stability("rgd-torsional.toml", &["--vary", "bit.wob=150:200:10 kN"]);
    let critical = doc["critical"].as_array().unwrap();
    assert_eq!(critical.len(), 1, "{doc}");
    let value = critical[0]["value"].as_f64().unwrap();
    assert_eq!(critical[0]["stable_below"], true, "{doc}");
    for (factor, stable) in [(0.98, true), (1.02, false)] {
        let wob = value * factor;
        let single = stability("rgd-torsional.toml", &["--set", &format!("bit.wob=\"{wob} N\"")]);
        assert_eq!(single["stable"], stable, "{wob} N: {single}");
        let root = &single["roots"][0];
        let (growth, f) = (root["growth_rate_1_s"].as_f64().unwrap(), root["frequency_hz"].as_f64().unwrap());
        assert!(f < 1.0, "{wob} N: rightmost root at {f} Hz");
        let mut stepper = implicit("rgd-torsional.toml", &[format!("bit.wob=\"{wob} N\"")], 4e-3, 1e-3);
        let levels = fluctuations(&mut stepper, &[150.0, 350.0], 6.0 / f, |s| {
            let view = s.view();
            assert!(!view.rgd.unwrap().step.stick);
            view.torsion.unwrap().bit_angular_velocity()
        });
        let ratio = levels[1] / levels[0];
        let predicted = (growth * 200.0).exp();
        eprintln!(
            "WOB {:.3} kN: σ = {growth:.4e} 1/s, ω_b rms {:.3e} → {:.3e} rad/s: {ratio:.4} (linear {predicted:.4})",
            wob / 1e3,
            levels[0],
            levels[1]
        );
        assert_eq!(ratio < 1.0, stable, "{wob} N: rms {levels:?} (σ = {growth})");
        assert!((ratio / predicted).ln().abs() < 1.03f64.ln(), "{wob} N: ratio {ratio} vs e^(σΔt) {predicted}");
    }
}

/// `run` drives the law on the implicit scheme end to end (the law's
/// series written); a step above a quarter of the delay 60/(n·rpm) is
/// refused naming simulation.time_step, exit 2, nothing written.
#[test]
fn run_drives_the_law_on_the_implicit_scheme_and_refuses_a_step_beyond_the_delay() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("implicit.h5");
    bitbounce()
        .args(["run", "--quiet", "-o"])
        .arg(&out)
        .arg(config("rgd-vertical.toml"))
        .args(["--set", "simulation.duration=2 s", "--set", "simulation.scheme=implicit"])
        .args(["--set", "simulation.time_step=1 ms"])
        .assert()
        .success();
    let reader = bitbounce_store::RunReader::open(&out).unwrap();
    let wob = reader.series_f64("/forces/rgd_wob").unwrap();
    assert!(wob.len() > 100 && wob.iter().all(|w| w.is_finite()), "{} samples", wob.len());
    drop(reader);
    // 120 rpm, 4 blades: t_n = 0.125 s; 40 ms is above a quarter of it.
    let refused = dir.path().join("refused.h5");
    let failed = bitbounce()
        .args(["run", "--quiet", "-o"])
        .arg(&refused)
        .arg(config("rgd-vertical.toml"))
        .args(["--set", "simulation.scheme=implicit", "--set", "simulation.time_step=40 ms"])
        .assert()
        .code(2);
    let stderr = String::from_utf8_lossy(&failed.get_output().stderr).to_string();
    assert!(stderr.contains("simulation.time_step") && stderr.contains("delay"), "{stderr}");
    assert!(!refused.exists());
}

/// `bit.rgd.initial_kick` starts the whole string moving on either scheme:
/// through `run`, a 1 cm/s kick at 170 rpm (a stable speed) moves the law's
/// WOB by ~8 kN on both (W₀ 100 kN), and the implicit run at 0.5 ms follows the
/// explicit one to 2 % of that swing (the convergence test above measures
/// ~1e-3 relative in u_L and φ_b at 0.5 ms; 2 % leaves room for the WOB
/// being the stiffest reading of the state). A kick the implicit stepper
/// dropped would leave its WOB at W₀ and fail the swing check.
#[test]
fn the_initial_kick_acts_alike_on_both_schemes() {
    let dir = tempfile::tempdir().unwrap();
    // (time, WOB) of a kicked run; the schemes sample at their own steps.
    let run = |name: &str, sets: &[&str]| -> (Vec<f64>, Vec<f64>) {
        let out = dir.path().join(format!("{name}.h5"));
        bitbounce()
            .args(["run", "--quiet", "-o"])
            .arg(&out)
            .arg(config("rgd-vertical.toml"))
            .args(["--set", "simulation.duration=2 s", "--set", "bit.rpm=170", "--set", "bit.rgd.initial_kick=1 cm/s"])
            .args(["--set", "simulation.output_interval=5 ms"])
            .args(sets.iter().flat_map(|s| ["--set", s]))
            .assert()
            .success();
        let reader = bitbounce_store::RunReader::open(&out).unwrap();
        (reader.series_f64("/time").unwrap(), reader.series_f64("/forces/rgd_wob").unwrap())
    };
    let (time_explicit, explicit) = run("explicit", &[]);
    let (time_implicit, implicit) = run("implicit", &["simulation.scheme=implicit", "simulation.time_step=0.5 ms"]);
    let swing =
        |w: &[f64]| w.iter().fold(f64::NEG_INFINITY, |m, x| m.max(*x)) - w.iter().fold(f64::INFINITY, |m, x| m.min(*x));
    let (swing_explicit, swing_implicit) = (swing(&explicit), swing(&implicit));
    assert!(swing_explicit > 5e3 && swing_implicit > 5e3, "swings {swing_explicit:.3e} / {swing_implicit:.3e} N");
    // The explicit WOB linearly interpolated at the implicit samples' times
    // (5 ms apart against a few-Hz response: ~1e-3 of the swing).
    let mut worst = 0.0f64;
    for (t, w) in time_implicit.iter().zip(&implicit) {
        let k = time_explicit.partition_point(|x| x <= t);
        if k == 0 || k == time_explicit.len() {
            continue;
        }
        let (t0, t1) = (time_explicit[k - 1], time_explicit[k]);
        let at = explicit[k - 1] + (explicit[k] - explicit[k - 1]) * (t - t0) / (t1 - t0);
        worst = worst.max((at - w).abs());
    }
    assert!(worst < 0.02 * swing_explicit, "worst difference {worst:.3e} N of a {swing_explicit:.3e} N swing");
}
