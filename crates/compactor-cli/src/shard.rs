//! Which shard of a map this process computes: `--shard K/N` as given, or `--shard auto` from
//! the array index of the batch engine the process runs under.
//!
//! | engine | index | count |
//! |---|---|---|
//! | Slurm job array | `SLURM_ARRAY_TASK_ID` | `SLURM_ARRAY_TASK_COUNT`, or `--shards N` |
//! | Kubernetes Indexed Job | `JOB_COMPLETION_INDEX` | `--shards N` (the Job's `completions`) |
//! | AWS Batch array job | `AWS_BATCH_JOB_ARRAY_INDEX` | `--shards N` (the array `size`) |
//!
//! Without `--shards`, a Slurm task's shard is its position in the array,
//! `(SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN) / SLURM_ARRAY_TASK_STEP` of
//! `SLURM_ARRAY_TASK_COUNT`, so `--array=1-32` and `--array=0-62:2` work as `--array=0-31` does.
//! With `--shards N` the index itself is the shard number, plus `--shard-offset M`: a
//! resubmission of the failed tasks only (`--array=3,17`) recomputes shards 3 and 17, a
//! 1-based array takes `--shard-offset -1`, and a map of more shards than one array may hold
//! (Slurm's `MaxArraySize` is 1001 by default) is several arrays with offsets 0, 1000, ...

use anyhow::bail;

/// Slurm's array task index.
pub(crate) const SLURM_ID: &str = "SLURM_ARRAY_TASK_ID";
/// Slurm's number of tasks in the array.
pub(crate) const SLURM_COUNT: &str = "SLURM_ARRAY_TASK_COUNT";
/// Slurm's lowest task index of the array.
pub(crate) const SLURM_MIN: &str = "SLURM_ARRAY_TASK_MIN";
/// Slurm's step between task indices (`--array=0-62:2`).
pub(crate) const SLURM_STEP: &str = "SLURM_ARRAY_TASK_STEP";
/// The completion index of a Kubernetes Indexed Job's pod.
pub(crate) const K8S_INDEX: &str = "JOB_COMPLETION_INDEX";
/// The array index of an AWS Batch array job's child.
pub(crate) const AWS_INDEX: &str = "AWS_BATCH_JOB_ARRAY_INDEX";

/// `--shard`: a fixed shard or `auto`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum ShardArg {
    /// `K/N`: shard `K` (0-based) of `N`.
    Fixed(usize, usize),
    /// `auto`: from the batch engine's environment ([`resolve`]).
    Auto,
}

/// A shard and where it came from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Shard {
    /// The shard, 0-based.
    pub(crate) k: usize,
    /// The number of shards.
    pub(crate) n: usize,
    /// How it was found, e.g. `SLURM_ARRAY_TASK_ID=4 - SLURM_ARRAY_TASK_MIN=1 of
    /// SLURM_ARRAY_TASK_COUNT=32`; empty for a `--shard K/N` given as such.
    pub(crate) source: String,
}

/// `K/N` with `0 <= K < N`.
pub(crate) fn parse_shard(text: &str) -> Result<(usize, usize), String> {
    let bad = || {
        format!(
            "`{text}`: expected K/N with 0 <= K < N, e.g. `0/8` for the first of 8 shards \
             (K counts from 0), or `auto` for the array index of Slurm, a Kubernetes Indexed \
             Job or AWS Batch"
        )
    };
    let (k, n) = text.split_once('/').ok_or_else(bad)?;
    let k: usize = k.trim().parse().map_err(|_| bad())?;
    let n: usize = n.trim().parse().map_err(|_| bad())?;
    if n == 0 || k >= n {
        return Err(bad());
    }
    Ok((k, n))
}

/// `--shard K/N` or `--shard auto`.
pub(crate) fn parse_shard_arg(text: &str) -> Result<ShardArg, String> {
    if text.trim().eq_ignore_ascii_case("auto") {
        return Ok(ShardArg::Auto);
    }
    parse_shard(text).map(|(k, n)| ShardArg::Fixed(k, n))
}

/// `--shards N`: at least 1.
pub(crate) fn parse_shards(text: &str) -> Result<usize, String> {
    match text.trim().parse::<usize>() {
        Ok(n) if n >= 1 => Ok(n),
        _ => Err(format!(
            "`{text}`: expected the number of shards, a whole number of at least 1 (the \
             array's size, e.g. --shards 32)"
        )),
    }
}

/// Refuses `--shard K/N` with more shards than the map has `units` to share out (`unit`:
/// the words for one and for several, cells or frequency lines): a shard beyond them would
/// hold nothing, and `compactor merge` would look for every one of them.
pub(crate) fn check_count(
    k: usize,
    n: usize,
    units: usize,
    unit: (&str, &str),
) -> anyhow::Result<()> {
    if n <= units {
        return Ok(());
    }
    crate::usage_bail!(
        "--shard {k}/{n}: the map has {}, so N may be at most {units} (each shard holds at \
         least one; more would hold nothing)",
        format!("{units} {}", if units == 1 { unit.0 } else { unit.1 })
    )
}

/// Reads variable `name` through `env` as an integer; `None` when it is not set (or empty).
fn int_var(env: &dyn Fn(&str) -> Option<String>, name: &str) -> anyhow::Result<Option<i64>> {
    let Some(text) = env(name).filter(|t| !t.trim().is_empty()) else {
        return Ok(None);
    };
    match text.trim().parse::<i64>() {
        Ok(v) => Ok(Some(v)),
        Err(_) => bail!("--shard auto: {name}={text:?} is not a whole number"),
    }
}

/// The shard of `arg`, with `--shards` (`shards`) and `--shard-offset` (`offset`); `env` reads
/// an environment variable (`std::env::var(..).ok()` in the binary).
///
/// Errors name the variables and flags involved and what was expected: no engine's variable
/// set, more than one engine's, a value that is no number, an index outside `0..N`, a Slurm
/// index that is not on the array's step, `--shards` or `--shard-offset` with `--shard K/N`.
pub(crate) fn resolve(
    arg: &ShardArg,
    shards: Option<usize>,
    offset: Option<i64>,
    env: &dyn Fn(&str) -> Option<String>,
) -> anyhow::Result<Shard> {
    if let ShardArg::Fixed(k, n) = *arg {
        if shards.is_some() || offset.is_some() {
            bail!(
                "--shard {k}/{n} already says the number of shards: --shards and \
                     --shard-offset go with --shard auto"
            );
        }
        return Ok(Shard {
            k,
            n,
            source: String::new(),
        });
    }
    let slurm = int_var(env, SLURM_ID)?;
    let k8s = int_var(env, K8S_INDEX)?;
    let aws = int_var(env, AWS_INDEX)?;
    let set: Vec<&str> = [(SLURM_ID, slurm), (K8S_INDEX, k8s), (AWS_INDEX, aws)]
        .iter()
        .filter(|(_, v)| v.is_some())
        .map(|(n, _)| *n)
        .collect();
    if set.is_empty() {
        bail!(
            "--shard auto: none of {SLURM_ID} (a Slurm job array), {K8S_INDEX} (a Kubernetes \
             Indexed Job) or {AWS_INDEX} (an AWS Batch array job) is set, so there is no array \
             index to take the shard from; run inside the array job, or give --shard K/N"
        );
    }
    if set.len() > 1 {
        bail!(
            "--shard auto: {} are all set, so the engine is ambiguous; give --shard K/N",
            set.join(" and ")
        );
    }
    let offset_text = |o: i64| {
        if o == 0 {
            String::new()
        } else {
            format!(" with --shard-offset {o}")
        }
    };
    let (var, index) = match (slurm, k8s, aws) {
        (Some(id), _, _) => {
            if shards.is_none() {
                if offset.is_some() {
                    bail!(
                        "--shard-offset needs --shards N (the number of shards of the whole \
                         map); without --shards the shard is the task's position in the \
                         Slurm array"
                    );
                }
                return slurm_position(env, id);
            }
            (SLURM_ID, id)
        }
        (_, Some(i), _) => (K8S_INDEX, i),
        (_, _, Some(i)) => (AWS_INDEX, i),
        _ => unreachable!("one variable is set"),
    };
    let Some(n) = shards else {
        bail!(
            "--shard auto: {var}={index} gives the index but not the number of shards; add \
             --shards N (the {}), e.g. --shards 32",
            if var == K8S_INDEX {
                "Job's `completions`"
            } else {
                "array job's `size`"
            }
        );
    };
    let o = offset.unwrap_or(0);
    let k = index.checked_add(o);
    match k {
        Some(k) if k >= 0 && (k as u64) < n as u64 => Ok(Shard {
            k: k as usize,
            n,
            source: format!("{var}={index}{}", offset_text(o)),
        }),
        _ => bail!(
            "--shard auto: {var}={index}{} is not a shard of --shards {n} (expected 0 to {}); \
             number the array from 0, or give --shard-offset (e.g. -1 for an array counted \
             from 1)",
            offset_text(o),
            n - 1
        ),
    }
}

/// A Slurm task's shard without `--shards`: its position in the array.
fn slurm_position(env: &dyn Fn(&str) -> Option<String>, id: i64) -> anyhow::Result<Shard> {
    let Some(count) = int_var(env, SLURM_COUNT)? else {
        bail!(
            "--shard auto: {SLURM_ID}={id} is set but {SLURM_COUNT} is not (Slurm before 17.11, \
             or a variable set by hand); add --shards N, the number of shards"
        );
    };
    let min = int_var(env, SLURM_MIN)?.unwrap_or(0);
    let step = int_var(env, SLURM_STEP)?.unwrap_or(1);
    if count < 1 || step < 1 {
        bail!(
            "--shard auto: {SLURM_COUNT}={count}, {SLURM_STEP}={step}: expected at least 1 for \
             both"
        );
    }
    let from_min = id - min;
    if from_min < 0 || from_min % step != 0 || from_min / step >= count {
        bail!(
            "--shard auto: {SLURM_ID}={id} is not on the array {min}, {}, ... ({count} tasks, \
             {SLURM_MIN}={min}, {SLURM_STEP}={step}): an array given as a list (--array=1,5,9) \
             has no position to take; give --shards N, and the task ID is the shard number",
            min + step
        );
    }
    let mut source = format!("{SLURM_ID}={id}");
    if min != 0 {
        source.push_str(&format!(" - {SLURM_MIN}={min}"));
    }
    if step != 1 {
        source.push_str(&format!(", / {SLURM_STEP}={step}"));
    }
    source.push_str(&format!(" of {SLURM_COUNT}={count}"));
    Ok(Shard {
        k: (from_min / step) as usize,
        n: count as usize,
        source,
    })
}

/// The process environment, for [`resolve`].
pub(crate) fn process_env(name: &str) -> Option<String> {
    std::env::var(name).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env_of(vars: &'static [(&'static str, &'static str)]) -> impl Fn(&str) -> Option<String> {
        move |name| {
            vars.iter()
                .find(|(n, _)| *n == name)
                .map(|(_, v)| v.to_string())
        }
    }

    fn auto(
        vars: &'static [(&'static str, &'static str)],
        shards: Option<usize>,
        offset: Option<i64>,
    ) -> anyhow::Result<(usize, usize)> {
        resolve(&ShardArg::Auto, shards, offset, &env_of(vars)).map(|s| (s.k, s.n))
    }

    fn err(r: anyhow::Result<(usize, usize)>) -> String {
        format!("{:#}", r.unwrap_err())
    }

    #[test]
    fn shard_syntax() {
        assert_eq!(parse_shard("3/8"), Ok((3, 8)));
        for bad in ["8/8", "1", "a/2", "0/0", "-1/2"] {
            assert!(parse_shard(bad).unwrap_err().contains("K/N"), "{bad}");
        }
        assert_eq!(parse_shard_arg("AUTO"), Ok(ShardArg::Auto));
        assert_eq!(parse_shard_arg("1/4"), Ok(ShardArg::Fixed(1, 4)));
        assert!(parse_shard_arg("auto/4").unwrap_err().contains("`auto`"));
        assert!(parse_shards("0").is_err() && parse_shards("x").is_err());
    }

    #[test]
    fn slurm_counts_from_the_array_minimum_and_step() {
        let plain = &[(SLURM_ID, "0"), (SLURM_COUNT, "32"), (SLURM_MIN, "0")];
        assert_eq!(auto(plain, None, None).unwrap(), (0, 32));
        let one_based = &[(SLURM_ID, "32"), (SLURM_COUNT, "32"), (SLURM_MIN, "1")];
        assert_eq!(auto(one_based, None, None).unwrap(), (31, 32));
        let stepped = &[
            (SLURM_ID, "62"),
            (SLURM_COUNT, "32"),
            (SLURM_MIN, "0"),
            (SLURM_STEP, "2"),
        ];
        assert_eq!(auto(stepped, None, None).unwrap(), (31, 32));
        let off_step = &[
            (SLURM_ID, "3"),
            (SLURM_COUNT, "32"),
            (SLURM_MIN, "0"),
            (SLURM_STEP, "2"),
        ];
        let e = err(auto(off_step, None, None));
        assert!(
            e.contains("SLURM_ARRAY_TASK_ID=3") && e.contains("--shards"),
            "{e}"
        );
        let no_count = &[(SLURM_ID, "3")];
        let e = err(auto(no_count, None, None));
        assert!(e.contains(SLURM_COUNT) && e.contains("--shards N"), "{e}");
    }

    #[test]
    fn slurm_with_shards_takes_the_id_as_the_shard_number() {
        // A resubmission of the failed tasks only: --array=3,17 of a 32-shard map.
        let retry = &[(SLURM_ID, "17"), (SLURM_COUNT, "2"), (SLURM_MIN, "3")];
        assert_eq!(auto(retry, Some(32), None).unwrap(), (17, 32));
        // The second of two arrays of 1000 tasks for a 2000-shard map.
        let second = &[(SLURM_ID, "999"), (SLURM_COUNT, "1000"), (SLURM_MIN, "0")];
        assert_eq!(auto(second, Some(2000), Some(1000)).unwrap(), (1999, 2000));
        let one_based = &[(SLURM_ID, "32"), (SLURM_COUNT, "32"), (SLURM_MIN, "1")];
        assert_eq!(auto(one_based, Some(32), Some(-1)).unwrap(), (31, 32));
        let e = err(auto(one_based, Some(32), None));
        assert!(
            e.contains("SLURM_ARRAY_TASK_ID=32") && e.contains("0 to 31"),
            "{e}"
        );
        let e = err(auto(one_based, None, Some(-1)));
        assert!(e.contains("--shard-offset needs --shards"), "{e}");
    }

    #[test]
    fn kubernetes_and_aws_need_the_count() {
        let k8s = &[(K8S_INDEX, "7")];
        assert_eq!(auto(k8s, Some(8), None).unwrap(), (7, 8));
        let e = err(auto(k8s, None, None));
        assert!(
            e.contains("JOB_COMPLETION_INDEX=7") && e.contains("completions"),
            "{e}"
        );
        let e = err(auto(k8s, Some(7), None));
        assert!(e.contains("not a shard of --shards 7"), "{e}");
        let aws = &[(AWS_INDEX, "0")];
        assert_eq!(auto(aws, Some(3), None).unwrap(), (0, 3));
        let e = err(auto(aws, None, None));
        assert!(
            e.contains("AWS_BATCH_JOB_ARRAY_INDEX=0") && e.contains("size"),
            "{e}"
        );
        let negative = &[(AWS_INDEX, "0")];
        let e = err(auto(negative, Some(3), Some(-1)));
        assert!(e.contains("=0 with --shard-offset -1"), "{e}");
    }

    #[test]
    fn no_engine_or_two_engines_or_garbage_are_errors_naming_the_variables() {
        let e = err(auto(&[], Some(4), None));
        for v in [SLURM_ID, K8S_INDEX, AWS_INDEX, "--shard K/N"] {
            assert!(e.contains(v), "{v} missing: {e}");
        }
        let both = &[(K8S_INDEX, "1"), (AWS_INDEX, "1")];
        let e = err(auto(both, Some(4), None));
        assert!(
            e.contains("JOB_COMPLETION_INDEX and AWS_BATCH_JOB_ARRAY_INDEX"),
            "{e}"
        );
        let garbage = &[(K8S_INDEX, "one")];
        let e = err(auto(garbage, Some(4), None));
        assert!(e.contains("JOB_COMPLETION_INDEX=\"one\""), "{e}");
        // An empty variable counts as unset.
        let empty = &[(SLURM_ID, ""), (K8S_INDEX, "2")];
        assert_eq!(auto(empty, Some(4), None).unwrap(), (2, 4));
    }

    #[test]
    fn fixed_shards_refuse_the_auto_flags() {
        let none = env_of(&[]);
        let s = resolve(&ShardArg::Fixed(1, 4), None, None, &none).unwrap();
        assert_eq!((s.k, s.n), (1, 4));
        let e = resolve(&ShardArg::Fixed(1, 4), Some(4), None, &none).unwrap_err();
        assert!(e.to_string().contains("--shard auto"), "{e}");
    }
}

#[cfg(test)]
mod examples {
    /// The example that was in the docs.
    #[test]
    fn example_of_module_docs() {
        use crate::shard::{parse_shard_arg, resolve, ShardArg};
        let env = |name: &str| match name {
            "SLURM_ARRAY_TASK_ID" => Some("5".to_string()),
            "SLURM_ARRAY_TASK_MIN" => Some("1".to_string()),
            "SLURM_ARRAY_TASK_COUNT" => Some("32".to_string()),
            _ => None,
        };
        assert_eq!(parse_shard_arg("auto"), Ok(ShardArg::Auto));
        let s = resolve(&ShardArg::Auto, None, None, &env).unwrap();
        assert_eq!((s.k, s.n), (4, 32));
    }
}
