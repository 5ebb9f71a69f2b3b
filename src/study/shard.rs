//! Shards: which cases one task of a batch scheduler's array runs (`i/n`: every n-th case from
//! case i), from the command line or the scheduler's environment, and the merge of the shards'
//! tables, which checks that every case of the study is there exactly once.

use std::path::PathBuf;

use super::output::Table;
use super::StudyError;

/// Environment variable giving the shard count beside Kubernetes' `JOB_COMPLETION_INDEX` (an
/// Indexed Job does not expose its `completions`; set it to the same number).
pub const SHARD_COUNT_ENV: &str = "MICROLANCET_SHARD_COUNT";

/// Shard `index` of `count`: the cases `i` with `i % count == index`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// From 0.
    pub index: u64,
    /// At least 1.
    pub count: u64,
}

impl Shard {
    /// The whole study.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// A checked shard; `source` names where the numbers came from in the message.
    ///
    /// # Errors
    /// [`StudyError::Shard`] for a count of 0 or an index at or past the count.
    pub fn new(index: u64, count: u64, source: &str) -> Result<Shard, StudyError> {
        if count == 0 {
            return Err(StudyError::Shard(format!("{source}: the shard count must be at least 1; hint: e.g. --shard 0/4")));
        }
        if index >= count {
            return Err(StudyError::Shard(format!("{source}: shard index {index} is at or past the count {count}; hint: indices run from 0 to {}", count - 1)));
        }
        Ok(Shard { index, count })
    }

    /// Parses `--shard i/n`.
    ///
    /// # Errors
    /// [`StudyError::Shard`] when it is not `i/n` with 0 ≤ i < n.
    pub fn parse(text: &str) -> Result<Shard, StudyError> {
        let bad = || StudyError::Shard(format!("--shard {text}: expected i/n with 0 <= i < n, e.g. --shard 0/4"));
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let i: u64 = i.trim().parse().map_err(|_| bad())?;
        let n: u64 = n.trim().parse().map_err(|_| bad())?;
        Shard::new(i, n, &format!("--shard {text}"))
    }

    /// The shard a batch scheduler's array task is: Slurm's `SLURM_ARRAY_TASK_ID` (less
    /// `SLURM_ARRAY_TASK_MIN`) of `SLURM_ARRAY_TASK_COUNT`, or Kubernetes'
    /// `JOB_COMPLETION_INDEX` of [`SHARD_COUNT_ENV`]; `None` outside an array. `var` reads the
    /// environment (tests pass their own).
    ///
    /// # Errors
    /// [`StudyError::Shard`] for variables that are not numbers or out of range, or a
    /// `JOB_COMPLETION_INDEX` without its count.
    pub fn from_env(var: &dyn Fn(&str) -> Option<String>) -> Result<Option<Shard>, StudyError> {
        let num = |name: &str| -> Result<Option<u64>, StudyError> {
            var(name).map(|v| v.trim().parse::<u64>().map_err(|_| StudyError::Shard(format!("{name}={v}: not a whole number")))).transpose()
        };
        if let (Some(id), Some(count)) = (num("SLURM_ARRAY_TASK_ID")?, num("SLURM_ARRAY_TASK_COUNT")?) {
            let min = num("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
            let index = id.checked_sub(min).ok_or_else(|| StudyError::Shard(format!("SLURM_ARRAY_TASK_ID={id} is below SLURM_ARRAY_TASK_MIN={min}")))?;
            return Shard::new(index, count, &format!("SLURM_ARRAY_TASK_ID={id} (from {min}), SLURM_ARRAY_TASK_COUNT={count}")).map(Some);
        }
        if let Some(index) = num("JOB_COMPLETION_INDEX")? {
            let count = num(SHARD_COUNT_ENV)?
                .ok_or_else(|| StudyError::Shard(format!("JOB_COMPLETION_INDEX={index} without {SHARD_COUNT_ENV}; hint: set {SHARD_COUNT_ENV} to the Job's completions")))?;
            return Shard::new(index, count, &format!("JOB_COMPLETION_INDEX={index}, {SHARD_COUNT_ENV}={count}")).map(Some);
        }
        Ok(None)
    }

    /// The case indices of this shard among `total`.
    pub fn cases(&self, total: u64) -> Vec<u64> {
        (self.index..total).step_by(self.count as usize).collect()
    }
}

/// Joins the shards' tables into one, rows sorted by case, after checking that they come from
/// one study (same `study_hash` and `cases_total`) and hold every case exactly once.
///
/// # Errors
/// [`StudyError::Mismatch`] naming the files: different studies or columns, a case twice, or
/// missing cases.
pub fn merge_tables(shards: &[(PathBuf, Table)]) -> Result<Table, StudyError> {
    let mut merged = Table { columns: Vec::new() };
    let mut first: Option<(&PathBuf, String, u64)> = None;
    for (path, t) in shards {
        if t.is_empty() {
            continue;
        }
        let hash = t.study_hash().ok_or_else(|| StudyError::Mismatch(format!("{}: its rows carry different study hashes", path.display())))?;
        let total = t.cases_total().unwrap_or(0);
        if let Some((p0, h0, n0)) = &first {
            if *h0 != hash || *n0 != total {
                return Err(StudyError::Mismatch(format!(
                    "{} and {} are shards of different studies (study_hash {h0} with {n0} cases, {hash} with {total}); hint: merge the shards of one run of one study file",
                    p0.display(),
                    path.display()
                )));
            }
        } else {
            first = Some((path, hash, total));
        }
        merged = merged.concat(t).map_err(|e| StudyError::Mismatch(format!("{}: {e}", path.display())))?;
    }
    let Some((_, _, total)) = first else { return Err(StudyError::Mismatch("the shards hold no rows".into())) };
    let merged = merged.sorted_by_case();
    check_every_case_once(&merged.cases(), total, shards)?;
    Ok(merged)
}

fn check_every_case_once(sorted: &[u64], total: u64, shards: &[(PathBuf, Table)]) -> Result<(), StudyError> {
    if let Some(w) = sorted.windows(2).find(|w| w[0] == w[1]) {
        let holders: Vec<String> = shards.iter().filter(|(_, t)| t.cases().contains(&w[0])).map(|(p, _)| p.display().to_string()).collect();
        return Err(StudyError::Mismatch(format!("case {} is there more than once (in {}); hint: merge each shard once", w[0], holders.join(", "))));
    }
    let missing: Vec<u64> = (0..total).filter(|c| sorted.binary_search(c).is_err()).collect();
    if let Some(c) = sorted.iter().find(|&&c| c >= total) {
        return Err(StudyError::Mismatch(format!("case {c} is past the study's {total} cases")));
    }
    if !missing.is_empty() {
        let shown: Vec<String> = missing.iter().take(8).map(u64::to_string).collect();
        return Err(StudyError::Mismatch(format!(
            "{} of {total} cases are missing (first: {}); hint: rerun the shards that hold them (a rerun resumes)",
            missing.len(),
            shown.join(", ")
        )));
    }
    Ok(())
}
