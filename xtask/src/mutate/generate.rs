//! The mutant generators: a small WGSL tokenizer (comments skipped) and the operators' edits
//! of each token ([`mutants_of`]), over every file of a directory ([`mutants`]).

use std::path::Path;

use anyhow::{Context, Result};

use super::{Mutant, Operator};

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Ident(String),
    Num(String),
    Punct(String),
}

/// Tokens of WGSL with their byte offsets; comments skipped.
fn tokens(src: &str) -> Vec<(usize, usize, Tok)> {
    let b = src.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        if b[i..].starts_with(b"//") {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if b[i..].starts_with(b"/*") {
            let mut depth = 0;
            while i < b.len() {
                if b[i..].starts_with(b"/*") {
                    depth += 1;
                    i += 2;
                } else if b[i..].starts_with(b"*/") {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
        } else if c.is_ascii_whitespace() {
            i += 1;
        } else if c.is_ascii_alphabetic() || c == b'_' {
            let s = i;
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
                i += 1;
            }
            out.push((s, i, Tok::Ident(src[s..i].to_string())));
        } else if c.is_ascii_digit() || (c == b'.' && i + 1 < b.len() && b[i + 1].is_ascii_digit()) {
            let s = i;
            if b[i..].starts_with(b"0x") || b[i..].starts_with(b"0X") {
                i += 2;
                while i < b.len() && (b[i].is_ascii_hexdigit()) {
                    i += 1;
                }
            } else {
                while i < b.len() && (b[i].is_ascii_digit() || b[i] == b'.') {
                    i += 1;
                }
                if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
                    i += 1;
                    if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
                        i += 1;
                    }
                    while i < b.len() && b[i].is_ascii_digit() {
                        i += 1;
                    }
                }
            }
            while i < b.len() && matches!(b[i], b'u' | b'i' | b'f' | b'h') {
                i += 1;
            }
            out.push((s, i, Tok::Num(src[s..i].to_string())));
        } else {
            let two = if i + 1 < b.len() { &src[i..i + 2] } else { "" };
            let len = if [
                "<=", ">=", "==", "!=", "&&", "||", "->", "++", "--", "<<", ">>", "+=", "-=", "*=", "/=",
            ]
            .contains(&two)
            {
                2
            } else {
                src[i..].chars().next().map_or(1, char::len_utf8)
            };
            out.push((i, i + len, Tok::Punct(src[i..i + len].to_string())));
            i += len;
        }
    }
    out
}

/// Type constructors whose `<…>` are type brackets, not comparisons.
const GENERIC: &[&str] = &[
    "vec2",
    "vec3",
    "vec4",
    "mat2x2",
    "mat3x3",
    "mat4x4",
    "array",
    "texture_2d",
    "texture_storage_2d",
    "ptr",
    "atomic",
    "var",
    "bitcast",
];

/// Functions whose call "drops a clamp" when replaced by its first argument.
const CLAMPS: &[&str] = &[
    "clamp",
    "clamp01",
    "clamp01_3",
    "clamp_param",
    "min_",
    "max_",
    "min",
    "max",
];

fn line_col(src: &str, at: usize) -> (usize, usize) {
    let before = &src[..at];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

fn nudge(num: &str) -> Option<String> {
    let suffix: String = num
        .chars()
        .rev()
        .take_while(|c| matches!(c, 'u' | 'i' | 'f' | 'h'))
        .collect();
    let body = &num[..num.len() - suffix.len()];
    let is_hex = body.starts_with("0x") || body.starts_with("0X");
    let is_float = !is_hex && (body.contains('.') || body.contains('e') || body.contains('E') || suffix == "f");
    if is_hex {
        let v = u64::from_str_radix(&body[2..], 16).ok()?;
        return Some(format!("0x{:x}{}", v + 1, suffix.chars().rev().collect::<String>()));
    }
    let sfx: String = suffix.chars().rev().collect();
    if is_float {
        let v: f64 = body.parse().ok()?;
        let n = if v == 0.0 { 0.001 } else { v * 1.001 };
        let mut s = format!("{n:?}");
        if !s.contains('.') && !s.contains('e') {
            s += ".0";
        }
        Some(s + &sfx)
    } else {
        let v: u64 = body.parse().ok()?;
        Some(format!("{}{}", v + 1, sfx))
    }
}

/// Every mutant of one file.
pub fn mutants_of(file: &str, src: &str) -> Vec<Mutant> {
    let toks = tokens(src);
    let mut out = Vec::new();
    // Regions not to mutate: attribute arguments and type brackets; and the enclosing fn of
    // each token.
    let n = toks.len();
    let mut skip = vec![false; n];
    let mut function = vec![String::from("<global>"); n];
    let mut generic_close = vec![false; n];
    let mut current_fn = String::from("<global>");
    let mut depth_brace = 0i32;
    let mut k = 0;
    while k < n {
        // Attributes: @name(...) — skip the parenthesised arguments.
        if toks[k].2 == Tok::Punct("@".into()) && k + 2 < n && toks[k + 2].2 == Tok::Punct("(".into()) {
            let mut d = 0;
            let mut j = k + 2;
            while j < n {
                match &toks[j].2 {
                    Tok::Punct(p) if p == "(" => d += 1,
                    Tok::Punct(p) if p == ")" => {
                        d -= 1;
                        if d == 0 {
                            break;
                        }
                    }
                    _ => {}
                }
                skip[j] = true;
                j += 1;
            }
        }
        // Type brackets: GENERIC '<' … '>' (nested).
        if let Tok::Ident(id) = &toks[k].2 {
            if GENERIC.contains(&id.as_str()) && k + 1 < n && toks[k + 1].2 == Tok::Punct("<".into()) {
                let mut d = 0;
                let mut j = k + 1;
                while j < n {
                    match &toks[j].2 {
                        Tok::Punct(p) if p == "<" => d += 1,
                        Tok::Punct(p) if p == ">" => {
                            d -= 1;
                            if d == 0 {
                                generic_close[j] = true;
                                skip[j] = true;
                                break;
                            }
                        }
                        Tok::Punct(p) if p == ">>" => {
                            d -= 2;
                            if d <= 0 {
                                skip[j] = true;
                                break;
                            }
                        }
                        _ => {}
                    }
                    skip[j] = true;
                    j += 1;
                }
            }
            if id == "fn" && k + 1 < n {
                if let Tok::Ident(name) = &toks[k + 1].2 {
                    current_fn = name.clone();
                }
            }
            if (id == "const" || id == "override" || id == "struct") && depth_brace == 0 {
                current_fn = "<global>".into();
            }
        }
        match &toks[k].2 {
            Tok::Punct(p) if p == "{" => depth_brace += 1,
            Tok::Punct(p) if p == "}" => {
                depth_brace -= 1;
                if depth_brace == 0 {
                    function[k] = current_fn.clone();
                    current_fn = "<global>".into();
                    k += 1;
                    continue;
                }
            }
            _ => {}
        }
        function[k] = current_fn.clone();
        k += 1;
    }
    let operand_end = |t: &Tok| match t {
        Tok::Ident(_) | Tok::Num(_) => true,
        Tok::Punct(p) => p == ")" || p == "]",
    };
    let mut push = |start: usize, end: usize, replacement: String, op: Operator, k: usize| {
        let (line, column) = line_col(src, start);
        let raw = src.lines().nth(line - 1).unwrap_or("");
        let source_line = raw.trim().to_string();
        let line_start = src[..start].rfind('\n').map_or(0, |i| i + 1);
        let lead = raw.len() - raw.trim_start().len();
        let line_offset = (start - line_start).saturating_sub(lead);
        out.push(Mutant {
            file: file.to_string(),
            start,
            end,
            original: src[start..end].to_string(),
            replacement,
            op,
            line,
            column,
            function: function[k].clone(),
            source_line,
            line_offset,
        });
    };
    for k in 0..n {
        if skip[k] {
            continue;
        }
        let (s, e, t) = &toks[k];
        let prev = if k > 0 { Some(&toks[k - 1].2) } else { None };
        let binary = prev.is_some_and(operand_end);
        match t {
            Tok::Punct(p) => {
                let p = p.as_str();
                match p {
                    "+" | "-" | "*" | "/" if binary => {
                        let r = match p {
                            "+" => "-",
                            "-" => "+",
                            "*" => "/",
                            _ => "*",
                        };
                        push(*s, *e, r.to_string(), Operator::Arith, k);
                    }
                    "<" | ">" | "<=" | ">=" if binary => {
                        let flip = match p {
                            "<" => ">",
                            ">" => "<",
                            "<=" => ">=",
                            _ => "<=",
                        };
                        push(*s, *e, flip.to_string(), Operator::Compare, k);
                        let swap = match p {
                            "<" => "<=",
                            "<=" => "<",
                            ">" => ">=",
                            _ => ">",
                        };
                        push(*s, *e, swap.to_string(), Operator::Boundary, k);
                    }
                    "==" | "!=" if binary => {
                        push(
                            *s,
                            *e,
                            if p == "==" { "!=" } else { "==" }.to_string(),
                            Operator::Compare,
                            k,
                        );
                    }
                    _ => {}
                }
            }
            Tok::Num(num) => {
                if let Some(r) = nudge(num) {
                    push(*s, *e, r, Operator::Literal, k);
                }
            }
            Tok::Ident(id) => {
                let is_def = prev == Some(&Tok::Ident("fn".into()));
                if CLAMPS.contains(&id.as_str()) && !is_def && k + 1 < n && toks[k + 1].2 == Tok::Punct("(".into()) {
                    // The first top-level argument.
                    let mut d = 0;
                    let mut j = k + 1;
                    let mut first_end = None;
                    let mut close = None;
                    while j < n {
                        match &toks[j].2 {
                            Tok::Punct(p) if p == "(" || p == "[" => d += 1,
                            Tok::Punct(p) if p == ")" || p == "]" => {
                                d -= 1;
                                if d == 0 {
                                    close = Some(j);
                                    break;
                                }
                            }
                            Tok::Punct(p) if p == "," && d == 1 && first_end.is_none() => first_end = Some(j),
                            _ => {}
                        }
                        j += 1;
                    }
                    if let Some(c) = close {
                        let arg_end = first_end.unwrap_or(c);
                        let arg = &src[toks[k + 2].0..toks[arg_end].0];
                        push(*s, toks[c].1, format!("({})", arg.trim()), Operator::Clamp, k);
                    }
                }
            }
        }
        let _ = generic_close[k];
    }
    out
}

/// Every mutant of every `.wgsl` file in `dir`, in file order.
pub fn mutants(dir: &Path) -> Result<Vec<Mutant>> {
    let mut all = Vec::new();
    for f in crate::validate::wgsl_files(dir) {
        let src = std::fs::read_to_string(dir.join(&f)).with_context(|| format!("cannot read {f}"))?;
        all.extend(mutants_of(&f, &src));
    }
    Ok(all)
}
