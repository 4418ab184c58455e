//! A bit lumped with the collar bottom (no shock sub) bouncing: the
//! feet-reading seed string at 126 RPM, a0 = 0.3 in, 60 s (issue 11's
//! "lumped bit without a shock sub"). The bouncing is a stable
//! subharmonic orbit, not chaos: six lift-offs every eight excitation
//! periods (4.725 a second), and a start perturbed by 1e-7 stays on it.
//! Which of its statistics converge at the default step, on both schemes,
//! against a step four times finer (see README, *Bounce statistics*).

use super::config;
use bitbounce::prepare::prepare;
use bitbounce::simulation::{simulate, Simulated, Until};

/// The feet mesh's wave limit min dx/a, s: the implicit scheme's step at
/// "Courant 1".
const WAVE_LIMIT: f64 = 5.9195e-4;

/// The case, with `extra` overrides.
fn lumped(extra: &[String]) -> Simulated {
    let mut all: Vec<String> = [
        "bit.contact=unilateral",
        "shock_sub.stiffness=rigid",
        "bit.amplitude=0.3 in",
        "simulation.duration=60 s",
        "simulation.output_interval=10 ms",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    all.extend_from_slice(extra);
    let prepared = prepare(&config("seed-table1-feet.toml"), &all).expect("valid config");
    let simulated = simulate(&prepared, None, true, Until { stop: None, settled: false });
    assert!(simulated.outcome.is_ok(), "run failed: {extra:?}");
    simulated
}

/// The implicit scheme at `factor` × the wave limit and `rho` = ρ∞.
fn implicit(factor: f64, rho: f64) -> Vec<String> {
    vec![
        "simulation.scheme=implicit".into(),
        format!("simulation.time_step={} s", factor * WAVE_LIMIT),
        format!("simulation.rho_infinity={rho}"),
    ]
}

/// The steady part's (second half's) statistics: bounces per second,
/// lift-off fraction, mean flight time (s), mean and RMS fluctuation of the
/// contact force (N), and its peak there (N).
fn statistics(run: &Simulated) -> [f64; 6] {
    let bounce = run.bounce.as_ref().expect("unilateral run tracks bounces");
    let flights: Vec<f64> = bounce.steady_bounces().map(|b| b.flight_duration()).filter(|d| d.is_finite()).collect();
    [
        bounce.bounces_per_second(),
        bounce.lift_off_fraction(),
        flights.iter().sum::<f64>() / flights.len() as f64,
        bounce.steady_wob.mean(),
        bounce.steady_wob.rms_fluctuation(),
        bounce.steady_wob.max,
    ]
}

const NAMES: [&str; 6] = [
    "bounces/s",
    "lift-off fraction",
    "mean flight s",
    "mean contact WOB N",
    "RMS contact WOB N",
    "peak contact force N",
];

/// Not chaotic: the start perturbed by 1e-7 of WOB0 (at the same step, on
/// each scheme) moves not one lift-off, the contact force's mean, RMS and
/// peak by less than 1e-4 of themselves, and the lift-off fraction and
/// mean flight (counted in whole steps: one step of flight is 3.7e-5 of
/// them) by less than 2e-4. On a chaotic orbit (a positive largest
/// Lyapunov exponent λ) the perturbation would grow as e^{λt}: 60 s is 10 s
/// of ramp and 50 s of bouncing, so λ above ~0.3 /s would bring it to O(1)
/// and the statistics would move by their scatter across steps (0.3–8 %).
/// Measured: the bit's displacement difference grows ×3000–5000 during the
/// start-up and then decays (a stable orbit); the force statistics move by
/// ≤ 1.3e-5, the lift-off fraction and mean flight by one step's worth.
#[test]
fn lumped_bouncing_is_not_chaotic() {
    for scheme in [vec![], implicit(1.0, 0.9)] {
        let perturbed: Vec<String> =
            scheme.iter().cloned().chain([format!("bit.wob={} kN", 150.0 * (1.0 + 1e-7))]).collect();
        let (a, b) = (lumped(&scheme), lumped(&perturbed));
        let (ba, bb) = (a.bounce.as_ref().expect("tracked"), b.bounce.as_ref().expect("tracked"));
        assert_eq!(ba.lift_offs(), bb.lift_offs(), "{scheme:?}: lift-offs");
        let (sa, sb) = (statistics(&a), statistics(&b));
        for k in 0..NAMES.len() {
            let change = (sb[k] / sa[k] - 1.0).abs();
            let bound = if k == 1 || k == 2 { 2e-4 } else { 1e-4 };
            assert!(change < bound, "{scheme:?}: {} {} → {} ({change:.1e})", NAMES[k], sa[k], sb[k]);
        }
    }
}

/// Lift-offs per excitation period over the last `periods` excitation
/// periods of the run (126 RPM × 3 lobes: T = 1/6.3 s).
fn lift_offs_per_period(run: &Simulated, periods: usize) -> f64 {
    let period = 60.0 / (126.0 * 3.0);
    let from = run.simulated - periods as f64 * period;
    let bounce = run.bounce.as_ref().expect("tracked");
    bounce.bounces().filter(|b| b.lift_off_time >= from).count() as f64 / periods as f64
}

/// Lift-offs per excitation period over 184 periods (23 repeats of the
/// orbit's 8, 29.2 s of the 30 s steady part: a whole number of orbits,
/// so the count has no window-phase error; the plain bounces/s over the
/// 30 s steady part, 23.6 orbits, moves ±1.3 % with the window's phase
/// alone), then the [`statistics`] without the plain rate.
fn converging(run: &Simulated) -> [f64; 6] {
    let mut s = statistics(run);
    s[0] = lift_offs_per_period(run, 184);
    s
}

/// The statistics that converge, at the default step against a step eight
/// times finer (explicit, Courant 0.125; its Courant 0.25 and the implicit
/// scheme's dt/4, dt/8 agree with it within 0.7 %, so it stands for the
/// dt → 0 limit, which Richardson cannot extrapolate from data that no
/// longer move monotonically), within 2 % (issue 11):
/// - explicit at Courant 1 (the lumped bit sub-cycled with the last 4
///   elements): all six — lift-offs per period, lift-off fraction, mean
///   flight, mean and RMS contact force, peak contact force (measured
///   0.0, +0.2, +0.5, −0.6, −0.2, −0.5 %);
/// - implicit at ρ∞ = 0.9 and 0.97, 1, 1.03 × the wave limit (the bit in
///   the system, not sub-cycled): the lift-off fraction and the mean and
///   RMS contact force (measured within 0.9 %, 0.1 %, 0.2 %). Its bounce
///   rate, mean flight and peak force are not converged there: spurious
///   micro-bounces of 1–8 steps (the collar node's contact oscillation,
///   0.755 ms, unresolved) add up to 4 % lift-offs at steps 3 % apart —
///   a step effect, not chaos ([`lumped_bouncing_is_not_chaotic`]).
#[test]
fn lumped_bounce_statistics_converge_at_the_default_step() {
    let limit = converging(&lumped(&["simulation.courant=0.125".into()]));
    assert!((limit[0] - 0.75).abs() < 1e-12, "the orbit: 6 lift-offs every 8 periods, got {} a period", limit[0]);
    let check = |what: &str, run: &Simulated, which: &[usize]| {
        let s = converging(run);
        for &k in which {
            let error = s[k] / limit[k] - 1.0;
            assert!(
                error.abs() <= 0.02,
                "{what}: {} {} against {} ({:+.2} %)",
                NAMES[k],
                s[k],
                limit[k],
                100.0 * error
            );
        }
    };
    check("explicit, Courant 1", &lumped(&[]), &[0, 1, 2, 3, 4, 5]);
    for factor in [0.97, 1.0, 1.03] {
        check(&format!("implicit, {factor} × wave limit"), &lumped(&implicit(factor, 0.9)), &[1, 3, 4]);
    }
}
