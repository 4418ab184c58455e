//! `bitbounce export`: CSV and Parquet read back equal the HDF5 data bit for
//! bit; bad `--what`, `--every`, extensions and `run -o x.csv` are exit 2.

use super::{bitbounce, config};
use bitbounce_store::RunReader;
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::record::Field;
use std::path::Path;

/// Header and columns of a CSV export, parsed back with Rust's own f64 parser.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let names: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let mut columns = vec![Vec::new(); names.len()];
    for line in lines {
        for (column, cell) in columns.iter_mut().zip(line.split(',')) {
            column.push(cell.parse::<f64>().unwrap());
        }
    }
    (names, columns)
}

/// Header and columns of a Parquet export, read with the parquet crate's record reader.
fn read_parquet(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let reader = SerializedFileReader::new(std::fs::File::open(path).unwrap()).unwrap();
    let schema = reader.metadata().file_metadata().schema_descr();
    let names: Vec<String> = schema.columns().iter().map(|c| c.name().to_string()).collect();
    let mut columns = vec![Vec::new(); names.len()];
    for row in reader.get_row_iter(None).unwrap() {
        for (column, (_, field)) in columns.iter_mut().zip(row.unwrap().get_column_iter()) {
            match field {
                Field::Double(v) => column.push(*v),
                other => panic!("{other:?}"),
            }
        }
    }
    (names, columns)
}

/// Same bits (NaN included), not just equal values.
fn assert_bits(what: &str, got: &[f64], expected: &[f64]) {
    assert_eq!(got.len(), expected.len(), "{what}: length");
    for (i, (a, b)) in got.iter().zip(expected).enumerate() {
        assert_eq!(a.to_bits(), b.to_bits(), "{what}[{i}]: {a} vs {b}");
    }
}

#[test]
fn exports_round_trip_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run.h5");
    let cfg = dir.path().join("probes.toml");
    let text = std::fs::read_to_string(config("seed-table1.toml")).unwrap();
    std::fs::write(
        &cfg,
        format!("{text}\n[output]\nenergy = true\n[[output.probes]]\nname = \"mid\"\ndepth = \"100 m\"\n"),
    )
    .unwrap();
    bitbounce()
        .args(["run", "--quiet", "--set", "simulation.duration=1.5 s", "-o"])
        .arg(&run)
        .arg(&cfg)
        .assert()
        .success();
    let file = RunReader::open(&run).unwrap();
    let time = file.series_f64("/time").unwrap();
    for extension in ["csv", "parquet"] {
        let read = |path: &Path| if extension == "csv" { read_csv(path) } else { read_parquet(path) };
        // Forces in a window, every 3rd sample.
        let out = dir.path().join(format!("forces.{extension}"));
        bitbounce()
            .args(["export", "--what", "forces", "--from", "0.5", "--to", "1.0", "--every", "3", "-o"])
            .arg(&out)
            .arg(&run)
            .assert()
            .success();
        let (names, columns) = read(&out);
        let rows: Vec<usize> = (0..time.len()).filter(|&i| time[i] >= 0.5 && time[i] <= 1.0).step_by(3).collect();
        assert_eq!(names[..3], ["time_s", "bit_contact", "hook_load_N"], "{names:?}");
        assert!(names.contains(&"wob_N".to_string()) && names.contains(&"surface_wob_N".to_string()));
        for (name, column) in names.iter().zip(&columns) {
            let path = match name.as_str() {
                "time_s" => "/time".to_string(),
                "bit_contact" => "/bit/contact".to_string(),
                n => format!("/forces/{}", n.strip_suffix("_N").unwrap()),
            };
            let all = file.series_f64(&path).unwrap();
            let expected: Vec<f64> = rows.iter().map(|&i| all[i]).collect();
            assert_bits(&format!("{extension} {name}"), column, &expected);
        }
        // Every probe's series, whole run.
        let out = dir.path().join(format!("probes.{extension}"));
        bitbounce().args(["export", "--what", "probes", "-o"]).arg(&out).arg(&run).assert().success();
        let (names, columns) = read(&out);
        assert_eq!(names.len(), 1 + 4 * 4, "{names:?}");
        for (probe, quantity, units) in
            [("mid", "displacement", "m"), ("top", "acceleration", "m_per_s2"), ("bit", "axial_force", "N")]
        {
            let name = format!("{probe}_{quantity}_{units}");
            let k = names.iter().position(|n| *n == name).unwrap_or_else(|| panic!("{name} in {names:?}"));
            assert_bits(&name, &columns[k], &file.series_f64(&format!("/probes/{probe}/{quantity}")).unwrap());
        }
        // The energy budget and the summary's numbers.
        let out = dir.path().join(format!("energy.{extension}"));
        bitbounce().args(["export", "--what", "energy", "-o"]).arg(&out).arg(&run).assert().success();
        let (names, columns) = read(&out);
        let k = names.iter().position(|n| n == "residual_J").unwrap();
        assert_bits("residual", &columns[k], &file.series_f64("/energy/residual").unwrap());
        let out = dir.path().join(format!("summary.{extension}"));
        bitbounce().args(["export", "--what", "summary", "-o"]).arg(&out).arg(&run).assert().success();
        let (names, columns) = read(&out);
        let k = names.iter().position(|n| n == "wob_max_N").unwrap();
        assert_bits("wob_max", &columns[k], &[file.attribute_f64("/summary", "wob_max").unwrap()]);
    }

    // A sweep: its parameters and quantities, one row per case.
    let sweep = dir.path().join("sweep.h5");
    bitbounce()
        .args(["sweep", "--quiet", "--vary", "bit.rpm=60,80,100", "--max-duration", "2 s", "-o"])
        .arg(&sweep)
        .arg(config("seed-table1.toml"))
        .assert()
        .success();
    let swept = RunReader::open(&sweep).unwrap();
    for extension in ["csv", "parquet"] {
        let out = dir.path().join(format!("sweep.{extension}"));
        bitbounce().args(["export", "-o"]).arg(&out).arg(&sweep).assert().success();
        let (names, columns) = if extension == "csv" { read_csv(&out) } else { read_parquet(&out) };
        assert_eq!(names[0], "bit.rpm_rpm");
        assert_bits("bit.rpm", &columns[0], &[60.0, 80.0, 100.0]);
        let k = names.iter().position(|n| n == "amplitude_top_m").unwrap();
        assert_bits("amplitude_top", &columns[k], &swept.series_f64("/sweep/amplitude_top").unwrap());
    }
}

#[test]
fn bad_exports_exit_2_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run.h5");
    bitbounce()
        .args(["run", "--quiet", "--set", "simulation.duration=0.2 s", "-o"])
        .arg(&run)
        .arg(config("seed-table1.toml"))
        .assert()
        .success();
    let out = dir.path().join("out.csv");
    for (args, expected) in [
        (vec!["--what", "sweep"], "--what sweep"),
        (vec!["--what", "profiles"], "output.profile_interval"),
        (vec!["--every", "0"], "--every 0"),
        (vec!["--from", "5"], "keep no sample"),
        (vec!["--every", "x"], "--every"),
    ] {
        let assert = bitbounce().arg("export").args(&args).arg("-o").arg(&out).arg(&run).assert().code(2);
        let stderr = String::from_utf8_lossy(&assert.get_output().stderr).to_string();
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
        assert!(!out.exists() && !dir.path().join("out.csv.partial").exists(), "{args:?}");
    }
    let assert = bitbounce().arg("export").arg("-o").arg(dir.path().join("out.xlsx")).arg(&run).assert().code(2);
    assert!(String::from_utf8_lossy(&assert.get_output().stderr).contains(".csv or .parquet"));
    // An existing output is kept unless --overwrite.
    std::fs::write(&out, "mine").unwrap();
    bitbounce().arg("export").arg("-o").arg(&out).arg(&run).assert().code(2);
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "mine");
    bitbounce().args(["export", "--overwrite", "-o"]).arg(&out).arg(&run).assert().success();
    // `run -o x.csv` writes no HDF5 under a CSV name: exit 2 pointing at export.
    let csv = dir.path().join("x.csv");
    let assert = bitbounce().args(["run", "--quiet", "-o"]).arg(&csv).arg(config("seed-table1.toml")).assert().code(2);
    let stderr = String::from_utf8_lossy(&assert.get_output().stderr).to_string();
    assert!(stderr.contains("bitbounce export"), "{stderr}");
    assert!(!csv.exists() && !dir.path().join("x.csv.partial").exists());
}
