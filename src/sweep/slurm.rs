//! `nhsim sweep ... --emit-slurm N`: a Slurm job array that makes the N shards of the sweep,
//! and a merge job that starts when all of them succeeded.
//!
//! Written into `DIR/slurm/`: `shards.sbatch` (`#SBATCH --array=0-(N-1)`; task K runs
//! `nhsim sweep ... --shard K/N --out DIR/shards/K --resume --threads $SLURM_CPUS_PER_TASK`,
//! so a requeued task continues where it stopped), `merge.sbatch` (`nhsim sweep-merge
//! DIR/shards/0 ... --out DIR`), and `submit.sh`, which submits the array and then the merge
//! with `--dependency=afterok:<array>`. Paths are absolute; every argument is single-quoted.
//! Slurm's default `MaxArraySize` is 1001 (tasks 0..1000): ask the cluster's admins for more.

use std::path::{Path, PathBuf};

use super::SweepError;
use crate::output::atomic::write_file;
use crate::output::OutputError;

/// Most shards an emitted array may have.
pub const MAX_SHARDS: usize = 10_000;

/// What the scripts run.
#[derive(Debug, Clone)]
pub struct SlurmJob {
    /// The nhsim binary (absolute).
    pub nhsim: PathBuf,
    /// The sweep's arguments after `sweep` (scene, `--set`, `--duration`, `--vary`, `--runs`,
    /// `--seed`, `--success`), without `--out`, `--shard`, `--threads` or `--resume`.
    pub args: Vec<String>,
    /// Number of shards.
    pub shards: usize,
    /// The sweep directory (absolute): shards in `shards/K`, the merge in the directory itself.
    pub dir: PathBuf,
    /// Threads per shard: `#SBATCH --cpus-per-task` (`None`: Slurm's default, one).
    pub threads: Option<usize>,
    /// Extra `#SBATCH` options, one per line (`--partition=debug`, `--time=01:00:00`).
    pub sbatch: Vec<String>,
}

/// `s` single-quoted for bash.
pub fn quote(s: &str) -> String {
    format!("'{}'", s.replace('\'', "'\\''"))
}

fn quote_path(p: &Path) -> String {
    quote(&p.display().to_string())
}

impl SlurmJob {
    /// Checks the shard count and options.
    pub fn check(&self) -> Result<(), SweepError> {
        if self.shards == 0 || self.shards > MAX_SHARDS {
            return Err(SweepError::arg(
                "--emit-slurm",
                &self.shards.to_string(),
                format!("expected 1..={MAX_SHARDS} shards"),
            ));
        }
        if let Some(bad) = self.sbatch.iter().find(|o| !o.starts_with('-') || o.contains('\n')) {
            return Err(SweepError::arg("--sbatch", bad, "expected one sbatch option, e.g. --partition=debug"));
        }
        Ok(())
    }

    /// The shard directory of task `k`.
    pub fn shard_dir(&self, k: usize) -> PathBuf {
        self.dir.join("shards").join(k.to_string())
    }

    fn directives(&self, name: &str, log: &str) -> String {
        let mut s = format!(
            "#SBATCH --job-name={name}\n#SBATCH --output={}\n",
            self.dir.join("slurm/logs").join(log).display()
        );
        for o in &self.sbatch {
            s += &format!("#SBATCH {o}\n");
        }
        s
    }

    /// The array job's script.
    pub fn shards_script(&self) -> String {
        let n = self.shards;
        let mut s = String::from("#!/bin/bash\n");
        s += &format!("#SBATCH --array=0-{}\n", n - 1);
        if let Some(t) = self.threads {
            s += &format!("#SBATCH --cpus-per-task={t}\n");
        }
        s += &self.directives("nhsim-sweep", "shard-%a.out");
        s += &format!(
            "# The {n} shards of an nhsim sweep, one array task each (written by nhsim sweep --emit-slurm).\n"
        );
        s += "set -euo pipefail\n";
        s += &format!("exec {} sweep", quote_path(&self.nhsim));
        for a in &self.args {
            s += &format!(" {}", quote(a));
        }
        s += &format!(
            " --shard \"${{SLURM_ARRAY_TASK_ID}}/{n}\" --out {}/\"${{SLURM_ARRAY_TASK_ID}}\" --resume --threads \"${{SLURM_CPUS_PER_TASK:-1}}\"\n",
            quote_path(&self.dir.join("shards"))
        );
        s
    }

    /// The merge job's script.
    pub fn merge_script(&self) -> String {
        let mut s = String::from("#!/bin/bash\n");
        s += &self.directives("nhsim-merge", "merge.out");
        s += "# Merges the shards of an nhsim sweep into the whole sweep's files (written by nhsim sweep --emit-slurm).\n";
        s += "set -euo pipefail\n";
        s += &format!("exec {} sweep-merge", quote_path(&self.nhsim));
        for k in 0..self.shards {
            s += &format!(" {}", quote_path(&self.shard_dir(k)));
        }
        s += &format!(" --out {}\n", quote_path(&self.dir));
        s
    }

    /// The submitting script.
    pub fn submit_script(&self) -> String {
        let slurm = self.dir.join("slurm");
        format!(
            "#!/bin/bash\n\
             # Submits the shards of an nhsim sweep as a job array and the merge as a job that starts\n\
             # when every shard succeeded; prints the two job ids (written by nhsim sweep --emit-slurm).\n\
             set -euo pipefail\n\
             array=$(sbatch --parsable {shards})\n\
             array=${{array%%;*}}\n\
             merge=$(sbatch --parsable --dependency=afterok:\"$array\" {merge})\n\
             merge=${{merge%%;*}}\n\
             echo \"$array $merge\"\n",
            shards = quote_path(&slurm.join("shards.sbatch")),
            merge = quote_path(&slurm.join("merge.sbatch")),
        )
    }

    /// Writes the three scripts (and the log directory Slurm writes into); their paths.
    pub fn write(&self) -> Result<Vec<PathBuf>, SweepError> {
        self.check()?;
        let slurm = self.dir.join("slurm");
        let logs = slurm.join("logs");
        std::fs::create_dir_all(&logs).map_err(|source| OutputError::CreateDir { path: logs.clone(), source })?;
        let files = [
            (slurm.join("shards.sbatch"), self.shards_script()),
            (slurm.join("merge.sbatch"), self.merge_script()),
            (slurm.join("submit.sh"), self.submit_script()),
        ];
        let mut written = Vec::new();
        for (path, text) in files {
            write_file(&path, text.as_bytes())?;
            #[cfg(unix)]
            {
                use std::os::unix::fs::PermissionsExt;
                let _ = std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755));
            }
            written.push(path);
        }
        Ok(written)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn job() -> SlurmJob {
        SlurmJob {
            nhsim: "/opt/nhsim".into(),
            args: vec![
                "ch4_smooth".into(),
                "--vary".into(),
                "initial_state.1=-1:1:3".into(),
                "--set".into(),
                "title=it's".into(),
            ],
            shards: 4,
            dir: "/data/sweep".into(),
            threads: Some(2),
            sbatch: vec!["--partition=debug".into()],
        }
    }

    #[test]
    fn the_array_runs_every_shard_and_the_merge_takes_them_all() {
        let j = job();
        let s = j.shards_script();
        assert!(s.contains("#SBATCH --array=0-3\n"), "{s}");
        assert!(s.contains("#SBATCH --cpus-per-task=2\n#SBATCH --job-name=nhsim-sweep\n"), "{s}");
        assert!(s.contains("#SBATCH --partition=debug\n"), "{s}");
        assert!(s.contains("exec '/opt/nhsim' sweep 'ch4_smooth' '--vary' 'initial_state.1=-1:1:3' '--set' 'title=it'\\''s' --shard \"${SLURM_ARRAY_TASK_ID}/4\" --out '/data/sweep/shards'/\"${SLURM_ARRAY_TASK_ID}\" --resume"), "{s}");
        let m = j.merge_script();
        assert!(m.contains("sweep-merge '/data/sweep/shards/0' '/data/sweep/shards/1' '/data/sweep/shards/2' '/data/sweep/shards/3' --out '/data/sweep'\n"), "{m}");
        let sub = j.submit_script();
        assert!(sub.contains("--dependency=afterok:\"$array\" '/data/sweep/slurm/merge.sbatch'"), "{sub}");
        let mut bad = job();
        bad.shards = 0;
        assert!(bad.check().is_err());
        bad.shards = 2;
        bad.sbatch = vec!["partition=x".into()];
        assert!(bad.check().unwrap_err().to_string().starts_with("--sbatch partition=x:"));
    }
}
