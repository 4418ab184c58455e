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
