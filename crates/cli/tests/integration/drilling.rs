//! The drilled depth advancing the rock surface under unilateral contact:
//! a drill-off test against its closed form on both schemes, the stored
//! drilled depth, and bonded runs left exactly linear by `[rop]`.

use super::config;
use bitbounce::prepare::{prepare, Prepared};
use bitbounce::simulation::{simulate, Simulated, Until};

/// A Detournay law with no friction WOB, linear: `ROP = c·W`,
/// `c = (RPM/60)/(ζ ε d_b/2)`; ε = 1 GPa (a hard rock) makes the drill-off
/// slow against the string's modes.
const DETOURNAY: [&str; 4] =
    ["rop.law=detournay", "rop.bit_diameter=8.5 in", "rop.intrinsic_specific_energy=1 GPa", "rop.cutting_ratio=0.6"];

fn prepared(extra: &[&str]) -> Prepared {
    let mut all: Vec<String> = DETOURNAY.iter().map(|s| s.to_string()).collect();
    all.extend(["bit.contact=unilateral", "simulation.duration=30 s"].iter().map(|s| s.to_string()));
    all.extend(extra.iter().map(|s| s.to_string()));
    prepare(&config("seed-table1-feet.toml"), &all).expect("valid config")
}

fn run(prepared: &Prepared) -> Simulated {
    let simulated = simulate(prepared, None, true, Until { stop: None, settled: false });
    assert!(simulated.outcome.is_ok(), "run failed");
    simulated
}

/// Drill-off test: the block held (`feed_rate = 0`), no excitation. The
/// bit drills the rock surface away and the string, a chain of springs in
/// series from the block to the rock (rig k, every section's L/EA, the
/// shock sub K, the rock k_r), unloads: quasi-statically
/// `W(t) = WOB0 e^{−t/τ}`, `τ = 1/(k_eff c)`, so the drilled depth is
/// `D(t) = (WOB0/k_eff)(1 − e^{−t/τ})`. Here τ ≈ 120 s against a first
/// mode near 0.4 Hz: the quasi-static error is ~(ω₁τ)⁻² ≈ 1e-6 and the
/// start-up ringing (the bit starts drilling at once) averages out in D
/// (measured 1e-5 on both schemes; tolerance 1e-4). The string's damping
/// is off: its drag against the borehole while the string creeps down
/// carries ~2e-3 of W, which the closed form leaves out.
#[test]
fn a_drill_off_test_follows_its_closed_form() {
    for scheme in [&[][..], &["simulation.scheme=implicit", "simulation.time_step=1 ms"][..]] {
        let mut extra = vec![
            "rop.feed_rate=0 m/s",
            "bit.amplitude=0 m",
            "string.sections.0.damping=0 N*s/m^2",
            "string.sections.1.damping=0 N*s/m^2",
        ];
        extra.extend_from_slice(scheme);
        let prepared = prepared(&extra);
        let model = prepared.model();
        let compliance = model.sections.iter().map(|s| s.length / (s.youngs_modulus * s.area)).sum::<f64>()
            + 1.0 / model.rig.stiffness
            + model.shock_sub.as_ref().map_or(0.0, |s| 1.0 / s.stiffness)
            + 1.0 / model.bit.rock_stiffness;
        let wob0 = model.bit.wob;
        let c = (model.bit.rpm / 60.0) / (0.6 * 1e9 * 0.5 * 8.5 * 0.0254);
        let tau = compliance / c;
        let expected = wob0 * compliance * (1.0 - (-30.0 / tau).exp());
        let drilled = run(&prepared).rop.expect("[rop]").total.depth;
        assert!(
            (drilled / expected - 1.0).abs() < 1e-4,
            "{scheme:?}: drilled {drilled} m, closed form {expected} m (τ = {tau} s)"
        );
    }
}

/// Steady drilling (the block fed at the static ROP) with the bit in
/// contact: a linear law's mean ROP is the static one, so the surface
/// keeps pace with the block and the contact WOB stays centred on WOB0
/// (1e-3: what the second half's transient leaves); `/bit/drilled_depth`
/// ends at the summary's drilled depth.
#[test]
fn steady_drilling_keeps_the_static_wob_and_stores_the_depth() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("drill.h5");
    let mut cmd = super::bitbounce();
    cmd.args(["run", "--quiet", "-o"]).arg(&out).arg(config("seed-table1-feet.toml"));
    for set in DETOURNAY.iter().chain(&["bit.contact=unilateral", "simulation.duration=20 s", "bit.amplitude=0.1 mm"]) {
        cmd.args(["--set", set]);
    }
    cmd.assert().success();
    let file = bitbounce_store::RunReader::open(&out).unwrap();
    let depth = file.series_f64("/bit/drilled_depth").unwrap();
    assert_eq!(file.units("/bit/drilled_depth").unwrap(), "m");
    let total = file.attribute_f64("/summary", "drilled_depth").unwrap();
    assert!((depth[depth.len() - 1] - total).abs() <= 1e-3 * total, "{} vs {total}", depth[depth.len() - 1]);
    assert!(depth.windows(2).all(|w| w[1] >= w[0]), "drilling never undrills");
    let feed = file.attribute_f64("/summary", "rop_feed_rate").unwrap();
    let rop_static = file.attribute_f64("/summary", "rop_static").unwrap();
    assert_eq!(feed, rop_static, "the default feed is the static ROP");
    let wob_mean = file.attribute_f64("/summary", "steady_contact_wob_mean").unwrap();
    assert!((wob_mean / 150e3 - 1.0).abs() < 1e-3, "contact WOB mean {wob_mean}");
}

/// `[rop]` leaves a bonded run's WOB and hook loads exactly as they were:
/// the drilled depth is reported, not fed back, in the linear model.
#[test]
fn bonded_runs_are_unchanged_by_rop() {
    let bonded = |rop: bool| {
        let mut all = vec!["simulation.duration=5 s".to_string()];
        if rop {
            all.extend(DETOURNAY.iter().map(|s| s.to_string()));
        }
        run(&prepare(&config("seed-table1-feet.toml"), &all).expect("valid config"))
    };
    let (with, without) = (bonded(true), bonded(false));
    assert_eq!(with.statistics, without.statistics);
    assert!(with.rop.expect("[rop]").total.depth > 0.0);
}
