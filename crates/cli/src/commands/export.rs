//! `bitbounce export`: a table of a bitbounce HDF5 file as CSV or Parquet,
//! for tools without an HDF5 reader (pandas, R, a spreadsheet). Columns are
//! named with their units (`time_s`, `wob_N`, `top_velocity_m_per_s`);
//! values are the file's f64s, bit for bit (CSV prints the shortest text that
//! parses back to the same double). With `--units field` the dimensional
//! columns are converted through the shared display table and named in
//! their field unit (`wob_klbf`, `top_displacement_in`, `rop_mean_ft_per_h`).

use crate::failure::{Classify, Failure};
use crate::output_file::{check_output, write_bytes_file};
use anyhow::anyhow;
use bitbounce_store::{AttrValue, RunReader};
use std::path::Path;

/// What `export --what` can take, by file kind.
pub const RUN_WHATS: [&str; 5] = ["forces", "probes", "energy", "summary", "profiles"];

/// `export`'s options (the command line's).
#[derive(Debug, Clone, Default)]
pub struct ExportOptions {
    /// `--what`: default `forces` for a run, `sweep` for a sweep.
    pub what: Option<String>,
    /// `--from`, `--to`: the time window of a run's series, s.
    pub from: Option<f64>,
    pub to: Option<f64>,
    /// `--every N`: every N-th sample of the window (≥ 1).
    pub every: Option<u64>,
    pub overwrite: bool,
}

/// Named columns of equal length.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    pub names: Vec<String>,
    pub columns: Vec<Vec<f64>>,
}

/// `run -o` takes HDF5 only: another extension is exit 2 pointing at
/// `export` (the run would otherwise write HDF5 under a misleading name).
pub fn require_hdf5_output(output: &Path) -> Result<(), Failure> {
    let extension = output.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    // No extension, or a directory: the output checks say what is wrong, if anything.
    if output.is_dir() {
        return Ok(());
    }
    match extension.as_deref() {
        None | Some("h5" | "hdf5") => Ok(()),
        other => Err(anyhow!(
            "-o {}: run writes HDF5 (.h5 or .hdf5){}; write the run to OUT.h5, then `bitbounce export OUT.h5 -o {}` for CSV or Parquet",
            output.display(),
            other.map_or(String::new(), |e| format!(", not .{e}")),
            output.display()
        ))
        .bad_input(),
    }
}

/// A column name: the quantity with its units, `wob_N`, `top_acceleration_m_per_s2`;
/// dimensionless (`1`) and text units add nothing.
pub fn column_name(quantity: &str, units: &str) -> String {
    let units = units.trim();
    if units.is_empty() || units == "1" || units == "text" || (units == "%" && quantity.ends_with("percent")) {
        return quantity.to_string();
    }
    let spelled = units.replace("%", "percent").replace("^", "").replace('*', "_").replace('/', "_per_");
    let spelled = spelled.strip_prefix("1_per_").map(|rest| format!("per_{rest}")).unwrap_or(spelled);
    format!("{quantity}_{spelled}")
}

/// A column in the output's units: as the file has it in SI (bit for bit),
/// or in the field unit of the shared display table (`--units field`),
/// named with that unit; a unit the table does not convert (s, Hz, J, rpm)
/// stays as stored.
pub fn shown_column(quantity: &str, units: &str, values: Vec<f64>) -> (String, Vec<f64>) {
    use bitbounce_model::display::{display_unit, LengthScale, UnitSystem};
    if crate::units::current() == UnitSystem::Si {
        return (column_name(quantity, units), values);
    }
    let scale = if quantity.contains("displacement") || quantity.contains("amplitude") {
        LengthScale::Vibration
    } else if quantity.starts_with("rop") || quantity.starts_with("rgd_rop") {
        LengthScale::Penetration
    } else {
        LengthScale::Geometry
    };
    let unit = display_unit(units, scale, UnitSystem::Field);
    if unit.size == 1.0 {
        return (column_name(quantity, units), values);
    }
    let label = unit.label.replace('²', "^2").replace('·', "*");
    (column_name(quantity, &label), values.into_iter().map(|v| unit.show(v)).collect())
}

/// `bitbounce export INPUT -o OUTPUT`.
pub fn export(input: &Path, output: &Path, options: &ExportOptions) -> Result<(), Failure> {
    let format = match output.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("csv") => Format::Csv,
        Some("parquet") => Format::Parquet,
        _ => {
            return Err(anyhow!("-o {}: export writes .csv or .parquet", output.display())).bad_input();
        }
    };
    if options.every == Some(0) {
        return Err(anyhow!("--every 0: give a whole number of samples, at least 1")).bad_input();
    }
    check_output(output, &[input.to_path_buf()], options.overwrite)?;
    let reader = RunReader::open(input).bad_input_with(format!("cannot read {}", input.display()))?;
    let table = read_table(&reader, input, options)?;
    let bytes = match format {
        Format::Csv => csv_bytes(&table),
        Format::Parquet => crate::commands::export_parquet::parquet_bytes(&table).runtime()?,
    };
    write_bytes_file(output, &bytes, options.overwrite)?;
    outln!(
        "{}: {} rows × {} columns ({})",
        output.display(),
        table.columns.first().map_or(0, Vec::len),
        table.names.len(),
        table.names.join(", ")
    );
    Ok(())
}

#[derive(Debug, Clone, Copy)]
enum Format {
    Csv,
    Parquet,
}

/// The table `options.what` of the file.
pub fn read_table(reader: &RunReader, input: &Path, options: &ExportOptions) -> Result<Table, Failure> {
    let kind = reader.root_attribute("kind").unwrap_or_default();
    let paths = reader.dataset_paths().bad_input_with(format!("cannot read {}", input.display()))?;
    let (default, whats): (&str, &[&str]) = match kind.as_str() {
        "run" => ("forces", &RUN_WHATS),
        "sweep" => ("sweep", &["sweep"]),
        other => {
            return Err(anyhow!(
                "{}: not a bitbounce run or sweep file (kind {other:?}); export reads those",
                input.display()
            ))
            .bad_input();
        }
    };
    let what = options.what.as_deref().unwrap_or(default);
    if what == "profiles" && !paths.iter().any(|p| p == "/profiles/time") {
        return Err(anyhow!(
            "{}: has no /profiles (set output.profile_interval to store them; --what {})",
            input.display(),
            whats.join(", ")
        ))
        .bad_input();
    }
    if !whats.contains(&what) {
        return Err(anyhow!("--what {what}: a {kind} file exports --what {}", whats.join(", "))).bad_input();
    }
    let column = |path: &str| -> Result<(String, Vec<f64>), Failure> {
        let units = reader.units(path).unwrap_or_default();
        let values = reader.series_f64(path).bad_input_with(format!("cannot read {path} of {}", input.display()))?;
        let quantity = path.rsplit('/').next().unwrap_or(path);
        Ok(shown_column(quantity, &units, values))
    };
    let mut table = Table { names: Vec::new(), columns: Vec::new() };
    let mut push = |(name, values): (String, Vec<f64>)| {
        table.names.push(name);
        table.columns.push(values);
    };
    match what {
        "summary" => {
            for name in
                reader.attribute_names("/summary").bad_input_with(format!("{}: no /summary", input.display()))?
            {
                let value = match reader.attribute("/summary", &name) {
                    Ok(AttrValue::F64(v)) => v,
                    Ok(AttrValue::U64(v)) => v as f64,
                    Ok(AttrValue::I64(v)) => v as f64,
                    Ok(AttrValue::Bool(v)) => f64::from(u8::from(v)),
                    // Sentences (the verdict, a failure) have no column in a numeric table.
                    _ => continue,
                };
                let units = reader.attribute_string("/summary/units", &name).unwrap_or_default();
                push(shown_column(&name, &units, vec![value]));
            }
            return Ok(table);
        }
        "sweep" => {
            for path in paths.iter().filter(|p| p.starts_with("/sweep/parameters/")) {
                push(column(path)?);
            }
            for path in paths.iter().filter(|p| p.matches('/').count() == 2 && p.starts_with("/sweep/")) {
                push(column(path)?);
            }
            return Ok(table);
        }
        "profiles" => {
            // Long form: one row per snapshot and node, `time_s, depth_m, <field>…`.
            let (_, time) = column("/profiles/time")?;
            let mut snapshots = Table { names: vec!["time_s".into()], columns: vec![time] };
            window(&mut snapshots, options)?;
            let kept = &snapshots.columns[0];
            let all_time = reader.series_f64("/profiles/time").bad_input()?;
            let rows: Vec<usize> = kept.iter().filter_map(|t| all_time.iter().position(|s| s == t)).collect();
            let x = reader.series_f64("/mesh/x").bad_input_with(format!("{}: no /mesh/x", input.display()))?;
            let nodes = x.len();
            push(("time_s".into(), rows.iter().flat_map(|&k| std::iter::repeat_n(all_time[k], nodes)).collect()));
            push(shown_column("depth", "m", rows.iter().flat_map(|_| x.iter().copied()).collect()));
            for (field, _) in bitbounce_store::PROFILE_FIELDS {
                let (name, values) = column(&format!("/profiles/{field}"))?;
                push((name, rows.iter().flat_map(|&k| values[k * nodes..(k + 1) * nodes].iter().copied()).collect()));
            }
            return Ok(table);
        }
        _ => {}
    }
    push(column("/time")?);
    let selected: Vec<&String> = match what {
        "forces" => paths.iter().filter(|p| p.starts_with("/forces/") || *p == "/bit/contact").collect(),
        "energy" => paths.iter().filter(|p| p.starts_with("/energy/")).collect(),
        _ => paths.iter().filter(|p| p.starts_with("/probes/")).collect(),
    };
    if selected.is_empty() {
        return Err(anyhow!("{}: has no data for --what {what}", input.display())).bad_input();
    }
    for path in selected {
        let (name, values) = column(path)?;
        // Probes carry their probe's name: /probes/top/velocity → top_velocity_m_per_s.
        let name = match path.strip_prefix("/probes/").and_then(|rest| rest.split_once('/')) {
            Some((probe, _)) => format!("{probe}_{name}"),
            None if path == "/bit/contact" => "bit_contact".into(),
            None => name,
        };
        push((name, values));
    }
    window(&mut table, options)?;
    Ok(table)
}

/// Keeps the rows of `--from`…`--to` (by the first column, time), every `--every`-th.
fn window(table: &mut Table, options: &ExportOptions) -> Result<(), Failure> {
    let time = table.columns[0].clone();
    let (from, to) = (options.from.unwrap_or(f64::NEG_INFINITY), options.to.unwrap_or(f64::INFINITY));
    if from > to {
        return Err(anyhow!("--from {from} s is after --to {to} s")).bad_input();
    }
    let every = options.every.unwrap_or(1) as usize;
    let rows: Vec<usize> = (0..time.len()).filter(|&i| time[i] >= from && time[i] <= to).step_by(every).collect();
    if rows.is_empty() {
        let (start, end) = (time.first().copied().unwrap_or(f64::NAN), time.last().copied().unwrap_or(f64::NAN));
        return Err(anyhow!("the run covers {start} … {end} s; --from/--to keep no sample")).bad_input();
    }
    for column in &mut table.columns {
        *column = rows.iter().map(|&i| column.get(i).copied().unwrap_or(f64::NAN)).collect();
    }
    Ok(())
}

/// The table as CSV: a header of names, one line per row, each value the
/// shortest decimal text that parses back to the same f64 (`NaN`, `inf`).
pub fn csv_bytes(table: &Table) -> Vec<u8> {
    use std::fmt::Write;
    let rows = table.columns.first().map_or(0, Vec::len);
    let mut text = table.names.join(",");
    text.push('\n');
    for row in 0..rows {
        for (k, column) in table.columns.iter().enumerate() {
            if k > 0 {
                text.push(',');
            }
            let _ = write!(text, "{}", column[row]);
        }
        text.push('\n');
    }
    text.into_bytes()
}

#[cfg(test)]
mod tests {
    use super::column_name;

    #[test]
    fn columns_carry_their_units() {
        for (quantity, units, expected) in [
            ("wob", "N", "wob_N"),
            ("time", "s", "time_s"),
            ("velocity", "m/s", "velocity_m_per_s"),
            ("acceleration", "m/s^2", "acceleration_m_per_s2"),
            ("contact", "1", "contact"),
            ("wob_fluctuation_percent", "%", "wob_fluctuation_percent"),
            ("lift_off", "%", "lift_off_percent"),
            ("decay_rate", "1/s", "decay_rate_per_s"),
            ("damping", "N*s/m", "damping_N_s_per_m"),
        ] {
            assert_eq!(column_name(quantity, units), expected);
        }
    }
}
