//! Slurm batch scripts for a sharded validation ([`super::shard`]): a job array with one task per shard, each
//! continuing its shard (`validate --resume DIR --shard $SLURM_ARRAY_TASK_ID/N`, so that a requeued or
//! preempted task picks up its checkpoints), and a merge job that runs when every task succeeded
//! (`sbatch --dependency=afterok:<array job>`). The scripts are pure text; [`submit`] calls `sbatch`.

use crate::error::{Error, Result};
use std::path::Path;

/// What the scripts ask of the scheduler.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SlurmSettings {
    /// Number of shards `N` (tasks `1..=N`).
    pub shards: usize,
    /// `--partition`, if any.
    pub partition: Option<String>,
    /// `--time` limit per task (`[D-]HH:MM:SS`), if any.
    pub time: Option<String>,
    /// CPUs per task (the replicas of a shard run in parallel on them).
    pub cpus_per_task: usize,
}

impl SlurmSettings {
    /// Check the values given on the command line.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] or [`Error::OutOfRange`] naming `--partition`, `--time` or
    /// `--cpus-per-task`, with the value and what is expected.
    pub fn validate(&self) -> Result<()> {
        if let Some(p) = &self.partition {
            let ok = !p.is_empty()
                && p.len() <= 128
                && p.chars()
                    .all(|c| c.is_ascii_alphanumeric() || "_.-,".contains(c));
            if !ok {
                return Err(Error::invalid(
                    "--partition",
                    format!(
                        "{p:?}: expected a Slurm partition name (letters, digits, `_ . - ,`; at most 128)"
                    ),
                ));
            }
        }
        if let Some(t) = &self.time {
            if !valid_time(t) {
                return Err(Error::invalid(
                    "--time",
                    format!(
                        "{t:?}: expected HH:MM:SS or D-HH:MM:SS (minutes and seconds below 60)"
                    ),
                ));
            }
        }
        if !(1..=1024).contains(&self.cpus_per_task) {
            return Err(Error::out_of_range(
                "--cpus-per-task",
                self.cpus_per_task as f64,
                "1 <= cpus-per-task <= 1024",
            ));
        }
        Ok(())
    }
}

/// `HH:MM:SS` or `D-HH:MM:SS`.
fn valid_time(t: &str) -> bool {
    let (days, clock) = match t.split_once('-') {
        Some((d, c)) => (Some(d), c),
        None => (None, t),
    };
    if days.is_some_and(|d| d.is_empty() || d.len() > 4 || !d.chars().all(|c| c.is_ascii_digit())) {
        return false;
    }
    let parts: Vec<&str> = clock.split(':').collect();
    parts.len() == 3
        && parts
            .iter()
            .all(|p| !p.is_empty() && p.len() <= 4 && p.chars().all(|c| c.is_ascii_digit()))
        && parts[1].len() == 2
        && parts[2].len() == 2
        && parts[1] < "60"
        && parts[2] < "60"
}

/// `path` quoted for a POSIX shell.
pub fn shell_quote(path: &Path) -> String {
    let s = path.to_string_lossy();
    format!("'{}'", s.replace('\'', "'\\''"))
}

/// `DIR/slurm/run.sbatch`: the job array. `binary` and `dir` absolute.
pub fn array_script(binary: &Path, dir: &Path, settings: &SlurmSettings) -> String {
    let n = settings.shards;
    let mut s = String::from("#!/bin/bash\n");
    s.push_str("# Written by `grancasimir validate --slurm` (docs/md-engine.md, \"Sharded runs and Slurm\"): one\n");
    s.push_str("# task per shard; a requeued or preempted task continues its shard from its checkpoints.\n");
    s.push_str("#SBATCH --job-name=gc-validate\n");
    s.push_str(&format!("#SBATCH --array=1-{n}\n"));
    s.push_str("#SBATCH --ntasks=1\n");
    s.push_str(&format!(
        "#SBATCH --cpus-per-task={}\n",
        settings.cpus_per_task
    ));
    if let Some(p) = &settings.partition {
        s.push_str(&format!("#SBATCH --partition={p}\n"));
    }
    if let Some(t) = &settings.time {
        s.push_str(&format!("#SBATCH --time={t}\n"));
    }
    s.push_str("#SBATCH --requeue\n");
    s.push_str("#SBATCH --open-mode=append\n");
    s.push_str(&format!(
        "#SBATCH --output={}/slurm/shard-%a.out\n",
        dir.to_string_lossy()
    ));
    s.push_str("set -euo pipefail\n");
    s.push_str(&format!(
        "export RAYON_NUM_THREADS=\"${{SLURM_CPUS_PER_TASK:-{}}}\"\n",
        settings.cpus_per_task
    ));
    s.push_str(
        "echo \"$(date -u '+%F %T') task $SLURM_ARRAY_TASK_ID of job ${SLURM_ARRAY_JOB_ID:-?} on $(hostname -s) \
         (restart ${SLURM_RESTART_COUNT:-0})\"\n",
    );
    s.push_str(&format!(
        "exec {} validate --resume {} --shard \"$SLURM_ARRAY_TASK_ID/{n}\"\n",
        shell_quote(binary),
        shell_quote(dir)
    ));
    s
}

/// `DIR/slurm/merge.sbatch`: the merge, submitted with `--dependency=afterok:<array job>`.
pub fn merge_script(binary: &Path, dir: &Path, settings: &SlurmSettings) -> String {
    let mut s = String::from("#!/bin/bash\n");
    s.push_str("# Written by `grancasimir validate --slurm`: merges the shards into DIR's report once every task\n");
    s.push_str("# of the array succeeded (submitted with --dependency=afterok:<array job id>).\n");
    s.push_str("#SBATCH --job-name=gc-merge\n");
    s.push_str("#SBATCH --ntasks=1\n");
    s.push_str("#SBATCH --cpus-per-task=1\n");
    if let Some(p) = &settings.partition {
        s.push_str(&format!("#SBATCH --partition={p}\n"));
    }
    s.push_str(&format!(
        "#SBATCH --output={}/slurm/merge.out\n",
        dir.to_string_lossy()
    ));
    s.push_str("set -euo pipefail\n");
    s.push_str(&format!(
        "exec {} validate --merge {}\n",
        shell_quote(binary),
        shell_quote(dir)
    ));
    s
}

/// The job id in the output of `sbatch --parsable` (`ID` or `ID;CLUSTER`).
pub fn parsable_job_id(output: &str) -> Option<u64> {
    output.trim().split(';').next()?.trim().parse().ok()
}

/// Whether `sbatch` can be run here (`sbatch --version` succeeds).
pub fn sbatch_installed() -> bool {
    std::process::Command::new("sbatch")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success())
}

/// Submit `script` with `sbatch --parsable` and the `extra` arguments; returns the job id. `by_hand`, the
/// command that submits the scripts by hand, is named in the errors.
///
/// # Errors
/// [`Error::InvalidParameter`] naming `--submit`: `sbatch` cannot be run, or it failed (its output quoted).
pub fn submit(extra: &[String], script: &Path, by_hand: &str) -> Result<u64> {
    let out = std::process::Command::new("sbatch")
        .arg("--parsable")
        .args(extra)
        .arg(script)
        .output()
        .map_err(|e| {
            Error::invalid(
                "--submit",
                format!("cannot run sbatch ({e}); is Slurm installed? The scripts are written: {by_hand}"),
            )
        })?;
    let text = String::from_utf8_lossy(&out.stdout);
    match parsable_job_id(&text) {
        Some(id) if out.status.success() => Ok(id),
        _ => Err(Error::invalid(
            "--submit",
            format!(
                "sbatch {} failed ({}): {}{}",
                script.display(),
                out.status,
                text.trim(),
                String::from_utf8_lossy(&out.stderr).trim()
            ),
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times_and_partitions_are_checked() {
        for t in ["00:10:00", "1-12:00:00", "100:00:00"] {
            assert!(valid_time(t), "{t}");
        }
        for t in [
            "10:00",
            "00:60:00",
            "1-",
            "a:00:00",
            "00:00:00\n#SBATCH",
            "",
        ] {
            assert!(!valid_time(t), "{t}");
        }
        let mut s = SlurmSettings {
            shards: 4,
            partition: Some("debug".into()),
            time: Some("00:30:00".into()),
            cpus_per_task: 2,
        };
        s.validate().unwrap();
        s.partition = Some("a b".into());
        assert!(s
            .validate()
            .unwrap_err()
            .to_string()
            .contains("--partition"));
        s.partition = None;
        s.cpus_per_task = 0;
        assert!(s
            .validate()
            .unwrap_err()
            .to_string()
            .contains("--cpus-per-task"));
        assert_eq!(parsable_job_id("42\n"), Some(42));
        assert_eq!(parsable_job_id("42;cluster\n"), Some(42));
        assert_eq!(parsable_job_id("Submitted"), None);
    }

    #[test]
    fn the_array_continues_its_shard_and_is_requeueable() {
        let s = SlurmSettings {
            shards: 4,
            partition: None,
            time: None,
            cpus_per_task: 1,
        };
        let text = array_script(Path::new("/opt/gc it's"), Path::new("/runs/a"), &s);
        assert!(text.contains("#SBATCH --array=1-4\n"), "{text}");
        assert!(text.contains("#SBATCH --requeue\n"), "{text}");
        assert!(
            text.contains(
                "exec '/opt/gc it'\\''s' validate --resume '/runs/a' --shard \"$SLURM_ARRAY_TASK_ID/4\""
            ),
            "{text}"
        );
        let merge = merge_script(Path::new("/opt/gc"), Path::new("/runs/a"), &s);
        assert!(merge.contains("validate --merge '/runs/a'"), "{merge}");
    }
}
