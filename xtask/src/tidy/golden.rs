//! The golden checks: pairs, exercised passes, tolerance comments, generated inputs.

use super::*;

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
    unmatched(
        &mut problems,
        (&pngs, &tomls),
        |name| format!("goldens/{name}.png has no goldens/{name}.toml (a golden without a case: delete it)"),
        |name| {
            format!("goldens/{name}.toml has no goldens/{name}.png (run `cargo xtask golden --bless --filter {name}`)")
        },
    );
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

/// The problems of one case or device file's tolerance comments: its `[tolerance]` and, in a
/// device file, each `[case."NAME"]` table.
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
        let bounds = table == "tolerance" || table.starts_with("case.");
        if !bounds || line.is_empty() || line.starts_with('#') {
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

/// Every tolerance line, of the cases and of the measured devices (`goldens/devices/`),
/// carries `# <device>: <why>`.
pub fn golden_tolerance_comments(root: &Path) -> Vec<String> {
    let mut problems = Vec::new();
    let goldens = root.join("goldens");
    let devices = goldens.join(crate::golden::devices::DIR);
    for path in sorted_files(&goldens, "toml")
        .into_iter()
        .chain(sorted_files(&devices, "toml"))
    {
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
