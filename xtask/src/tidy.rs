//! `cargo xtask tidy`: parity and consistency checks, also run as plain `#[test]`s
//! (`xtask/tests/tidy.rs`), so `cargo test` catches them.
//!
//! Each [`Check`] reads the tree and returns its problems, one line each, naming the file.
//! Naga validation and layout reflection are `validate`'s job; these are the
//! checks that need no shader compiler.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use crate::golden::case::{self, Case, Command};

/// One tidy check.
pub struct Check {
    /// Its name, as `cargo xtask tidy` prints it.
    pub name: &'static str,
    /// What it enforces, one line.
    pub what: &'static str,
    /// Runs it on the tree at `root`: the problems found, one line each.
    pub run: fn(&Path) -> Vec<String>,
}

/// Every check, in the order `cargo xtask tidy` runs them.
pub const CHECKS: &[Check] = &[
    Check {
        name: "pass-parity",
        what: "every pass in inkwash_math::PASSES has shaders/<pass>.wgsl, crates/inkwash-math/src/<pass>.rs and a golden case that exercises it",
        run: pass_parity,
    },
    Check {
        name: "registry-enable-bits",
        what: "common.wgsl's ENABLE_<PASS> constants are exactly the registry's post passes and their enable bits",
        run: registry_enable_bits,
    },
    Check {
        name: "registry-gpu-lists",
        what: "inkwash_gpu's embedded SHADER_FILES are exactly shaders/*.wgsl, and LAYOUTS has a layout for every registered pass",
        run: registry_gpu_lists,
    },
    Check {
        name: "wgsl-duplicate-fn",
        what: "no WGSL function (other than entry points) is defined in more than one shaders/*.wgsl",
        run: wgsl_duplicate_fns,
    },
    Check {
        name: "wgsl-twins",
        what: "every WGSL fn with a Rust twin of the same name in inkwash-math sits in a WGSL file named like the twin's module (<module>.wgsl or <module>.lib.wgsl)",
        run: wgsl_twins,
    },
    Check {
        name: "param-flags",
        what: "the render, stylize and view flags and the parameter table (inkwash_math::params::PARAMS) match one to one",
        run: param_flags,
    },
    Check {
        name: "golden-pairs",
        what: "every goldens/*.png has a .toml and vice versa, every case loads, every stylize input exists",
        run: golden_pairs,
    },
    Check {
        name: "golden-passes",
        what: "each case's `passes` list equals the passes its parameters exercise",
        run: golden_passes,
    },
    Check {
        name: "golden-tolerance-comments",
        what: "every [tolerance] line in goldens/*.toml has a comment `# <device>: <why>`",
        run: golden_tolerance_comments,
    },
    Check {
        name: "golden-inputs",
        what: "goldens/inputs/*.png are exactly what their generator (xtask golden::inputs) makes",
        run: golden_inputs,
    },
    Check {
        name: "readme-ci-command",
        what: "the README's test command (the block after \"Run all tests:\") is .ci/run's last command",
        run: readme_ci_command,
    },
];

/// The problems of the check called `name` (panics on an unknown name: a typo in a test).
pub fn check(root: &Path, name: &str) -> Vec<String> {
    let c = CHECKS
        .iter()
        .find(|c| c.name == name)
        .unwrap_or_else(|| panic!("no tidy check named {name:?}"));
    (c.run)(root)
}

/// Runs every check: `(name, problems)` in order.
pub fn run_all(root: &Path) -> Vec<(&'static str, Vec<String>)> {
    CHECKS.iter().map(|c| (c.name, (c.run)(root))).collect()
}

fn rel(root: &Path, path: &Path) -> String {
    path.strip_prefix(root).unwrap_or(path).display().to_string()
}

fn sorted_files(dir: &Path, ext: &str) -> Vec<std::path::PathBuf> {
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .map(|rd| {
            rd.filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.is_file() && p.extension().is_some_and(|e| e == ext))
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

/// Every pass has its shader, its CPU mirror and a golden that exercises it.
pub fn pass_parity(root: &Path) -> Vec<String> {
    let mut problems = Vec::new();
    let cases = case::load_all(&root.join("goldens"));
    let mut exercised: BTreeMap<&str, Vec<String>> = BTreeMap::new();
    match &cases {
        Ok(cases) => {
            for c in cases {
                for p in c.exercised_passes() {
                    exercised.entry(p).or_default().push(c.name.clone());
                }
            }
        }
        Err(e) => problems.push(format!("goldens: {e:#}")),
    }
    for pass in inkwash_math::PASSES {
        let shader = root.join("shaders").join(format!("{pass}.wgsl"));
        if !shader.is_file() {
            problems.push(format!("pass {pass}: no shader {}", rel(root, &shader)));
        }
        let mirror = root.join("crates/inkwash-math/src").join(format!("{pass}.rs"));
        if !mirror.is_file() {
            problems.push(format!("pass {pass}: no CPU mirror {}", rel(root, &mirror)));
        }
        if cases.is_ok() && !exercised.contains_key(pass) {
            problems.push(format!(
                "pass {pass}: no golden case exercises it (give a goldens/*.toml parameters that make {pass} not the identity)"
            ));
        }
    }
    problems
}

/// `const ENABLE_<PASS>: u32 = <bit>u;` in `shaders/common.wgsl` for exactly the registry's
/// post passes, with their [`inkwash_math::registry::Pass::enable_bit`].
pub fn registry_enable_bits(root: &Path) -> Vec<String> {
    let path = root.join("shaders/common.wgsl");
    let Ok(src) = std::fs::read_to_string(&path) else {
        return vec![format!("{}: cannot read", rel(root, &path))];
    };
    let src = strip_wgsl_comments(&src);
    let mut found: BTreeMap<String, u32> = BTreeMap::new();
    let mut problems = Vec::new();
    for line in src.lines() {
        let Some(rest) = line.trim().strip_prefix("const ENABLE_") else {
            continue;
        };
        let parsed = rest.split_once(':').and_then(|(name, v)| {
            let v = v.split_once('=')?.1.trim().trim_end_matches(';').trim_end_matches('u');
            Some((name.trim().to_ascii_lowercase(), v.trim().parse::<u32>().ok()?))
        });
        match parsed {
            Some((name, bit)) => {
                found.insert(name, bit);
            }
            None => problems.push(format!("shaders/common.wgsl: cannot parse `{}`", line.trim())),
        }
    }
    for pass in inkwash_math::registry::post_passes() {
        match found.remove(pass.name) {
            Some(bit) if bit == pass.enable_bit => {}
            Some(bit) => problems.push(format!(
                "shaders/common.wgsl: ENABLE_{} = {bit}, the registry says {}",
                pass.name.to_ascii_uppercase(),
                pass.enable_bit
            )),
            None => problems.push(format!(
                "shaders/common.wgsl: no `const ENABLE_{}: u32 = {}u;` for registered pass {}",
                pass.name.to_ascii_uppercase(),
                pass.enable_bit,
                pass.name
            )),
        }
    }
    for name in found.keys() {
        problems.push(format!(
            "shaders/common.wgsl: ENABLE_{} names no registered post pass",
            name.to_ascii_uppercase()
        ));
    }
    problems
}

/// The embedded shader list is the directory, and every registered pass has a layout.
pub fn registry_gpu_lists(root: &Path) -> Vec<String> {
    let mut problems = Vec::new();
    let on_disk: BTreeSet<String> = sorted_files(&root.join("shaders"), "wgsl")
        .iter()
        .filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
        .collect();
    let embedded: BTreeSet<String> = inkwash_gpu::shader::SHADER_FILES
        .iter()
        .map(|f| f.name.to_string())
        .collect();
    for f in on_disk.difference(&embedded) {
        problems.push(format!(
            "shaders/{f}: not in inkwash_gpu::shader::SHADER_FILES (crates/inkwash-gpu/src/shader.rs)"
        ));
    }
    for f in embedded.difference(&on_disk) {
        problems.push(format!(
            "inkwash_gpu::shader::SHADER_FILES lists {f}, which is not in shaders/"
        ));
    }
    for pass in inkwash_math::registry::PASSES {
        if !inkwash_gpu::passes::LAYOUTS.iter().any(|l| l.name == pass.name) {
            problems.push(format!(
                "pass {}: no layout in inkwash_gpu::passes::LAYOUTS (crates/inkwash-gpu/src/passes/mod.rs)",
                pass.name
            ));
        }
    }
    problems
}

/// Blanks `//` and (nested) `/* */` comments, keeping newlines so line numbers hold.
pub fn strip_wgsl_comments(src: &str) -> String {
    let b = src.as_bytes();
    let mut out = String::with_capacity(src.len());
    let mut i = 0;
    let mut depth = 0usize;
    while i < b.len() {
        if depth == 0 && b[i..].starts_with(b"//") {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if b[i..].starts_with(b"/*") {
            depth += 1;
            out.push_str("  ");
            i += 2;
        } else if depth > 0 && b[i..].starts_with(b"*/") {
            depth -= 1;
            out.push_str("  ");
            i += 2;
        } else {
            let ch = src[i..].chars().next().unwrap_or(' ');
            if depth > 0 && ch != '\n' {
                out.push(' ');
            } else {
                out.push(ch);
            }
            i += ch.len_utf8();
        }
    }
    out
}

/// The functions a WGSL source defines, as `(name, line, is_entry_point)`.
pub fn wgsl_functions(src: &str) -> Vec<(String, usize, bool)> {
    let code = strip_wgsl_comments(src);
    let is_ident = |c: char| c.is_ascii_alphanumeric() || c == '_';
    let mut fns = Vec::new();
    let mut item_start = 0; // where the current item's attributes start
    let chars: Vec<(usize, char)> = code.char_indices().collect();
    let mut k = 0;
    while k < chars.len() {
        let (pos, c) = chars[k];
        if c == ';' || c == '}' {
            item_start = pos + 1;
        }
        let starts_word = k == 0 || !is_ident(chars[k - 1].1);
        if starts_word && code[pos..].starts_with("fn") && code[pos + 2..].starts_with(|c: char| c.is_whitespace()) {
            let rest = code[pos + 2..].trim_start();
            let name: String = rest.chars().take_while(|&c| is_ident(c)).collect();
            if !name.is_empty() {
                let attrs = &code[item_start..pos];
                let entry = ["@vertex", "@fragment", "@compute"].iter().any(|a| attrs.contains(a));
                let line = code[..pos].matches('\n').count() + 1;
                fns.push((name, line, entry));
            }
        }
        k += 1;
    }
    fns
}

/// No function is defined in two WGSL files (shared code belongs in `common.wgsl`).
/// Entry points are per module and exempt.
pub fn wgsl_duplicate_fns(root: &Path) -> Vec<String> {
    let mut defs: BTreeMap<String, Vec<String>> = BTreeMap::new();
    let mut problems = Vec::new();
    let files = sorted_files(&root.join("shaders"), "wgsl");
    if files.is_empty() {
        problems.push("shaders/: no .wgsl files".to_string());
    }
    for path in files {
        let src = match std::fs::read_to_string(&path) {
            Ok(s) => s,
            Err(e) => {
                problems.push(format!("{}: {e}", rel(root, &path)));
                continue;
            }
        };
        for (name, line, entry) in wgsl_functions(&src) {
            if !entry {
                defs.entry(name)
                    .or_default()
                    .push(format!("{}:{line}", rel(root, &path)));
            }
        }
    }
    for (name, places) in defs {
        let files: BTreeSet<&str> = places
            .iter()
            .map(|p| p.rsplit_once(':').map_or(p.as_str(), |(f, _)| f))
            .collect();
        if files.len() > 1 {
            problems.push(format!(
                "WGSL fn {name} is defined in {} files: {} (move it to shaders/common.wgsl)",
                files.len(),
                places.join(", ")
            ));
        }
    }
    problems
}

/// The `inkwash-math` modules whose functions' WGSL twins live in a file of another name:
/// the scalar and image helpers of `float` and `image` are in `common.wgsl`, the
/// rasteriser's vertex stage (`raster`) is in `geometry.wgsl`.
const TWIN_FILE_ALIASES: &[(&str, &str)] = &[("float", "common"), ("image", "common"), ("raster", "geometry")];

/// The module a WGSL file is named for: its name up to the first `.` (`edge.lib.wgsl` and
/// `edge.wgsl` are both `edge`).
fn wgsl_module(file: &str) -> &str {
    file.split('.').next().unwrap_or(file)
}

/// Every function defined in `crates/inkwash-math/src` (any `fn name`, methods included), with
/// the modules that define it (`raster/setup.rs` is module `raster`).
fn rust_functions(root: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let src = root.join("crates/inkwash-math/src");
    let mut out: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    let mut files: Vec<(String, std::path::PathBuf)> = sorted_files(&src, "rs")
        .into_iter()
        .map(|p| (String::new(), p))
        .collect();
    if let Ok(rd) = std::fs::read_dir(&src) {
        for dir in rd.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.is_dir()) {
            let module = dir
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            files.extend(sorted_files(&dir, "rs").into_iter().map(|p| (module.clone(), p)));
        }
    }
    for (module, path) in files {
        let module = if module.is_empty() {
            path.file_stem()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default()
        } else {
            module
        };
        let Ok(text) = std::fs::read_to_string(&path) else {
            continue;
        };
        for line in text.lines() {
            let t = line.trim_start();
            let t = t
                .strip_prefix("pub(crate) ")
                .or_else(|| t.strip_prefix("pub "))
                .unwrap_or(t);
            let t = t.strip_prefix("const ").unwrap_or(t);
            if let Some(rest) = t.strip_prefix("fn ") {
                let name: String = rest
                    .chars()
                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                    .collect();
                out.entry(name).or_default().insert(module.clone());
            }
        }
    }
    out
}

/// Each WGSL function with a Rust twin sits in a file named for one of the twin's modules.
pub fn wgsl_twins(root: &Path) -> Vec<String> {
    let rust = rust_functions(root);
    let mut problems = Vec::new();
    for path in sorted_files(&root.join("shaders"), "wgsl") {
        let Ok(src) = std::fs::read_to_string(&path) else {
            continue;
        };
        let file = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let module = wgsl_module(&file);
        for (name, line, entry) in wgsl_functions(&src) {
            let Some(modules) = rust.get(&name).filter(|_| !entry) else {
                continue;
            };
            let ok = modules.iter().any(|m| {
                let m = TWIN_FILE_ALIASES
                    .iter()
                    .find(|(r, _)| r == m)
                    .map_or(m.as_str(), |(_, w)| w);
                m == module
            });
            if !ok {
                let homes: Vec<String> = modules.iter().map(|m| format!("{m}.rs")).collect();
                problems.push(format!(
                    "shaders/{file}:{line}: fn {name} mirrors inkwash-math's {}, so it belongs in shaders/{}.lib.wgsl (or {}.wgsl)",
                    homes.join(" / "),
                    modules.iter().next().map_or("?", |m| m.as_str()),
                    modules.iter().next().map_or("?", |m| m.as_str()),
                ));
            }
        }
    }
    problems
}

/// The flags of `render`, `stylize` and `view` that set no parameter of the table.
const NON_PARAMETER_FLAGS: &[&str] = &[
    "preset",
    "paper-texture",
    "turbulence-texture",
    "paper-normal",
    "out",
    "width",
    "height",
    "backend",
    "dump-passes",
    "format",
    "repeat",
    "timings",
    "variant",
    "intermediate-format",
    "turntable",
    "apng",
    "gif",
    "batch",
    "watch-shaders",
    "exit-after-frames",
    "screenshot",
    "screenshot-window",
    "help",
    "version",
];

/// Every parameter of the table is a flag (`_` as `-`) of each painting command, and every
/// flag is a parameter or one of [`NON_PARAMETER_FLAGS`].
pub fn param_flags(_root: &Path) -> Vec<String> {
    use clap::CommandFactory;
    let cli = inkwash_engine::cli::Cli::command();
    let mut problems = Vec::new();
    for name in ["render", "stylize", "view"] {
        let Some(cmd) = cli.find_subcommand(name) else {
            problems.push(format!("inkwash has no `{name}` subcommand"));
            continue;
        };
        let flags: BTreeSet<String> = cmd
            .get_arguments()
            .filter_map(|a| a.get_long().map(String::from))
            .collect();
        for p in inkwash_math::params::PARAMS {
            let flag = p.name.replace('_', "-");
            if !flags.contains(&flag) {
                problems.push(format!(
                    "inkwash {name}: no --{flag} for parameter {} (crates/inkwash-engine/src/cli.rs)",
                    p.name
                ));
            }
        }
        for flag in &flags {
            let param = flag.replace('-', "_");
            if inkwash_math::params::ParamKey::from_name(&param).is_none()
                && !NON_PARAMETER_FLAGS.contains(&flag.as_str())
            {
                problems.push(format!(
                    "inkwash {name}: --{flag} is neither a parameter of inkwash_math::params::PARAMS nor a listed non-parameter flag"
                ));
            }
        }
    }
    problems
}

/// PNGs and TOMLs in `goldens/` come in pairs; every case loads; every input exists.
pub fn golden_pairs(root: &Path) -> Vec<String> {
    let dir = root.join("goldens");
    let mut problems = Vec::new();
    let stems = |ext: &str| -> BTreeSet<String> {
        sorted_files(&dir, ext)
            .iter()
            .filter_map(|p| p.file_stem().and_then(|s| s.to_str()).map(String::from))
            .collect()
    };
    let (pngs, tomls) = (stems("png"), stems("toml"));
    for name in pngs.difference(&tomls) {
        problems.push(format!(
            "goldens/{name}.png has no goldens/{name}.toml (a golden without a case: delete it)"
        ));
    }
    for name in tomls.difference(&pngs) {
        problems.push(format!(
            "goldens/{name}.toml has no goldens/{name}.png (run `cargo xtask golden --bless --filter {name}`)"
        ));
    }
    for path in sorted_files(&dir, "toml") {
        match Case::load(&path) {
            Ok(c) => {
                if let Some(input) = &c.input {
                    if !input.is_file() {
                        problems.push(format!(
                            "{}: input {} does not exist",
                            rel(root, &path),
                            rel(root, input)
                        ));
                    }
                }
                if let Some(spec) = c.scene.as_deref().and_then(|s| s.strip_prefix("models/")) {
                    let model = crate::paths::shared_models().join(spec);
                    if !model.is_file() {
                        problems.push(format!(
                            "{}: shared model {} does not exist",
                            rel(root, &path),
                            model.display()
                        ));
                    }
                }
            }
            Err(e) => problems.push(format!("{e:#}")),
        }
    }
    problems
}

/// Each case declares the passes it exercises, and the declaration is what its parameters do.
pub fn golden_passes(root: &Path) -> Vec<String> {
    let mut problems = Vec::new();
    for path in sorted_files(&root.join("goldens"), "toml") {
        let Ok(c) = Case::load(&path) else { continue }; // golden-pairs reports it
        let computed: Vec<&str> = c.exercised_passes();
        let declared: BTreeSet<&str> = c.declared_passes.iter().map(String::as_str).collect();
        let actual: BTreeSet<&str> = computed.iter().copied().collect();
        if declared != actual || declared.len() != c.declared_passes.len() {
            problems.push(format!(
                "{}: passes = {:?}, but its parameters exercise {:?}",
                rel(root, &path),
                c.declared_passes,
                computed
            ));
        }
        for p in &c.declared_passes {
            if !inkwash_math::PASSES.contains(&p.as_str()) {
                problems.push(format!(
                    "{}: unknown pass {p:?} (passes: {})",
                    rel(root, &path),
                    inkwash_math::PASSES.join(", ")
                ));
            }
        }
        if c.command == Command::Stylize && c.declared_passes.iter().any(|p| p == "geometry") {
            problems.push(format!("{}: a stylize case cannot exercise geometry", rel(root, &path)));
        }
    }
    problems
}

/// The problems of one case file's `[tolerance]` comments.
pub fn tolerance_comment_problems(file: &str, text: &str) -> Vec<String> {
    let mut problems = Vec::new();
    let mut table = String::new();
    for (i, raw) in text.lines().enumerate() {
        let line = raw.trim();
        let n = i + 1;
        if line.starts_with('[') {
            table = line
                .trim_start_matches('[')
                .split(']')
                .next()
                .unwrap_or("")
                .trim()
                .to_string();
            continue;
        }
        if table.is_empty() && line.starts_with("tolerance") && line.contains('{') {
            problems.push(format!(
                "{file}:{n}: write [tolerance] as a table, one commented line per bound"
            ));
            continue;
        }
        if table != "tolerance" || line.is_empty() || line.starts_with('#') {
            continue;
        }
        let (key, comment) = match line.split_once('#') {
            Some((kv, c)) => (kv.split('=').next().unwrap_or("").trim(), c.trim()),
            None => (line.split('=').next().unwrap_or("").trim(), ""),
        };
        let device = comment.split_once(':').map(|(d, why)| (d.trim(), why.trim()));
        match device {
            Some((d, why)) if !d.is_empty() && !why.is_empty() => {}
            _ => problems.push(format!(
                "{file}:{n}: tolerance `{key}` needs a comment naming the device that bounds it: `# <device>: <why>`"
            )),
        }
    }
    problems
}

/// Every tolerance line carries `# <device>: <why>`.
pub fn golden_tolerance_comments(root: &Path) -> Vec<String> {
    let mut problems = Vec::new();
    for path in sorted_files(&root.join("goldens"), "toml") {
        match std::fs::read_to_string(&path) {
            Ok(text) => problems.extend(tolerance_comment_problems(&rel(root, &path), &text)),
            Err(e) => problems.push(format!("{}: {e}", rel(root, &path))),
        }
    }
    problems
}

/// The committed stylize inputs are reproducible from their generator.
pub fn golden_inputs(root: &Path) -> Vec<String> {
    let dir = root.join("goldens").join("inputs");
    let mut problems = Vec::new();
    for (name, generate) in crate::golden::inputs::INPUTS {
        let path = dir.join(name);
        match image::open(&path) {
            Ok(img) => {
                if img.into_rgb8() != generate() {
                    problems.push(format!(
                        "{}: differs from its generator (xtask/src/golden/inputs.rs); regenerate it with `cargo xtask golden --regen-inputs` and rebless the cases that use it",
                        rel(root, &path)
                    ));
                }
            }
            Err(e) => problems.push(format!(
                "{}: {e} (run `cargo xtask golden --regen-inputs`)",
                rel(root, &path)
            )),
        }
    }
    for path in sorted_files(&dir, "png") {
        let name = path.file_name().and_then(|s| s.to_str()).unwrap_or("");
        if !crate::golden::inputs::INPUTS.iter().any(|(n, _)| *n == name) {
            problems.push(format!(
                "{}: no generator in xtask/src/golden/inputs.rs makes it",
                rel(root, &path)
            ));
        }
    }
    problems
}

/// The command in the README's fenced block after `Run all tests:`.
pub fn readme_test_command(readme: &str) -> Option<String> {
    let mut lines = readme
        .lines()
        .skip_while(|l| !l.trim().starts_with("Run all tests:"))
        .skip(1);
    lines.by_ref().find(|l| l.trim_start().starts_with("```"))?;
    let block: Vec<&str> = lines
        .take_while(|l| !l.trim_start().starts_with("```"))
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect();
    (!block.is_empty()).then(|| block.join("\n"))
}

/// The last command of a shell script: its last line that is neither blank nor a comment.
pub fn script_last_command(script: &str) -> Option<String> {
    script
        .lines()
        .map(str::trim)
        .rfind(|l| !l.is_empty() && !l.starts_with('#'))
        .map(String::from)
}

/// README's test command is what CI runs.
pub fn readme_ci_command(root: &Path) -> Vec<String> {
    let read = |p: &str| std::fs::read_to_string(root.join(p)).map_err(|e| format!("{p}: {e}"));
    let (readme, ci) = match (read("README.md"), read(".ci/run")) {
        (Ok(r), Ok(c)) => (r, c),
        (r, c) => return [r.err(), c.err()].into_iter().flatten().collect(),
    };
    let Some(readme_cmd) = readme_test_command(&readme) else {
        return vec!["README.md: no fenced block after \"Run all tests:\"".into()];
    };
    let Some(ci_cmd) = script_last_command(&ci) else {
        return vec![".ci/run: no command".into()];
    };
    if readme_cmd != ci_cmd {
        return vec![format!(
            "README.md's test command `{readme_cmd}` is not .ci/run's last command `{ci_cmd}`"
        )];
    }
    Vec::new()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_functions_and_entry_points_ignoring_comments() {
        let src = "// fn commented(\n/* fn blocked() { /* nested */ } */\nfn helper(x: f32) -> f32 { return x; }\n\
                   @fragment\nfn fs_main(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> { return p; }\n\
                   struct S { a: f32 };\n@compute @workgroup_size(8)\nfn cs() {}\nfn confn() {}\n";
        let fns = wgsl_functions(src);
        assert_eq!(
            fns,
            vec![
                ("helper".into(), 3, false),
                ("fs_main".into(), 5, true),
                ("cs".into(), 8, true),
                ("confn".into(), 9, false)
            ]
        );
    }

    #[test]
    fn tolerance_lines_need_device_comments() {
        let text = "command = \"render\" # not checked\n[tolerance]\n# a heading comment\nflip_mean = 0.0 # CPU reference: exact\n\
                    flip_p99 = 0.0\nmax_abs = 0 # no device\nmean_abs = 0.0 #: nothing\n[other]\nx = 1\n";
        let p = tolerance_comment_problems("g.toml", text);
        assert_eq!(p.len(), 3, "{p:#?}");
        assert!(p[0].starts_with("g.toml:5: tolerance `flip_p99`"));
        assert!(p[1].starts_with("g.toml:6: tolerance `max_abs`"));
        assert!(p[2].starts_with("g.toml:7: tolerance `mean_abs`"));
    }

    #[test]
    fn readme_and_script_commands_are_parsed() {
        let readme = "Intro\n```sh\ncargo run\n```\nRun all tests:\n\n```sh\ncargo test --workspace\n```\n";
        assert_eq!(readme_test_command(readme).as_deref(), Some("cargo test --workspace"));
        assert_eq!(readme_test_command("no such heading"), None);
        let script =
            "#!/bin/bash\nset -e\n# The README's test command:\ncargo test --workspace\n\n# trailing comment\n";
        assert_eq!(script_last_command(script).as_deref(), Some("cargo test --workspace"));
    }
}
