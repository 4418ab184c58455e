//! `[[output.probes]]`: series anywhere along the string, against the
//! analytic steady state at the probe's depth, and bad probes refused.

use super::{bitbounce, config};
use bitbounce_analytic::steady_state;
use bitbounce_store::RunReader;

/// Seed Table 1 as printed (254 m, shock sub) on the first resonance peak
/// (101.94 RPM, `bitbounce modes`), 60 s like the validation's "at f1" case:
/// the slowest transient has decayed below 1e-4 of the response by then.
const RESONANCE: [&str; 3] = ["bit.rpm=101.94", "simulation.duration=60 s", "simulation.output_interval=1 ms"];

/// The probes of the test: in the pipe between nodes (10 in elements: 100 m
/// is 3937.0 in, not a node), on a node, at the crossover (a section's
/// bottom, by place), inside the collars, and the collar bottom by place.
const PROBES: &str = r#"
[[output.probes]]
name = "pipe_100m"
depth = "100 m"
[[output.probes]]
name = "pipe_node"
depth = "5000 in"
[[output.probes]]
name = "crossover"
at = "drill pipe bottom"
[[output.probes]]
name = "collars_mid"
depth = "9700.5 in"
[[output.probes]]
name = "end"
at = "collar_bottom"
"#;

/// The first harmonic `Q` of `q(t) = Im(Q e^{iωt}) + c` fitted by least
/// squares to the samples of the last `periods` whole periods: `(Re Q, Im Q)`.
fn first_harmonic(time: &[f64], q: &[f64], omega: f64, periods: f64) -> (f64, f64) {
    let start = time.last().unwrap() - periods * std::f64::consts::TAU / omega;
    // Normal equations of q ≈ a sin ωt + b cos ωt + c, Q = a + ib.
    let mut m = [[0.0f64; 4]; 3];
    for (&t, &v) in time.iter().zip(q).filter(|(&t, _)| t >= start) {
        let basis = [(omega * t).sin(), (omega * t).cos(), 1.0];
        for i in 0..3 {
            for j in 0..3 {
                m[i][j] += basis[i] * basis[j];
            }
            m[i][3] += basis[i] * v;
        }
    }
    // Gauss–Jordan on the 3×3 system (well conditioned over whole periods).
    for col in 0..3 {
        let pivot = m[col].map(|v| v / m[col][col]);
        m[col] = pivot;
        for (r, row) in m.iter_mut().enumerate() {
            if r != col {
                let f = row[col];
                for (v, p) in row.iter_mut().zip(pivot) {
                    *v -= f * p;
                }
            }
        }
    }
    (m[0][3], m[1][3])
}

/// Each probe's displacement, velocity, acceleration and axial force against
/// the analytic phasors at its depth, `U(x)`, `iωU`, `−ω²U`, `N(x)`, as
/// complex numbers (amplitude and phase): ≤ 1e-3 of the amplitude, the
/// validation's bound for 1000 elements on the resonance peak, where the
/// mesh's dispersion and the transient's remains are largest. Tight enough to
/// fail for a probe one element off (a 10 in shift changes U by ~1e-3·|U|
/// only near its maximum, but N by ~1e-2 where the force varies fastest) and
/// for a force read off one element (first order) instead of the node's mean.
#[test]
fn probes_match_the_analytic_steady_state_at_their_depths() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("probes.toml");
    let text = std::fs::read_to_string(config("seed-table1.toml")).unwrap();
    std::fs::write(&cfg, format!("{text}\n{PROBES}")).unwrap();
    let out = dir.path().join("run.h5");
    bitbounce()
        .args(["run", "--quiet", "-o"])
        .arg(&out)
        .arg(&cfg)
        .args(RESONANCE.map(|s| format!("--set={s}")))
        .assert()
        .success();

    let overrides: Vec<String> = RESONANCE.iter().map(|s| s.to_string()).collect();
    let model = bitbounce_model::load_file(&cfg, &overrides).unwrap().model;
    let omega = model.bit.excitation_angular_frequency();
    let exact = steady_state(&model, omega).unwrap();
    let file = RunReader::open(&out).unwrap();
    let time = file.series_f64("/time").unwrap();
    let inch = 0.0254;
    let probes = [
        ("pipe_100m", 100.0),
        ("pipe_node", 5000.0 * inch),
        ("crossover", 9400.0 * inch),
        ("collars_mid", 9700.5 * inch),
        ("end", 10000.0 * inch),
        ("top", 0.0),
        ("collar_bottom", 10000.0 * inch),
    ];
    for (name, depth) in probes {
        let stored = file.attribute_f64(&format!("/probes/{name}/displacement"), "depth").unwrap();
        assert!((stored - depth).abs() < 1e-9 * depth.max(1.0), "{name}: depth {stored} vs {depth}");
        let u = exact.displacement_at(depth).unwrap().0;
        let n = exact.force_at(depth).unwrap().0;
        let i_omega = num_complex(0.0, omega);
        let expected = [
            ("displacement", u, "m"),
            ("velocity", u * i_omega, "m/s"),
            ("acceleration", u * i_omega * i_omega, "m/s^2"),
            ("axial_force", n, "N"),
        ];
        for (quantity, phasor, units) in expected {
            let path = format!("/probes/{name}/{quantity}");
            assert_eq!(file.units(&path).unwrap(), units, "{path}");
            let (re, im) = first_harmonic(&time, &file.series_f64(&path).unwrap(), omega, 5.0);
            let error = ((re - phasor.re).powi(2) + (im - phasor.im).powi(2)).sqrt() / phasor.norm();
            assert!(error <= 1e-3, "{path} at {depth} m: ({re}, {im}) vs analytic {phasor}: {error:.2e}");
        }
    }
}

fn num_complex(re: f64, im: f64) -> bitbounce_analytic::Complex64 {
    bitbounce_analytic::Complex64::new(re, im)
}

/// A probe outside the string, at an unknown place, or without a name is
/// bad input: exit 2 naming the key, no file written.
#[test]
fn bad_probes_exit_2_naming_the_key() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(config("seed-table1.toml")).unwrap();
    for (probe, expected) in [
        ("name = \"deep\"\ndepth = \"300 m\"\n", "output.probes.0.depth"),
        ("name = \"x\"\nat = \"casing bottom\"\n", "output.probes.0.at"),
        ("depth = \"1 m\"\n", "output.probes.0.name"),
    ] {
        let cfg = dir.path().join("bad.toml");
        std::fs::write(&cfg, format!("{text}\n[[output.probes]]\n{probe}")).unwrap();
        let out = dir.path().join("bad.h5");
        let assert = bitbounce().args(["run", "--quiet", "-o"]).arg(&out).arg(&cfg).assert().code(2);
        let stderr = String::from_utf8_lossy(&assert.get_output().stderr).to_string();
        assert!(stderr.contains(expected), "{probe}: {stderr}");
        assert!(!out.exists() && !dir.path().join("bad.h5.partial").exists());
    }
}
