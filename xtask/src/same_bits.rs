//! `cargo xtask same-bits REV [--models DIR]`: renders every scene (and optionally every model of a
//! folder) with the `illum` of a git revision and with the working tree's, and compares the EXR
//! files byte for byte.
//!
//! The revision is checked out in a `git worktree` at `target/same-bits/rev/` and built there
//! with its own target directory (`target/same-bits/rev-target/`), so the working tree's build is
//! left alone; both are kept between runs so that a second run rebuilds only what changed. The
//! working tree's binary is the ordinary `cargo build --release -p illum`, built first and
//! copied aside, so that edits made while the revision builds do not reach the run.
//!
//! Both binaries render the working tree's `scenes/*.toml` and `scenes/bench/*.toml` at their own
//! size and, with `--models DIR`, every `.gltf`, `.glb` and `.obj` under DIR at 320 x 240 in Phong
//! and in Gouraud shading, all to 32-bit float EXR under `target/same-bits/out/{rev,work}/`.

use std::path::{Path, PathBuf};
use std::process::Command;

use illum_tests::workspace_root;

const USAGE: &str = "usage: cargo xtask same-bits REV [--models DIR]";

/// Size of the model renders.
const MODEL_SIZE: (u32, u32) = (320, 240);

/// Shadings each model is rendered in (the values of `illum render --shading`).
const MODEL_SHADINGS: [&str; 2] = ["phong", "gouraud"];

/// One image both binaries render: its output name and the arguments after `illum render INPUT`.
struct Job {
    name: String,
    input: PathBuf,
    extra: Vec<String>,
}

/// What became of one job.
enum Outcome {
    Same,
    Different,
    /// Both binaries refused the input with the same message (an unsupported model, say).
    BothFailed(String),
    /// Exactly one binary failed, or both with different messages.
    Failed(String),
}

/// `cargo xtask same-bits` with its arguments (after `same-bits`).
pub fn main(args: &[String]) -> Result<(), String> {
    let (rev, models) = match args {
        [rev] => (rev.as_str(), None),
        [rev, flag, dir] if flag == "--models" => (rev.as_str(), Some(PathBuf::from(dir))),
        [flag, dir, rev] if flag == "--models" => (rev.as_str(), Some(PathBuf::from(dir))),
        _ => return Err(USAGE.to_owned()),
    };
    let root = workspace_root();
    let work_dir = root.join("target").join("same-bits");
    let sha = git(
        &root,
        &["rev-parse", "--verify", &format!("{rev}^{{commit}}")],
    )?;
    println!("same-bits: {rev} ({}) against the working tree", &sha[..12]);

    let jobs = jobs(&root, models.as_deref())?;
    // The working tree first, and its binary copied aside: edits made while the revision
    // builds do not reach this run.
    let work_exe = build_working_tree(&root, &work_dir)?;
    let rev_exe = build_revision(&root, &work_dir, &sha)?;

    let out_rev = work_dir.join("out").join("rev");
    let out_work = work_dir.join("out").join("work");
    for dir in [&out_rev, &out_work] {
        if dir.exists() {
            std::fs::remove_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        }
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }

    let width = jobs.iter().map(|j| j.name.len()).max().unwrap_or(4);
    let (mut same, mut different, mut both_failed) = (0, 0, 0);
    for job in &jobs {
        let a = out_rev.join(format!("{}.exr", job.name));
        let b = out_work.join(format!("{}.exr", job.name));
        let outcome = match (run_job(&rev_exe, job, &a), run_job(&work_exe, job, &b)) {
            (Ok(()), Ok(())) => compare(&a, &b)?,
            (Err(x), Err(y)) if x == y => Outcome::BothFailed(x),
            (Err(x), Err(y)) => Outcome::Failed(format!("revision: {x}; working tree: {y}")),
            (Err(x), Ok(())) => Outcome::Failed(format!("revision only: {x}")),
            (Ok(()), Err(y)) => Outcome::Failed(format!("working tree only: {y}")),
        };
        let status = match &outcome {
            Outcome::Same => {
                same += 1;
                "same".to_owned()
            }
            Outcome::Different => {
                different += 1;
                "DIFFERENT".to_owned()
            }
            Outcome::BothFailed(message) => {
                both_failed += 1;
                format!("fails in both: {message}")
            }
            Outcome::Failed(message) => {
                different += 1;
                format!("FAILED: {message}")
            }
        };
        println!("{:<width$}  {status}", job.name);
    }
    println!(
        "{} files: {same} identical, {different} different, {both_failed} failing in both",
        jobs.len()
    );
    if different > 0 {
        Err(format!("{different} of {} files differ", jobs.len()))
    } else {
        Ok(())
    }
}

/// The scenes of `scenes/` and `scenes/bench/`, then the models under `models` in each shading.
fn jobs(root: &Path, models: Option<&Path>) -> Result<Vec<Job>, String> {
    let mut jobs = Vec::new();
    for (dir, prefix) in [("scenes", "scene"), ("scenes/bench", "bench")] {
        for input in files_with(&root.join(dir), &["toml"], false)? {
            let stem = input.file_stem().unwrap_or_default().to_string_lossy();
            jobs.push(Job {
                name: format!("{prefix}-{stem}"),
                input,
                extra: Vec::new(),
            });
        }
    }
    if let Some(models) = models {
        let found = files_with(models, &["gltf", "glb", "obj"], true)?;
        if found.is_empty() {
            return Err(format!(
                "{}: no .gltf, .glb or .obj files",
                models.display()
            ));
        }
        for input in found {
            let relative = input.strip_prefix(models).unwrap_or(&input);
            let flat: String = relative
                .to_string_lossy()
                .chars()
                .map(|c| {
                    if c.is_ascii_alphanumeric() || c == '-' {
                        c
                    } else {
                        '_'
                    }
                })
                .collect();
            for shading in MODEL_SHADINGS {
                jobs.push(Job {
                    name: format!("model-{flat}-{shading}"),
                    input: input.clone(),
                    extra: vec![
                        "--width".to_owned(),
                        MODEL_SIZE.0.to_string(),
                        "--height".to_owned(),
                        MODEL_SIZE.1.to_string(),
                        "--shading".to_owned(),
                        shading.to_owned(),
                    ],
                });
            }
        }
    }
    Ok(jobs)
}

/// The files under `dir` (recursively if asked) whose extension is one of `extensions`, sorted.
fn files_with(dir: &Path, extensions: &[&str], recursive: bool) -> Result<Vec<PathBuf>, String> {
    let mut found = Vec::new();
    let mut pending = vec![dir.to_path_buf()];
    while let Some(current) = pending.pop() {
        let entries =
            std::fs::read_dir(&current).map_err(|e| format!("{}: {e}", current.display()))?;
        for entry in entries {
            let path = entry
                .map_err(|e| format!("{}: {e}", current.display()))?
                .path();
            if path.is_dir() {
                if recursive {
                    pending.push(path);
                }
            } else if path
                .extension()
                .and_then(|e| e.to_str())
                .is_some_and(|e| extensions.iter().any(|x| x.eq_ignore_ascii_case(e)))
            {
                found.push(path);
            }
        }
    }
    found.sort();
    Ok(found)
}

/// Checks `sha` out (detached) in `work_dir/rev` and builds its release `illum` there.
fn build_revision(root: &Path, work_dir: &Path, sha: &str) -> Result<PathBuf, String> {
    let tree = work_dir.join("rev");
    let tree_text = tree.to_string_lossy().into_owned();
    if tree.join(".git").exists() {
        git(&tree, &["checkout", "--quiet", "--force", "--detach", sha])?;
    } else {
        std::fs::create_dir_all(work_dir).map_err(|e| format!("{}: {e}", work_dir.display()))?;
        // A stale registration (the folder deleted by hand) would make `add` refuse.
        git(root, &["worktree", "prune"])?;
        git(
            root,
            &[
                "worktree", "add", "--quiet", "--force", "--detach", &tree_text, sha,
            ],
        )?;
    }
    let target = work_dir.join("rev-target");
    cargo_build(&tree, Some(&target))?;
    Ok(target.join("release").join(exe_name()))
}

/// Builds the working tree's release `illum` (its ordinary target directory) and copies it
/// to `work_dir/work-illum`.
fn build_working_tree(root: &Path, work_dir: &Path) -> Result<PathBuf, String> {
    cargo_build(root, None)?;
    let built = root.join("target").join("release").join(exe_name());
    std::fs::create_dir_all(work_dir).map_err(|e| format!("{}: {e}", work_dir.display()))?;
    let copy = work_dir.join(format!("work-{}", exe_name()));
    std::fs::copy(&built, &copy).map_err(|e| format!("{}: {e}", built.display()))?;
    Ok(copy)
}

fn cargo_build(dir: &Path, target: Option<&Path>) -> Result<(), String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_owned());
    let mut command = Command::new(&cargo);
    command
        .current_dir(dir)
        .args(["build", "--release", "--locked", "-p", "illum"]);
    if let Some(target) = target {
        command.arg("--target-dir").arg(target);
    }
    println!("building {} ...", dir.display());
    let status = command.status().map_err(|e| format!("{cargo}: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!(
            "cargo build in {} failed ({status})",
            dir.display()
        ))
    }
}

fn exe_name() -> String {
    format!("illum{}", std::env::consts::EXE_SUFFIX)
}

/// `git ARGS` in `dir`; its trimmed standard output.
fn git(dir: &Path, args: &[&str]) -> Result<String, String> {
    let output = Command::new("git")
        .current_dir(dir)
        .args(args)
        .output()
        .map_err(|e| format!("git: {e}"))?;
    if output.status.success() {
        Ok(String::from_utf8_lossy(&output.stdout).trim().to_owned())
    } else {
        Err(format!(
            "git {}: {}",
            args.join(" "),
            String::from_utf8_lossy(&output.stderr).trim()
        ))
    }
}

/// `exe render INPUT -o out EXTRA...`; the first line of its standard error if it fails.
fn run_job(exe: &Path, job: &Job, out: &Path) -> Result<(), String> {
    let output = Command::new(exe)
        .arg("render")
        .arg(&job.input)
        .arg("-o")
        .arg(out)
        .args(&job.extra)
        .output()
        .map_err(|e| format!("{}: {e}", exe.display()))?;
    if output.status.success() {
        Ok(())
    } else {
        let stderr = String::from_utf8_lossy(&output.stderr);
        Err(stderr
            .lines()
            .next()
            .unwrap_or("no message")
            .trim()
            .to_owned())
    }
}

fn compare(a: &Path, b: &Path) -> Result<Outcome, String> {
    let read = |p: &Path| std::fs::read(p).map_err(|e| format!("{}: {e}", p.display()));
    Ok(if read(a)? == read(b)? {
        Outcome::Same
    } else {
        Outcome::Different
    })
}
