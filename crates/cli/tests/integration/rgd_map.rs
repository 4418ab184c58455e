//! RGD regime maps (issue 19 item 4): a small sweep of
//! configs/rgd-vertical.toml across the linear stability boundary that
//! `bitbounce stability` finds — no bounce and no stick on the stable
//! side, with the law's closed-form MSE and ROP there; bounce and stick
//! well inside the unstable side — the new columns' units and export, and
//! `plot --boundary` / `--dimensionless` with their refusals.

use super::{bitbounce, config};
use bitbounce_store::RunReader;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// `bitbounce stability rgd-vertical.toml ARGS --json`.
fn stability(args: &[&str]) -> serde_json::Value {
    let out = bitbounce().arg("stability").args(args).arg("--json").arg(config("rgd-vertical.toml")).assert().success();
    serde_json::from_slice(&out.get_output().stdout).unwrap()
}

/// A sweep of rgd-vertical.toml over `rpms` × `wobs` for 40 s a case.
fn sweep(dir: &Path, rpms: &str, wobs: &str) -> PathBuf {
    let out = dir.join("map.h5");
    bitbounce()
        .args(["sweep", "--quiet", "-o"])
        .arg(&out)
        .arg(config("rgd-vertical.toml"))
        .args(["--vary", &format!("bit.rpm={rpms}"), "--vary", &format!("bit.wob={wobs}")])
        .args(["--max-duration", "40 s"])
        .assert()
        .success();
    out
}

/// The lower critical speed at 100 kN (rgd-vertical.toml's WOB), stable above.
fn lower_critical_rpm() -> f64 {
    let doc = stability(&["--vary", "bit.rpm=100:160:60"]);
    let critical = doc["critical"].as_array().unwrap();
    assert_eq!(critical.len(), 1, "{doc}");
    assert_eq!(critical[0]["stable_below"], false, "{doc}");
    critical[0]["value"].as_f64().unwrap()
}

/// The map puts one speed 10 % above the lower critical speed Ω_c ≈ 137.4
/// rpm (stable: the run, started in steady drilling, stays there) and one
/// at 40 rpm, far below it (`stability`: unstable, growth +1.3/s, fast enough
/// to reach lift-off and stick within the first 20 s), at 100 and 120 kN.
/// Stable cases: bounce and stick fractions exactly 0, the mean ROP the
/// closed form V₀ = d₀Ω/2π and MSE the closed form
/// `W₀/(πa²) + ε + μγσl/d₀` with d₀ = (W₀ − σal)/(ζεa) (tolerance 1e-9:
/// the run stays in the discrete steady state to rounding, measured
/// ~1e-12; a lost term of the MSE is ≥ 1e-2 of it). Unstable cases: off
/// the rock and stuck a visible part of the time (> 1 %).
#[test]
fn a_map_across_the_linear_boundary_bounces_only_on_the_unstable_side() {
    let rpm_c = lower_critical_rpm();
    let stable_rpm = 1.1 * rpm_c;
    for (rpm, wob, stable) in [(stable_rpm, 100.0, true), (stable_rpm, 120.0, true), (40.0, 100.0, false)] {
        let doc = stability(&["--set", &format!("bit.rpm={rpm}"), "--set", &format!("bit.wob={wob} kN")]);
        assert_eq!(doc["stable"], stable, "{rpm} rpm, {wob} kN: {doc}");
    }
    let dir = tempfile::tempdir().unwrap();
    let file = sweep(dir.path(), &format!("40,{stable_rpm}"), "100 kN,120 kN");
    let reader = RunReader::open(&file).unwrap();
    for (name, units) in [
        ("bit_bounce_fraction", "1"),
        ("mse", "Pa"),
        ("rgd_rop_mean", "m/s"),
        ("scaled_speed", "1"),
        ("scaled_depth_of_cut", "1"),
    ] {
        assert_eq!(reader.units(&format!("/sweep/{name}")).unwrap(), units, "{name}");
    }
    let series = |name: &str| reader.series_f64(&format!("/sweep/{name}")).unwrap();
    let (rpm, wob) = (series("parameters/bit.rpm"), series("parameters/bit.wob"));
    let (bounce, stick) = (series("bit_bounce_fraction"), series("stick_fraction"));
    let (mse, rop) = (series("mse"), series("rgd_rop_mean"));
    // configs/rgd-vertical.toml's bit.
    let (a, eps, zeta, sigma, l, mu, gamma) = (0.1, 60e6, 0.6, 60e6, 1.2e-3, 0.6, 1.0);
    for case in 0..rpm.len() {
        let what = format!("{} rpm, {} kN", rpm[case], wob[case] / 1e3);
        if rpm[case] > rpm_c {
            let d0 = (wob[case] - sigma * a * l) / (zeta * eps * a);
            let closed = wob[case] / (PI * a * a) + eps + mu * gamma * sigma * l / d0;
            let v0 = d0 * rpm[case] / 60.0;
            assert_eq!((bounce[case], stick[case]), (0.0, 0.0), "{what}");
            assert!((mse[case] - closed).abs() <= 1e-9 * closed, "{what}: MSE {} vs {closed}", mse[case]);
            assert!((rop[case] - v0).abs() <= 1e-9 * v0, "{what}: ROP {} vs {v0}", rop[case]);
        } else {
            assert!(
                bounce[case] > 0.01 && stick[case] > 0.01,
                "{what}: bounce {}, stick {}",
                bounce[case],
                stick[case]
            );
            // Whatever the regime, an MSE is positive or NaN (mean ROP ≤ 0), never negative.
            assert!(mse[case].is_nan() || mse[case] > 0.0, "{what}: MSE {}", mse[case]);
            assert_eq!(mse[case].is_nan(), rop[case] <= 0.0, "{what}: MSE {}, ROP {}", mse[case], rop[case]);
        }
    }
    // Export: the MSE in Pa (SI) or psi (field), the ROP in m/s or ft/h.
    for (units, names) in [("si", ["mse_Pa", "rgd_rop_mean_m_per_s"]), ("field", ["mse_psi", "rgd_rop_mean_ft_per_h"])]
    {
        let csv = dir.path().join(format!("map-{units}.csv"));
        bitbounce().args(["export", "--units", units]).arg(&file).arg("-o").arg(&csv).assert().success();
        let header = std::fs::read_to_string(&csv).unwrap().lines().next().unwrap().to_owned();
        for name in names.iter().chain(&["bit_bounce_fraction"]) {
            assert!(header.split(',').any(|c| c == *name), "{units}: no {name} in {header}");
        }
    }

    // The boundary over the map, in both forms; the SVG's legend names it.
    let boundary = dir.path().join("boundary.csv");
    std::fs::write(&boundary, format!("bit.rpm,bit.wob\n{rpm_c},90000\n{rpm_c},130000\n")).unwrap();
    for extra in [&[][..], &["--dimensionless"][..]] {
        let svg = dir.path().join("map.svg");
        bitbounce()
            .arg("plot")
            .arg(&file)
            // A 2 × 2 map draws lines by default.
            .args(["--what", "bit_bounce_fraction", "--style", "heatmap", "--boundary"])
            .arg(&boundary)
            .args(["--boundary-label", "critical speed"])
            .args(extra)
            .arg("-o")
            .arg(&svg)
            .assert()
            .success();
        let text = std::fs::read_to_string(&svg).unwrap();
        assert!(text.contains("critical speed"), "{extra:?}");
        // The RGD map's caption names the law, not the lobed bit's a0 or a shock sub.
        assert!(text.contains("RGD bit") && !text.contains("a0") && !text.contains("shock sub"), "{extra:?}");
        if !extra.is_empty() {
            assert!(text.contains("ω₀t_*") && text.contains("δ₀"), "dimensionless axes");
        }
    }

    // Refusals: exit 2, the file or option named, no figure written.
    let bad = dir.path().join("bad.csv");
    let refused = |args: &[&str], says: &str| {
        let svg = dir.path().join("refused.svg");
        let out = bitbounce().arg("plot").arg(&file).args(args).arg("-o").arg(&svg).assert().code(2);
        let stderr = String::from_utf8_lossy(&out.get_output().stderr).to_string();
        assert!(stderr.contains(says), "{args:?}: {stderr}");
        assert!(!svg.exists(), "{args:?}: a figure was written");
    };
    let bad_text = bad.to_str().unwrap();
    for (text, says) in [
        ("bit.rpm,rig.mass\n1,2\n3,4\n", "must name the map's two varied keys"),
        ("bit.rpm,bit.wob\n140,1e5\n150,abc\n", "line 3"),
        ("bit.rpm,bit.wob\n140,1e5\n", "nothing to draw"),
    ] {
        std::fs::write(&bad, text).unwrap();
        refused(&["--style", "heatmap", "--boundary", bad_text], "bad.csv");
        refused(&["--style", "heatmap", "--boundary", bad_text], says);
    }
    refused(&["--style", "heatmap", "--boundary", "/nonexistent/b.csv"], "cannot read it");
    refused(&["--boundary-label", "x"], "--boundary-label");
    let line = ["--boundary", boundary.to_str().unwrap(), "--style", "lines"];
    refused(&line, "heat map");
}

/// `--dimensionless` on a sweep without the RGD law (torsion-vertical.toml's
/// lobed bit over bit.rpm × bit.wob: its groups are NaN) is refused, exit 2,
/// naming the option, no figure written.
#[test]
fn the_dimensionless_map_needs_an_rgd_sweep_over_rpm_and_wob() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("lobes.h5");
    bitbounce()
        .args(["sweep", "--quiet", "-o"])
        .arg(&out)
        .arg(config("torsion-vertical.toml"))
        .args(["--vary", "bit.rpm=60,80", "--vary", "bit.wob=80 kN,100 kN"])
        .args(["--max-duration", "2 s", "--set", "simulation.elements=100"])
        .assert()
        .success();
    let svg = dir.path().join("d.svg");
    let run = bitbounce()
        .arg("plot")
        .arg(&out)
        .args(["--what", "stick_fraction", "--style", "heatmap", "--dimensionless", "-o"])
        .arg(&svg)
        .assert()
        .code(2);
    let stderr = String::from_utf8_lossy(&run.get_output().stderr).to_string();
    assert!(stderr.contains("--dimensionless"), "{stderr}");
    assert!(!svg.exists());
}
