//! The table of bad inputs through the binary. Every row runs `illum` in a fresh scratch folder
//! and asserts: the exit code; one line on stderr that starts `illum: ` and names the file (and,
//! for a scene, the line where the fault is); no panic text; and that nothing new is left behind
//! (no output, no staging or temporary file) anywhere in the folder.

use std::ops::RangeInclusive;

use crate::support::{GOOD_SCENE, glb, gltf, listing, place_after, run, text, write_files};

/// Where the message must point.
#[derive(Clone, Debug)]
enum Names {
    /// `file:line:col` with the line in the range.
    Place(&'static str, RangeInclusive<usize>),
    /// Just the file (and whatever place it gives).
    File(&'static str),
    /// Several files must all be named (a scene and the model it loads).
    Files(&'static [&'static str]),
    /// A clap usage error: several lines of usage are fine; only the exit code and no panic.
    Usage,
}

struct Case {
    name: &'static str,
    files: Vec<(&'static str, Vec<u8>)>,
    dirs: &'static [&'static str],
    args: Vec<&'static str>,
    code: i32,
    names: Names,
}

fn scene(text: &str) -> Vec<(&'static str, Vec<u8>)> {
    vec![("scene.toml", text.as_bytes().to_vec())]
}

fn with(
    mut files: Vec<(&'static str, Vec<u8>)>,
    name: &'static str,
    bytes: &[u8],
) -> Vec<(&'static str, Vec<u8>)> {
    files.push((name, bytes.to_vec()));
    files
}

const RENDER: [&str; 4] = ["render", "scene.toml", "-o", "out/image.png"];

fn render_case(name: &'static str, toml: &str, lines: RangeInclusive<usize>) -> Case {
    Case {
        name,
        files: scene(toml),
        dirs: &[],
        args: RENDER.to_vec(),
        code: 2,
        names: Names::Place("scene.toml", lines),
    }
}

fn model_scene(model: &'static str, bytes: &[u8]) -> Vec<(&'static str, Vec<u8>)> {
    let toml = format!("[image]\nwidth = 32\nheight = 24\n[[object]]\nmesh = \"{model}\"\n");
    with(scene(&toml), model, bytes)
}

const TRIANGLE_OBJ: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";

/// The quad of [`gltf`] with its embedded buffer replaced by `uri` of `byte_length` bytes.
fn external_buffer(gltf: &str, uri: &str, byte_length: usize) -> String {
    let start = gltf.find("{\"byteLength\": 60, \"uri\": \"data:").unwrap();
    let end = start + gltf[start..].find("\"}").unwrap() + 2;
    format!(
        "{}{{\"byteLength\": {byte_length}, \"uri\": \"{uri}\"}}{}",
        &gltf[..start],
        &gltf[end..]
    )
}

#[allow(clippy::vec_init_then_push)]
fn cases() -> Vec<Case> {
    let mut c = Vec::new();
    // --- The scene file: syntax, types, unknown keys and modes (line known exactly).
    c.push(render_case("malformed TOML", "[image\nwidth = 64\n", 1..=1));
    c.push(render_case(
        "unterminated string",
        "[shading]\nmode = \"phong\n",
        2..=2,
    ));
    c.push(render_case(
        "duplicate key",
        "[image]\nwidth = 64\nwidth = 32\n",
        3..=3,
    ));
    c.push(render_case(
        "wrong type: width string",
        "[image]\nwidth = \"big\"\n",
        2..=2,
    ));
    c.push(render_case(
        "wrong type: negative width",
        "[image]\nwidth = -5\n",
        2..=2,
    ));
    c.push(render_case(
        "wrong type: eye string",
        "[camera]\neye = \"here\"\n",
        2..=2,
    ));
    c.push(render_case(
        "vector of two",
        "[image]\nbackground = [0.0, 0.0]\n",
        2..=2,
    ));
    c.push(render_case(
        "unknown table",
        "[imagee]\nwidth = 64\n",
        1..=1,
    ));
    c.push(render_case("unknown key", "[camera]\nfov = 40.0\n", 2..=2));
    c.push(render_case(
        "unknown key in object",
        "[[object]]\nmesh = \"sphere\"\ncolour = 1.0\n",
        3..=3,
    ));
    c.push(render_case(
        "unknown shading mode",
        "[shading]\nmode = \"gourad\"\n",
        2..=2,
    ));
    c.push(render_case(
        "unknown specular",
        "[shading]\nspecular = \"cook\"\n",
        2..=2,
    ));
    c.push(render_case(
        "unknown interpolation",
        "[shading]\ninterpolation = \"linear\"\n",
        2..=2,
    ));
    c.push(render_case(
        "unknown polygons",
        "[shading]\npolygons = \"quads\"\n",
        2..=2,
    ));
    c.push(render_case(
        "unknown light kind",
        "[[light]]\nkind = \"area\"\nposition = [0.0, 1.0, 0.0]\n",
        1..=2,
    ));
    c.push(render_case(
        "unknown builtin mesh",
        "[[object]]\nmesh = \"donut\"\n",
        2..=2,
    ));
    c.push(render_case(
        "unknown normals mode",
        "[[object]]\nnormals = \"bent\"\n",
        2..=2,
    ));
    // --- Values out of range.
    c.push(render_case(
        "negative kd",
        "[[object]]\nmesh = \"sphere\"\nmaterial = { kd = -0.5 }\n",
        3..=3,
    ));
    c.push(render_case(
        "negative ka in RGB",
        "[[object]]\nmaterial = { ka = [0.1, -0.2, 0.3] }\n",
        2..=2,
    ));
    c.push(render_case(
        "negative exponent",
        "[[object]]\nmaterial = { n = -1.0 }\n",
        2..=2,
    ));
    c.push(render_case(
        "nan in a vector",
        "[[object]]\ntranslate = [nan, 0.0, 0.0]\n",
        2..=2,
    ));
    c.push(render_case(
        "inf light intensity",
        "[[light]]\nkind = \"point\"\nposition = [0.0, 2.0, 0.0]\nintensity = [inf, 1.0, 1.0]\n",
        1..=4,
    ));
    c.push(render_case(
        "nan ambient",
        "[ambient]\nintensity = [0.3, nan, 0.3]\n",
        2..=2,
    ));
    c.push(render_case("width zero", "[image]\nwidth = 0\n", 1..=2));
    c.push(render_case(
        "image too large",
        "[image]\nwidth = 40000\nheight = 480\n",
        1..=3,
    ));
    c.push(render_case(
        "too many samples",
        "[image]\nwidth = 16384\nheight = 16384\nsamples = 4\n",
        1..=4,
    ));
    c.push(render_case("samples zero", "[image]\nsamples = 0\n", 1..=2));
    c.push(render_case(
        "segments too few",
        "[[object]]\nmesh = \"sphere\"\nsegments = 2\n",
        1..=3,
    ));
    c.push(render_case(
        "segments absurd",
        "[[object]]\nmesh = \"sphere\"\nsegments = 100000000\n",
        1..=3,
    ));
    c.push(render_case(
        "point light without position",
        "[[light]]\nkind = \"point\"\n",
        1..=2,
    ));
    c.push(render_case(
        "spot without cutoff",
        "[[light]]\nkind = \"spot\"\nposition = [0.0, 3.0, 0.0]\ndirection = [0.0, -1.0, 0.0]\n",
        1..=4,
    ));
    c.push(render_case(
        "directional of zero direction",
        "[[light]]\nkind = \"directional\"\ndirection = [0.0, 0.0, 0.0]\n",
        1..=3,
    ));
    // --- Cameras.
    c.push(render_case(
        "camera eye == target",
        "[camera]\neye = [1.0, 2.0, 3.0]\ntarget = [1.0, 2.0, 3.0]\n",
        1..=3,
    ));
    c.push(render_case(
        "camera up parallel",
        "[camera]\neye = [0.0, 5.0, 0.0]\ntarget = [0.0, 0.0, 0.0]\nup = [0.0, 1.0, 0.0]\n",
        1..=4,
    ));
    c.push(render_case(
        "near >= far",
        "[camera]\nnear = 10.0\nfar = 1.0\n",
        1..=3,
    ));
    c.push(render_case(
        "near negative",
        "[camera]\nnear = -1.0\n",
        1..=2,
    ));
    c.push(render_case("fov 0", "[camera]\nfov_y = 0.0\n", 1..=2));
    c.push(render_case("fov 180", "[camera]\nfov_y = 180.0\n", 1..=2));
    c.push(Case {
        name: "scene not UTF-8",
        files: vec![("scene.toml", vec![b'[', 0xff, 0xfe, b']'])],
        dirs: &[],
        args: RENDER.to_vec(),
        code: 2,
        names: Names::File("scene.toml"),
    });
    // --- Files the scene or the command names.
    c.push(Case {
        name: "missing scene",
        files: vec![],
        dirs: &[],
        args: vec!["render", "nope.toml", "-o", "out/image.png"],
        code: 1,
        names: Names::File("nope.toml"),
    });
    c.push(Case {
        name: "scene is a folder",
        files: vec![],
        dirs: &["folder.toml"],
        args: vec!["render", "folder.toml", "-o", "out/image.png"],
        code: 1,
        names: Names::File("folder.toml"),
    });
    c.push(Case {
        name: "unsupported input extension",
        files: vec![("model.stl", b"solid x\nendsolid x\n".to_vec())],
        dirs: &[],
        args: vec!["render", "model.stl", "-o", "out/image.png"],
        code: 2,
        names: Names::File("model.stl"),
    });
    c.push(Case {
        name: "missing mesh file",
        files: scene("[[object]]\nmesh = \"missing.obj\"\n"),
        dirs: &[],
        args: RENDER.to_vec(),
        code: 1,
        names: Names::Files(&["scene.toml", "missing.obj"]),
    });
    c.push(Case {
        name: "mesh is a folder",
        files: scene("[[object]]\nmesh = \"dir.obj\"\n"),
        dirs: &["dir.obj"],
        args: RENDER.to_vec(),
        code: 1,
        names: Names::Files(&["scene.toml", "dir.obj"]),
    });
    c.push(Case {
        name: "OBJ index out of range",
        files: model_scene("model.obj", format!("{TRIANGLE_OBJ}f 1 2 9\n").as_bytes()),
        dirs: &[],
        args: RENDER.to_vec(),
        code: 2,
        names: Names::Files(&["scene.toml", "model.obj"]),
    });
    c.push(Case {
        name: "OBJ index zero",
        files: with(
            vec![],
            "model.obj",
            format!("{TRIANGLE_OBJ}f 0 1 2\n").as_bytes(),
        ),
        dirs: &[],
        args: vec!["render", "model.obj", "-o", "out/image.png"],
        code: 2,
        names: Names::File("model.obj"),
    });
    c.push(Case {
        name: "OBJ negative index out of range",
        files: with(
            vec![],
            "model.obj",
            format!("{TRIANGLE_OBJ}f -1 -2 -7\n").as_bytes(),
        ),
        dirs: &[],
        args: vec!["render", "model.obj", "-o", "out/image.png"],
        code: 2,
        names: Names::File("model.obj"),
    });
    c.push(Case {
        name: "OBJ garbage number",
        files: with(
            vec![],
            "model.obj",
            b"v 0 0 zero\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
        ),
        dirs: &[],
        args: vec!["render", "model.obj", "-o", "out/image.png"],
        code: 2,
        names: Names::File("model.obj"),
    });
    c.push(Case {
        name: "empty OBJ",
        files: model_scene("empty.obj", b"# nothing\n"),
        dirs: &[],
        args: RENDER.to_vec(),
        code: 2,
        names: Names::File("scene.toml"),
    });
    c.push(Case {
        name: "empty OBJ as the input",
        files: with(vec![], "empty.obj", b""),
        dirs: &[],
        args: vec!["render", "empty.obj", "-o", "out/image.png"],
        code: 2,
        names: Names::File("empty.obj"),
    });
    let full = glb();
    c.push(Case {
        name: "truncated GLB",
        files: with(vec![], "model.glb", &full[..full.len() / 2]),
        dirs: &[],
        args: vec!["render", "model.glb", "-o", "out/image.png"],
        code: 2,
        names: Names::File("model.glb"),
    });
    c.push(Case {
        name: "GLB with bad magic",
        files: with(
            vec![],
            "model.glb",
            &[b"gLTF".as_slice(), &full[4..]].concat(),
        ),
        dirs: &[],
        args: vec!["render", "model.glb", "-o", "out/image.png"],
        code: 2,
        names: Names::File("model.glb"),
    });
    c.push(Case {
        name: "truncated GLB through a scene",
        files: model_scene("model.glb", &full[..30]),
        dirs: &[],
        args: RENDER.to_vec(),
        code: 2,
        names: Names::Files(&["scene.toml", "model.glb"]),
    });
    let good = gltf();
    c.push(Case {
        name: "bad JSON in .gltf",
        files: with(vec![], "model.gltf", &good.as_bytes()[..good.len() / 3]),
        dirs: &[],
        args: vec!["render", "model.gltf", "-o", "out/image.png"],
        code: 2,
        names: Names::File("model.gltf"),
    });
    c.push(Case {
        name: "glTF buffer shorter than its byteLength",
        files: with(
            vec![],
            "model.gltf",
            good.replace("\"byteLength\": 60,", "\"byteLength\": 6000,")
                .as_bytes(),
        ),
        dirs: &[],
        args: vec!["render", "model.gltf", "-o", "out/image.png"],
        code: 2,
        names: Names::File("model.gltf"),
    });
    c.push(Case {
        name: "glTF camera index out of range",
        files: with(vec![], "model.gltf", good.as_bytes()),
        dirs: &[],
        args: vec![
            "render",
            "model.gltf",
            "-o",
            "out/image.png",
            "--camera",
            "3",
        ],
        code: 2,
        names: Names::File("model.gltf"),
    });
    c.push(Case {
        name: "glTF camera name unknown",
        files: with(vec![], "model.gltf", good.as_bytes()),
        dirs: &[],
        args: vec![
            "render",
            "model.gltf",
            "-o",
            "out/image.png",
            "--camera",
            "back",
        ],
        code: 2,
        names: Names::File("model.gltf"),
    });
    c.push(Case {
        name: "glTF index count not a multiple of 3",
        files: with(
            vec![],
            "model.gltf",
            good.replace("\"count\": 6,", "\"count\": 5,").as_bytes(),
        ),
        dirs: &[],
        args: vec!["render", "model.gltf", "-o", "out/image.png"],
        code: 2,
        names: Names::File("model.gltf"),
    });
    c.push(Case {
        name: "glTF node that is its own child",
        files: with(
            vec![],
            "model.gltf",
            good.replace("{\"mesh\": 0}", "{\"mesh\": 0, \"children\": [0]}")
                .as_bytes(),
        ),
        dirs: &[],
        args: vec!["render", "model.gltf", "-o", "out/image.png"],
        code: 2,
        names: Names::File("model.gltf"),
    });
    c.push(Case {
        name: "glTF external buffer larger than its file",
        files: with(
            with(vec![], "model.bin", &[0u8; 60]),
            "model.gltf",
            external_buffer(&good, "model.bin", 6000).as_bytes(),
        ),
        dirs: &[],
        args: vec!["render", "model.gltf", "-o", "out/image.png"],
        code: 2,
        names: Names::File("model.gltf"),
    });
    c.push(Case {
        name: "glTF external buffer that never ends (/dev/zero)",
        files: with(
            vec![],
            "model.gltf",
            external_buffer(&good, "/dev/zero", 60).as_bytes(),
        ),
        dirs: &[],
        args: vec!["render", "model.gltf", "-o", "out/image.png"],
        code: 2,
        names: Names::Files(&["model.gltf", "/dev/zero"]),
    });
    c.push(Case {
        name: "empty OBJ named with the object's place",
        files: model_scene("empty.obj", b"# nothing\n"),
        dirs: &[],
        args: RENDER.to_vec(),
        code: 2,
        names: Names::Files(&["scene.toml:5:8:", "empty.obj"]),
    });
    c.push(Case {
        name: "OBJ of zero-area faces only",
        files: model_scene(
            "flat.obj",
            b"v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\nf 1 2 3\nf 1 1 4\n",
        ),
        dirs: &[],
        args: RENDER.to_vec(),
        code: 2,
        names: Names::Files(&["scene.toml:5:8:", "flat.obj"]),
    });
    c.push(Case {
        name: "MTL colour of two values",
        files: with(
            model_scene(
                "model.obj",
                format!("mtllib model.mtl\n{TRIANGLE_OBJ}usemtl red\nf 1 2 3\n").as_bytes(),
            ),
            "model.mtl",
            b"newmtl red\nKd 0.8 0.1\n",
        ),
        dirs: &[],
        args: RENDER.to_vec(),
        code: 2,
        names: Names::Files(&["scene.toml:5:8:", "model.mtl:2:"]),
    });
    for (name, flag, value) in [
        ("--camera on a scene", "--camera", "0"),
        ("--up on a scene", "--up", "z"),
    ] {
        c.push(Case {
            name,
            files: scene(GOOD_SCENE),
            dirs: &[],
            args: vec!["render", "scene.toml", "-o", "out/image.png", flag, value],
            code: 2,
            names: Names::File("scene.toml"),
        });
    }
    // --- Outputs: rejected before anything is rendered.
    for (name, out, dirs) in [
        ("output folder missing", "missing/image.png", &[][..]),
        (
            "output path is a folder",
            "out/folder.png",
            &["out/folder.png"][..],
        ),
        ("unsupported extension", "out/image.bmp", &[][..]),
        ("no extension", "out/image", &[][..]),
    ] {
        c.push(Case {
            name,
            files: scene(GOOD_SCENE),
            dirs,
            args: vec!["render", "scene.toml", "-o", out],
            code: 2,
            names: Names::File(out),
        });
    }
    c.push(Case {
        name: "second output bad, first fine",
        files: scene(GOOD_SCENE),
        dirs: &[],
        args: vec![
            "render",
            "scene.toml",
            "-o",
            "out/a.png",
            "-o",
            "out/b.tiff",
        ],
        code: 2,
        names: Names::File("out/b.tiff"),
    });
    c.push(Case {
        name: "image too large by flags",
        files: scene(GOOD_SCENE),
        dirs: &[],
        args: vec![
            "render",
            "scene.toml",
            "-o",
            "out/a.png",
            "--width",
            "30000",
            "--height",
            "30000",
        ],
        code: 2,
        names: Names::File("scene.toml"),
    });
    // --- info and bench report the same errors.
    c.push(Case {
        name: "info on a bad scene",
        files: scene("[shading]\nmode = \"gourad\"\n"),
        dirs: &[],
        args: vec!["info", "scene.toml"],
        code: 2,
        names: Names::Place("scene.toml", 2..=2),
    });
    c.push(Case {
        name: "info on a missing file",
        files: vec![],
        dirs: &[],
        args: vec!["info", "nope.obj"],
        code: 1,
        names: Names::File("nope.obj"),
    });
    c.push(Case {
        name: "bench on a bad scene",
        files: scene("[camera]\nfov_y = \"wide\"\n"),
        dirs: &[],
        args: vec!["bench", "scene.toml", "--frames", "2"],
        code: 2,
        names: Names::Place("scene.toml", 2..=2),
    });
    // --- Usage errors (clap).
    for (name, args) in [
        ("no output", &["render", "scene.toml"][..]),
        (
            "unknown shading flag value",
            &[
                "render",
                "scene.toml",
                "-o",
                "out/a.png",
                "--shading",
                "gourad",
            ],
        ),
        (
            "width zero flag",
            &["render", "scene.toml", "-o", "out/a.png", "--width", "0"],
        ),
        (
            "width too large flag",
            &[
                "render",
                "scene.toml",
                "-o",
                "out/a.png",
                "--width",
                "40000",
            ],
        ),
        (
            "threads zero",
            &["render", "scene.toml", "-o", "out/a.png", "--threads", "0"],
        ),
        (
            "exposure nan",
            &[
                "render",
                "scene.toml",
                "-o",
                "out/a.png",
                "--exposure",
                "nan",
            ],
        ),
        (
            "unknown flag",
            &["render", "scene.toml", "-o", "out/a.png", "--colour"],
        ),
        ("frames zero", &["bench", "scene.toml", "--frames", "0"]),
        ("no subcommand", &[]),
    ] {
        c.push(Case {
            name,
            files: scene(GOOD_SCENE),
            dirs: &[],
            args: args.to_vec(),
            code: 2,
            names: Names::Usage,
        });
    }
    c
}

fn check(case: &Case) -> Result<(), String> {
    check_with(case, |_| {})
}

/// [`check`] with `setup` run on the scratch folder once the files are written.
fn check_with(case: &Case, setup: impl FnOnce(&std::path::Path)) -> Result<(), String> {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path();
    std::fs::create_dir(root.join("out")).unwrap();
    write_files(root, &case.files);
    for d in case.dirs {
        std::fs::create_dir_all(root.join(d)).unwrap();
    }
    setup(root);
    let before = listing(root);
    let output = run(root, &case.args);
    let stderr = text(&output.stderr);
    let stdout = text(&output.stdout);
    let mut problems = Vec::new();
    if output.status.code() != Some(case.code) {
        problems.push(format!(
            "exit {:?}, expected {}",
            output.status.code(),
            case.code
        ));
    }
    for bad in ["panicked", "RUST_BACKTRACE", "stack backtrace"] {
        if stderr.contains(bad) {
            problems.push(format!("stderr contains {bad:?}"));
        }
    }
    if !stdout.is_empty() {
        problems.push(format!("stdout not empty: {stdout:?}"));
    }
    let after = listing(root);
    let left: Vec<_> = after.difference(&before).collect();
    if !left.is_empty() {
        problems.push(format!("left behind: {left:?}"));
    }
    let lines: Vec<&str> = stderr.lines().collect();
    let named = |file: &str| stderr.contains(file);
    match &case.names {
        Names::Usage => {}
        names => {
            if lines.len() != 1 || !lines[0].starts_with("illum: ") {
                problems.push("stderr is not one line starting with \"illum: \"".to_owned());
            }
            match names {
                Names::Place(file, range) => match place_after(&stderr, file) {
                    Some((line, col)) if range.contains(&line) && col >= 1 => {}
                    other => problems.push(format!(
                        "no {file}:LINE:COL with LINE in {range:?} (found {other:?})"
                    )),
                },
                Names::File(file) => {
                    if !named(file) {
                        problems.push(format!("does not name {file}"));
                    }
                }
                Names::Files(files) => {
                    for file in *files {
                        if !named(file) {
                            problems.push(format!("does not name {file}"));
                        }
                    }
                }
                Names::Usage => unreachable!(),
            }
        }
    }
    if problems.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "{}: {}\n    stderr: {}",
            case.name,
            problems.join("; "),
            stderr.trim_end().replace('\n', "\n            ")
        ))
    }
}

#[test]
fn bad_inputs_fail_cleanly() {
    let cases = cases();
    assert!(cases.len() >= 40, "{} cases", cases.len());
    let failures: Vec<String> = cases.iter().filter_map(|c| check(c).err()).collect();
    assert!(
        failures.is_empty(),
        "{} of {} bad-input cases failed:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
}

/// Inputs that exist but cannot be read. Permission bits do not stop root (the tests may run as
/// root), so a symbolic link that points at itself stands for an unreadable file: opening it
/// fails with ELOOP ("too many levels of symbolic links"), an I/O error like EACCES. When not
/// root, a file with mode 000 is checked too.
#[cfg(unix)]
#[test]
fn unreadable_inputs_fail_cleanly() {
    use std::os::unix::fs::{PermissionsExt, symlink};
    let cases = [
        (
            Case {
                name: "scene is an unreadable file (symlink loop)",
                files: vec![],
                dirs: &[],
                args: vec!["render", "loop.toml", "-o", "out/image.png"],
                code: 1,
                names: Names::File("loop.toml"),
            },
            "loop.toml",
        ),
        (
            Case {
                name: "mesh is an unreadable file (symlink loop)",
                files: scene("[[object]]\nmesh = \"loop.obj\"\n"),
                dirs: &[],
                args: RENDER.to_vec(),
                code: 1,
                names: Names::Files(&["scene.toml:2:8:", "loop.obj"]),
            },
            "loop.obj",
        ),
    ];
    let mut failures: Vec<String> = cases
        .iter()
        .filter_map(|(case, link)| {
            check_with(case, |root| {
                symlink(root.join(link), root.join(link)).unwrap();
            })
            .err()
        })
        .collect();
    // Mode 000 only stops a user without CAP_DAC_OVERRIDE: probe whether it bites here.
    let probe = tempfile::tempdir().unwrap();
    let file = probe.path().join("probe");
    std::fs::write(&file, b"x").unwrap();
    std::fs::set_permissions(&file, std::fs::Permissions::from_mode(0o000)).unwrap();
    if std::fs::read(&file).is_err() {
        let case = Case {
            name: "scene with mode 000",
            files: scene(GOOD_SCENE),
            dirs: &[],
            args: RENDER.to_vec(),
            code: 1,
            names: Names::File("scene.toml"),
        };
        let chmod = |root: &std::path::Path| {
            let p = root.join("scene.toml");
            std::fs::set_permissions(p, std::fs::Permissions::from_mode(0o000)).unwrap();
        };
        failures.extend(check_with(&case, chmod).err());
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
