//! `output.energy`: the scheme's energy budget under `/energy`, closed to
//! rounding, and its steady dissipation against the analytic steady state.

use super::{bitbounce, config};
use bitbounce_analytic::steady_state;
use bitbounce_store::RunReader;

/// Seed Table 1 as printed (bonded, shock sub, damped string) on the first
/// resonance peak, 60 s: settled to ~1e-4 (as in the probe test).
const RESONANCE: [&str; 3] = ["bit.rpm=101.94", "simulation.duration=60 s", "output.energy=true"];

/// The budget closes at every sample to ≤ 1e-9 of the work put in (the
/// issue's bound; the account is the scheme's own, so only rounding is
/// left, ~1e-13). Independently of the account, the string's mean
/// dissipated power over the last 5 periods equals the analytic steady
/// state's `Σᵢ ½ cᵢ ω² |U(xᵢ)|²` over the mesh's lumped dashpots to 1e-3 (the
/// probe test's bound for amplitudes; power is quadratic in them, so 2e-3),
/// and so does the mean rate of the rock's work (the energy is periodic).
#[test]
fn energy_budget_closes_and_matches_the_analytic_dissipation() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run.h5");
    let sets: Vec<String> = RESONANCE.iter().map(|s| format!("--set={s}")).collect();
    bitbounce().args(["run", "--quiet", "-o"]).arg(&out).arg(config("seed-table1.toml")).args(&sets).assert().success();
    let file = RunReader::open(&out).unwrap();
    let read = |name: &str| {
        let path = format!("/energy/{name}");
        assert_eq!(file.units(&path).unwrap(), "J", "{path}");
        file.series_f64(&path).unwrap()
    };
    let (work, residual) = (read("excitation_work"), read("residual"));
    let total_work = *work.last().unwrap();
    assert!(total_work > 0.0);
    let worst = residual.iter().fold(0.0f64, |m, r| m.max(r.abs()));
    assert!(worst <= 1e-9 * total_work, "residual {worst:e} J of {total_work:e} J");
    // The figures of the budget and of the probes' axial force draw (PNG signature).
    for what in ["energy", "axial_force"] {
        let png = dir.path().join(format!("{what}.png"));
        bitbounce().arg("plot").arg(&out).args(["--what", what, "-o"]).arg(&png).assert().success();
        assert_eq!(&std::fs::read(&png).unwrap()[1..4], b"PNG", "{what}");
    }
    for name in ["contact", "dissipated_contact", "dissipated_rig", "dissipated_shock_sub"] {
        // Seed Table 1 has no rig or shock-sub dashpot, and the bit is bonded.
        assert!(read(name).iter().all(|&v| v == 0.0), "{name}");
    }
    for name in ["kinetic", "strain", "rig_spring", "shock_sub", "dissipated_string"] {
        assert!(read(name).iter().all(|&v| v.is_finite() && v >= 0.0), "{name}");
    }

    let overrides: Vec<String> = RESONANCE.iter().map(|s| s.to_string()).collect();
    let model = bitbounce_model::load_file(&config("seed-table1.toml"), &overrides).unwrap().model;
    let omega = model.bit.excitation_angular_frequency();
    let exact = steady_state(&model, omega).unwrap();
    let mesh = bitbounce_mesh::Mesh::new(&model.sections, model.simulation.elements).unwrap();
    let analytic: f64 = mesh
        .x
        .iter()
        .zip(&mesh.node_damping)
        .map(|(&x, &c)| 0.5 * c * omega * omega * exact.displacement_at(x).unwrap().amplitude().powi(2))
        .sum();
    let time = file.series_f64("/time").unwrap();
    let span = 5.0 * std::f64::consts::TAU / omega;
    let end = time.len() - 1;
    let start = time.iter().position(|&t| t >= time[end] - span).unwrap();
    let rate = |v: &[f64]| (v[end] - v[start]) / (time[end] - time[start]);
    let dissipated = rate(&read("dissipated_string"));
    let put_in = rate(&work);
    for (what, value) in [("string dissipation", dissipated), ("rock's work", put_in)] {
        let error = (value - analytic).abs() / analytic;
        eprintln!(
            "{what}: {value} W vs analytic {analytic} W ({error:.2e}); worst residual {:.2e} of the work",
            worst / total_work
        );
        assert!(error <= 2e-3, "{what}: {value} W vs analytic {analytic} W ({error:.2e})");
    }
}

/// Runs the account cannot cover yet are refused, naming the key and why:
/// the implicit scheme's unilateral bit below a shock sub that its step
/// sub-cycles outside the system (seed Table 1 at 1 ms), an autodriller, and
/// the RGD law (its work on both fields is not in the account).
#[test]
fn energy_outside_its_scope_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run.h5");
    let cases: [(&str, &[&str], &str); 3] = [
        (
            "seed-table1.toml",
            &["bit.contact=unilateral", "simulation.scheme=implicit", "simulation.time_step=1 ms"],
            "sub-cycled outside the system",
        ),
        ("autodriller.toml", &[], "autodriller"),
        ("rgd-vertical.toml", &[], "rgd"),
    ];
    for (file, extra, why) in cases {
        let mut sets = vec!["--set=output.energy=true".to_string()];
        sets.extend(extra.iter().map(|s| format!("--set={s}")));
        let assert =
            bitbounce().args(["run", "--quiet", "-o"]).arg(&out).arg(config(file)).args(&sets).assert().code(2);
        let stderr = String::from_utf8_lossy(&assert.get_output().stderr).to_string();
        assert!(stderr.contains("output.energy") && stderr.contains(why), "{file}: {stderr}");
        assert!(!out.exists());
    }
}

/// Runs `config` with `sets` and `output.energy = true` into `dir`/`name`.h5:
/// the input work, the contact's loss and the worst |residual|, J.
fn budget_of(dir: &std::path::Path, name: &str, config_path: &std::path::Path, sets: &[&str]) -> (f64, f64, f64) {
    let out = dir.join(format!("{name}.h5"));
    let sets: Vec<String> = sets.iter().chain(&["output.energy=true"]).map(|s| format!("--set={s}")).collect();
    bitbounce().args(["run", "--quiet", "-o"]).arg(&out).arg(config_path).args(&sets).assert().success();
    let file = RunReader::open(&out).unwrap();
    let read = |name: &str| file.series_f64(&format!("/energy/{name}")).unwrap();
    let work = *read("excitation_work").last().unwrap();
    let loss = *read("dissipated_contact").last().unwrap();
    let worst = read("residual").iter().fold(0.0f64, |m, r| m.max(r.abs()));
    eprintln!(
        "{name}: input work {work:.4e} J, contact loss {loss:.4e} J, worst residual {:.2e} of the work",
        worst / work
    );
    (work, loss, worst)
}

/// The bit lumped with the collar bottom (no shock sub), bouncing on the
/// seed's rock, sub-cycled with the string's end region at Courant 1 and
/// 0.5: the region's nodes are accounted at their sub-steps, so what is
/// left is the split's interface error and the sub-steps' midpoint errors
/// (`bounce_energy.rs` shows the two exactly): below 1e-3 of the work, and
/// falling with the step, ≥ 1.6× from Courant 1 to 0.5 (2 at first order;
/// measured 5.2e-4 and 2.3e-4 of the work), which a missing term would
/// not. The rock is undamped, so the contact's loss is rounding.
#[test]
fn subcycled_lumped_bit_energy_budget_closes_to_the_splits_error() {
    let dir = tempfile::tempdir().unwrap();
    let mut relative = vec![];
    for courant in ["1", "0.5"] {
        let sets = ["bit.contact=unilateral", "simulation.duration=4 s", &format!("simulation.courant={courant}")];
        let name = format!("lumped{courant}");
        let (work, loss, worst) = budget_of(dir.path(), &name, &config("seed-table1-no-shock-sub.toml"), &sets);
        assert!(work > 0.0 && worst <= 1e-3 * work, "Courant {courant}: residual {worst:e} J of {work:e} J");
        assert!(loss.abs() <= 1e-9 * work, "no rock dashpot: {loss:e} J");
        relative.push(worst / work);
    }
    assert!(relative[0] >= 1.6 * relative[1], "the residual at Courant 1 and 0.5: {relative:?}");
}

/// The implicit scheme's unilateral bit in its system (lumped with the
/// collar bottom; 25 µs resolves its contact step), bouncing, at ρ∞ = 1:
/// the contact's work at `n+1−αf` is the rock's, the potential's change
/// and its loss but for the trapezoid's error across the lift-off kink,
/// O(dt²) per landing or lift-off: the residual is small (≤ 2e-4 of the
/// work; measured 9.9e-5 and 2.1e-5 at 50 and 25 µs; `bounce_energy.rs`
/// bounds it exactly) and falls ≥ 2.5× at half the step (4 at second
/// order; the bounces' timing moves a little with dt).
#[test]
fn implicit_unilateral_energy_budget_closes_to_the_contacts_known_loss() {
    let dir = tempfile::tempdir().unwrap();
    let mut relative = vec![];
    for step in ["0.05 ms", "0.025 ms"] {
        let sets = [
            "bit.contact=unilateral",
            "simulation.scheme=implicit",
            "simulation.rho_infinity=1",
            &format!("simulation.time_step={step}"),
            "simulation.output_interval=1 ms",
            "simulation.duration=3 s",
            "simulation.elements=300",
        ];
        let name = format!("implicit{}", step.replace(" ms", ""));
        let (work, _, worst) = budget_of(dir.path(), &name, &config("seed-table1-no-shock-sub.toml"), &sets);
        assert!(work > 0.0 && worst <= 2e-4 * work, "{step}: residual {worst:e} J of {work:e} J");
        relative.push(worst / work);
    }
    assert!(relative[0] >= 2.5 * relative[1], "the residual at 50 and 25 µs: {relative:?}");
}

/// A scheduled pressure gradient (500 → 3000 Pa/m over 2 s) on the implicit
/// scheme at ρ∞ = 1: its nodal load at `n+1−αf` works along each step, so
/// the bonded account closes to ≤ 1e-9 of the work put in.
#[test]
fn implicit_pressure_gradient_energy_budget_closes() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("pressure.toml");
    let text = std::fs::read_to_string(config("seed-table1.toml")).unwrap();
    let schedule = "[schedule]\npoints = [{ time = \"0 s\", pressure_gradient = \"500 Pa/m\" }, \
                    { time = \"2 s\", pressure_gradient = \"3000 Pa/m\" }]\n";
    std::fs::write(&cfg, format!("{text}\n{schedule}")).unwrap();
    let sets = [
        "simulation.scheme=implicit",
        "simulation.rho_infinity=1",
        "simulation.time_step=1 ms",
        "simulation.duration=3 s",
        "bit.amplitude=0 in",
        // Seed eq. 2's load needs the sections' outer diameters.
        "string.sections.0.outer_diameter=5 in",
        "string.sections.1.outer_diameter=6.5 in",
    ];
    let (work, _, worst) = budget_of(dir.path(), "pressure", &cfg, &sets);
    assert!(work > 0.0 && worst <= 1e-9 * work, "residual {worst:e} J of {work:e} J");
}

/// A shipped bouncing run (`hoist-off-bottom.toml`: a shock sub, the bit
/// bouncing at 60 rpm on an undamped rock, then the block hoisting it off
/// bottom; 8 s, so both): the budget is the scheme's own, the sub-cycled
/// bit's at its sub-steps, so what is left is the split's interface error
/// (and the contact's midpoint error at landings and lift-offs; the
/// integrator's `bounce_energy` tests show both exactly). That is the
/// scheme's own O(dt) exchange between the string's step and the bit's,
/// so it falls with the step: ≥ 1.6× from Courant 1 to 0.5 (2 at first
/// order; measured 3.2e-4 and 1.6e-4 of the input work), which a missing
/// term would not; and it stays below 1e-3 of the input work. The rock has
/// no dashpot here, so the contact's loss is rounding (≤ 1e-9 of the work).
#[test]
fn bouncing_energy_budget_closes_to_the_contacts_known_loss() {
    let dir = tempfile::tempdir().unwrap();
    let mut relative = vec![];
    for courant in ["1", "0.5"] {
        let out = dir.path().join(format!("run{courant}.h5"));
        let sets = [
            "simulation.duration=8 s".to_string(),
            "output.energy=true".into(),
            format!("simulation.courant={courant}"),
        ];
        let sets: Vec<String> = sets.iter().map(|s| format!("--set={s}")).collect();
        bitbounce()
            .args(["run", "--quiet", "-o"])
            .arg(&out)
            .arg(config("hoist-off-bottom.toml"))
            .args(&sets)
            .assert()
            .success();
        let file = RunReader::open(&out).unwrap();
        let read = |name: &str| file.series_f64(&format!("/energy/{name}")).unwrap();
        let work = *read("excitation_work").last().unwrap();
        let contact_loss = *read("dissipated_contact").last().unwrap();
        let worst = read("residual").iter().fold(0.0f64, |m, r| m.max(r.abs()));
        eprintln!(
            "hoist-off-bottom 8 s, Courant {courant}: input work {work:.4e} J, contact loss {contact_loss:.2e} J, \
             worst residual {:.2e} of the work",
            worst / work
        );
        assert!(work > 0.0 && worst <= 1e-3 * work, "residual {worst:e} J of {work:e} J");
        assert!(contact_loss.abs() <= 1e-9 * work, "no rock dashpot: {contact_loss:e} J");
        assert!(read("contact").iter().any(|&v| v != 0.0));
        relative.push(worst / work);
    }
    assert!(relative[0] / relative[1] >= 1.6, "the residual at Courant 1 and 0.5: {relative:?}");
}

/// A scheduled RPM ramp (60 → 120 rpm over 2 s, then held) moves the rock
/// as the stepper does, so the account still closes to ≤ 1e-9 of the work.
#[test]
fn energy_budget_closes_under_an_rpm_schedule() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("ramp.toml");
    let text = std::fs::read_to_string(config("seed-table1.toml")).unwrap();
    // The schedule gives the RPM, so [bit]'s rpm line goes.
    let text: String = text.lines().filter(|l| !l.trim_start().starts_with("rpm")).map(|l| format!("{l}\n")).collect();
    let schedule = "[schedule]\npoints = [{ time = \"0 s\", rpm = 60 }, { time = \"2 s\", rpm = 120 }]\n";
    std::fs::write(&cfg, format!("{text}\n{schedule}")).unwrap();
    let out = dir.path().join("run.h5");
    let sets = ["--set", "simulation.duration=4 s", "--set", "output.energy=true"];
    bitbounce().args(["run", "--quiet", "-o"]).arg(&out).arg(&cfg).args(sets).assert().success();
    let file = RunReader::open(&out).unwrap();
    let work = *file.series_f64("/energy/excitation_work").unwrap().last().unwrap();
    let residual = file.series_f64("/energy/residual").unwrap();
    let worst = residual.iter().fold(0.0f64, |m, r| m.max(r.abs()));
    assert!(work > 0.0 && worst <= 1e-9 * work, "residual {worst:e} J of {work:e} J");
}

/// The implicit scheme's account: at `simulation.rho_infinity = 1` (the
/// trapezoidal rule) it closes to ≤ 1e-9 of the work like the explicit one;
/// at the default ρ∞ the residual is the scheme's algorithmic dissipation,
/// small against the work (≤ 1e-3) but far above rounding (≥ 1e-10).
#[test]
fn implicit_energy_budget_closes_at_rho_1() {
    let dir = tempfile::tempdir().unwrap();
    let mut residuals = Vec::new();
    for rho in ["1", "0.9"] {
        let out = dir.path().join(format!("rho{rho}.h5"));
        let sets = [
            "simulation.scheme=implicit".to_string(),
            "simulation.time_step=1 ms".into(),
            format!("simulation.rho_infinity={rho}"),
            "simulation.duration=4 s".into(),
            "output.energy=true".into(),
        ];
        let sets: Vec<String> = sets.iter().map(|s| format!("--set={s}")).collect();
        bitbounce()
            .args(["run", "--quiet", "-o"])
            .arg(&out)
            .arg(config("seed-table1.toml"))
            .args(&sets)
            .assert()
            .success();
        let file = RunReader::open(&out).unwrap();
        let work = *file.series_f64("/energy/excitation_work").unwrap().last().unwrap();
        let worst = file.series_f64("/energy/residual").unwrap().iter().fold(0.0f64, |m, r| m.max(r.abs()));
        eprintln!("rho_infinity = {rho}: worst residual {:.2e} of the work {work:.3e} J", worst / work);
        assert!(work > 0.0);
        residuals.push(worst / work);
    }
    assert!(residuals[0] <= 1e-9, "rho 1: {:e}", residuals[0]);
    assert!(residuals[1] <= 1e-3 && residuals[1] >= 1e-10, "rho 0.9: {:e}", residuals[1]);
}
