//! The sweep journal `OUT.h5.journal`: every finished case's row, appended
//! as the case ends, so an interrupted sweep (signal, SIGKILL, a crash)
//! keeps its finished cases and `sweep --resume` runs only the rest.
//!
//! Text, one line a case: `index`, the time-domain figures, the analytic
//! figures (or `-`) as the hexadecimal bits of each f64 (so a resumed
//! sweep's table is bit-identical to an uninterrupted one), and the failure
//! (a JSON string, or `-`). The header holds a fingerprint of each input
//! that decides the results, so a journal is never resumed by another sweep.
//! A last line without its newline (killed while writing), or rows from the
//! first damaged one on (a power loss), are dropped and recomputed.

use super::{CaseResult, ANALYTIC_QUANTITIES, QUANTITIES};
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

const MAGIC: &str = "bitbounce sweep journal 1";

/// The journal's name beside the output file.
pub fn journal_path(output: &Path) -> PathBuf {
    let mut name = output.as_os_str().to_os_string();
    name.push(".journal");
    PathBuf::from(name)
}

/// What a sweep's results depend on, each as a fingerprint line
/// `name value`.
#[derive(Debug, Clone, PartialEq)]
pub struct Fingerprint {
    pub lines: Vec<(String, String)>,
}

impl Fingerprint {
    /// `parts`: (what it is, as the user would name it; its full text).
    pub fn of(parts: &[(&str, &str)]) -> Self {
        let lines =
            parts.iter().map(|(name, text)| (name.to_string(), format!("{:016x}", fnv1a(text.as_bytes())))).collect();
        Fingerprint { lines }
    }
}

/// FNV-1a, 64 bit: stable across builds and platforms (std's hasher is not).
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |hash, &b| (hash ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3))
}

/// An open journal, appended to as cases finish.
pub struct Journal {
    file: File,
    path: PathBuf,
}

/// Rows read back from a journal (index, row).
pub type Recorded = Vec<(usize, CaseResult)>;

impl Journal {
    /// Starts a new journal; fails if one exists (never overwritten).
    pub fn create(path: &Path, fingerprint: &Fingerprint, cases: usize) -> std::io::Result<Journal> {
        let mut file = OpenOptions::new().write(true).create_new(true).open(path)?;
        let mut header = format!("{MAGIC}\ncases {cases}\n");
        for (name, value) in &fingerprint.lines {
            header.push_str(&format!("{name} {value}\n"));
        }
        header.push_str("rows\n");
        file.write_all(header.as_bytes())?;
        file.sync_all()?;
        Ok(Journal { file, path: path.to_path_buf() })
    }

    /// Opens an existing journal to resume: its rows, checked against this
    /// sweep's fingerprint and case count; a torn last line is cut off.
    pub fn resume(path: &Path, fingerprint: &Fingerprint, cases: usize) -> Result<(Journal, Recorded), String> {
        let text = std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        let complete = text.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
        let text = String::from_utf8_lossy(&text[..complete]).into_owned();
        let mut lines = text.lines();
        let bad = |why: &str| format!("{} is not a sweep journal ({why})", path.display());
        if lines.next() != Some(MAGIC) {
            return Err(bad("no header"));
        }
        let recorded_cases = lines.next().and_then(|l| l.strip_prefix("cases ")).and_then(|n| n.parse::<usize>().ok());
        if recorded_cases != Some(cases) {
            return Err(format!(
                "{} was written by a sweep of {} cases, this one has {cases}: the --vary values differ",
                path.display(),
                recorded_cases.map_or("?".to_string(), |n| n.to_string())
            ));
        }
        for (name, value) in &fingerprint.lines {
            let line = lines.next().ok_or_else(|| bad("short header"))?;
            if line != format!("{name} {value}") {
                return Err(format!(
                    "{} was written by a different sweep: its {name} differs; run the first sweep's arguments with --resume, or remove the journal",
                    path.display()
                ));
            }
        }
        if lines.next() != Some("rows") {
            return Err(bad("no rows line"));
        }
        // Rows up to the first damaged one (a power loss can leave a tail of
        // zeros or a torn line); the rest is cut off and recomputed.
        let rows_start = text.find("\nrows\n").map_or(complete, |i| i + "\nrows\n".len());
        let mut rows = Vec::new();
        let mut valid = rows_start;
        for line in text[rows_start..].split_inclusive('\n') {
            match parse_row(line.trim_end_matches('\n'), cases) {
                Some(row) => rows.push(row),
                None => break,
            }
            valid += line.len();
        }
        let mut file =
            OpenOptions::new().write(true).open(path).map_err(|e| format!("cannot open {}: {e}", path.display()))?;
        file.set_len(valid as u64).map_err(|e| format!("cannot truncate {}: {e}", path.display()))?;
        use std::io::Seek;
        file.seek(std::io::SeekFrom::End(0)).map_err(|e| format!("cannot append to {}: {e}", path.display()))?;
        Ok((Journal { file, path: path.to_path_buf() }, rows))
    }

    /// Appends one finished case (one `write` of one whole line).
    pub fn record(&mut self, index: usize, result: &CaseResult) -> std::io::Result<()> {
        self.file.write_all(format_row(index, result).as_bytes())
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Removes the journal once the table is written.
    pub fn remove(self) -> std::io::Result<()> {
        drop(self.file);
        std::fs::remove_file(&self.path)
    }
}

fn hex(values: &[f64]) -> String {
    values.iter().map(|v| format!("{:016x}", v.to_bits())).collect::<Vec<_>>().join(",")
}

fn format_row(index: usize, r: &CaseResult) -> String {
    let analytic = r.analytic.as_ref().map_or("-".to_string(), |a| hex(a));
    let failure = r.failure.as_ref().map_or("-".to_string(), |f| serde_json::Value::from(f.as_str()).to_string());
    format!("{index} {} {analytic} {failure}\n", hex(&r.time_domain))
}

fn unhex<const N: usize>(text: &str) -> Option<[f64; N]> {
    let mut out = [0.0; N];
    let mut parts = text.split(',');
    for slot in &mut out {
        *slot = f64::from_bits(u64::from_str_radix(parts.next()?, 16).ok()?);
    }
    parts.next().is_none().then_some(out)
}

fn parse_row(line: &str, cases: usize) -> Option<(usize, CaseResult)> {
    let mut fields = line.splitn(4, ' ');
    let index: usize = fields.next()?.parse().ok().filter(|&i| i < cases)?;
    let time_domain = unhex::<{ QUANTITIES.len() }>(fields.next()?)?;
    let analytic = match fields.next()? {
        "-" => None,
        text => Some(unhex::<{ ANALYTIC_QUANTITIES.len() }>(text)?),
    };
    let failure = match fields.next()? {
        "-" => None,
        text => Some(serde_json::from_str::<String>(text).ok()?),
    };
    Some((index, CaseResult { time_domain, analytic, failure }))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(seed: f64, failure: Option<&str>) -> CaseResult {
        let mut time_domain = [0.0; QUANTITIES.len()];
        for (i, v) in time_domain.iter_mut().enumerate() {
            *v = seed / (i as f64 + 3.0);
        }
        time_domain[5] = f64::NAN;
        time_domain[6] = -0.0;
        CaseResult {
            time_domain,
            analytic: Some([seed.sqrt(); ANALYTIC_QUANTITIES.len()]),
            failure: failure.map(String::from),
        }
    }

    fn same(a: &CaseResult, b: &CaseResult) -> bool {
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        bits(&a.time_domain) == bits(&b.time_domain)
            && a.analytic.map(|x| bits(&x)) == b.analytic.map(|x| bits(&x))
            && a.failure == b.failure
    }

    #[test]
    fn rows_come_back_bit_for_bit_and_a_torn_line_is_dropped() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("o.h5.journal");
        let print = Fingerprint::of(&[("config", "a = 1"), ("--vary", "bit.rpm=1,2")]);
        let mut journal = Journal::create(&path, &print, 3).unwrap();
        let rows = [row(0.1, None), row(7.0, Some("the solution became \"unstable\"\nat step 3"))];
        journal.record(2, &rows[0]).unwrap();
        journal.record(0, &rows[1]).unwrap();
        drop(journal);
        // A kill in the middle of a write leaves part of a line.
        let mut file = OpenOptions::new().append(true).open(&path).unwrap();
        file.write_all(b"1 3ff0000000").unwrap();
        drop(file);
        let (mut journal, back) = Journal::resume(&path, &print, 3).unwrap();
        assert_eq!(back.len(), 2);
        assert_eq!(back[0].0, 2);
        assert!(same(&back[0].1, &rows[0]));
        assert_eq!(back[1].0, 0);
        assert!(same(&back[1].1, &rows[1]));
        journal.record(1, &rows[0]).unwrap();
        drop(journal);
        let (_, back) = Journal::resume(&path, &print, 3).unwrap();
        assert_eq!(back.iter().map(|(i, _)| *i).collect::<Vec<_>>(), [2, 0, 1]);
        // A power loss can leave zeros after the last row: cut off, the rows before kept.
        let mut file = OpenOptions::new().append(true).open(&path).unwrap();
        file.write_all(&[0u8; 64]).unwrap();
        file.write_all(b"\n").unwrap();
        drop(file);
        let (_, back) = Journal::resume(&path, &print, 3).unwrap();
        assert_eq!(back.len(), 3);
        assert!(std::fs::read(&path).unwrap().ends_with(b"\n") && !std::fs::read(&path).unwrap().contains(&0));
    }

    #[test]
    fn another_sweep_cannot_resume_it() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("o.h5.journal");
        let print = Fingerprint::of(&[("config", "a = 1"), ("--vary", "bit.rpm=1,2")]);
        Journal::create(&path, &print, 2).unwrap();
        assert!(Journal::create(&path, &print, 2).is_err(), "an existing journal must not be replaced");
        let other = Fingerprint::of(&[("config", "a = 1"), ("--vary", "bit.rpm=1,3")]);
        let err = Journal::resume(&path, &other, 2).err().unwrap();
        assert!(err.contains("its --vary differs"), "{err}");
        let err = Journal::resume(&path, &print, 5).err().unwrap();
        assert!(err.contains("2 cases, this one has 5"), "{err}");
    }
}
