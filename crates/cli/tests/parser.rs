//! A parser that never panics (issue 12 item 5): random configs built from
//! the schema, and random byte-level mutations of every shipped config
//! (`configs/*.toml`, `validation/*.toml`) and survey CSV, go through the
//! library's load and check entry points in process (`load_file` →
//! `prepare_loaded`, what `check` and `run` do before computing). Each must
//! end in success or bad input (exit 2) with a message — never a panic
//! (proptest fails the case), a runtime failure, or a slow case (a hang
//! shows as one). A few per batch go through the binary (`check`, and
//! `torque-drag -o` to see that nothing is written on error).
//!
//! `make test` runs 10³ cases; `cargo test --release -p bitbounce --test
//! parser -- --ignored fuzz` runs 10⁶ (see the README's "Robustness").

use bitbounce::failure::Failure;
use bitbounce::prepare::prepare_loaded;
use bitbounce_model::load_file;
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Every shipped config and survey CSV, by file name and text.
fn shipped() -> Vec<(String, Vec<u8>)> {
    let mut files = Vec::new();
    for dir in ["configs", "validation"] {
        let mut names: Vec<_> = std::fs::read_dir(repo().join(dir))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "toml" || e == "csv"))
            .collect();
        names.sort();
        for path in names {
            files.push((path.file_name().unwrap().to_string_lossy().into_owned(), std::fs::read(&path).unwrap()));
        }
    }
    assert!(files.len() >= 9, "shipped configs and surveys not found");
    files
}

/// Longest one case may take in process: the largest accepted mesh is
/// planned in well under a second; a loop that never ends shows as this.
const CASE_BUDGET: Duration = Duration::from_secs(20);

/// What a command would exit with for this config: 0, or 2 with a message.
fn outcome(config: &Path) -> Result<bool, String> {
    let started = Instant::now();
    let result = load_file(config, &[]).map_err(|e| Failure::BadInput(e.into())).and_then(prepare_loaded);
    let elapsed = started.elapsed();
    if elapsed > CASE_BUDGET {
        return Err(format!("took {elapsed:?}"));
    }
    match result {
        Ok(_) => Ok(true),
        Err(failure) if failure.exit_code() == 2 && !failure.message().trim().is_empty() => Ok(false),
        Err(failure) => Err(format!("exit {} with {:?}", failure.exit_code(), failure.message())),
    }
}

/// One byte-level edit: (kind, position fraction, byte).
type Edit = (u8, f64, u8);

/// Bytes the edits insert: digits, signs, unit letters and TOML syntax
/// are what turn a valid config into an interesting one.
const INTERESTING: &[u8] = b"0123456789.-+eE \t\n\"'=[],#:/*^ftinmkNsgPa\xef\xbb\xbf\xff\x00";

fn mutate(mut bytes: Vec<u8>, edits: &[Edit]) -> Vec<u8> {
    for &(kind, at, byte) in edits {
        let at = ((at * bytes.len() as f64) as usize).min(bytes.len());
        let byte = if byte % 2 == 0 { INTERESTING[byte as usize % INTERESTING.len()] } else { byte };
        match kind % 5 {
            0 if at < bytes.len() => bytes[at] = byte,
            1 => bytes.insert(at, byte),
            2 if at < bytes.len() => {
                bytes.remove(at);
            }
            // Duplicate or cut a stretch: repeated keys, truncated files.
            3 => {
                let end = (at + byte as usize).min(bytes.len());
                let stretch = bytes[at..end].to_vec();
                bytes.splice(at..at, stretch);
            }
            4 => bytes.truncate(at.max(bytes.len().saturating_sub(byte as usize))),
            _ => {}
        }
    }
    bytes
}

fn edits() -> impl Strategy<Value = Vec<Edit>> {
    prop::collection::vec((any::<u8>(), 0.0..1.0f64, any::<u8>()), 1..6)
}

/// A value for a key: mostly sensible, often not.
fn value() -> impl Strategy<Value = String> {
    let number = prop_oneof![
        Just(0.0),
        Just(1.0),
        -10.0..10.0f64,
        0.0..1e4f64,
        Just(1e300),
        Just(-1e300),
        Just(1e-300),
        Just(f64::MAX),
        (1u32..9).prop_map(|k| 10f64.powi(k as i32)),
    ];
    let unit = prop::sample::select(vec![
        "",
        " m",
        " ft",
        " in",
        " mm",
        " in^2",
        " m^2",
        " psi",
        " GPa",
        " kg/m^3",
        " sg",
        " ppg",
        " N",
        " kN",
        " lbf",
        " kg",
        " lbf*s^2/in",
        " N/m",
        " lbf/in",
        " N*s/m",
        " lbf*s/in^2",
        " s",
        " ms",
        " h",
        " rpm",
        " Hz",
        " bar/m",
        " parsec",
        "m",
        " m/s",
        " N*m",
    ]);
    prop_oneof![
        4 => (number.clone(), unit).prop_map(|(n, u)| format!("\"{n:?}{u}\"")),
        2 => number.prop_map(|n| format!("{n:?}")),
        1 => (0u64..2_000_000_000).prop_map(|n| n.to_string()),
        1 => prop::sample::select(vec![
            "true", "\"\"", "[]", "{}", "\"nan m\"", "\"inf s\"", "\"rigid\"", "\"bonded\"", "\"unilateral\"",
            "\"implicit\"", "\"explicit\"", "\"faer\"", "\"bingham\"", "\"detournay\"", "-0", "nan", "inf",
            "\"1e999 m\"", "\"1 m m\"", "\"m\"", "1979-05-27",
        ]).prop_map(String::from),
    ]
}

/// A valid value of each key (seed Table 1 on a short, coarse run), which
/// the schema generator mostly uses, so that the error paths of one bad key
/// among good ones are reached.
const SCHEMA: &[(&str, &[(&str, &str)])] = &[
    (
        "string",
        &[("youngs_modulus", "\"3e7 psi\""), ("density", "\"7850 kg/m^3\""), ("damping", "\"0.00888 lbf*s/in^2\"")],
    ),
    ("rig", &[("mass", "\"38.9 lbf*s^2/in\""), ("stiffness", "\"6.5e4 lbf/in\""), ("damping", "\"0 N*s/m\"")]),
    ("shock_sub", &[("stiffness", "\"40000 lbf/in\""), ("damping", "\"10 N*s/m\"")]),
    (
        "bit",
        &[
            ("rpm", "126"),
            ("lobes", "3"),
            ("amplitude", "\"1 in\""),
            ("wob", "\"150 kN\""),
            ("contact", "\"bonded\""),
            ("mass", "\"100 kg\""),
            ("rock_stiffness", "\"1e9 N/m\""),
            ("rock_damping", "\"0 N*s/m\""),
            ("ramp", "\"1 s\""),
        ],
    ),
    ("fluid", &[("density", "\"1.5 sg\""), ("pressure_gradient", "\"0 bar/m\"")]),
    (
        "rop",
        &[
            ("law", "\"detournay\""),
            ("bit_diameter", "\"0.2 m\""),
            ("coefficient", "1e-8"),
            ("wob_exponent", "1"),
            ("rpm_exponent", "1"),
            ("threshold_wob", "\"0 N\""),
            ("intrinsic_specific_energy", "\"100 MPa\""),
            ("cutting_ratio", "0.6"),
            ("friction_wob", "\"0 N\""),
            ("feed_rate", "\"0.001 m/s\""),
        ],
    ),
    ("well", &[("friction", "0.25"), ("bit_torque", "\"4000 N*m\"")]),
    (
        "simulation",
        &[
            ("duration", "\"2 s\""),
            ("scheme", "\"explicit\""),
            ("time_step", "\"1 ms\""),
            ("rho_infinity", "0.9"),
            ("linear_solver", "\"partitioned\""),
            ("elements", "200"),
            ("courant", "1.0"),
            ("output_interval", "\"1 ms\""),
            ("steady_periods", "5"),
            ("steady_tolerance", "1e-3"),
        ],
    ),
];

const SECTION: &[(&str, &str)] = &[
    ("name", "\"pipe\""),
    ("length", "\"9400 in\""),
    ("area", "\"5.87 in^2\""),
    ("youngs_modulus", "\"30000 ksi\""),
    ("density", "\"7850 kg/m^3\""),
    ("damping", "\"0.01 lbf*s/in^2\""),
    ("outer_diameter", "\"5 in\""),
];

/// One key: absent, its valid value, or a random one.
fn entry(key: &'static str, valid: &'static str) -> BoxedStrategy<String> {
    prop_oneof![
        1 => Just(String::new()),
        30 => Just(format!("{key} = {valid}\n")),
        1 => value().prop_map(move |v| format!("{key} = {v}\n")),
    ]
    .boxed()
}

fn table(header: String, keys: &'static [(&'static str, &'static str)]) -> BoxedStrategy<String> {
    keys.iter()
        .map(|&(k, v)| entry(k, v))
        .collect::<Vec<_>>()
        .prop_map(move |lines| format!("{header}\n{}", lines.concat()))
        .boxed()
}

/// A config built from the schema: every table and key the README lists,
/// each present or absent, valid or random.
fn schema_config() -> impl Strategy<Value = String> {
    let tables: Vec<BoxedStrategy<String>> = SCHEMA
        .iter()
        .map(|&(name, keys)| {
            // The four tables every config needs are nearly always there.
            let required = matches!(name, "string" | "rig" | "bit" | "simulation");
            let weight = if required { 0.97 } else { 0.4 };
            prop::option::weighted(weight, table(format!("[{name}]"), keys)).prop_map(Option::unwrap_or_default).boxed()
        })
        .collect();
    let sections = prop::collection::vec(table("[[string.sections]]".into(), SECTION), 0..=3);
    (tables, sections)
        .prop_map(|(tables, sections)| format!("title = \"schema\"\n{}{}", tables.concat(), sections.concat()))
}

/// Runs `cases` cases of each family; every 100th mutated one also goes
/// through the binary.
fn never_panics(cases: u32, binary_every: u32) {
    // In memory where there is a tmpfs: a case writes a file or two.
    let dir = tempfile::tempdir_in("/dev/shm").or_else(|_| tempfile::tempdir()).unwrap();
    let files = shipped();
    // The surveys beside the configs, as the shipped configs name them.
    for (name, text) in files.iter().filter(|(n, _)| n.ends_with(".csv")) {
        std::fs::write(dir.path().join(name), text).unwrap();
    }
    let counter = std::cell::Cell::new(0u32);
    let started = Instant::now();
    let accepted = std::cell::Cell::new(0u32);

    // Mutated shipped files: a mutated config, or a shipped config beside
    // its mutated survey.
    let mut runner = TestRunner::new(Config { cases, failure_persistence: None, ..Config::default() });
    let case = dir.path().to_path_buf();
    runner
        .run(&(0..files.len(), edits()), |(which, edits)| {
            let (name, text) = &files[which];
            let mutated = mutate(text.clone(), &edits);
            let config = if name.ends_with(".csv") {
                std::fs::write(case.join(name), &mutated).unwrap();
                let toml = if name.starts_with("s-well") { "s-well.toml" } else { "j-well.toml" };
                let config = case.join(toml);
                std::fs::write(&config, &files.iter().find(|(n, _)| n == toml).unwrap().1).unwrap();
                config
            } else {
                let config = case.join(name);
                std::fs::write(&config, &mutated).unwrap();
                config
            };
            let verdict = outcome(&config);
            counter.set(counter.get() + 1);
            accepted.set(accepted.get() + u32::from(verdict == Ok(true)));
            if verdict.is_ok() && binary_every > 0 && counter.get() % binary_every == 0 {
                through_the_binary(&config, &case);
            }
            if name.ends_with(".csv") {
                std::fs::write(case.join(name), text).unwrap();
            }
            prop_assert!(verdict.is_ok(), "{name} mutated by {edits:?}: {}", verdict.unwrap_err());
            Ok(())
        })
        .unwrap();

    // Most single edits land in comments, names or digits: a good share
    // still loads, so the accepting paths are exercised too.
    eprintln!("mutations: {} of {} accepted in {:?}", accepted.get(), counter.get(), started.elapsed());
    assert!(accepted.get() * 20 >= counter.get(), "fewer than 5 % of the mutated files load: the test is not probing");

    // Configs from the schema.
    let schema_accepted = std::cell::Cell::new(0u32);
    let mut runner = TestRunner::new(Config { cases, failure_persistence: None, ..Config::default() });
    runner
        .run(&schema_config(), |text| {
            let config = dir.path().join("schema.toml");
            std::fs::write(&config, &text).unwrap();
            let verdict = outcome(&config);
            schema_accepted.set(schema_accepted.get() + u32::from(verdict == Ok(true)));
            prop_assert!(verdict.is_ok(), "{text}\n→ {}", verdict.unwrap_err());
            Ok(())
        })
        .unwrap();
    eprintln!("schema: {} of {cases} accepted", schema_accepted.get());
    assert!(schema_accepted.get() * 50 >= cases, "fewer than 2 % of the schema configs load: the test is not probing");
}

/// `check` exits 0 or 2 with a message; `torque-drag -o` writes its file
/// only when it succeeds.
fn through_the_binary(config: &Path, dir: &Path) {
    let bin = assert_cmd::cargo::cargo_bin("bitbounce");
    let check = std::process::Command::new(&bin).arg("check").arg(config).output().unwrap();
    let code = check.status.code();
    let stderr = String::from_utf8_lossy(&check.stderr);
    assert!(code == Some(0) || (code == Some(2) && stderr.contains("error: ")), "check {config:?}: {code:?} {stderr}");
    let out = dir.join("td.h5");
    let _ = std::fs::remove_file(&out);
    let td = std::process::Command::new(&bin).arg("torque-drag").arg(config).arg("-o").arg(&out).output().unwrap();
    let code = td.status.code();
    assert!(code == Some(0) || code == Some(2), "torque-drag {config:?}: {code:?}");
    if code == Some(2) {
        let left: Vec<_> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert!(!left.iter().any(|n| n.to_string_lossy().starts_with("td.h5")), "torque-drag wrote on error: {left:?}");
    }
}

/// 10³ cases of each family (mutations, schema), 10 through the binary.
#[test]
fn random_and_mutated_configs_end_in_success_or_bad_input() {
    never_panics(1000, 100);
}

/// The fuzz target: 10⁶ cases of each family, run once and reported
/// (`cargo test --release -p bitbounce --test parser -- --ignored fuzz`).
#[test]
#[ignore]
fn fuzz_a_million_configs() {
    let cases = std::env::var("BITBOUNCE_FUZZ_CASES").ok().and_then(|n| n.parse().ok()).unwrap_or(1_000_000);
    never_panics(cases, 10_000);
}
