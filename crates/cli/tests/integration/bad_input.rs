//! Bad input, table-driven: each case exits 2 with one message that names
//! the key, file or argument, writes nothing and does not panic.

use super::{bitbounce, config_text};

/// How a case spoils the shipped config (seed Table 1, inches).
enum Spoil {
    /// Replace the first occurrence of `.0` with `.1` in the config text.
    Replace(&'static str, &'static str),
    /// Pass extra arguments after the config.
    Args(&'static [&'static str]),
    /// Use this text as the whole config.
    Whole(&'static str),
    /// Replace as [`Spoil::Replace`] and pass extra arguments too.
    ReplaceWithArgs(&'static str, &'static str, &'static [&'static str]),
}

struct Case {
    name: &'static str,
    spoil: Spoil,
    /// Every one of these must appear in stderr.
    expect: &'static [&'static str],
}

const CASES: &[Case] = &[
    Case { name: "malformed TOML", spoil: Spoil::Replace("[rig]", "[rig"), expect: &["malformed TOML", "cfg.toml"] },
    Case { name: "unknown key", spoil: Spoil::Replace("rpm = 126", "rpmm = 126"), expect: &["unknown key `bit.rpmm`", "did you mean `bit.rpm`"] },
    Case { name: "missing required key", spoil: Spoil::Replace("wob = \"150 kN\"", ""), expect: &["missing key `bit.wob`"] },
    Case { name: "no sections", spoil: Spoil::Whole("[string]\n[rig]\nmass=\"1 kg\"\nstiffness=\"1 N/m\"\n[bit]\nrpm=1\namplitude=\"1 in\"\nwob=\"1 N\"\n[simulation]\nduration=\"1 s\"\n"), expect: &["string.sections"] },
    Case { name: "negative length", spoil: Spoil::Replace("\"9400 in\"", "\"-9400 in\""), expect: &["string.sections.0.length", "positive"] },
    Case { name: "zero area", spoil: Spoil::Replace("\"29.6 in^2\"", "\"0 in^2\""), expect: &["string.sections.1.area", "positive"] },
    Case { name: "zero density", spoil: Spoil::Replace("\"0.730e-3 lbf*s^2/in^4\"", "\"0 lbf*s^2/in^4\""), expect: &["string.density", "positive"] },
    Case { name: "negative modulus", spoil: Spoil::Replace("\"3e7 psi\"", "\"-3e7 psi\""), expect: &["string.youngs_modulus", "positive"] },
    Case { name: "negative damping", spoil: Spoil::Replace("\"0.00888 lbf*s/in^2\"", "\"-0.00888 lbf*s/in^2\""), expect: &["string.sections.0.damping", "negative"] },
    Case { name: "unknown unit", spoil: Spoil::Replace("\"600 in\"", "\"600 furlong\""), expect: &["string.sections.1.length", "unknown unit \"furlong\""] },
    Case { name: "wrong dimension", spoil: Spoil::Replace("\"600 in\"", "\"3 psi\""), expect: &["string.sections.1.length", "is a pressure, expected a length"] },
    Case { name: "NaN", spoil: Spoil::Replace("rpm = 126", "rpm = nan"), expect: &["bit.rpm", "finite"] },
    Case { name: "infinite", spoil: Spoil::Replace("\"1 in\"", "\"inf in\""), expect: &["bit.amplitude", "no number"] },
    Case { name: "overflowing", spoil: Spoil::Replace("\"1 in\"", "\"1e999 in\""), expect: &["bit.amplitude", "not a finite number"] },
    Case { name: "lobes = 0", spoil: Spoil::Replace("lobes = 3", "lobes = 0"), expect: &["bit.lobes", "at least 1"] },
    Case { name: "courant = 1.5", spoil: Spoil::Replace("courant = 1.0", "courant = 1.5"), expect: &["simulation.courant", "(0, 1]"] },
    Case { name: "elements = 0", spoil: Spoil::Replace("elements = 1000", "elements = 0"), expect: &["simulation.elements", "at least 1"] },
    Case { name: "too many elements for memory", spoil: Spoil::Replace("elements = 1000", "elements = 100000000000"), expect: &["simulation.elements", "GiB", "memory"] },
    Case { name: "zero duration", spoil: Spoil::Replace("\"30 s\"", "\"0 s\""), expect: &["simulation.duration", "positive"] },
    Case { name: "negative duration", spoil: Spoil::Replace("\"30 s\"", "\"-2 s\""), expect: &["simulation.duration", "positive"] },
    Case { name: "output interval below dt", spoil: Spoil::Replace("\"1 ms\"", "\"1e-6 s\""), expect: &["simulation.output_interval", "time step dt = 4.933e-5 s"] },
    Case { name: "unwritable output", spoil: Spoil::Args(&["-o", "/proc/no-such-dir/out.h5"]), expect: &["/proc/no-such-dir/out.h5"] },
    Case { name: "malformed --set", spoil: Spoil::Args(&["--set", "bit.rpm"]), expect: &["--set \"bit.rpm\"", "KEY=VALUE"] },
    Case { name: "--set unknown key", spoil: Spoil::Args(&["--set", "bit.lobs=3"]), expect: &["unknown key `bit.lobs`", "did you mean `bit.lobes`"] },
    Case { name: "--set out of range", spoil: Spoil::Args(&["--set", "string.sections.5.length=1 m"]), expect: &["string.sections.5", "out of range"] },
    Case { name: "scheme not available", spoil: Spoil::Replace("scheme = \"explicit\"", "scheme = \"semi\""), expect: &["simulation.scheme", "not one of"] },
    Case { name: "implicit without time_step", spoil: Spoil::Replace("scheme = \"explicit\"", "scheme = \"implicit\""), expect: &["missing key `simulation.time_step`", "implicit scheme"] },
    Case { name: "time_step = 0", spoil: Spoil::Replace("scheme = \"explicit\"", "scheme = \"implicit\"\ntime_step = \"0 s\""), expect: &["simulation.time_step", "must be positive"] },
    Case { name: "negative time_step", spoil: Spoil::Replace("scheme = \"explicit\"", "scheme = \"implicit\"\ntime_step = \"-1 ms\""), expect: &["simulation.time_step", "must be positive"] },
    Case { name: "time_step in the wrong dimension", spoil: Spoil::Replace("scheme = \"explicit\"", "scheme = \"implicit\"\ntime_step = \"1 m\""), expect: &["simulation.time_step", "expected a time"] },
    Case { name: "time_step above a quarter period", spoil: Spoil::Replace("scheme = \"explicit\"", "scheme = \"implicit\"\ntime_step = \"50 ms\""), expect: &["`simulation.time_step` = 5.0000e-2 s", "quarter of the excitation period T = 1.5873e-1 s", "T/4 = 3.9683e-2 s", "--force"] },
    Case { name: "rho_infinity above 1", spoil: Spoil::Replace("scheme = \"explicit\"", "scheme = \"implicit\"\ntime_step = \"1 ms\"\nrho_infinity = 1.5"), expect: &["simulation.rho_infinity", "[0, 1]", "1.5"] },
    Case { name: "rho_infinity below 0", spoil: Spoil::Replace("scheme = \"explicit\"", "scheme = \"implicit\"\ntime_step = \"1 ms\"\nrho_infinity = -0.1"), expect: &["simulation.rho_infinity", "[0, 1]"] },
    Case { name: "implicit output interval below dt", spoil: Spoil::Replace("scheme = \"explicit\"", "scheme = \"implicit\"\ntime_step = \"5 ms\""), expect: &["simulation.output_interval", "time step dt = 5.000e-3 s"] },
    Case { name: "negative bit mass", spoil: Spoil::Args(&["--set", "bit.mass=-1 kg"]), expect: &["bit.mass", "must not be negative"] },
    Case { name: "negative rock stiffness", spoil: Spoil::Args(&["--set", "bit.rock_stiffness=-1e9 N/m"]), expect: &["bit.rock_stiffness", "must not be negative"] },
    Case { name: "negative rock damping", spoil: Spoil::Args(&["--set", "bit.rock_damping=-1 N*s/m"]), expect: &["bit.rock_damping", "must not be negative"] },
    Case { name: "contact step below 1e-9 s", spoil: Spoil::Args(&["--set", "bit.contact=unilateral", "--set", "bit.rock_stiffness=1e21 N/m"]), expect: &["bit.rock_stiffness", "2√(m_b/k_r) = 6.3246e-10 s", "1e-9 s", "implicit scheme"] },
    Case { name: "ROP exponent missing", spoil: Spoil::Args(&["--set", "rop.law=bingham", "--set", "rop.bit_diameter=8.5 in", "--set", "rop.coefficient=1e-10", "--set", "rop.rpm_exponent=0.5"]), expect: &["missing key `rop.wob_exponent`"] },
    Case { name: "unknown linear solver", spoil: Spoil::Args(&["--set", "simulation.linear_solver=lu"]), expect: &["simulation.linear_solver", "partitioned", "faer"] },
    Case { name: "negative feed rate", spoil: Spoil::Args(&["--set", "rop.law=detournay", "--set", "rop.bit_diameter=8.5 in", "--set", "rop.intrinsic_specific_energy=100 MPa", "--set", "rop.cutting_ratio=0.6", "--set", "rop.feed_rate=-10 m/h"]), expect: &["rop.feed_rate", "must not be negative"] },
    Case { name: "feed rate not a velocity", spoil: Spoil::Args(&["--set", "rop.law=detournay", "--set", "rop.bit_diameter=8.5 in", "--set", "rop.intrinsic_specific_energy=100 MPa", "--set", "rop.cutting_ratio=0.6", "--set", "rop.feed_rate=10 m"]), expect: &["rop.feed_rate", "velocity"] },
    Case { name: "ROP law missing", spoil: Spoil::Args(&["--set", "rop.bit_diameter=8.5 in"]), expect: &["missing key `rop.law`"] },
    Case { name: "string with no support", spoil: Spoil::Replace("stiffness = \"40000 lbf/in\"", "stiffness = \"0 lbf/in\""), expect: &["shock_sub.stiffness", "positive"] },
    Case { name: "implicit system cannot be factorised", spoil: Spoil::ReplaceWithArgs("scheme = \"explicit\"", "scheme = \"implicit\"\ntime_step = \"1e200 s\"", &["--force", "--set", "simulation.output_interval=1e200 s", "--set", "simulation.duration=1e200 s"]), expect: &["`simulation.time_step` = 1.0000e200 s", "cannot be factorised", "not a finite number"] },
];

#[test]
fn every_bad_input_exits_2_naming_the_problem_and_writes_nothing() {
    let base = config_text("seed-table1.toml");
    let mut failures = Vec::new();
    for case in CASES {
        let dir = tempfile::tempdir().unwrap();
        let cfg = dir.path().join("cfg.toml");
        let out = dir.path().join("out.h5");
        let mut extra: &[&str] = &[];
        let text = match &case.spoil {
            Spoil::Replace(from, to) => {
                assert!(base.contains(from), "{}: the base config has no {from:?}", case.name);
                base.replacen(from, to, 1)
            }
            Spoil::Whole(text) => text.to_string(),
            Spoil::Args(args) => {
                extra = args;
                base.clone()
            }
            Spoil::ReplaceWithArgs(from, to, args) => {
                assert!(base.contains(from), "{}: the base config has no {from:?}", case.name);
                extra = args;
                base.replacen(from, to, 1)
            }
        };
        std::fs::write(&cfg, text).unwrap();
        let mut command = bitbounce();
        command.arg("run").arg(&cfg);
        if !extra.contains(&"-o") {
            command.arg("-o").arg(&out);
        }
        let output = command.args(extra).output().unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        let mut problems = Vec::new();
        if output.status.code() != Some(2) {
            problems.push(format!("exit {:?}", output.status.code()));
        }
        for needle in case.expect {
            if !stderr.contains(needle) {
                problems.push(format!("no {needle:?}"));
            }
        }
        if stderr.contains("panicked") {
            problems.push("panicked".into());
        }
        if stderr.lines().filter(|l| l.starts_with("error")).count() != 1 {
            problems.push("not exactly one error line".into());
        }
        let written: Vec<_> =
            std::fs::read_dir(dir.path()).unwrap().filter_map(|e| e.ok()).map(|e| e.file_name()).collect();
        if written.len() != 1 {
            problems.push(format!("files left: {written:?}"));
        }
        if !problems.is_empty() {
            failures.push(format!("{}: {} — stderr: {stderr}", case.name, problems.join(", ")));
        }
    }
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

#[test]
fn a_missing_config_file_is_named() {
    let assert = bitbounce().args(["check", "/no/such/config.toml"]).assert().code(2);
    let stderr = String::from_utf8_lossy(&assert.get_output().stderr).to_string();
    assert!(stderr.contains("/no/such/config.toml"), "{stderr}");
}

/// Five distinct mistakes in five tables — a misspelt key, a missing key, a
/// bad value, a wrong dimension and an unknown key — are all reported by
/// one run, each naming its key, with exit 2 and nothing written.
#[test]
fn five_mistakes_are_reported_in_one_go() {
    let text = config_text("seed-table1.toml")
        .replacen("mass = \"38.9 lbf*s^2/in\"", "masss = \"38.9 lbf*s^2/in\"", 1)
        .replacen("wob = \"150 kN\"", "", 1)
        .replacen("\"9400 in\"", "\"-9400 in\"", 1)
        .replacen("duration = \"30 s\"", "duration = \"30 kg\"", 1)
        .replacen("courant = 1.0", "courant = 1.0\ncuorant = 0.5", 1);
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("cfg.toml");
    std::fs::write(&cfg, text).unwrap();
    let out = dir.path().join("out.h5");
    for command in ["run", "check"] {
        let mut bitbounce = bitbounce();
        bitbounce.arg(command).arg(&cfg);
        if command == "run" {
            bitbounce.arg("-o").arg(&out);
        }
        let output = bitbounce.output().unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{command}: {stderr}");
        for needle in [
            "5 problems in the config",
            "unknown key `rig.masss` (did you mean `rig.mass`?)",
            "missing key `bit.wob`",
            "`string.sections.0.length`: must be positive",
            "`simulation.duration` = \"30 kg\" is a mass, expected a time",
            "unknown key `simulation.cuorant` (did you mean `simulation.courant`?)",
        ] {
            assert!(stderr.contains(needle), "{command}: no {needle:?} in {stderr}");
        }
        assert_eq!(stderr.lines().filter(|l| l.starts_with("error")).count(), 1, "{stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
    let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().filter_map(|e| e.ok()).map(|e| e.file_name()).collect();
    assert_eq!(left.len(), 1, "files left: {left:?}");
}

/// A config file that is not there is one clean line naming it.
#[test]
fn a_missing_config_file_is_one_clean_line() {
    let assert = bitbounce().args(["run", "/no/such/config.toml"]).assert().code(2);
    let stderr = String::from_utf8_lossy(&assert.get_output().stderr).to_string();
    assert_eq!(stderr.trim_end(), "error: cannot read config file /no/such/config.toml: no such file", "{stderr}");
}

/// Two mistakes in each of `[shock_sub]`, `[rop]`, `[autodriller]`,
/// `[well]` and `[schedule]` (a bad value and a wrong dimension or a missing
/// key): all ten reported by one `check`, each naming its key, exit 2 —
/// these tables used to stop at their first problem.
#[test]
fn every_problem_of_the_operation_tables_is_reported() {
    let text = config_text("autodriller.toml")
        .replacen("stiffness = \"40000 lbf/in\"", "stiffness = \"-40000 lbf/in\"\ndamping = \"5 kg\"", 1)
        .replacen("wob_exponent = 1\n", "", 1)
        .replacen("bit_diameter = \"8.5 in\"", "bit_diameter = \"8.5 s\"", 1)
        .replacen("gain_i = \"5e-8 m/s/N/s\"", "gain_i = \"-5e-8 m/s/N/s\"", 1)
        .replacen("max_velocity = \"60 m/h\"", "max_velocity = \"60 N\"", 1)
        .replacen("time = \"150 s\"", "time = \"150 kg\"", 1)
        .replacen("rpm = 140", "rpm = \"140 N\"", 1)
        .replacen("[fluid]", "[well]\nfriction = -0.2\nbit_torque = \"5 kg\"\n\n[fluid]", 1);
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("cfg.toml");
    std::fs::write(&cfg, text).unwrap();
    let output = bitbounce().arg("check").arg(&cfg).output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    for key in [
        "`shock_sub.stiffness`",
        "`shock_sub.damping`",
        "`rop.wob_exponent`",
        "`rop.bit_diameter`",
        "`autodriller.gain_i`",
        "`autodriller.max_velocity`",
        "`well.friction`",
        "`well.bit_torque`",
        "`schedule.points.1.time`",
        "`schedule.points.2.rpm`",
    ] {
        assert!(stderr.contains(key), "no {key} in {stderr}");
    }
    assert!(stderr.contains("10 problems in the config"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}
