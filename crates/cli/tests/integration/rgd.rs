//! The RGD bit–rock law in the time domain (issue 19) on
//! configs/rgd-vertical.toml: a perturbed run at a stable speed returns to
//! the law's closed-form steady drilling (`check`'s V₀, ω₀, W₀, T₀); the
//! onset of self-excited oscillation agrees with `bitbounce stability`'s
//! critical speeds (just inside: the perturbation decays; just outside: it
//! grows); `run` drives it end to end.

use super::{bitbounce, config};
use bitbounce::prepare::prepare;
use bitbounce::simulation::explicit_stepper;
use bitbounce_integrator::ExplicitStepper;
use std::f64::consts::TAU;

fn stability(args: &[&str]) -> serde_json::Value {
    let out = bitbounce().arg("stability").args(args).arg("--json").arg(config("rgd-vertical.toml")).assert().success();
    serde_json::from_slice(&out.get_output().stdout).unwrap()
}

/// The stepper of rgd-vertical.toml at `rpm`, with the whole string given
/// a downward velocity `kick` (m/s) at t = 0 (a perturbation of the
/// steady state that excites every axial mode and, through the law, the
/// torsional ones).
fn kicked(rpm: f64, kick: f64) -> ExplicitStepper {
    let prepared = prepare(&config("rgd-vertical.toml"), &[format!("bit.rpm={rpm}")]).expect("valid config");
    let mut stepper = explicit_stepper(&prepared);
    let current = stepper.displacement().to_vec();
    let previous: Vec<f64> = current.iter().map(|u| u - kick * stepper.dt()).collect();
    stepper.set_initial_levels(&previous, &current);
    stepper
}

/// What the bit does over a run: per step, the time, ω_b (rad/s, over the
/// step), W and T from the law (N, N·m), u_b (m).
struct Track {
    time: Vec<f64>,
    speed: Vec<f64>,
    wob: Vec<f64>,
    tob: Vec<f64>,
    advance: Vec<f64>,
}

fn track(stepper: &mut ExplicitStepper, duration: f64) -> Track {
    let steps = (duration / stepper.dt()).round() as u64;
    let mut t = Track { time: vec![], speed: vec![], wob: vec![], tob: vec![], advance: vec![] };
    for _ in 0..steps {
        stepper.compute_next();
        let view = stepper.view();
        let rgd = view.rgd.expect("rgd run");
        let torsion = view.torsion.expect("torsion");
        t.time.push(view.time);
        t.speed.push(torsion.bit_angular_velocity());
        t.wob.push(rgd.step.wob);
        t.tob.push(rgd.step.tob);
        t.advance.push(rgd.advance);
        assert!(rgd.step.wob.is_finite(), "t = {}: {:?}", view.time, rgd.step);
        stepper.rotate();
    }
    t
}

/// Root-mean-square fluctuation of `series` about its own mean over
/// `[from, to)` s.
fn fluctuation(t: &Track, series: &[f64], from: f64, to: f64) -> f64 {
    let picked: Vec<f64> =
        t.time.iter().zip(series).filter(|(time, _)| **time >= from && **time < to).map(|(_, v)| *v).collect();
    let mean = picked.iter().sum::<f64>() / picked.len() as f64;
    (picked.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / picked.len() as f64).sqrt()
}

/// 170 rpm lies inside the stable band (137.4 … 212.6 rpm): a 1 mm/s kick
/// dies away and the bit settles back to the law's closed form, V₀ = d₀ω₀/2π
/// with d₀ = (W₀ − σal)/(ζεa) (`check`'s, from the analytic crate), W₀,
/// T₀ = ½εa²d₀ + ½μγaσal and ω₀ = the set speed. The tolerance: the
/// rightmost root (the first torsional mode, 0.13 Hz) decays at σ ≈
/// −0.06 1/s (from `stability`); after 190 s the kick's trace is below
/// e^{190σ} ≈ 1e-5 of its start, so 1e-4 of each quantity, averaged over
/// the last 10 s, is ample if the state is the closed form and fails
/// otherwise.
#[test]
fn a_kicked_run_at_a_stable_speed_returns_to_the_closed_form_steady_state() {
    let rpm = 170.0;
    let single = stability(&["--set", &format!("bit.rpm={rpm}")]);
    assert_eq!(single["stable"], true, "{single}");
    let growth = single["roots"][0]["growth_rate_1_s"].as_f64().unwrap();
    assert!(growth * 190.0 < -9.0, "decays too slowly to test at 190 s: σ = {growth}");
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
    let mut stepper = kicked(rpm, 1e-3);
    let t = track(&mut stepper, 200.0);
    let last = t.time.len() - 1;
    let window = |series: &[f64]| {
        let picked: Vec<f64> = t.time.iter().zip(series).filter(|(time, _)| **time >= 190.0).map(|(_, v)| *v).collect();
        picked.iter().sum::<f64>() / picked.len() as f64
    };
    for (name, got, want) in
        [("WOB", window(&t.wob), wob), ("TOB", window(&t.tob), tob), ("ω_b", window(&t.speed), omega)]
    {
        assert!((got - want).abs() < 1e-4 * want, "{name}: {got} vs closed form {want}");
    }
    // ROP from the bit's own advance over the last 10 s.
    let first = t.time.iter().position(|time| *time >= 190.0).unwrap();
    let measured = (t.advance[last] - t.advance[first]) / (t.time[last] - t.time[first]);
    assert!((measured - rop).abs() < 1e-4 * rop, "ROP {measured} vs closed form {rop} m/s");
}

/// The onset against the linear stability map at both critical speeds of
/// `stability --vary bit.rpm` (each 2 % inside and outside): inside, the
/// kick's WOB fluctuation (about its mean) at 70–80 s is below its
/// 30–40 s level; outside, above. Near a critical value the rightmost
/// root's growth rate is small (|σ| ≈ 0.04–0.09 1/s here), so the windows
/// are 40 s apart, the first after the faster roots' traces have gone; the
/// ratio of their levels is checked against e^{σΔt} from the root to 25 %
/// (the windows still hold the other slow roots' traces; measured within
/// 4 % at all four points).
#[test]
fn self_excited_onset_agrees_with_the_linear_critical_speeds() {
    let doc = stability(&["--vary", "bit.rpm=100:240:20"]);
    let critical = doc["critical"].as_array().unwrap();
    assert_eq!(critical.len(), 2, "{doc}");
    for c in critical {
        let (value, stable_below) = (c["value"].as_f64().unwrap(), c["stable_below"].as_bool().unwrap());
        for (factor, below) in [(0.98, true), (1.02, false)] {
            let rpm = value * factor;
            let stable = below == stable_below;
            let single = stability(&["--set", &format!("bit.rpm={rpm}")]);
            assert_eq!(single["stable"], stable, "{rpm} rpm: {single}");
            let growth = single["roots"][0]["growth_rate_1_s"].as_f64().unwrap();
            let mut stepper = kicked(rpm, 1e-5);
            let t = track(&mut stepper, 80.0);
            let (early, late) = (fluctuation(&t, &t.wob, 30.0, 40.0), fluctuation(&t, &t.wob, 70.0, 80.0));
            let ratio = late / early;
            let predicted = (growth * 40.0).exp();
            eprintln!("{rpm:.2} rpm: σ = {growth:.4e} 1/s, WOB rms {early:.3e} → {late:.3e} N: {ratio:.3} (linear {predicted:.3})");
            assert_eq!(ratio < 1.0, stable, "{rpm:.2} rpm: rms {early} → {late} N (σ = {growth})");
            assert!(
                (ratio / predicted).ln().abs() < 1.25f64.ln(),
                "{rpm:.2} rpm: ratio {ratio} vs e^(σΔt) {predicted}"
            );
        }
    }
}

/// At 50 rpm the delay is long (t_n = 0.3 s) and the growing root sits far
/// right of the imaginary axis (σ ≈ 1.66 1/s at 2.84 Hz): a search started
/// only on and near the axis missed it and called the state stable while
/// the time domain bounced; the argument principle's count of growing
/// roots now sends the search after it. The verdict must be unstable, and a
/// 1 nm/s kick's WOB fluctuation must grow between 4–5 s and 8–9 s at the
/// root's rate to 2 % (the other roots decay at ≥ 0.07 1/s from a kick
/// ~10³ below the growing trace by 4 s; measured 1.1 % off on the explicit
/// step, its discretisation).
#[test]
fn the_long_delay_root_far_from_the_axis_is_found_and_the_time_domain_grows_at_its_rate() {
    let single = stability(&["--set", "bit.rpm=50"]);
    assert_eq!(single["stable"], false, "{single}");
    let growth = single["roots"][0]["growth_rate_1_s"].as_f64().unwrap();
    let frequency = single["roots"][0]["frequency_hz"].as_f64().unwrap();
    assert!(growth > 1.0 && (2.0..4.0).contains(&frequency), "{single}");
    let mut stepper = kicked(50.0, 1e-9);
    let t = track(&mut stepper, 9.0);
    let (early, late) = (fluctuation(&t, &t.wob, 4.0, 5.0), fluctuation(&t, &t.wob, 8.0, 9.0));
    let measured = (late / early).ln() / 4.0;
    eprintln!(
        "50 rpm: root σ = {growth:.4} 1/s at {frequency:.3} Hz; WOB rms {early:.3e} → {late:.3e} N: σ = {measured:.4}"
    );
    assert!(late < 0.05 * 1e5, "left the linear range: {late} N");
    assert!((measured / growth - 1.0).abs() < 0.02, "time domain σ {measured} vs root {growth}");
}

/// `run` end to end writes the law's series (the implicit scheme's run is
/// crates/cli/tests/integration/rgd_implicit.rs's).
#[test]
fn run_drives_the_law() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("rgd.h5");
    bitbounce()
        .args(["run", "--quiet", "-o"])
        .arg(&out)
        .arg(config("rgd-vertical.toml"))
        .args(["--set", "simulation.duration=2 s"])
        .assert()
        .success();
    assert!(out.exists());
}
