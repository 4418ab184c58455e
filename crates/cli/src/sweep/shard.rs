//! Sweeps split across machines: `--shard K/N` (or `auto/N`, K from
//! `SLURM_ARRAY_TASK_ID`) picks the K-th of N contiguous, balanced ranges of
//! the cartesian product's case indices, and every sweep file carries the
//! whole sweep's fingerprint, so `bitbounce merge` can tell which files
//! belong together and put the ranges back in order.
//!
//! The partition depends only on the case count and N (shard K holds cases
//! `⌊K·C/N⌋ … ⌊(K+1)·C/N⌋ − 1`), never on the machine or the thread count,
//! and the cases of a shard are computed exactly as in an unsharded sweep, so
//! the merged columns are bit-identical to the single-machine ones.

use crate::failure::{Classify, Failure};
use crate::sweep::spec::Varied;
use crate::sweep::SweepSettings;
use anyhow::anyhow;
use sha2::{Digest, Sha256};
use std::ops::Range;

/// `/sweep` attribute of every sweep file: the whole sweep's case count.
pub const CASE_COUNT: &str = "case_count";
/// `/sweep` attribute of every sweep file: [`fingerprint`] of the whole sweep.
pub const FINGERPRINT: &str = "fingerprint";
/// `/sweep` attribute of a shard file: its index K, from 0.
pub const SHARD_INDEX: &str = "shard_index";
/// `/sweep` attribute of a shard file: the number of shards N.
pub const SHARD_COUNT: &str = "shard_count";
/// `/sweep` attribute of a shard file: its first case index.
pub const CASE_START: &str = "case_start";
/// `/sweep` attribute of a shard file: one past its last case index.
pub const CASE_END: &str = "case_end";
/// `/sweep` attribute of a shard file: the groups (comma-separated) that hold
/// whole-sweep data rather than one row per case, written by shard 0 only.
pub const WHOLE_SWEEP_GROUPS: &str = "shard_whole_sweep";

/// The attributes a shard file has and the merged file does not.
pub const SHARD_ONLY: [&str; 5] = [SHARD_INDEX, SHARD_COUNT, CASE_START, CASE_END, WHOLE_SWEEP_GROUPS];

/// The Slurm variable `--shard auto/N` takes K from.
pub const TASK_ID_VARIABLE: &str = "SLURM_ARRAY_TASK_ID";

/// One shard of a sweep: K of N.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Shard {
    /// Parses `--shard K/N` or `--shard auto/N`; `task_id` is the value of
    /// `SLURM_ARRAY_TASK_ID` (None when unset).
    pub fn parse(text: &str, task_id: Option<&str>) -> Result<Shard, Failure> {
        let form = "expected K/N or auto/N with whole numbers, K from 0 (e.g. --shard 0/4, --shard auto/4)";
        let Some((k, n)) = text.split_once('/') else {
            return Err(anyhow!("--shard {text:?}: no `/`; {form}")).bad_input();
        };
        let Ok(count) = n.trim().parse::<usize>() else {
            return Err(anyhow!("--shard {text:?}: N = {n:?} is not a whole number; {form}")).bad_input();
        };
        if count == 0 {
            return Err(anyhow!("--shard {text:?}: N must be at least 1")).bad_input();
        }
        let index = if k.trim() == "auto" {
            let Some(id) = task_id else {
                return Err(anyhow!(
                    "--shard {text:?}: {TASK_ID_VARIABLE} is not set (auto takes K from it inside a Slurm array \
                     job; elsewhere give K/N)"
                ))
                .bad_input();
            };
            id.trim()
                .parse::<usize>()
                .map_err(|_| anyhow!("--shard {text:?}: {TASK_ID_VARIABLE}={id:?} is not a whole number"))
                .bad_input()?
        } else {
            k.trim()
                .parse::<usize>()
                .map_err(|_| anyhow!("--shard {text:?}: K = {k:?} is not a whole number; {form}"))
                .bad_input()?
        };
        if index >= count {
            return Err(anyhow!(
                "--shard {text:?}: K = {index} is not below N = {count} (the shards are 0 to {})",
                count - 1
            ))
            .bad_input();
        }
        Ok(Shard { index, count })
    }

    /// The case indices of this shard, out of `cases`; refuses more shards than cases.
    pub fn cases(&self, cases: usize) -> Result<Range<usize>, Failure> {
        if self.count > cases {
            return Err(anyhow!(
                "--shard {}/{}: {} shards for a sweep of {cases} cases; at most one shard per case",
                self.index,
                self.count,
                self.count
            ))
            .bad_input();
        }
        Ok(shard_range(self.index, self.count, cases))
    }
}

/// Cases `⌊K·C/N⌋ … ⌊(K+1)·C/N⌋` (end excluded) of shard K of N: contiguous,
/// in order, covering `0..C` once, sizes differing by at most one.
pub fn shard_range(index: usize, count: usize, cases: usize) -> Range<usize> {
    let bound = |k: usize| (k as u128 * cases as u128 / count as u128) as usize;
    bound(index)..bound(index + 1)
}

/// SHA-256 of what determines a sweep's results: the fully resolved config
/// (overrides applied), the varied keys and their values in order, the
/// settings each case runs with, and the software version; `sha256:<hex>`.
/// Not the thread count or the output path, which change nothing in the file.
pub fn fingerprint(resolved_config: &str, varied: &[Varied], settings: &SweepSettings) -> String {
    let mut hash = Sha256::new();
    // Every field is length-prefixed, so no two sweeps share a byte stream.
    let mut field = |name: &str, value: &[u8]| {
        hash.update(name.as_bytes());
        hash.update((value.len() as u64).to_le_bytes());
        hash.update(value);
    };
    field("bitbounce sweep fingerprint", b"1");
    field("version", env!("CARGO_PKG_VERSION").as_bytes());
    field("config", resolved_config.as_bytes());
    for v in varied {
        field("vary", v.key.as_bytes());
        for value in &v.values {
            field("value", value.as_bytes());
        }
    }
    field("max_duration", &settings.max_duration.to_bits().to_le_bytes());
    field("tolerance", &settings.tolerance.to_bits().to_le_bytes());
    field("analytic", &[u8::from(settings.analytic)]);
    field("extend_to_decay", &[u8::from(settings.extend_to_decay)]);
    let digest = hash.finalize();
    let hex: String = digest.iter().map(|b| format!("{b:02x}")).collect();
    format!("sha256:{hex}")
}

/// Shard indices as Slurm's `--array` takes them: `1-3,7`.
pub fn index_ranges(indices: &[usize]) -> String {
    let mut parts = Vec::new();
    let mut i = 0;
    while i < indices.len() {
        let mut j = i;
        while j + 1 < indices.len() && indices[j + 1] == indices[j] + 1 {
            j += 1;
        }
        parts.push(if i == j { indices[i].to_string() } else { format!("{}-{}", indices[i], indices[j]) });
        i = j + 1;
    }
    parts.join(",")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::spec::parse_vary;

    #[test]
    fn ranges_cover_every_case_once_in_order() {
        for cases in [1, 2, 7, 16, 1000, 1_000_000] {
            for count in [1, 2, 3, 4, 7, 16, 1000] {
                if count > cases {
                    continue;
                }
                let mut next = 0;
                let (mut smallest, mut largest) = (usize::MAX, 0);
                for k in 0..count {
                    let r = shard_range(k, count, cases);
                    assert_eq!(r.start, next, "{k}/{count} of {cases}");
                    next = r.end;
                    smallest = smallest.min(r.len());
                    largest = largest.max(r.len());
                }
                assert_eq!(next, cases);
                // Balanced: ⌊C/N⌋ or ⌈C/N⌉ cases a shard.
                assert!(largest - smallest <= 1 && smallest >= 1, "{count} of {cases}: {smallest}..{largest}");
            }
        }
        assert_eq!(shard_range(1, 4, 16), 4..8);
        assert_eq!(shard_range(2, 3, 10), 6..10);
    }

    #[test]
    fn shard_text_and_its_errors() {
        assert_eq!(Shard::parse("3/4", None).unwrap(), Shard { index: 3, count: 4 });
        assert_eq!(Shard::parse("auto/4", Some("2")).unwrap(), Shard { index: 2, count: 4 });
        for (text, id, says) in [
            ("5/4", None, "K = 5 is not below N = 4"),
            ("4/4", None, "the shards are 0 to 3"),
            ("x/y", None, "is not a whole number"),
            ("1/x", None, "N = \"x\""),
            ("3", None, "no `/`"),
            ("0/0", None, "N must be at least 1"),
            ("auto/4", None, "SLURM_ARRAY_TASK_ID is not set"),
            ("auto/4", Some("a"), "SLURM_ARRAY_TASK_ID=\"a\""),
            ("auto/4", Some("4"), "K = 4 is not below N = 4"),
        ] {
            let err = Shard::parse(text, id).unwrap_err();
            assert_eq!(err.exit_code(), 2, "{text}");
            assert!(err.message().contains(says) && err.message().contains("--shard"), "{text}: {}", err.message());
        }
        let err = Shard { index: 0, count: 5 }.cases(4).unwrap_err();
        assert!(err.message().contains("5 shards for a sweep of 4 cases"), "{}", err.message());
    }

    #[test]
    fn fingerprint_changes_with_each_input() {
        let settings = SweepSettings { max_duration: 10.0, extend_to_decay: false, tolerance: 1e-3, analytic: false };
        let varied = vec![parse_vary("bit.rpm=60,80").unwrap()];
        let base = fingerprint("a = 1", &varied, &settings);
        assert!(base.starts_with("sha256:") && base.len() == 7 + 64);
        assert_eq!(base, fingerprint("a = 1", &varied, &settings));
        let mut others = vec![
            fingerprint("a = 2", &varied, &settings),
            fingerprint("a = 1", &[parse_vary("bit.rpm=60,81").unwrap()], &settings),
            fingerprint("a = 1", &[parse_vary("bit.wob=60,80").unwrap()], &settings),
            fingerprint("a = 1", &[parse_vary("bit.rpm=60").unwrap(), parse_vary("x=80").unwrap()], &settings),
            fingerprint("a = 1", &varied, &SweepSettings { max_duration: 11.0, ..settings }),
            fingerprint("a = 1", &varied, &SweepSettings { tolerance: 2e-3, ..settings }),
            fingerprint("a = 1", &varied, &SweepSettings { analytic: true, ..settings }),
            fingerprint("a = 1", &varied, &SweepSettings { extend_to_decay: true, ..settings }),
        ];
        others.push(base);
        let distinct: std::collections::HashSet<_> = others.iter().collect();
        assert_eq!(distinct.len(), others.len());
    }

    #[test]
    fn index_ranges_for_sbatch() {
        assert_eq!(index_ranges(&[]), "");
        assert_eq!(index_ranges(&[3]), "3");
        assert_eq!(index_ranges(&[0, 1, 2, 5, 7, 8]), "0-2,5,7-8");
    }
}
