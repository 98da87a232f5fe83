//! `cargo xtask tidy`: parity and consistency checks, also run as plain `#[test]`s
//! (`xtask/tests/tidy.rs`), so `cargo test` catches them.
//!
//! Each [`Check`] reads the tree and returns its problems, one line each, naming the file.
//! Naga validation and layout reflection are `validate`'s job; these are the
//! checks that need no shader compiler.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use crate::golden::case::{self, Case, Command};

mod golden;
mod wgsl;

pub use golden::*;
pub use wgsl::*;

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
        what: "common.wgsl's ENABLE_<PASS> constants (as composed, with the generated post_uniforms.wgsl) are exactly the registry's post passes and their enable bits",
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

/// A problem for each name of `a` not in `b` (`only_a`) and of `b` not in `a` (`only_b`).
fn unmatched(
    problems: &mut Vec<String>,
    (a, b): (&BTreeSet<String>, &BTreeSet<String>),
    only_a: impl Fn(&str) -> String,
    only_b: impl Fn(&str) -> String,
) {
    problems.extend(a.difference(b).map(|n| only_a(n)));
    problems.extend(b.difference(a).map(|n| only_b(n)));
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

/// `const ENABLE_<PASS>: u32 = <bit>u;` in `shaders/common.wgsl` as composed (with the
/// generated `post_uniforms.wgsl` it includes) for exactly the registry's post passes, with
/// their [`inkwash_math::registry::Pass::enable_bit`].
pub fn registry_enable_bits(root: &Path) -> Vec<String> {
    let src = match inkwash_gpu::shader::compose_from_dir(&root.join("shaders"), "common.wgsl") {
        Ok(c) => c.source,
        Err(e) => return vec![format!("shaders/common.wgsl: {e}")],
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
    unmatched(
        &mut problems,
        (&on_disk, &embedded),
        |f| format!("shaders/{f}: not in inkwash_gpu::shader::SHADER_FILES (crates/inkwash-gpu/src/shader.rs)"),
        |f| format!("inkwash_gpu::shader::SHADER_FILES lists {f}, which is not in shaders/"),
    );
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
    "png-compression",
    "repeat",
    "timings",
    "variant",
    "intermediate-format",
    "turntable",
    "apng",
    "gif",
    "batch",
    "gltf-scene",
    "camera",
    "verbose",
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
                    "inkwash {name}: no --{flag} for parameter {} (its `flag` in the params! table of crates/inkwash-math/src/params.rs, or a flag of crates/inkwash-engine/src/cli.rs)",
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
