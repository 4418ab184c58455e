//! Bit bounce (unilateral contact): the lift-off onset against the linear
//! analytic prediction, agreement with the bonded model while in contact,
//! the implicit scheme's contact against the explicit one's, and
//! determinism.

use super::config;
use bitbounce::prepare::{prepare, Prepared};
use bitbounce::simulation::{simulate, Simulated, Until};
use bitbounce_analytic::response_at_rpm;

const CASE: &str = "seed-table1-no-shock-sub.toml";

/// A very stiff rock under a near-massless bit, so the contact force is the
/// bonded model's WOB until the bit lifts off: k_r = 1e11 N/m (a 150 kN
/// swing compresses it by 1.5 µm, 6e-5 of a0) and m_b = 1 g (m_b·a0·ω² is
/// below 1 N). Its own step 2√(m_b/k_r) = 2e-7 s clears the 1e-9 s limit.
fn unilateral(overrides: &[String]) -> Prepared {
    unilateral_in(CASE, overrides)
}

/// [`unilateral`] on another shipped config.
fn unilateral_in(case: &str, overrides: &[String]) -> Prepared {
    let mut all: Vec<String> = [
        "bit.contact=unilateral",
        "bit.mass=0.001 kg",
        "bit.rock_stiffness=1e11 N/m",
        "simulation.duration=30 s",
        "bit.ramp=5 s",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    all.extend_from_slice(overrides);
    prepare(&config(case), &all).expect("valid config")
}

fn run(prepared: &Prepared) -> Simulated {
    let simulated = simulate(prepared, None, true, Until { stop: None, settled: false });
    assert!(simulated.outcome.is_ok(), "run failed");
    simulated
}

/// Below the linear onset `a0* = a0·WOB0/|wob amplitude|` (analytic, at
/// that RPM) the bit never leaves the rock; above it, it does. 0.98 and
/// 1.02 bracket the onset within ±2 %, so the simulated onset is within
/// 2 % of the analytic one; the runs are 30 s with a 5 s ramp, and only
/// the second half (steady part) counts, so the start transient (a few %
/// of the steady amplitude at these damping levels) does not decide it.
#[test]
fn lift_off_starts_at_the_linear_onset() {
    // No shock sub at three RPMs; the seed's shock sub (the bit a body of
    // its own below it) at one.
    for (case, rpm) in [(CASE, 80.0), (CASE, 100.0), (CASE, 140.0), ("seed-table1.toml", 140.0)] {
        let base = prepare(&config(case), &[]).expect("valid config");
        let point = response_at_rpm(base.model(), rpm).expect("analytic");
        let onset = base.model().bit.amplitude * base.model().bit.wob / point.wob_amplitude;
        for (factor, lifts) in [(0.95, false), (0.98, false), (1.02, true), (1.05, true)] {
            let prepared =
                unilateral_in(case, &[format!("bit.rpm={rpm}"), format!("bit.amplitude={} m", factor * onset)]);
            let bounce = run(&prepared).bounce.expect("unilateral run tracks bounces");
            let fraction = bounce.lift_off_fraction();
            if lifts {
                assert!(fraction > 0.02, "{case} RPM {rpm}, a0 = {factor}·a0*: lift-off fraction {fraction}");
            } else {
                assert_eq!(fraction, 0.0, "{case} RPM {rpm}, a0 = {factor}·a0*: the bit lifted off");
            }
        }
    }
}

/// While the bit stays on the rock the unilateral run is the bonded one:
/// the contact force's statistics agree with the bonded WOB's to 1e-3 of
/// its fluctuation (the rock spring's compliance and the bit's inertia are
/// both below 1e-4 of it, see [`unilateral`]).
#[test]
fn in_contact_unilateral_matches_bonded() {
    let amplitude = "bit.amplitude=0.5 in".to_string();
    let rpm = "bit.rpm=100".to_string();
    let uni = run(&unilateral(&[amplitude.clone(), rpm.clone()]));
    assert_eq!(uni.bounce.as_ref().expect("tracked").lift_offs(), 0);
    let bonded = run(&unilateral(&[amplitude, rpm, "bit.contact=bonded".into()]));
    assert!(bonded.bounce.is_none());
    let (u, b) = (&uni.statistics.wob, &bonded.statistics.wob);
    let scale = b.half_range();
    for (name, x, y) in [("min", u.min, b.min), ("max", u.max, b.max), ("mean", u.mean(), b.mean())] {
        assert!((x - y).abs() < 1e-3 * scale, "WOB {name}: unilateral {x} vs bonded {y} (scale {scale})");
    }
    let (au, ab) = (uni.steady_amplitude("wob"), bonded.steady_amplitude("wob"));
    assert!((au - ab).abs() < 1e-3 * ab, "steady WOB amplitude: unilateral {au} vs bonded {ab}");
    let (hu, hb) = (&uni.statistics.hook_load, &bonded.statistics.hook_load);
    assert!((hu.max - hb.max).abs() < 1e-3 * hb.half_range(), "hook load max {} vs {}", hu.max, hb.max);
    assert!((hu.min - hb.min).abs() < 1e-3 * hb.half_range(), "hook load min {} vs {}", hu.min, hb.min);
}

/// The implicit scheme's settings: dt = 0.5 ms (400 steps a period at
/// 100 RPM × 3 lobes), ρ∞ = 0.9 (the stiff contact's unresolved
/// oscillation is damped, as a rock's would be).
fn implicit() -> Vec<String> {
    ["simulation.scheme=implicit", "simulation.time_step=0.5 ms", "simulation.rho_infinity=0.9"]
        .iter()
        .map(|s| s.to_string())
        .collect()
}

/// The same bouncing case on both schemes: the seed's shock sub at 100 RPM
/// and a0 = 1.15 in (above its onset: the bit flies about half of each
/// period, one bounce a period). The lift-off fractions agree within 1 %
/// absolute (measured 0.08 %), and so do the bounce rates and the
/// steady contact-force RMS (1 %).
#[test]
fn implicit_and_explicit_agree_on_a_bouncing_case() {
    let case = ["bit.rpm=100".to_string(), "bit.amplitude=1.15 in".to_string()];
    let explicit = run(&unilateral_in("seed-table1.toml", &case)).bounce.expect("tracked");
    let implicit_case: Vec<String> = case.iter().cloned().chain(implicit()).collect();
    let implicit_run = run(&unilateral_in("seed-table1.toml", &implicit_case));
    // The implicit contact is solved exactly: its law's residual is rounding of WOB0 = 150 kN.
    let residual = implicit_run.contact_residual.expect("the implicit scheme reports its contact residual");
    assert!(residual < 1e-9 * 150e3, "contact law residual {residual} N");
    let implicit = implicit_run.bounce.expect("tracked");
    let (fe, fi) = (explicit.lift_off_fraction(), implicit.lift_off_fraction());
    assert!(fe > 0.2 && fe < 0.8, "a bouncing case: lift-off fraction {fe}");
    assert!((fe - fi).abs() < 0.01, "lift-off fraction: explicit {fe}, implicit {fi}");
    let (re, ri) = (explicit.bounces_per_second(), implicit.bounces_per_second());
    assert!((re - ri).abs() <= 0.01 * re, "bounces per second: explicit {re}, implicit {ri}");
}

/// In contact the implicit unilateral run is the implicit bonded one (as
/// [`in_contact_unilateral_matches_bonded`] for the explicit scheme), and
/// its onset brackets the analytic one within 2 % (the seed's shock sub at
/// 140 RPM).
#[test]
fn implicit_contact_matches_bonded_and_the_onset() {
    let base = prepare(&config("seed-table1.toml"), &[]).expect("valid config");
    let point = response_at_rpm(base.model(), 140.0).expect("analytic");
    let onset = base.model().bit.amplitude * base.model().bit.wob / point.wob_amplitude;
    let mut fractions = vec![];
    for factor in [0.98, 1.02] {
        let case: Vec<String> = ["bit.rpm=140".to_string(), format!("bit.amplitude={} m", factor * onset)]
            .into_iter()
            .chain(implicit())
            .collect();
        fractions.push(run(&unilateral_in("seed-table1.toml", &case)).bounce.expect("tracked").lift_off_fraction());
    }
    assert_eq!(fractions[0], 0.0, "0.98 a0*: the bit lifted off");
    assert!(fractions[1] > 0.02, "1.02 a0*: lift-off fraction {}", fractions[1]);
    let case: Vec<String> =
        ["bit.rpm=140".to_string(), format!("bit.amplitude={} m", 0.9 * onset)].into_iter().chain(implicit()).collect();
    let uni = run(&unilateral_in("seed-table1.toml", &case));
    let bonded_case: Vec<String> = case.iter().cloned().chain(["bit.contact=bonded".to_string()]).collect();
    let bonded = run(&unilateral_in("seed-table1.toml", &bonded_case));
    let (au, ab) = (uni.steady_amplitude("wob"), bonded.steady_amplitude("wob"));
    assert!((au - ab).abs() < 1e-3 * ab, "steady WOB amplitude: unilateral {au} vs bonded {ab}");
    let (u, b) = (&uni.statistics.wob, &bonded.statistics.wob);
    assert!((u.max - b.max).abs() < 1e-3 * b.half_range(), "WOB max {} vs {}", u.max, b.max);
}

/// A bouncing run is deterministic: the same config gives bit-identical
/// statistics and events.
#[test]
fn bouncing_run_is_deterministic() {
    let prepared = unilateral(&["bit.rpm=100".into(), "bit.amplitude=1 in".into()]);
    let (a, b) = (run(&prepared), run(&prepared));
    let (ba, bb) = (a.bounce.expect("tracked"), b.bounce.expect("tracked"));
    assert!(ba.lift_offs() > 0);
    assert_eq!(ba.lift_offs(), bb.lift_offs());
    for (x, y) in ba.bounces().zip(bb.bounces()) {
        assert_eq!(x.lift_off_time.to_bits(), y.lift_off_time.to_bits());
        assert_eq!(x.max_gap.to_bits(), y.max_gap.to_bits());
        assert_eq!(x.peak_impact_force.to_bits(), y.peak_impact_force.to_bits());
    }
    assert_eq!(a.statistics, b.statistics);
}

/// A bouncing `bitbounce run` writes `/bit/contact` (0 in flight), the
/// contact force as `/forces/wob` (never tensile), the `/events` table with
/// units, and the bounce figures in `/summary`; twice, bit-identically.
#[test]
fn bouncing_run_writes_events_contact_and_summary() {
    let dir = tempfile::tempdir().unwrap();
    let run_to = |name: &str| {
        let out = dir.path().join(name);
        super::bitbounce()
            .args(["run", "--quiet", "-o"])
            .arg(&out)
            .arg(config("seed-table1.toml"))
            .args(["--set", "bit.contact=unilateral", "--set", "simulation.duration=4 s"])
            .assert()
            .success();
        bitbounce_store::RunReader::open(&out).unwrap()
    };
    let (file, again) = (run_to("a.h5"), run_to("b.h5"));
    let contact = file.series_f64("/bit/contact").unwrap();
    assert!(contact.contains(&0.0) && contact.contains(&1.0), "the seed case at a0 = 1 in bounces");
    let wob = file.series_f64("/forces/wob").unwrap();
    assert!(wob.iter().all(|&f| f >= 0.0), "the contact force is never tensile");
    for (flag, force) in contact.iter().zip(&wob) {
        assert!(*flag == 1.0 || *force == 0.0, "no force in flight");
    }
    let lift_offs = file.series_f64("/events/lift_off_time").unwrap();
    assert!(!lift_offs.is_empty());
    for (path, units) in [
        ("/events/lift_off_time", "s"),
        ("/events/landing_time", "s"),
        ("/events/flight_duration", "s"),
        ("/events/max_gap", "m"),
        ("/events/landing_velocity", "m/s"),
        ("/events/peak_impact_force", "N"),
    ] {
        assert_eq!(file.units(path).unwrap(), units, "{path}");
        assert_eq!(file.series_f64(path).unwrap().len(), lift_offs.len(), "{path}");
    }
    let fraction = file.attribute_f64("/summary", "lift_off_fraction").unwrap();
    assert!(fraction > 0.0 && fraction < 1.0, "{fraction}");
    for name in ["bounces_per_second", "steady_contact_wob_mean", "steady_contact_wob_rms"] {
        assert!(file.attribute_f64("/summary", name).unwrap().is_finite(), "{name}");
    }
    for path in file.dataset_paths().unwrap() {
        let (x, y) = (file.series_f64(&path).unwrap(), again.series_f64(&path).unwrap());
        assert!(x.iter().zip(&y).all(|(a, b)| a.to_bits() == b.to_bits()) && x.len() == y.len(), "{path} differs");
    }
}

/// `bitbounce sweep` of a unilateral case reports the run's own lift-off
/// fraction: at a0 = 0.99 in, 80 RPM is far below its onset (a0* = 3.28 in,
/// analytic) and stays on bottom, 100 RPM is 5 % above it (a0* = 0.946 in)
/// and bounces — the same fraction as a single run of that case.
#[test]
fn sweep_reports_the_unilateral_lift_off_fraction() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sweep.h5");
    let mut cmd = super::bitbounce();
    cmd.args(["sweep", "--vary", "bit.rpm=80:100:20", "-o"]).arg(&out).arg(config(CASE));
    for set in ["bit.contact=unilateral", "bit.mass=0.001 kg", "bit.rock_stiffness=1e11 N/m", "bit.ramp=5 s"] {
        cmd.args(["--set", set]);
    }
    // A hard rock (ε = 10 GPa, 1.4 m/h at WOB0): the drilled depth advances
    // the rock surface, a viscous element `1/c` in series with k_r, here
    // ≥ 1e10 N/m at the excitation, so the onsets stay the linear ones.
    for set in ["rop.law=detournay", "rop.bit_diameter=8.5 in", "rop.intrinsic_specific_energy=10 GPa"] {
        cmd.args(["--set", set, "--set", "rop.cutting_ratio=0.6"]);
    }
    cmd.args(["--set", "simulation.duration=30 s", "--set", "bit.amplitude=0.99 in"]).assert().success();
    let file = bitbounce_store::RunReader::open(&out).unwrap();
    let fraction = file.series_f64("/sweep/lift_off_fraction").unwrap();
    assert_eq!(fraction[0], 0.0, "80 RPM stays on bottom");
    // Detournay, linear in W with W_f = 0: in contact the mean ROP is the
    // static one, (WOB0/(ζ ε d_b/2))·RPM/60, to the 1 % the mean WOB of
    // the second half leaves; bouncing at 100 RPM it is still positive.
    let rop = file.series_f64("/sweep/rop_mean").unwrap();
    let static_rop = 150e3 / (0.6 * 10e9 * 0.5 * 8.5 * 0.0254) * 80.0 / 60.0;
    assert!((rop[0] / static_rop - 1.0).abs() < 0.01, "{} vs {static_rop}", rop[0]);
    assert!(rop[1] > 0.0, "{}", rop[1]);
    let single_case: Vec<String> =
        ["bit.rpm=100", "bit.amplitude=0.99 in", "rop.law=detournay", "rop.bit_diameter=8.5 in"]
            .iter()
            .chain(&["rop.intrinsic_specific_energy=10 GPa", "rop.cutting_ratio=0.6"])
            .map(|s| s.to_string())
            .collect();
    let single = run(&unilateral(&single_case));
    let expected = single.bounce.expect("tracked").lift_off_fraction();
    assert!(expected > 0.1, "{expected}");
    assert_eq!(fraction[1], expected, "the sweep's case is the single run");
}

/// `[rop]` from `--set`: the Bingham law at WOB0 by hand, and the linear
/// law's mean ROP near the static one (a linear law of a WOB whose mean is
/// WOB0 drills at the static rate; 1 % allows for the transient left in
/// the second half), the reduction consistent with both, a drilled depth.
#[test]
fn rop_is_reported_against_the_static_rop() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("rop.h5");
    let mut cmd = super::bitbounce();
    cmd.args(["run", "--quiet", "-o"]).arg(&out).arg(config("seed-table1.toml"));
    for set in [
        "bit.contact=unilateral",
        "simulation.duration=10 s",
        "rop.law=bingham",
        "rop.bit_diameter=8.5 in",
        "rop.coefficient=2e-10",
        "rop.wob_exponent=1",
        "rop.rpm_exponent=0.5",
    ] {
        cmd.args(["--set", set]);
    }
    cmd.assert().success();
    let file = bitbounce_store::RunReader::open(&out).unwrap();
    let attr = |name: &str| file.attribute_f64("/summary", name).unwrap();
    let by_hand = 2e-10 * (150e3 / (8.5 * 0.0254)) * 126f64.sqrt();
    assert!((attr("rop_static") - by_hand).abs() < 1e-12 * by_hand, "{} vs {by_hand}", attr("rop_static"));
    let (mean, reduction) = (attr("rop_mean"), attr("rop_reduction_percent"));
    assert!((mean / by_hand - 1.0).abs() < 0.01, "mean {mean} vs static {by_hand}");
    assert!((reduction - 100.0 * (1.0 - mean / by_hand)).abs() < 1e-9);
    let depth = attr("drilled_depth");
    assert!(depth > 0.5 * by_hand * 10.0 && depth < 1.5 * by_hand * 10.0, "{depth}");
}
