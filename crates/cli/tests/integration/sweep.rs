//! `bitbounce sweep`: agreement with the analytic solution, thread-count
//! independence, and bad input.

use super::{bitbounce, config};
use bitbounce_store::RunReader;

fn sweep(out: &std::path::Path, threads: &str) {
    bitbounce()
        .args(["sweep", "--quiet", "--analytic", "--threads", threads, "-o"])
        .arg(out)
        .arg(config("seed-table1.toml"))
        .args(["--vary", "bit.rpm=60:200:35", "--set", "simulation.elements=500"])
        .args(["--max-duration", "60 s", "--tolerance", "1e-6"])
        .assert()
        .success();
}

/// Seed Table 1 as printed over 60…200 RPM (5 points): every time-domain
/// amplitude within 1e-3 of the analytic one. At 500 elements the mesh error
/// is ~1e-5 (validation/REPORT.md) and a settled case (1e-6 per period) has a
/// residual transient well below that, so 1e-3 is the tolerance with margin.
#[test]
fn sweep_agrees_with_analytic_and_is_thread_independent() {
    let dir = tempfile::tempdir().unwrap();
    let (one, two) = (dir.path().join("one.h5"), dir.path().join("two.h5"));
    sweep(&one, "1");
    sweep(&two, "2");
    let file = RunReader::open(&one).unwrap();
    let rpm = file.series_f64("/sweep/parameters/bit.rpm").unwrap();
    assert_eq!(rpm, [60.0, 95.0, 130.0, 165.0, 200.0]);
    assert_eq!(file.units("/sweep/parameters/bit.rpm").unwrap(), "rpm");
    for quantity in
        ["amplitude_top", "amplitude_collar_bottom", "wob_fluctuation", "hook_load_fluctuation", "acceleration_top"]
    {
        let td = file.series_f64(&format!("/sweep/{quantity}")).unwrap();
        let exact = file.series_f64(&format!("/sweep/analytic/{quantity}")).unwrap();
        for ((t, a), r) in td.iter().zip(&exact).zip(&rpm) {
            assert!(((t - a) / a).abs() < 1e-3, "{quantity} at {r} RPM: {t} vs {a}");
        }
    }
    assert!(file.series_f64("/sweep/settled").unwrap().iter().all(|s| *s == 1.0));
    // Bit-identical whatever the thread count.
    let other = RunReader::open(&two).unwrap();
    for path in file.dataset_paths().unwrap() {
        let (a, b) = (file.series_f64(&path).unwrap(), other.series_f64(&path).unwrap());
        assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()), "{path} differs between 1 and 2 threads");
    }
}

#[test]
fn bad_sweeps_exit_2_naming_the_problem() {
    let cases: &[(&[&str], &str)] = &[
        (&["--vary", "bit.rmp=60:200:10"], "unknown key `bit.rmp`"),
        (&["--vary", "bit.rpm=60:200"], "--vary \"bit.rpm=60:200\""),
        (&["--vary", "bit.rpm=60:200:0"], "STEP must be positive"),
        (&["--vary", "bit.rpm=60:200:-5"], "STEP must be positive"),
        (&["--vary", "bit.amplitude=1 psi,2 psi"], "is a pressure, expected a length"),
        (&["--vary", "bit.rpm=0:999:1", "--vary", "bit.lobes=1:1001:1"], "1001000 cases"),
        (&["--vary", "bit.rpm=1,2", "--max-duration=-3 s"], "--max-duration"),
    ];
    for (args, expected) in cases {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("s.h5");
        let assert =
            bitbounce().args(["sweep", "-o"]).arg(&out).arg(config("seed-table1.toml")).args(*args).assert().code(2);
        let stderr = String::from_utf8_lossy(&assert.get_output().stderr).to_string();
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
        assert!(!out.exists());
    }
}

/// The lift-off map of the integration tests: seed Table 1 as printed
/// without shock sub (the bit lumped with the collar bottom), unilateral on
/// a very stiff rock (k_r = 1e10 N/m, m_b = 100 kg), RPM 80…140 × WOB0 60,
/// 120, 240 kN, 200 elements, 8 s per case (1 s ramp; the lift-off fraction
/// is that of the last 4 s). The linear ratios of its cells run from 0.20
/// to 25, none within 10 % of the onset (0.79 the closest below, 1.18 above).
pub fn lift_off_map(out: &std::path::Path) {
    bitbounce()
        .args(["sweep", "--quiet", "-o"])
        .arg(out)
        .arg(config("seed-table1-no-shock-sub.toml"))
        .args(["--vary", "bit.rpm=80:140:20", "--vary", "bit.wob=60 kN,120 kN,240 kN"])
        .args(["--set", "bit.contact=unilateral", "--set", "bit.rock_stiffness=1e10 N/m", "--set", "bit.mass=100 kg"])
        .args(["--set", "simulation.elements=200", "--max-duration", "8 s"])
        .assert()
        .success();
}

/// The linear onset ratio `|ΔF|/WOB0` of a unilateral case without shock
/// sub, computed independently of `bitbounce_analytic::contact_force`: the
/// bit lumped with the collar bottom on the rock makes the bottom condition
/// `N(L) = −Z_a U(L) + Z_r S` with `Z_a = Z_r − m_b ω²`; the bonded model
/// with a shock sub of impedance `Z_a` solves `N(L) = −Z_a (U(L) − S)`, whose
/// collar bottom `U'` scales to the true `U(L) = U' Z_r/Z_a` (the system is
/// linear), and `ΔF = Z_r (U(L) − S)`.
fn independent_ratio(overrides: &[String]) -> f64 {
    use bitbounce_analytic::{steady_state, Complex64};
    let model = bitbounce_model::load_file(&config("seed-table1-no-shock-sub.toml"), overrides).unwrap().model;
    let (bit, omega) = (&model.bit, model.bit.excitation_angular_frequency());
    let zr = Complex64::new(bit.rock_stiffness, omega * bit.rock_damping);
    let za = zr - bit.mass * omega * omega;
    let mut bonded = model.clone();
    bonded.bit.contact = bitbounce_model::Contact::Bonded;
    bonded.shock_sub = Some(bitbounce_model::ShockSub { stiffness: za.re, damping: za.im / omega });
    let u_collar = steady_state(&bonded, omega).unwrap().collar_bottom.displacement * zr / za;
    (zr * (u_collar - bit.amplitude)).norm() / bit.wob
}

/// A 4 × 3 lift-off map: the datasets and their units, the per-case linear
/// ratio against an independent computation (1e-9), the fine onset grid
/// consistent with the cells, and the time domain on the right side of the
/// onset in every cell more than 10 % from it.
#[test]
fn lift_off_map_has_the_linear_onset_and_agrees_with_it() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("map.h5");
    lift_off_map(&out);
    let file = RunReader::open(&out).unwrap();
    let series = |path: &str| file.series_f64(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    for (path, units) in [
        ("/sweep/lift_off_fraction", "1"),
        ("/sweep/rop_mean", "m/s"),
        ("/sweep/rop_reduction_percent", "%"),
        ("/sweep/analytic/liftoff_onset_ratio", "1"),
        ("/sweep/parameters/bit.wob", "N"),
    ] {
        assert_eq!(series(path).len(), 12, "{path}");
        assert_eq!(file.units(path).unwrap(), units, "{path}");
    }
    assert!(file.attribute_string("/sweep/analytic/liftoff_onset_ratio", "doc").unwrap().contains("WOB0"));
    let (rpm, wob) = (series("/sweep/parameters/bit.rpm"), series("/sweep/parameters/bit.wob"));
    let (ratio, lift_off) = (series("/sweep/analytic/liftoff_onset_ratio"), series("/sweep/lift_off_fraction"));
    let base = ["bit.contact=unilateral", "bit.rock_stiffness=1e10 N/m", "bit.mass=100 kg"].map(String::from);
    for case in [0, 4, 7, 9] {
        let mut overrides = base.to_vec();
        overrides.extend([format!("bit.rpm={}", rpm[case]), format!("bit.wob={} N", wob[case])]);
        let expected = independent_ratio(&overrides);
        assert!((ratio[case] - expected).abs() < 1e-9 * expected, "case {case}: {} vs {expected}", ratio[case]);
    }
    let (mut below, mut above) = (0, 0);
    for case in 0..12 {
        let at = format!(
            "{} RPM, WOB0 {} kN: ratio {}, lift-off {}",
            rpm[case],
            wob[case] / 1e3,
            ratio[case],
            lift_off[case]
        );
        if ratio[case] < 0.9 {
            assert_eq!(lift_off[case], 0.0, "{at}");
            below += 1;
        } else if ratio[case] > 1.1 {
            assert!(lift_off[case] > 0.0, "{at}");
            above += 1;
        }
    }
    assert!(below >= 4 && above >= 4, "{below} cells below and {above} above the onset");

    // The fine grid: 8 points a cell from edge to edge, first key slowest,
    // and at the cell centres the cells' own ratio.
    let grid = "/sweep/analytic/onset_grid";
    assert_eq!(file.attribute_string(grid, "varied").unwrap(), "bit.rpm,bit.wob");
    assert_eq!(file.attribute_string(grid, "shape").unwrap(), "33,25");
    assert_eq!(file.attribute_f64(grid, "level").unwrap(), 1.0);
    let cells = series(&format!("{grid}/cell_index/bit.wob"));
    assert_eq!((cells.len(), cells[0], cells[24]), (25, -0.5, 2.5));
    let fine_rpm = series(&format!("{grid}/parameters/bit.rpm"));
    assert_eq!((fine_rpm[0], fine_rpm[4], fine_rpm[32]), (70.0, 80.0, 150.0));
    assert_eq!(file.units(&format!("{grid}/parameters/bit.wob")).unwrap(), "N");
    let fine = series(&format!("{grid}/liftoff_onset_ratio"));
    assert_eq!(fine.len(), 33 * 25);
    for i in 0..4 {
        for j in 0..3 {
            let (at_centre, cell) = (fine[(8 * i + 4) * 25 + 8 * j + 4], ratio[3 * i + j]);
            assert!((at_centre - cell).abs() < 1e-12 * cell, "cell ({i}, {j}): {at_centre} vs {cell}");
        }
    }
}

/// Bonded cases give the ratio only with --analytic: then it is the
/// analytic WOB fluctuation over WOB0.
#[test]
fn bonded_sweeps_give_the_onset_ratio_with_analytic_only() {
    let dir = tempfile::tempdir().unwrap();
    let run = |name: &str, analytic: bool| {
        let out = dir.path().join(name);
        let mut cmd = bitbounce();
        cmd.args(["sweep", "--quiet", "-o"]).arg(&out).arg(config("seed-table1.toml"));
        cmd.args(["--vary", "bit.rpm=60,120", "--set", "simulation.elements=100", "--max-duration", "2 s"]);
        if analytic {
            cmd.arg("--analytic");
        }
        cmd.assert().success();
        RunReader::open(&out).unwrap()
    };
    let plain = run("plain.h5", false);
    assert!(!plain.dataset_paths().unwrap().iter().any(|d| d.contains("onset")));
    let file = run("analytic.h5", true);
    let ratio = file.series_f64("/sweep/analytic/liftoff_onset_ratio").unwrap();
    let wob = file.series_f64("/sweep/analytic/wob_fluctuation").unwrap();
    for (r, w) in ratio.iter().zip(&wob) {
        assert!((r - w / 150e3).abs() < 1e-12 * r, "{r} vs {w} / 150 kN");
    }
    assert!(!file.dataset_paths().unwrap().iter().any(|d| d.contains("onset_grid")), "one parameter: no grid");
}
