//! Operations through the binary: bad schedules exit 2 naming the point
//! and key (or the cross-checked key) and write nothing; a schedule file
//! is embedded in the run file's resolved config as inline points; the
//! set points applied are stored every sample under `/schedule`, with the
//! surface WOB under `/forces`.

use super::{bitbounce, config, config_text};
use bitbounce_store::RunReader;

/// `[schedule]` (and more) spliced into the bonded seed config before
/// `[simulation]`, with `bit.rpm` removed when `drop_rpm`.
fn spliced(extra: &str, drop_rpm: bool) -> String {
    let base = config_text("seed-table1.toml");
    let base = if drop_rpm { base.replacen("rpm = 126", "", 1) } else { base };
    base.replacen("[simulation]", &format!("{extra}\n[simulation]"), 1)
}

#[test]
fn bad_schedules_exit_2_naming_the_point_and_key() {
    let unilateral = |extra: &str| spliced(extra, true).replacen("contact = \"bonded\"", "contact = \"unilateral\"", 1);
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        (
            "times not increasing",
            spliced("[schedule]\npoints = [{ time = \"10 s\", rpm = 60 }, { time = \"5 s\", rpm = 90 }]", true),
            vec!["schedule.points.1.time", "times must increase"],
        ),
        (
            "unknown key in a point",
            spliced("[schedule]\npoints = [{ time = \"0 s\", rpn = 60 }]", true),
            vec!["schedule.points.0.rpn", "did you mean `schedule.points.0.rpm`"],
        ),
        (
            "unit of the wrong dimension",
            spliced("[schedule]\npoints = [{ time = \"0 s\", rpm = 60 }, { time = \"1 s\", block_velocity = \"3 kN\" }]", true),
            vec!["schedule.points.1.block_velocity", "expected a velocity"],
        ),
        (
            "block velocity with bonded contact",
            spliced("[schedule]\npoints = [{ time = \"0 s\", rpm = 60 }, { time = \"1 s\", block_velocity = \"-0.3 m/s\" }]", true),
            vec!["schedule.points.1.block_velocity", "unilateral"],
        ),
        (
            "wob target without an autodriller",
            unilateral("[schedule]\npoints = [{ time = \"0 s\", rpm = 60, wob = \"100 kN\" }]"),
            vec!["schedule.points.0.wob", "[autodriller]"],
        ),
        (
            "rpm in [bit] and in the schedule",
            spliced("[schedule]\npoints = [{ time = \"0 s\", rpm = 60 }]", false),
            vec!["bit.rpm", "schedule.points.0.rpm", "one place"],
        ),
        ("no rpm anywhere", spliced("", true), vec!["missing key `bit.rpm`", "[schedule]"]),
        (
            "autodriller with bonded contact",
            spliced("[autodriller]\ngain_p = \"1e-7 m/s/N\"\nmax_velocity = \"0.01 m/s\"", false),
            vec!["autodriller", "unilateral"],
        ),
        (
            "autodriller gain of the wrong dimension",
            unilateral("[autodriller]\ngain_p = \"1e-7 m/s\"\nmax_velocity = \"0.01 m/s\"\n[schedule]\npoints = [{ time = \"0 s\", rpm = 60 }]"),
            vec!["autodriller.gain_p"],
        ),
        (
            "unknown rig.top",
            spliced("", false).replacen("[rig]", "[rig]\ntop = \"floating\"", 1),
            vec!["rig.top", "drawworks"],
        ),
        (
            "a fixed top with a moving block",
            unilateral("[schedule]\npoints = [{ time = \"0 s\", rpm = 60, block_velocity = \"0.1 m/s\" }]")
                .replacen("[rig]", "[rig]\ntop = \"fixed\"", 1),
            vec!["rig.top", "fixed"],
        ),
        (
            "a schedule file that is missing",
            spliced("[schedule]\nfile = \"no-such-ops.csv\"", true),
            vec!["schedule.file", "no-such-ops.csv"],
        ),
    ];
    let mut failures = Vec::new();
    for (name, text, expect) in &cases {
        let dir = tempfile::tempdir().unwrap();
        let cfg = dir.path().join("cfg.toml");
        std::fs::write(&cfg, text).unwrap();
        let output = bitbounce().arg("run").arg(&cfg).arg("-o").arg(dir.path().join("out.h5")).output().unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        let mut problems = Vec::new();
        if output.status.code() != Some(2) {
            problems.push(format!("exit {:?}", output.status.code()));
        }
        problems.extend(expect.iter().filter(|n| !stderr.contains(**n)).map(|n| format!("no {n:?}")));
        if stderr.contains("panicked") {
            problems.push("panicked".into());
        }
        if std::fs::read_dir(dir.path()).unwrap().count() != 1 {
            problems.push("files left".into());
        }
        if !problems.is_empty() {
            failures.push(format!("{name}: {} — stderr: {stderr}", problems.join(", ")));
        }
    }
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

/// A CSV schedule (units in the header) runs, lands in the file's resolved
/// config as inline SI points (the file is not needed to read the run
/// back), and `/schedule/*` holds what was applied: the RPM of the CSV (held
/// from the first row) and
/// the block position in closed form (−0.3 m/s from t = 0.1 s: z(0.3 s) =
/// −0.06 m).
#[test]
fn a_schedule_file_is_embedded_and_the_applied_set_points_are_stored() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("ops.csv"),
        "time_s,rpm,block_velocity_m_per_s,hold\n0,60,0,true\n0.1,,-0.3,true\n0.2,90,,\n",
    )
    .unwrap();
    let text = config_text("hoist-off-bottom.toml");
    let start = text.find("[schedule]").unwrap();
    let end = text.find("[fluid]").unwrap();
    let text = format!("{}[schedule]\nfile = \"ops.csv\"\n\n{}", &text[..start], &text[end..]);
    let cfg = dir.path().join("ops.toml");
    std::fs::write(&cfg, text).unwrap();
    let out = dir.path().join("ops.h5");
    bitbounce()
        .args(["run", "--quiet", "-o"])
        .arg(&out)
        .arg(&cfg)
        .args(["--set", "simulation.duration=0.4 s", "--set", "simulation.elements=60"])
        .assert()
        .success();
    let file = RunReader::open(&out).unwrap();
    let resolved = file.root_attribute("config").unwrap();
    assert!(!resolved.contains("ops.csv") && resolved.contains("points"), "{resolved}");
    let reloaded = bitbounce_model::load_str(&resolved, "resolved", &[]).unwrap().model;
    let original = bitbounce_model::load_file(&cfg, &[]).unwrap().model;
    let (a, b) = (reloaded.schedule.unwrap(), original.schedule.unwrap());
    for key in bitbounce_model::schedule::ScheduleKey::ALL {
        assert_eq!(a.track(key), b.track(key), "{key:?}");
    }
    let time = file.series_f64("/time").unwrap();
    let rpm = file.series_f64("/schedule/rpm").unwrap();
    let block = file.series_f64("/schedule/block_position").unwrap();
    let velocity = file.series_f64("/schedule/block_velocity").unwrap();
    let surface_wob = file.series_f64("/forces/surface_wob").unwrap();
    assert_eq!(file.units("/schedule/block_position").unwrap(), "m");
    assert_eq!(file.units("/forces/surface_wob").unwrap(), "N");
    for (i, t) in time.iter().enumerate() {
        // `hold` on the first row holds every key it gives until that key's
        // next point: 60 rpm until 0.2 s.
        let expected_rpm = if *t < 0.2 { 60.0 } else { 90.0 };
        assert!((rpm[i] - expected_rpm).abs() < 1e-9, "t = {t}: rpm {} vs {expected_rpm}", rpm[i]);
        let expected_block = -0.3 * (t - 0.1).max(0.0);
        assert!((block[i] - expected_block).abs() < 1e-12, "t = {t}: block {} vs {expected_block}", block[i]);
        assert_eq!(velocity[i], if *t < 0.1 { 0.0 } else { -0.3 });
    }
    assert_eq!(surface_wob[0], 150e3, "at rest the rig reads WOB0");
}

/// The shipped operation examples pass `check`.
#[test]
fn the_shipped_operation_examples_check() {
    for name in ["drill-off.toml", "run-up.toml", "connection.toml", "hoist-off-bottom.toml", "autodriller.toml"] {
        bitbounce().arg("check").arg(config(name)).assert().success();
    }
}

/// A scheduled pressure gradient is applied in time (the closed-form
/// hook-load test is the integrator's `operations.rs`): `check` no longer
/// warns that it is not; without the sections' outer diameters (seed eq.
/// 2's d) it is refused, exit 2 naming the key, instead of applying nothing.
#[test]
fn a_scheduled_pressure_gradient_is_applied_not_warned_about() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("pressure.toml");
    let schedule =
        "[schedule]\npoints = [{ time = \"0 s\", rpm = 60 }, { time = \"1 s\", pressure_gradient = \"0.05 psi/ft\" }]";
    let bare = spliced(schedule, true);
    std::fs::write(&cfg, &bare).unwrap();
    let refused = bitbounce().arg("check").arg(&cfg).assert().code(2);
    let said = String::from_utf8_lossy(&refused.get_output().stderr).into_owned();
    assert!(said.contains("string.sections.0.outer_diameter") && said.contains("pressure_gradient"), "{said}");
    let sized = bare.replacen("area = \"5.87 in^2\"", "area = \"5.87 in^2\"\nouter_diameter = \"5 in\"", 1).replacen(
        "area = \"29.6 in^2\"",
        "area = \"29.6 in^2\"\nouter_diameter = \"8 in\"",
        1,
    );
    std::fs::write(&cfg, sized).unwrap();
    let out = bitbounce().arg("check").arg(&cfg).assert().success();
    let stderr = String::from_utf8_lossy(&out.get_output().stderr).into_owned();
    let stdout = String::from_utf8_lossy(&out.get_output().stdout).into_owned();
    let said = format!("{stdout}{stderr}");
    assert!(!said.contains("not yet applied") && !said.contains("pressure_gradient"), "{said}");
}

/// Off bottom and on bottom as events of their own (issue 13): the shipped
/// connection (pick up at 0.3 m/s from 20 s, rotation stopping, hold, slack
/// off from 113.3 s back to bottom) leaves bottom once, during the pick-up
/// — the block has to take back WOB0 through the string's stretch first,
/// so after 20 s but before the 10 m pick-up ends at 53.3 s — and tags
/// bottom once, after the slack-off starts and before rotation resumes at
/// 157 s; its many short bounces (flights under one excitation period) are
/// not among them.
#[test]
fn a_connection_goes_off_bottom_once_and_tags_bottom_once() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("connection.h5");
    bitbounce().args(["run", "--quiet", "-o"]).arg(&out).arg(config("connection.toml")).assert().success();
    let file = RunReader::open(&out).unwrap();
    let off = file.series_f64("/events/off_bottom_time").unwrap();
    let on = file.series_f64("/events/on_bottom_time").unwrap();
    let lift_offs = file.series_f64("/events/lift_off_time").unwrap();
    assert_eq!(file.units("/events/off_bottom_time").unwrap(), "s");
    assert!(off.len() == 1 && off[0] > 20.0 && off[0] < 53.3, "off bottom at {off:?}");
    assert!(on.len() == 1 && on[0] > 113.3 && on[0] < 157.0, "on bottom at {on:?}");
    assert!(lift_offs.len() > 10, "the bounces stay lift-offs: {}", lift_offs.len());
    assert_eq!(file.attribute_f64("/summary", "off_bottom_events").unwrap(), 1.0);
}
