//! `spanfe study STUDY --slurm DIR`: the job-array and merge scripts of a study (see
//! [`crate::slurm`]), and with `--submit` their submission.

use super::{usage_error, Args};
use crate::error::Error;
use crate::slurm::{self, Plan};
use crate::study::{self, AxisKey, Study};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The options only `--slurm` takes.
pub(crate) const OPTIONS: &[&str] = &[
    "shards",
    "task-time",
    "max-running",
    "cpus-per-task",
    "partition",
    "account",
    "time",
    "engine",
];

/// Default seconds between two saves of a task's rows: a requeued task loses at most this.
const CHECKPOINT_S: f64 = 60.0;

fn solve_error(reason: String) -> Error {
    Error::Solve(crate::error::SolveError::new(reason))
}

/// A Slurm word (partition, account): letters, digits and `_ . , -`.
fn slurm_word(args: &Args, name: &str) -> Result<Option<String>, Error> {
    match args.get(name) {
        None => Ok(None),
        Some(s)
            if !s.is_empty()
                && s.chars()
                    .all(|c| c.is_ascii_alphanumeric() || "_.,-".contains(c)) =>
        {
            Ok(Some(s.to_string()))
        }
        Some(s) => Err(usage_error(
            &format!("--{name}"),
            format!("expected letters, digits, '_', '.', ',' or '-' (got '{s}')"),
        )),
    }
}

/// An absolute form of `p` (against the current directory), without requiring it to exist.
fn absolute(p: &Path) -> Result<PathBuf, Error> {
    std::path::absolute(p)
        .map_err(|e| usage_error("", format!("cannot make {} absolute: {e}", p.display())))
}

/// Seconds to solve the first configuration's bare reference and then the configuration
/// itself, on one thread.
fn time_first_configuration(study: &Study) -> Result<(f64, f64), Error> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .map_err(|e| solve_error(format!("cannot start a thread to time the study: {e}")))?;
    pool.install(|| {
        let t0 = Instant::now();
        let refs = study::references(study, &[0])?;
        let t1 = Instant::now();
        study::run_one(study, &refs, 0)?;
        Ok(((t1 - t0).as_secs_f64(), t1.elapsed().as_secs_f64()))
    })
}

/// `spanfe study STUDY --slurm DIR [--shards N | --task-time T] ...`.
pub(crate) fn cmd_slurm(
    study_path: &Path,
    dir: &str,
    args: &Args,
    submit: bool,
) -> Result<(), Error> {
    let study = Study::from_file(study_path)?;
    let cpus = args.positive_integer("cpus-per-task")?.unwrap_or(1);
    let checkpoint_s = super::study::checkpoint_seconds(args, CHECKPOINT_S)?;
    let time = match args.get("time") {
        None => None,
        Some(t)
            if !t.is_empty()
                && t.chars()
                    .all(|c| c.is_ascii_digit() || c == ':' || c == '-') =>
        {
            Some(t.to_string())
        }
        Some(t) => {
            return Err(usage_error(
                "--time",
                format!("expected a Slurm time limit such as 30, 01:00:00 or 1-12:00 (got '{t}')"),
            ))
        }
    };
    let partition = slurm_word(args, "partition")?;
    let account = slurm_word(args, "account")?;
    let total = study.len();
    // the number of shards: given, or from the timed first configuration
    let (shards, estimate) = match (args.positive_integer("shards")?, args.get("task-time")) {
        (Some(_), Some(_)) => {
            return Err(usage_error(
                "--task-time",
                "give --shards N or --task-time T, not both",
            ))
        }
        (None, None) => {
            return Err(usage_error(
                "--slurm",
                "needs --shards N, or --task-time T to choose N from a timed configuration",
            ))
        }
        (Some(n), None) => (n, None),
        (None, Some(t)) => {
            let target = slurm::parse_duration_s(t).ok_or_else(|| {
                usage_error(
                    "--task-time",
                    format!("expected a duration such as 600, 10m, 2h or 1:30:00 (got '{t}')"),
                )
            })?;
            let (reference_s, configuration_s) = time_first_configuration(&study)?;
            let tensions = study
                .axes
                .iter()
                .find(|a| a.key == AxisKey::Tension)
                .map_or(1, |a| {
                    let mut v: Vec<u64> = a.values.iter().map(|x| x.to_bits()).collect();
                    v.sort_unstable();
                    v.dedup();
                    v.len()
                });
            let n = slurm::shards_for(total, configuration_s, tensions, reference_s, cpus, target);
            (n, Some((reference_s, configuration_s, tensions, target)))
        }
    };
    if shards > total {
        return Err(usage_error(
            "--shards",
            format!("{shards} shards for {total} configurations: some would be empty"),
        ));
    }
    let max_running = args.positive_integer("max-running")?.unwrap_or(shards);
    std::fs::create_dir_all(Path::new(dir).join("shards"))
        .and_then(|_| std::fs::create_dir_all(Path::new(dir).join("logs")))
        .map_err(|e| usage_error("--slurm", format!("cannot create {dir}: {e}")))?;
    let dir_abs = std::fs::canonicalize(dir)
        .map_err(|e| usage_error("--slurm", format!("cannot resolve {dir}: {e}")))?;
    let dir_str = dir_abs.display().to_string();
    if dir_str
        .chars()
        .any(|c| c.is_whitespace() || "%'\"\\".contains(c))
    {
        return Err(usage_error(
            "--slurm",
            format!("{dir_str}: Slurm log paths cannot hold spaces, quotes or '%': choose another directory"),
        ));
    }
    let engine = match args.get("engine") {
        Some(e) => absolute(Path::new(e))?,
        None => std::env::current_exe().map_err(|e| {
            usage_error(
                "--engine",
                format!("cannot find this executable's path ({e}): give --engine PATH"),
            )
        })?,
    };
    let output = match args.get("output") {
        Some(o) => absolute(Path::new(o))?,
        None => dir_abs.join("study.csv"),
    };
    let stem = study_path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let job_name = format!(
        "spanfe-{}",
        stem.chars()
            .map(|c| if c.is_ascii_alphanumeric() || c == '-' {
                c
            } else {
                '_'
            })
            .collect::<String>()
    );
    let plan = Plan {
        engine,
        study: absolute(study_path)?,
        dir: dir_abs.clone(),
        output,
        job_name,
        shards,
        max_running,
        cpus_per_task: cpus,
        checkpoint_s,
        partition,
        account,
        time,
    };
    let array = dir_abs.join("array.sh");
    let merge = dir_abs.join("merge.sh");
    for (p, text) in [(&array, plan.array_script()), (&merge, plan.merge_script())] {
        crate::report::write_atomic(p, text.as_bytes())
            .map_err(|e| usage_error("--slurm", format!("cannot write {}: {e}", p.display())))?;
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let _ = std::fs::set_permissions(p, std::fs::Permissions::from_mode(0o755));
        }
    }
    let mut out = format!(
        "{total} configurations in {shards} shards of at most {} ({} CPU(s) each, at most {max_running} running)\n",
        total.div_ceil(shards),
        cpus
    );
    if let Some((r, c, t, target)) = estimate {
        let per_task = t as f64 * r + total.div_ceil(shards) as f64 * c / cpus as f64;
        out.push_str(&format!(
            "estimate from the first configuration timed on one thread: {c:.3} s per configuration, {r:.3} s per bare reference ({t} tension(s)); about {per_task:.0} s per task for a target of {target:.0} s\n"
        ));
    }
    out.push_str(&format!(
        "wrote {} and {}\n",
        array.display(),
        merge.display()
    ));
    if !submit {
        out.push_str(&format!(
            "submit: jobid=$(sbatch --parsable {}) && sbatch --dependency=afterok:${{jobid%%;*}} {}\n",
            array.display(),
            merge.display()
        ));
        return super::to_stdout(out.as_bytes());
    }
    let array_id = sbatch(&[array.display().to_string()])?;
    let merge_id = sbatch(&[
        format!("--dependency=afterok:{array_id}"),
        merge.display().to_string(),
    ])?;
    out.push_str(&format!(
        "array job {array_id} ({shards} tasks)\nmerge job {merge_id} (after every task succeeded; writes {})\n",
        plan.output.display()
    ));
    super::to_stdout(out.as_bytes())
}

/// Runs `sbatch --parsable ARGS...` and returns the job id it prints.
fn sbatch(args: &[String]) -> Result<String, Error> {
    let out = std::process::Command::new("sbatch")
        .arg("--parsable")
        .args(args)
        .output()
        .map_err(|e| solve_error(format!("cannot run sbatch: {e}")))?;
    let stdout = String::from_utf8_lossy(&out.stdout);
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        return Err(solve_error(format!(
            "sbatch {} failed: {}",
            args.join(" "),
            err.trim()
        )));
    }
    // --parsable prints JOBID or JOBID;CLUSTER
    let id = stdout.trim().split(';').next().unwrap_or("").to_string();
    if id.is_empty() || !id.chars().all(|c| c.is_ascii_digit()) {
        return Err(solve_error(format!(
            "sbatch printed no job id (got '{}')",
            stdout.trim()
        )));
    }
    Ok(id)
}
