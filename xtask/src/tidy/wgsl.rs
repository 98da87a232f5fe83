//! The WGSL checks: no function defined twice, and each function with a Rust twin in a file
//! named for the twin's module.

use super::*;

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
