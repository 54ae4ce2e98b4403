//! `--shard k/n`: the shard of a run's trial indices, given as numbers or taken from a
//! cluster scheduler's environment (docs/CLUSTER.md).

/// Parses `k/n` with 0 ≤ k < n, or takes k and n from the cluster scheduler's environment:
/// `slurm` — k = `SLURM_ARRAY_TASK_ID` − `SLURM_ARRAY_TASK_MIN` (0 when unset), n =
/// `SLURM_ARRAY_TASK_COUNT`; `k8s` — k = `JOB_COMPLETION_INDEX` (an Indexed Job's), n =
/// `HEXCAL_SHARD_COUNT` (set in the Job manifest to its `completions`).
///
/// # Errors
/// A message naming what is wrong or which variable is missing.
pub fn parse_shard(s: &str) -> Result<(u64, u64), String> {
    let var = |name: &str| -> Result<u64, String> {
        let v = std::env::var(name).map_err(|_| format!("--shard {s}: {name} is not set"))?;
        v.trim().parse().map_err(|_| format!("--shard {s}: {name} = `{v}` is not a number"))
    };
    let (k, n) = match s {
        "slurm" => {
            let min = if std::env::var("SLURM_ARRAY_TASK_MIN").is_ok() { var("SLURM_ARRAY_TASK_MIN")? } else { 0 };
            let id = var("SLURM_ARRAY_TASK_ID")?;
            (
                id.checked_sub(min).ok_or(format!("--shard slurm: task {id} is below the array's first, {min}"))?,
                var("SLURM_ARRAY_TASK_COUNT")?,
            )
        }
        "k8s" => (var("JOB_COMPLETION_INDEX")?, var("HEXCAL_SHARD_COUNT")?),
        _ => return parse_shard_numbers(s),
    };
    if n == 0 || k >= n {
        return Err(format!("shard {k}/{n}: need 0 ≤ k < n"));
    }
    Ok((k, n))
}

fn parse_shard_numbers(s: &str) -> Result<(u64, u64), String> {
    let (k, n) = s.split_once('/').ok_or("shard is k/n, e.g. 0/4, or slurm or k8s")?;
    let k: u64 = k.parse().map_err(|_| format!("shard index `{k}` is not a number"))?;
    let n: u64 = n.parse().map_err(|_| format!("shard count `{n}` is not a number"))?;
    if n == 0 || k >= n {
        return Err(format!("shard {k}/{n}: need 0 ≤ k < n"));
    }
    Ok((k, n))
}
