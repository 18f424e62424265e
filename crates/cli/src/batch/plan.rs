//! `illum batch plan`: the manifest of every scene and model under some folders.

use std::fs;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use clap::ValueEnum;

use crate::batch::args::PlanArgs;
use crate::batch::manifest::{Item, ItemArgs};
use crate::error::CliError;

/// Side of a thumbnail when `--width` / `--height` are not given.
pub const DEFAULT_SIDE: u32 = 512;

/// The extensions planned, compared without case.
const EXTENSIONS: [&str; 4] = ["gltf", "glb", "obj", "toml"];

/// Writes the manifest of `a.dirs` on stdout, one item a line.
pub fn plan(a: &PlanArgs) -> Result<(), CliError> {
    let items = items(a)?;
    let mut text = String::new();
    for item in &items {
        // Serialising plain strings, numbers and booleans cannot fail.
        text.push_str(&serde_json::to_string(item).unwrap_or_default());
        text.push('\n');
    }
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())
        .and_then(|()| out.flush())
        .map_err(|source| CliError::Io {
            path: PathBuf::from("<stdout>"),
            source,
        })
}

/// The items of `a.dirs`: sorted byte-wise by relative path (prefixed with the folder's name
/// when several folders are given), symbolic links not followed.
pub fn items(a: &PlanArgs) -> Result<Vec<Item>, CliError> {
    let several = a.dirs.len() > 1;
    let mut found: Vec<(String, PathBuf)> = Vec::new();
    for dir in &a.dirs {
        if !fs::symlink_metadata(dir).is_ok_and(|m| m.is_dir()) {
            return Err(CliError::Usage(format!(
                "{}: not a folder (symbolic links are not followed)",
                dir.display()
            )));
        }
        let prefix = if several {
            let name = dir.file_name().and_then(|n| n.to_str()).ok_or_else(|| {
                CliError::Usage(format!(
                    "{}: several folders are prefixed with their names, and this one has none",
                    dir.display()
                ))
            })?;
            format!("{name}/")
        } else {
            String::new()
        };
        let mut files = Vec::new();
        walk(dir, &mut files)?;
        for file in files {
            let rel = relative_name(dir, &file)?;
            found.push((format!("{prefix}{rel}"), file));
        }
    }
    found.sort_by(|a, b| a.0.as_bytes().cmp(b.0.as_bytes()));
    if let Some(w) = found.windows(2).find(|w| w[0].0 == w[1].0) {
        return Err(CliError::Usage(format!(
            "{} and {}: the same id {:?} (two folders of the same name)",
            w[0].1.display(),
            w[1].1.display(),
            w[0].0
        )));
    }
    Ok(found
        .into_iter()
        .map(|(id, input)| {
            let args = item_args(a, is_scene(&input));
            let outputs = outputs(&id, a.views, a.format.extension());
            Item {
                id,
                input,
                outputs,
                args,
            }
        })
        .collect())
}

/// Every file with a planned extension under `dir`; links are neither followed nor listed.
fn walk(dir: &Path, files: &mut Vec<PathBuf>) -> Result<(), CliError> {
    let io = |source| CliError::Io {
        path: dir.to_path_buf(),
        source,
    };
    for entry in fs::read_dir(dir).map_err(io)? {
        let entry = entry.map_err(io)?;
        let kind = entry.file_type().map_err(io)?;
        let path = entry.path();
        if kind.is_dir() {
            walk(&path, files)?;
        } else if kind.is_file() && has_planned_extension(&path) {
            files.push(path);
        }
    }
    Ok(())
}

fn has_planned_extension(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| EXTENSIONS.iter().any(|x| e.eq_ignore_ascii_case(x)))
}

fn is_scene(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("toml"))
}

/// `file`'s path below `dir` with `/` between the parts; it must be UTF-8 to go into JSON.
fn relative_name(dir: &Path, file: &Path) -> Result<String, CliError> {
    let rel = file.strip_prefix(dir).unwrap_or(file);
    let parts: Option<Vec<&str>> = rel.iter().map(|p| p.to_str()).collect();
    parts.map(|p| p.join("/")).ok_or_else(|| {
        CliError::Usage(format!(
            "{}: the name is not valid UTF-8, which a JSON manifest cannot hold",
            file.display()
        ))
    })
}

/// `ID.EXT` for one view, `ID.000.EXT`, `ID.001.EXT`, ... for several (at least three digits).
#[must_use]
pub fn outputs(id: &str, views: u32, ext: &str) -> Vec<String> {
    if views == 1 {
        return vec![format!("{id}.{ext}")];
    }
    let digits = (views - 1).to_string().len().max(3);
    (0..views)
        .map(|k| format!("{id}.{k:0digits$}.{ext}"))
        .collect()
}

/// The flags of `a` as a manifest's `args`; `--camera` and `--up` only for model files.
fn item_args(a: &PlanArgs, scene: bool) -> ItemArgs {
    fn name<T: ValueEnum>(v: Option<T>) -> Option<String> {
        v.and_then(|v| v.to_possible_value().map(|p| p.get_name().to_owned()))
    }
    let f = &a.frame;
    ItemArgs {
        width: f.width.unwrap_or(DEFAULT_SIDE),
        height: f.height.unwrap_or(DEFAULT_SIDE),
        views: a.views,
        samples: f.samples,
        shading: name(f.shading),
        specular: name(f.specular),
        interpolation: name(f.interpolation),
        method: name(f.method),
        spp: f.spp,
        exposure: a.exposure,
        tone_map: name(Some(a.tone_map)).unwrap_or_else(|| "clamp".to_owned()),
        alpha: a.alpha,
        half: a.half,
        camera: if scene { None } else { a.model.camera.clone() },
        up: if scene { None } else { name(a.model.up) },
    }
}

#[cfg(test)]
mod tests {
    use clap::Parser;

    use super::*;
    use crate::args::{Cli, Command};
    use crate::batch::args::BatchCommand;

    fn plan_args(args: &[&str]) -> PlanArgs {
        let mut all = vec!["illum", "batch", "plan"];
        all.extend_from_slice(args);
        let Command::Batch(b) = Cli::try_parse_from(all).unwrap().command else {
            panic!("not batch")
        };
        let Some(BatchCommand::Plan(p)) = b.command else {
            panic!("not plan")
        };
        p
    }

    #[test]
    fn output_names() {
        assert_eq!(outputs("a/b.glb", 1, "png"), ["a/b.glb.png"]);
        assert_eq!(
            outputs("m.obj", 3, "exr"),
            ["m.obj.000.exr", "m.obj.001.exr", "m.obj.002.exr"]
        );
        assert_eq!(outputs("m.obj", 1001, "png")[1000], "m.obj.1000.png");
        assert_eq!(outputs("m.obj", 1001, "png")[7], "m.obj.0007.png");
    }

    #[test]
    fn finds_sorts_and_skips() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        fs::create_dir_all(d.join("B/deep")).unwrap();
        fs::create_dir_all(d.join("a")).unwrap();
        for f in [
            "z.obj",
            "a/x.GLB",
            "B/deep/s.toml",
            "B/y.gltf",
            "notes.txt",
            "a/x.bin",
        ] {
            fs::write(d.join(f), b"").unwrap();
        }
        #[cfg(unix)]
        {
            std::os::unix::fs::symlink(d.join("z.obj"), d.join("link.obj")).unwrap();
            std::os::unix::fs::symlink(d.join("a"), d.join("linked-dir")).unwrap();
        }
        let root = d.to_str().unwrap();
        let found = items(&plan_args(&[root, "--views", "2", "--up", "z"])).unwrap();
        let ids: Vec<&str> = found.iter().map(|i| i.id.as_str()).collect();
        // Byte-wise: upper case before lower case; no links, no other extensions.
        assert_eq!(ids, ["B/deep/s.toml", "B/y.gltf", "a/x.GLB", "z.obj"]);
        assert_eq!(found[1].input, d.join("B/y.gltf"));
        assert_eq!(found[1].outputs, ["B/y.gltf.000.png", "B/y.gltf.001.png"]);
        assert_eq!((found[1].args.width, found[1].args.height), (512, 512));
        // --up applies to models, not to the scene.
        assert_eq!(found[0].args.up, None);
        assert_eq!(found[1].args.up.as_deref(), Some("z"));

        let one = d.join("a");
        let two = d.join("B");
        let both = items(&plan_args(&[
            one.to_str().unwrap(),
            two.to_str().unwrap(),
            "--format",
            "exr",
        ]))
        .unwrap();
        let ids: Vec<&str> = both.iter().map(|i| i.id.as_str()).collect();
        assert_eq!(ids, ["B/deep/s.toml", "B/y.gltf", "a/x.GLB"]);
        assert_eq!(both[2].outputs, ["a/x.GLB.exr"]);

        let e = items(&plan_args(&[d.join("z.obj").to_str().unwrap()])).unwrap_err();
        assert!(e.to_string().contains("not a folder"), "{e}");
    }
}
