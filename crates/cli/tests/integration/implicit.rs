//! The implicit scheme end to end: `run` writes the explicit scheme's HDF5
//! layout, the two schemes agree on a transient read back from their files,
//! `check` reports the step, the stability limit and the modes resolved, and
//! `--force` lets a coarse step through.

use super::{bitbounce, config};
use bitbounce_store::RunReader;
use std::path::Path;

fn run_to(out: &Path, args: &[&str]) {
    bitbounce()
        .args(["run", "--quiet", "-o"])
        .arg(out)
        .arg(config("seed-table1-feet.toml"))
        .args(args)
        .assert()
        .success();
}

fn check_json(args: &[&str]) -> serde_json::Value {
    let assert =
        bitbounce().args(["check", "--json"]).arg(config("seed-table1-feet.toml")).args(args).assert().success();
    serde_json::from_slice(&assert.get_output().stdout).unwrap()
}

#[test]
fn implicit_run_writes_the_same_layout_as_explicit() {
    let dir = tempfile::tempdir().unwrap();
    let (explicit, implicit) = (dir.path().join("explicit.h5"), dir.path().join("implicit.h5"));
    let short = ["--set", "simulation.duration=2 s", "--set", "simulation.output_interval=2 ms"];
    run_to(&explicit, &short);
    run_to(
        &implicit,
        &[&short[..], &["--set", "simulation.scheme=implicit", "--set", "simulation.time_step=2 ms"]].concat(),
    );
    let (explicit, implicit) = (RunReader::open(&explicit).unwrap(), RunReader::open(&implicit).unwrap());
    assert_eq!(implicit.root_attribute("status").unwrap(), "complete");
    assert!(implicit.root_attribute("config").unwrap().contains("scheme = \"implicit\""));
    // The saved end state (/restart) is each stepper's own.
    let series = |file: &RunReader| -> Vec<String> {
        file.dataset_paths().unwrap().into_iter().filter(|p| !p.starts_with("/restart/")).collect()
    };
    let paths = series(&explicit);
    assert_eq!(series(&implicit), paths);
    for path in &paths {
        assert_eq!(implicit.units(path).unwrap(), explicit.units(path).unwrap(), "{path}");
    }
    assert_eq!(
        implicit.group_attribute_names("/summary").unwrap(),
        explicit.group_attribute_names("/summary").unwrap()
    );
    assert_eq!(implicit.attribute_f64("/summary", "dt").unwrap(), 2e-3);
    // 2 s at 2 ms, a sample every step.
    let time = implicit.series_f64("/time").unwrap();
    assert_eq!(time.len(), 1001);
    for path in ["/probes/top/displacement", "/probes/top/acceleration", "/forces/wob", "/forces/hook_load"] {
        assert!(implicit.series_f64(path).unwrap().iter().all(|v| v.is_finite()), "{path}");
    }
    // The bit probe is the rock surface at the sample times, as in the explicit file.
    let omega = 3.0 * 126.0 * std::f64::consts::TAU / 60.0;
    let ramp = |t: f64| if t < 1.0 { 0.5 * (1.0 - (std::f64::consts::PI * t).cos()) } else { 1.0 };
    for (t, s) in time.iter().zip(implicit.series_f64("/probes/bit/displacement").unwrap()) {
        assert!((s - 0.0254 * ramp(*t) * (omega * t).sin()).abs() < 1e-12, "t = {t}");
    }
}

/// The shipped feet config from rest over 10 s (start-up through the 1 s
/// ramp and well into the decay of the transient): explicit at Courant 1 and
/// implicit at half that step, both resolving the start-up, agree in the top
/// displacement at every explicit step to < 1e-3 of its peak (4.1e-4 in
/// `bitbounce validate` over 20 s; the implicit time error, ∝ dt²).
#[test]
fn implicit_and_explicit_agree_on_a_transient_from_rest() {
    let dt = check_json(&[])["time_step"]["dt_s"].as_f64().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let (explicit, implicit) = (dir.path().join("explicit.h5"), dir.path().join("implicit.h5"));
    let interval = format!("simulation.output_interval={dt:e} s");
    let duration = "simulation.duration=10 s";
    run_to(&explicit, &["--set", duration, "--set", &interval]);
    let step = format!("simulation.time_step={:e} s", dt / 2.0);
    run_to(&implicit, &["--set", duration, "--set", &interval, "--set", "simulation.scheme=implicit", "--set", &step]);
    let read = |path: &Path| {
        let file = RunReader::open(path).unwrap();
        (file.series_f64("/time").unwrap(), file.series_f64("/probes/top/displacement").unwrap())
    };
    let ((t_explicit, u_explicit), (t_implicit, u_implicit)) = (read(&explicit), read(&implicit));
    // The last step may differ: ⌈10 s/dt⌉ steps of each (16894 explicit, 33787 implicit).
    assert!(t_explicit.len().abs_diff(t_implicit.len()) <= 1 && t_implicit.len() > 16_000);
    for (a, b) in t_explicit.iter().zip(&t_implicit) {
        assert!((a - b).abs() < 1e-9, "{a} vs {b}");
    }
    let peak = u_explicit.iter().fold(0.0, |m: f64, v| m.max(v.abs()));
    let worst = u_explicit.iter().zip(&u_implicit).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(worst < 1e-3 * peak, "largest difference {:.2e} of the peak", worst / peak);
}

#[test]
fn check_reports_the_implicit_step_and_the_modes_it_resolves() {
    let implicit = ["--set", "simulation.scheme=implicit", "--set", "simulation.time_step=1 ms"];
    let json = check_json(&implicit);
    let step = &json["time_step"];
    assert_eq!(step["scheme"], "implicit");
    assert_eq!(step["dt_s"].as_f64(), Some(1e-3));
    assert_eq!(step["rho_infinity"].as_f64(), Some(0.9));
    assert_eq!(step["unconditionally_stable"], true);
    // The explicit limit of the 1000-element feet mesh, dx/a = 3.048 m / 5149.1 m/s.
    let limit = step["stability_limit_s"].as_f64().unwrap();
    assert!((limit - 5.9195e-4).abs() < 1e-7, "{limit}");
    assert!((step["courant"].as_f64().unwrap() - 1e-3 / limit).abs() < 1e-9);
    // dt·f ≤ 1/20: f ≤ 50 Hz. The modes are ~0.83 Hz apart: about 60 of them.
    assert_eq!(step["highest_resolved_frequency_hz"].as_f64(), Some(50.0));
    let resolved = step["resolved_modes"].as_u64().unwrap();
    assert!((55..=65).contains(&resolved), "{resolved}");
    let highest = step["highest_resolved_mode"]["frequency_hz"].as_f64().unwrap();
    assert!(highest <= 50.0 && highest > 48.0, "{highest}");
    // 126 RPM × 3 lobes = 6.3 Hz: 158.7 steps a period.
    assert!((step["steps_per_excitation_period"].as_f64().unwrap() - 1000.0 / 6.3).abs() < 1e-6);

    let text = bitbounce().arg("check").arg(config("seed-table1-feet.toml")).args(implicit).assert().success();
    let stdout = String::from_utf8_lossy(&text.get_output().stdout).to_string();
    for needle in [
        "time step (implicit, ρ∞ = 0.9, partitioned solver): dt = 1.0000e-3 s, 1.689 × the explicit limit min dx/a = 5.9195e-4 s",
        "158.7 steps per excitation period",
        "modes resolved in time (dt·f ≤ 1/20): f ≤ 50.0000 Hz, the first",
    ] {
        assert!(stdout.contains(needle), "no {needle:?} in {stdout}");
    }
    assert!(!stdout.contains("warning"), "{stdout}");

    assert_eq!(step["linear_solver"], "partitioned");
    let faer = check_json(&[&implicit[..], &["--set", "simulation.linear_solver=faer"]].concat());
    assert_eq!(faer["time_step"]["linear_solver"], "faer");

    // The explicit scheme: no ρ∞, its own (finer) resolution.
    let explicit = check_json(&[]);
    assert!(explicit["time_step"]["rho_infinity"].is_null());
    assert_eq!(explicit["time_step"]["unconditionally_stable"], false);
    assert!(explicit["time_step"]["resolved_modes"].as_u64().unwrap() > resolved);
}

#[test]
fn force_lets_a_step_above_a_quarter_period_through_with_warnings() {
    let coarse = [
        "--set",
        "simulation.scheme=implicit",
        "--set",
        "simulation.time_step=50 ms",
        "--set",
        "simulation.output_interval=50 ms",
    ];
    let refused = bitbounce().arg("check").arg(config("seed-table1-feet.toml")).args(coarse).assert().code(2);
    let stderr = String::from_utf8_lossy(&refused.get_output().stderr).to_string();
    assert!(stderr.contains("quarter of the excitation period") && stderr.contains("--force"), "{stderr}");
    let forced =
        bitbounce().arg("check").arg(config("seed-table1-feet.toml")).args(coarse).arg("--force").assert().success();
    let stdout = String::from_utf8_lossy(&forced.get_output().stdout).to_string();
    assert!(
        stdout.contains("warning: the implicit time step resolves the excitation period with only 3.2 steps"),
        "{stdout}"
    );
    // A forced run is stable however coarse: 10 s at 50 ms finishes with finite forces.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("coarse.h5");
    bitbounce()
        .args(["run", "--quiet", "--force", "-o"])
        .arg(&out)
        .arg(config("seed-table1-feet.toml"))
        .args(coarse)
        .args(["--set", "simulation.duration=10 s"])
        .assert()
        .success();
    let wob = RunReader::open(&out).unwrap().series_f64("/forces/wob").unwrap();
    assert_eq!(wob.len(), 201);
    assert!(wob.iter().all(|v| v.is_finite()));
}

/// The implicit scheme on a contact its step does not resolve (the feet
/// config's default bit, 2√(m_b/k_r) = 0.63 ms, at dt = 1 ms) is warned
/// about with the numbers and both remedies; a step a tenth of the contact
/// step is not, and the explicit scheme has its own, different note.
#[test]
fn an_unresolved_implicit_contact_is_warned_about() {
    let check = |extra: &[&str]| {
        let mut cmd = bitbounce();
        cmd.arg("check").arg(config("seed-table1-feet.toml"));
        for set in ["bit.contact=unilateral"].iter().chain(extra) {
            cmd.args(["--set", set]);
        }
        String::from_utf8_lossy(&cmd.assert().success().get_output().stdout).to_string()
    };
    // A lumped bit stays in the implicit system: warned about.
    let implicit = check(&["simulation.scheme=implicit", "simulation.time_step=1 ms", "shock_sub.stiffness=rigid"]);
    for needle in [
        "does not resolve the bit–rock contact",
        "2√(m_b/k_r) = 6.325e-4 s",
        "time_step ≤ 6.325e-5 s",
        "explicit scheme",
    ] {
        assert!(implicit.contains(needle), "no {needle:?} in {implicit}");
    }
    // Below the shock sub the implicit scheme sub-cycles the bit instead.
    let subcycled = check(&["simulation.scheme=implicit", "simulation.time_step=1 ms"]);
    assert!(subcycled.contains("bit sub-cycled") && !subcycled.contains("does not resolve the bit–rock contact"));
    let resolved = check(&["simulation.scheme=implicit", "simulation.time_step=0.05 ms"]);
    assert!(!resolved.contains("does not resolve the bit–rock contact"), "{resolved}");
    assert!(!check(&[]).contains("does not resolve the bit–rock contact"));
}
