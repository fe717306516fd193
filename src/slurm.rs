//! Slurm job arrays for parameter studies: the two `sbatch` scripts that
//! `spanfe study STUDY --slurm DIR` writes.
//!
//! - `DIR/array.sh`: a job array of N tasks (`--array=0-(N−1)%K`, at most K running at
//!   once); task i runs shard i + 1 of N with `--resume --output DIR/shards/shard-(i+1)-of-N.csv`
//!   and `--threads` equal to its CPUs, saving its finished rows every `--checkpoint`
//!   seconds, so a task that is requeued (`--requeue`, pre-emption, `scontrol requeue`)
//!   continues where its last save stopped instead of starting again;
//! - `DIR/merge.sh`: `spanfe study merge` of the N shard files into the study's CSV, to be
//!   submitted with `--dependency=afterok:ARRAY_JOB` so it runs once every task succeeded;
//!   the merge refuses shards from another study or engine version, and missing or
//!   duplicated configurations.
//!
//! Logs go to `DIR/logs/shard-I.log` (array index I) and `DIR/logs/merge.log`, appended to
//! across requeues. Every path in the scripts is absolute, so they run from any directory.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// What a job array needs to know.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The engine binary the tasks run (absolute path).
    pub engine: PathBuf,
    /// The study file (absolute path).
    pub study: PathBuf,
    /// The directory of the scripts, shards and logs (absolute path).
    pub dir: PathBuf,
    /// The merged CSV the merge job writes (absolute path).
    pub output: PathBuf,
    /// Slurm job name of the array (the merge job appends `-merge`).
    pub job_name: String,
    /// Number of shards N (array tasks).
    pub shards: usize,
    /// Most tasks running at once (the `%K` of `--array`).
    pub max_running: usize,
    /// CPUs per task, and the threads each task's study runs on.
    pub cpus_per_task: usize,
    /// Seconds between two saves of a task's finished rows.
    pub checkpoint_s: f64,
    /// Slurm partition, if not the cluster's default.
    pub partition: Option<String>,
    /// Slurm account to charge, if not the user's default.
    pub account: Option<String>,
    /// Time limit of each task, in a Slurm format (`MM`, `HH:MM:SS`, `D-HH:MM`, ...).
    pub time: Option<String>,
}

/// `s` quoted for a POSIX shell: inside single quotes, each `'` written as `'\''`.
pub fn quote(s: &str) -> String {
    format!("'{}'", s.replace('\'', r"'\''"))
}

fn path_str(p: &Path) -> String {
    p.display().to_string()
}

impl Plan {
    /// The CSV file of shard `k` (1-based) of the plan's N.
    pub fn shard_path(&self, k: usize) -> PathBuf {
        self.dir
            .join("shards")
            .join(format!("shard-{k}-of-{}.csv", self.shards))
    }

    fn common_directives(&self, s: &mut String) {
        let _ = writeln!(s, "#SBATCH --ntasks=1");
        let _ = writeln!(s, "#SBATCH --cpus-per-task={}", self.cpus_per_task);
        if let Some(t) = &self.time {
            let _ = writeln!(s, "#SBATCH --time={t}");
        }
        if let Some(p) = &self.partition {
            let _ = writeln!(s, "#SBATCH --partition={p}");
        }
        if let Some(a) = &self.account {
            let _ = writeln!(s, "#SBATCH --account={a}");
        }
        let _ = writeln!(s, "#SBATCH --open-mode=append");
    }

    /// The job-array script (`DIR/array.sh`).
    pub fn array_script(&self) -> String {
        let n = self.shards;
        let mut s = String::from("#!/bin/bash\n");
        let _ = writeln!(
            s,
            "# Parameter study {} as a Slurm job array, written by spanfe {} (study --slurm).",
            path_str(&self.study),
            env!("CARGO_PKG_VERSION")
        );
        let _ = writeln!(
            s,
            "# Task i computes shard i+1 of {n}, saving its finished rows every {} s; a \
             requeued task resumes them.",
            self.checkpoint_s
        );
        let _ = writeln!(
            s,
            "# Submit it, then merge.sh once every task has succeeded:\n#   jobid=$(sbatch --parsable {}) && sbatch --dependency=afterok:${{jobid%%;*}} {}",
            path_str(&self.dir.join("array.sh")),
            path_str(&self.dir.join("merge.sh"))
        );
        let _ = writeln!(s, "#SBATCH --job-name={}", self.job_name);
        let _ = writeln!(s, "#SBATCH --array=0-{}%{}", n - 1, self.max_running);
        self.common_directives(&mut s);
        let _ = writeln!(
            s,
            "#SBATCH --output={}",
            path_str(&self.dir.join("logs").join("shard-%a.log"))
        );
        let _ = writeln!(s, "#SBATCH --requeue");
        let _ = writeln!(s, "set -euo pipefail");
        let _ = writeln!(s, "shard=$((SLURM_ARRAY_TASK_ID + 1))");
        let shards = path_str(&self.dir.join("shards"));
        let _ = writeln!(
            s,
            "exec {} study {} \\\n    --shard \"$shard/{n}\" --threads {} --checkpoint {} --resume \\\n    --output {}/shard-\"$shard\"-of-{n}.csv",
            quote(&path_str(&self.engine)),
            quote(&path_str(&self.study)),
            self.cpus_per_task,
            self.checkpoint_s,
            quote(&shards),
        );
        s
    }

    /// The merge script (`DIR/merge.sh`).
    pub fn merge_script(&self) -> String {
        let n = self.shards;
        let mut s = String::from("#!/bin/bash\n");
        let _ = writeln!(
            s,
            "# Merges the {n} shards of {} into one CSV (spanfe study merge refuses missing,\n# duplicated or foreign shards). Submit with --dependency=afterok: on array.sh's job.",
            path_str(&self.study)
        );
        let _ = writeln!(s, "#SBATCH --job-name={}-merge", self.job_name);
        // the merge is a single-threaded read and write
        let one = Plan {
            cpus_per_task: 1,
            ..self.clone()
        };
        one.common_directives(&mut s);
        let _ = writeln!(
            s,
            "#SBATCH --output={}",
            path_str(&self.dir.join("logs").join("merge.log"))
        );
        let _ = writeln!(s, "set -euo pipefail");
        let _ = writeln!(
            s,
            "exec {} study merge {}/shard-*-of-{n}.csv \\\n    --output {}",
            quote(&path_str(&self.engine)),
            quote(&path_str(&self.dir.join("shards"))),
            quote(&path_str(&self.output)),
        );
        s
    }
}

/// Number of shards that keeps each task near `target_s` seconds, from measured costs: a
/// task solves `references` bare references of `reference_s` seconds each, then its share
/// of the `configurations`, `configuration_s` seconds each on one thread, spread over
/// `cpus` threads (taken as perfect scaling). Between 1 and `configurations`; all of them
/// when the references alone exceed the target.
pub fn shards_for(
    configurations: usize,
    configuration_s: f64,
    references: usize,
    reference_s: f64,
    cpus: usize,
    target_s: f64,
) -> usize {
    let budget = target_s - references as f64 * reference_s;
    if budget <= 0.0 {
        return configurations.max(1);
    }
    let work = configurations as f64 * configuration_s / cpus.max(1) as f64;
    let n = (work / budget).ceil();
    if n.is_finite() {
        (n as usize).clamp(1, configurations.max(1))
    } else {
        configurations.max(1)
    }
}

/// Seconds of a duration written `90`, `90s`, `15m`, `2h` or `H:MM:SS`; `None` if it is
/// none of these or not positive.
pub fn parse_duration_s(s: &str) -> Option<f64> {
    let s = s.trim();
    let x = if s.contains(':') {
        let parts: Vec<f64> = s
            .split(':')
            .map(|p| p.parse::<u32>().ok().map(f64::from))
            .collect::<Option<_>>()?;
        if parts.len() > 3 {
            return None;
        }
        parts.iter().fold(0.0, |acc, p| acc * 60.0 + p)
    } else {
        let (num, unit) = match s.char_indices().last()? {
            (i, 's') => (&s[..i], 1.0),
            (i, 'm') => (&s[..i], 60.0),
            (i, 'h') => (&s[..i], 3600.0),
            _ => (s, 1.0),
        };
        num.parse::<f64>().ok()? * unit
    };
    (x.is_finite() && x > 0.0).then_some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan() -> Plan {
        Plan {
            engine: "/opt/spanfe/bin/spanfe".into(),
            study: "/home/a/it's a study.toml".into(),
            dir: "/scratch/run".into(),
            output: "/scratch/run/study.csv".into(),
            job_name: "masses".into(),
            shards: 4,
            max_running: 2,
            cpus_per_task: 3,
            checkpoint_s: 30.0,
            partition: Some("short".into()),
            account: None,
            time: Some("00:20:00".into()),
        }
    }

    #[test]
    fn array_script_runs_one_resumable_shard_per_task() {
        let s = plan().array_script();
        assert!(s.starts_with("#!/bin/bash\n"));
        for line in [
            "#SBATCH --array=0-3%2",
            "#SBATCH --cpus-per-task=3",
            "#SBATCH --time=00:20:00",
            "#SBATCH --partition=short",
            "#SBATCH --requeue",
            "#SBATCH --output=/scratch/run/logs/shard-%a.log",
        ] {
            assert!(s.lines().any(|l| l == line), "{line} missing:\n{s}");
        }
        assert!(!s.contains("--account"));
        assert!(s.contains("--shard \"$shard/4\" --threads 3 --checkpoint 30 --resume"));
        assert!(s.contains("'/home/a/it'\\''s a study.toml'"), "{s}");
        // every directive precedes the first command, as sbatch requires
        let first_cmd = s.lines().position(|l| l.starts_with("set ")).unwrap();
        let lines: Vec<&str> = s.lines().collect();
        let last_directive = lines
            .iter()
            .rposition(|l| l.starts_with("#SBATCH"))
            .unwrap();
        assert!(last_directive < first_cmd);
    }

    #[test]
    fn merge_script_merges_the_shards_of_this_plan() {
        let s = plan().merge_script();
        assert!(s.contains("study merge '/scratch/run/shards'/shard-*-of-4.csv"));
        assert!(s.contains("--output '/scratch/run/study.csv'"));
        assert!(s.lines().any(|l| l == "#SBATCH --cpus-per-task=1"));
        assert!(s.lines().any(|l| l == "#SBATCH --job-name=masses-merge"));
    }

    #[test]
    fn shard_count_meets_the_target_time() {
        // 1000 configurations of 2 s on 4 CPUs = 500 s of work; 60 s tasks after 10 s
        // of references each: ⌈500 / 50⌉ = 10 shards
        assert_eq!(shards_for(1000, 2.0, 1, 10.0, 4, 60.0), 10);
        let n = shards_for(1000, 2.0, 1, 10.0, 4, 60.0);
        let per_task = 10.0 + (1000.0 / n as f64) * 2.0 / 4.0;
        assert!(per_task <= 60.0);
        let more = n - 1;
        assert!(10.0 + (1000.0 / more as f64) * 2.0 / 4.0 > 60.0);
        // bounds: never more shards than configurations, never fewer than one
        assert_eq!(shards_for(3, 100.0, 1, 0.0, 1, 1.0), 3);
        assert_eq!(shards_for(3, 0.001, 1, 0.0, 1, 3600.0), 1);
        assert_eq!(shards_for(8, 1.0, 1, 100.0, 1, 60.0), 8);
    }

    #[test]
    fn durations() {
        assert_eq!(parse_duration_s("90"), Some(90.0));
        assert_eq!(parse_duration_s("90s"), Some(90.0));
        assert_eq!(parse_duration_s("15m"), Some(900.0));
        assert_eq!(parse_duration_s("2h"), Some(7200.0));
        assert_eq!(parse_duration_s("1:02:03"), Some(3723.0));
        assert_eq!(parse_duration_s("10:00"), Some(600.0));
        for bad in ["", "0", "-5m", "x", "1:2:3:4", "1:-2", "infs"] {
            assert_eq!(parse_duration_s(bad), None, "{bad}");
        }
    }
}
