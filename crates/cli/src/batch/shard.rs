//! Which items this process renders: item j (0-based manifest line) belongs to shard j mod N, and
//! the shard comes from `--shard K/N` or from the scheduler's environment.

use std::fmt;

/// One shard of `count`: the items whose line number is `index` modulo `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub struct Shard {
    /// K, in `0..count`.
    pub index: u32,
    /// N, at least 1.
    pub count: u32,
}

impl Shard {
    /// Every item: shard 0 of 1.
    pub const ALL: Self = Self { index: 0, count: 1 };

    /// Whether item `line` (0-based) belongs to this shard: `line mod N = K`.
    #[must_use]
    pub fn owns(self, line: usize) -> bool {
        line as u64 % u64::from(self.count) == u64::from(self.index)
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// Where the shard came from, for messages and the report.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// `--shard K/N`.
    Flag,
    /// A Slurm job array (`SLURM_ARRAY_TASK_ID`).
    Slurm,
    /// A Kubernetes Indexed Job (`JOB_COMPLETION_INDEX`).
    Kubernetes,
    /// An AWS Batch array job (`AWS_BATCH_JOB_ARRAY_INDEX`).
    AwsBatch,
    /// No shard given: every item.
    Whole,
}

/// Parses `K/N` with `0 <= K < N`.
pub fn parse_shard(text: &str) -> Result<Shard, String> {
    let (k, n) = text
        .split_once('/')
        .ok_or_else(|| format!("{text:?} is not a shard: expected K/N, e.g. 3/16"))?;
    let k: u32 = k
        .trim()
        .parse()
        .map_err(|_| format!("{text:?}: the shard index {k:?} is not a whole number"))?;
    let n: u32 = n
        .trim()
        .parse()
        .map_err(|_| format!("{text:?}: the shard count {n:?} is not a whole number"))?;
    check(k, n, "--shard", "--shard")
}

/// `0 <= K < N`, with the origin of each number in the message.
fn check(index: u32, count: u32, index_from: &str, count_from: &str) -> Result<Shard, String> {
    if count == 0 {
        return Err(format!("the shard count (from {count_from}) is 0"));
    }
    if index >= count {
        return Err(format!(
            "shard index {index} (from {index_from}) is not below the shard count {count} (from {count_from}): expected 0 <= K < N"
        ));
    }
    Ok(Shard { index, count })
}

/// The shard of this process.
///
/// In order: `flag` (`--shard K/N`); Slurm's `SLURM_ARRAY_TASK_ID`; Kubernetes'
/// `JOB_COMPLETION_INDEX`; AWS Batch's `AWS_BATCH_JOB_ARRAY_INDEX`; else every item. The count of
/// a scheduler's index is `count` (`--shards N`), else `ILLUM_SHARD_COUNT`, else the scheduler's
/// own: `SLURM_ARRAY_TASK_COUNT` when the array is `0..N-1` (`SLURM_ARRAY_TASK_MIN` 0,
/// `SLURM_ARRAY_TASK_MAX` N - 1, step 1), `AWS_BATCH_JOB_ARRAY_SIZE`; Kubernetes gives none.
/// `env` reads a variable (`std::env::var` outside tests).
pub fn resolve(
    flag: Option<Shard>,
    count: Option<u32>,
    env: &dyn Fn(&str) -> Option<String>,
) -> Result<(Shard, Source), String> {
    if let Some(shard) = flag {
        return check(shard.index, shard.count, "--shard", "--shard").map(|s| (s, Source::Flag));
    }
    let number = |name: &str| -> Result<Option<u32>, String> {
        match env(name) {
            None => Ok(None),
            Some(text) => text
                .trim()
                .parse()
                .map(Some)
                .map_err(|_| format!("{name}={text:?} is not a whole number")),
        }
    };
    let given = match count {
        Some(n) => Some((n, "--shards")),
        None => number("ILLUM_SHARD_COUNT")?.map(|n| (n, "ILLUM_SHARD_COUNT")),
    };
    let schedulers = [
        ("SLURM_ARRAY_TASK_ID", Source::Slurm),
        ("JOB_COMPLETION_INDEX", Source::Kubernetes),
        ("AWS_BATCH_JOB_ARRAY_INDEX", Source::AwsBatch),
    ];
    for (name, source) in schedulers {
        let Some(index) = number(name)? else {
            continue;
        };
        let (n, from) = match given {
            Some(g) => g,
            None => (scheduler_count(source, &number)?, count_name(source)),
        };
        return check(index, n, name, from).map(|s| (s, source));
    }
    if let Some((_, from)) = given {
        return Err(format!(
            "{from} gives a shard count but no shard index: use --shard K/N, or run under a scheduler's array"
        ));
    }
    Ok((Shard::ALL, Source::Whole))
}

fn count_name(source: Source) -> &'static str {
    match source {
        Source::Slurm => "SLURM_ARRAY_TASK_COUNT",
        Source::AwsBatch => "AWS_BATCH_JOB_ARRAY_SIZE",
        _ => "--shards",
    }
}

/// The count a scheduler states itself, or why it cannot be used.
fn scheduler_count(
    source: Source,
    number: &dyn Fn(&str) -> Result<Option<u32>, String>,
) -> Result<u32, String> {
    let hint = "give the count with --shards N or ILLUM_SHARD_COUNT";
    match source {
        Source::Slurm => {
            let count = number("SLURM_ARRAY_TASK_COUNT")?
                .ok_or_else(|| format!("SLURM_ARRAY_TASK_COUNT is not set: {hint}"))?;
            let min = number("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
            let max = number("SLURM_ARRAY_TASK_MAX")?.unwrap_or(count.saturating_sub(1));
            let step = number("SLURM_ARRAY_TASK_STEP")?.unwrap_or(1);
            if min != 0 || step != 1 || u64::from(max) + 1 != u64::from(count) {
                return Err(format!(
                    "the Slurm array is {min}-{max} (step {step}, {count} tasks), not 0..N-1, so its task count is not the shard count: {hint}"
                ));
            }
            Ok(count)
        }
        Source::AwsBatch => number("AWS_BATCH_JOB_ARRAY_SIZE")?
            .ok_or_else(|| format!("AWS_BATCH_JOB_ARRAY_SIZE is not set: {hint}")),
        Source::Kubernetes => Err(format!(
            "Kubernetes sets JOB_COMPLETION_INDEX but no count: {hint} (the Job's completions)"
        )),
        Source::Flag | Source::Whole => Ok(1),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env_of<'a>(vars: &'a [(&'a str, &'a str)]) -> impl Fn(&str) -> Option<String> + 'a {
        move |name| {
            vars.iter()
                .find(|(k, _)| *k == name)
                .map(|(_, v)| (*v).to_owned())
        }
    }

    fn shard(index: u32, count: u32) -> Shard {
        Shard { index, count }
    }

    #[test]
    fn items_go_to_line_mod_count() {
        let s = shard(3, 4);
        let owned: Vec<usize> = (0..16).filter(|&j| s.owns(j)).collect();
        assert_eq!(owned, [3, 7, 11, 15]);
        // Every line in exactly one of the four shards.
        for j in 0..100 {
            assert_eq!((0..4).filter(|&k| shard(k, 4).owns(j)).count(), 1);
        }
        assert!((0..10).all(|j| Shard::ALL.owns(j)));
        assert_eq!(shard(7, 256).to_string(), "7/256");
    }

    #[test]
    fn parses_and_checks_k_of_n() {
        assert_eq!(parse_shard("0/1"), Ok(shard(0, 1)));
        assert_eq!(parse_shard("15/16"), Ok(shard(15, 16)));
        for bad in ["16/16", "1/0", "3", "a/4", "-1/4", "1/b", ""] {
            assert!(parse_shard(bad).is_err(), "{bad}");
        }
        let e = parse_shard("5/4").unwrap_err();
        assert!(
            e.contains("shard index 5") && e.contains("0 <= K < N"),
            "{e}"
        );
    }

    #[test]
    fn flag_wins_over_the_environment() {
        let env = env_of(&[
            ("SLURM_ARRAY_TASK_ID", "2"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ]);
        assert_eq!(
            resolve(Some(shard(1, 3)), None, &env),
            Ok((shard(1, 3), Source::Flag))
        );
    }

    #[test]
    fn slurm_array_from_zero() {
        let env = env_of(&[
            ("SLURM_ARRAY_TASK_ID", "2"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
            ("SLURM_ARRAY_TASK_MIN", "0"),
            ("SLURM_ARRAY_TASK_MAX", "3"),
            ("SLURM_ARRAY_TASK_STEP", "1"),
        ]);
        assert_eq!(resolve(None, None, &env), Ok((shard(2, 4), Source::Slurm)));
        // A rerun of one index (`--array=2`) is an array 2-2 of one task: the count must be given.
        let one = env_of(&[
            ("SLURM_ARRAY_TASK_ID", "2"),
            ("SLURM_ARRAY_TASK_COUNT", "1"),
            ("SLURM_ARRAY_TASK_MIN", "2"),
            ("SLURM_ARRAY_TASK_MAX", "2"),
        ]);
        let e = resolve(None, None, &one).unwrap_err();
        assert!(e.contains("not 0..N-1") && e.contains("--shards"), "{e}");
        assert_eq!(
            resolve(None, Some(4), &one),
            Ok((shard(2, 4), Source::Slurm))
        );
        let counted = env_of(&[
            ("SLURM_ARRAY_TASK_ID", "2"),
            ("SLURM_ARRAY_TASK_COUNT", "1"),
            ("ILLUM_SHARD_COUNT", "4"),
        ]);
        assert_eq!(
            resolve(None, None, &counted),
            Ok((shard(2, 4), Source::Slurm))
        );
        // Index out of range, named by its variables.
        let e = resolve(None, Some(2), &one).unwrap_err();
        assert!(
            e.contains("SLURM_ARRAY_TASK_ID") && e.contains("--shards"),
            "{e}"
        );
    }

    #[test]
    fn kubernetes_needs_a_count() {
        let env = env_of(&[("JOB_COMPLETION_INDEX", "5")]);
        let e = resolve(None, None, &env).unwrap_err();
        assert!(
            e.contains("JOB_COMPLETION_INDEX") && e.contains("ILLUM_SHARD_COUNT"),
            "{e}"
        );
        assert_eq!(
            resolve(None, Some(8), &env),
            Ok((shard(5, 8), Source::Kubernetes))
        );
        let env = env_of(&[("JOB_COMPLETION_INDEX", "5"), ("ILLUM_SHARD_COUNT", "6")]);
        assert_eq!(
            resolve(None, None, &env),
            Ok((shard(5, 6), Source::Kubernetes))
        );
        let env = env_of(&[("JOB_COMPLETION_INDEX", "6"), ("ILLUM_SHARD_COUNT", "6")]);
        assert!(resolve(None, None, &env).is_err());
    }

    #[test]
    fn aws_batch_array() {
        let env = env_of(&[
            ("AWS_BATCH_JOB_ARRAY_INDEX", "9"),
            ("AWS_BATCH_JOB_ARRAY_SIZE", "10"),
        ]);
        assert_eq!(
            resolve(None, None, &env),
            Ok((shard(9, 10), Source::AwsBatch))
        );
        let env = env_of(&[("AWS_BATCH_JOB_ARRAY_INDEX", "9")]);
        assert!(
            resolve(None, None, &env)
                .unwrap_err()
                .contains("AWS_BATCH_JOB_ARRAY_SIZE")
        );
    }

    #[test]
    fn no_scheduler_means_every_item() {
        let env = env_of(&[]);
        assert_eq!(resolve(None, None, &env), Ok((Shard::ALL, Source::Whole)));
        // A count without an index is a mistake, not "everything".
        assert!(
            resolve(None, Some(4), &env)
                .unwrap_err()
                .contains("no shard index")
        );
        let env = env_of(&[("SLURM_ARRAY_TASK_ID", "x")]);
        assert!(
            resolve(None, None, &env)
                .unwrap_err()
                .contains("not a whole number")
        );
    }
}
