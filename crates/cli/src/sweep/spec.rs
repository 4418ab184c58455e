//! `--vary KEY=SPEC` for sweeps: a range `A:B:STEP` (optionally with a unit,
//! `5000:10000:1000 ft`) or a list `v1,v2,…` (each value as it would be
//! written with `--set`, e.g. `20000 lbf/in,40000 lbf/in,rigid`), and the
//! cartesian product of several.

use crate::failure::{Classify, Failure};
use anyhow::anyhow;
use bitbounce_model::units::{parse_quantity, Dimension};

/// Most cases one sweep takes.
pub const MAX_CASES: u64 = 1_000_000;

/// One varied key and its values, as config text.
#[derive(Debug, Clone, PartialEq)]
pub struct Varied {
    pub key: String,
    pub values: Vec<String>,
}

impl Varied {
    /// SI value of each value and their units: numbers as they are ("1"),
    /// quantities in SI, words (`rigid`) as +∞.
    pub fn si_values(&self) -> (Vec<f64>, String) {
        let mut units: Option<String> = None;
        let values = self
            .values
            .iter()
            .map(|text| match parse_quantity(text) {
                Ok(q) => {
                    if q.dimension != Dimension::DIMENSIONLESS {
                        units.get_or_insert_with(|| q.dimension.si_unit());
                    }
                    q.value
                }
                Err(_) => f64::INFINITY,
            })
            .collect();
        // Plain numbers are dimensionless, except the rotary speed.
        let plain = if self.key == "bit.rpm" { "rpm".to_string() } else { Dimension::DIMENSIONLESS.si_unit() };
        (values, units.unwrap_or(plain))
    }
}

/// Parses one `--vary KEY=SPEC`.
pub fn parse_vary(text: &str) -> Result<Varied, Failure> {
    let form = "expected --vary KEY=A:B:STEP [UNIT] or KEY=v1,v2,…";
    let bad = |why: String| Err(anyhow!("--vary {text:?}: {why}; {form}")).bad_input();
    let Some((key, spec)) = text.split_once('=') else { return bad("no `=`".into()) };
    let key = key.trim();
    if key.is_empty() || key.split('.').any(str::is_empty) {
        return bad("the key is empty".into());
    }
    let spec = spec.trim();
    let values = if spec.contains(':') {
        let (range, unit) = match spec.split_once(char::is_whitespace) {
            Some((range, unit)) => (range, unit.trim()),
            None => (spec, ""),
        };
        let parts: Result<Vec<f64>, _> = range.split(':').map(|p| p.trim().parse::<f64>()).collect();
        let parts = match parts {
            Ok(p) if p.len() == 3 && p.iter().all(|v| v.is_finite()) => p,
            _ => return bad(format!("{range:?} is not a range of three finite numbers")),
        };
        let (start, end, step) = (parts[0], parts[1], parts[2]);
        if step <= 0.0 {
            return bad("STEP must be positive".into());
        }
        if start > end {
            return bad("A is larger than B".into());
        }
        let count = ((end - start) / step * (1.0 + 1e-12)).floor() + 1.0;
        if count > MAX_CASES as f64 {
            return bad(format!("{count:.0} values is more than {MAX_CASES}"));
        }
        (0..count as u64)
            .map(|i| {
                // Twelve significant digits: `0.1:0.5:0.1` gives 0.3, not 0.30000000000000004.
                let value = start + i as f64 * step;
                let value: f64 = format!("{value:.11e}").parse().unwrap_or(value);
                if unit.is_empty() {
                    format!("{value}")
                } else {
                    format!("{value} {unit}")
                }
            })
            .collect()
    } else {
        let values: Vec<String> = spec.split(',').map(|v| v.trim().to_string()).collect();
        if values.iter().any(String::is_empty) {
            return bad("an empty value in the list".into());
        }
        values
    };
    Ok(Varied { key: key.to_string(), values })
}

/// Number of cases of the product, refusing more than [`MAX_CASES`].
pub fn case_count(varied: &[Varied]) -> Result<usize, Failure> {
    let count = varied.iter().fold(1u64, |n, v| n.saturating_mul(v.values.len() as u64));
    if count > MAX_CASES {
        return Err(anyhow!("the sweep has {count} cases, more than the {MAX_CASES} allowed")).bad_input();
    }
    Ok(count as usize)
}

/// The `--set` overrides of case `index` (first key slowest).
pub fn case_overrides(varied: &[Varied], index: usize) -> Vec<String> {
    varied.iter().zip(case_indices(varied, index)).map(|(v, i)| format!("{}={}", v.key, v.values[i])).collect()
}

/// The value index of each key for case `index`.
pub fn case_indices(varied: &[Varied], index: usize) -> Vec<usize> {
    let mut rest = index;
    let mut picks = vec![0; varied.len()];
    for (pick, v) in picks.iter_mut().zip(varied).rev() {
        *pick = rest % v.values.len();
        rest /= v.values.len();
    }
    picks
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_lists_and_units() {
        let v = parse_vary("bit.rpm=60:200:35").unwrap();
        assert_eq!(v.values, ["60", "95", "130", "165", "200"]);
        let v = parse_vary("string.sections.0.length=5000:7000:1000 ft").unwrap();
        assert_eq!(v.values, ["5000 ft", "6000 ft", "7000 ft"]);
        let (si, units) = v.si_values();
        assert_eq!(units, "m");
        assert!((si[0] - 1524.0).abs() < 1e-9);
        let v = parse_vary("shock_sub.stiffness=20000 lbf/in, rigid").unwrap();
        assert_eq!(v.values, ["20000 lbf/in", "rigid"]);
        assert_eq!(v.si_values().0[1], f64::INFINITY);
    }

    #[test]
    fn product_is_row_major_first_key_slowest() {
        let varied = [parse_vary("a=1,2").unwrap(), parse_vary("b=x,y,z").unwrap()];
        assert_eq!(case_count(&varied).unwrap(), 6);
        assert_eq!(case_overrides(&varied, 0), ["a=1", "b=x"]);
        assert_eq!(case_overrides(&varied, 4), ["a=2", "b=y"]);
        assert_eq!(case_indices(&varied, 5), [1, 2]);
    }

    #[test]
    fn bad_specs_are_bad_input() {
        for text in [
            "bit.rpm",
            "bit.rpm=1:2",
            "bit.rpm=5:1:1",
            "bit.rpm=1:5:0",
            "bit.rpm=1:5:-1",
            "=1,2",
            "bit.rpm=1,,2",
            "bit.rpm=a:b:c",
        ] {
            let err = parse_vary(text).unwrap_err();
            assert_eq!(err.exit_code(), 2, "{text}");
            assert!(err.message().contains("--vary"), "{text}: {}", err.message());
        }
        let many = [parse_vary("a=0:999:1").unwrap(), parse_vary("b=0:999:1").unwrap(), parse_vary("c=1,2").unwrap()];
        let err = case_count(&many).unwrap_err();
        assert!(err.message().contains("2000000 cases"), "{}", err.message());
    }
}
