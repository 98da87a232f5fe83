//! `target/golden/report.html`: every case side by side (expected, actual, FLIP diff), its
//! metrics against its thresholds, and pass/fail. Self-contained: the images are embedded
//! as PNG data URIs, so the file can be copied anywhere (a CI artifact) and still opens.

use std::fmt::Write as _;

use image::RgbImage;

use super::compare::{bucket_label, fmt_metric, HISTOGRAM_BUCKETS};
use super::{CaseResult, Options, Status, Summary};

const STYLE: &str = r#"
:root { --ok:#1f7a3a; --bad:#b3261e; --skip:#8a6d00; --bless:#1f4fa8; --line:#ddd; }
* { box-sizing: border-box; }
body { font: 14px/1.45 system-ui, -apple-system, "Segoe UI", sans-serif; margin: 24px; color: #1b1b1b; background: #fafaf7; }
h1 { font-size: 22px; margin: 0 0 4px; }
h2 { font-size: 17px; margin: 0; display: flex; gap: 10px; align-items: center; }
code, .mono { font-family: ui-monospace, "DejaVu Sans Mono", monospace; font-size: 12.5px; }
.sub { color: #555; margin: 0 0 16px; }
.badge { display: inline-block; padding: 1px 8px; border-radius: 10px; color: #fff; font-size: 12px; font-weight: 600; letter-spacing: .03em; }
.PASS { background: var(--ok); } .FAIL, .ERROR { background: var(--bad); } .SKIPPED { background: var(--skip); } .BLESSED { background: var(--bless); }
table { border-collapse: collapse; }
th, td { border-bottom: 1px solid var(--line); padding: 3px 10px 3px 0; text-align: left; vertical-align: top; }
th { font-weight: 600; color: #444; }
td.num, th.num { text-align: right; font-variant-numeric: tabular-nums; }
.over { color: var(--bad); font-weight: 700; }
.case { background: #fff; border: 1px solid var(--line); border-left: 6px solid var(--ok); border-radius: 6px; padding: 14px 16px; margin: 18px 0; }
.case.FAIL, .case.ERROR { border-left-color: var(--bad); } .case.SKIPPED { border-left-color: var(--skip); } .case.BLESSED { border-left-color: var(--bless); }
.desc { margin: 4px 0 8px; color: #333; }
.meta { color: #555; margin-bottom: 10px; }
.images { display: grid; grid-template-columns: repeat(4, minmax(0, 1fr)); gap: 12px; max-width: 1320px; }
figure { margin: 0; }
figure img { width: 100%; height: auto; image-rendering: pixelated; border: 1px solid #ccc; background: #fff; display: block; }
figcaption { font-size: 12px; color: #555; margin-top: 3px; }
.missing { border: 1px dashed #bbb; color: #777; display: flex; align-items: center; justify-content: center; aspect-ratio: 4 / 3; background: #f3f3f0; }
.details { display: flex; flex-wrap: wrap; align-items: flex-start; gap: 28px; margin-top: 12px; }
.reasons { color: var(--bad); margin: 8px 0 0; padding-left: 18px; }
.reasons.skip { color: var(--skip); }
.hist td.num { min-width: 44px; }
"#;

/// The report for `summary` as one HTML document.
pub fn html(summary: &Summary, opts: &Options) -> String {
    let mut h = String::new();
    let title = if summary.ok() {
        "golden: all within tolerance"
    } else {
        "golden: FAILURES"
    };
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>inkwash {title}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n"
    );
    let _ = write!(h, "<h1>inkwash golden report</h1>\n<p class=\"sub\">");
    let _ = write!(
        h,
        "<strong>{}</strong> · {} case(s) from <code>{}</code>{}{} · WGPU_BACKEND={} · {}={}",
        esc(&summary.line()),
        summary.results.len(),
        esc(&crate::paths::display(&opts.goldens)),
        if summary.bless {
            " · <strong>--bless</strong>"
        } else {
            ""
        },
        match &opts.filter {
            Some(f) => format!(" · --filter <code>{}</code>", esc(f)),
            None => String::new(),
        },
        esc(&std::env::var("WGPU_BACKEND").unwrap_or_else(|_| "(unset)".into())),
        crate::gpu::REQUIRE_GPU_ENV,
        if opts.require_gpu { "1" } else { "(unset)" },
    );
    if let Some(adapter) = &summary.adapter {
        let _ = write!(h, "<br>GPU adapter: <code>{}</code>", esc(adapter));
        let _ = match &summary.device {
            Some(d) => write!(
                h,
                " — a measured device: GPU cases held to <code>goldens/devices/{}.toml</code>",
                esc(d)
            ),
            None => write!(
                h,
                " — an unknown device: GPU cases held to their own <code>[tolerance]</code>"
            ),
        };
    }
    h.push_str("<br>Images: expected (the golden), actual (this run), the FLIP error map (magma: black = identical, bright = visible difference), and every pixel that differs at all (even by 1 in 8 bits). Rewrite goldens only with <code>cargo xtask golden --bless [--filter NAME]</code>.</p>\n");

    // Overview table.
    h.push_str("<table>\n<tr><th>case</th><th>status</th><th>backend</th><th>passes exercised</th>");
    for m in ["flip_mean", "flip_p99", "max_abs", "mean_abs"] {
        let _ = write!(h, "<th class=\"num\">{m}</th>");
    }
    h.push_str("</tr>\n");
    for r in &summary.results {
        let label = r.status.label();
        let _ = write!(
            h,
            "<tr><td><a href=\"#{n}\"><code>{n}</code></a></td><td><span class=\"badge {label}\">{label}</span></td><td>{b}</td><td>{p}</td>",
            n = esc(&r.case.name),
            b = r.case.backend.name(),
            p = esc(&r.case.exercised_passes().join(", ")),
        );
        for (m, bound) in r.tolerance.bounds() {
            match &r.metrics {
                Some(metrics) => {
                    let v = metrics.get(m);
                    let class = if v > bound { "num over" } else { "num" };
                    let _ = write!(
                        h,
                        "<td class=\"{class}\">{} <span style=\"color:#999\">/ {}</span></td>",
                        fmt_metric(m, v),
                        fmt_metric(m, bound)
                    );
                }
                None => h.push_str("<td class=\"num\">—</td>"),
            }
        }
        h.push_str("</tr>\n");
    }
    h.push_str("</table>\n");

    // Failures first, so the page opens on what needs looking at.
    let rank = |s: &Status| match s {
        Status::Fail(_) | Status::Error(_) => 0,
        Status::Blessed(_) => 1,
        Status::Skipped(_) => 2,
        Status::Pass => 3,
    };
    let mut order: Vec<&CaseResult> = summary.results.iter().collect();
    order.sort_by_key(|r| rank(&r.status));
    for r in order {
        case_section(&mut h, r);
    }
    h.push_str("</body>\n</html>\n");
    h
}

fn case_section(h: &mut String, r: &CaseResult) {
    let c = &r.case;
    let label = r.status.label();
    let _ = write!(
        h,
        "<section class=\"case {label}\" id=\"{n}\">\n<h2><code>{n}</code> <span class=\"badge {label}\">{label}</span></h2>\n<p class=\"desc\">{d}</p>\n",
        n = esc(&c.name),
        d = esc(&c.description),
    );
    let what = match (&c.scene, &c.input) {
        (Some(s), _) => format!("render <code>{}</code>", esc(s)),
        (None, Some(i)) => format!("stylize <code>{}</code>", esc(&crate::paths::display(i))),
        _ => String::new(),
    };
    let size = match (&r.actual, c.size) {
        (Some(a), _) => format!("{}×{}", a.width(), a.height()),
        (None, Some((w, h))) => format!("{w}×{h}"),
        _ => "?".into(),
    };
    let _ = writeln!(
        h,
        "<div class=\"meta\">{what} · {style} · {size} · backend <code>{b}</code>{ran} · passes: {passes} · render {t:.2} s · <code>{toml}</code></div>",
        style = c.style.name(),
        b = c.backend.name(),
        ran = match r.ran_on {
            Some(on) if on != c.backend.name() => format!(" (ran on <strong>{on}</strong>)"),
            _ => String::new(),
        },
        passes = esc(&c.exercised_passes().join(", ")),
        t = r.render_time.as_secs_f64(),
        toml = esc(&crate::paths::display(&c.toml_path)),
    );

    h.push_str("<div class=\"images\">\n");
    let expected_caption = match &r.status {
        Status::Blessed(_) => "expected (the golden before --bless)",
        _ => "expected (golden)",
    };
    figure(h, r.expected.as_ref(), expected_caption, "no golden yet");
    figure(h, r.actual.as_ref(), "actual (this run)", "not rendered");
    figure(h, r.diff.as_ref(), "FLIP error map", "no comparison");
    figure(
        h,
        r.abs_diff.as_ref(),
        "pixels that differ at all (max channel |Δ|, √-scaled)",
        "no comparison",
    );
    h.push_str("</div>\n");

    let (reasons, class) = match &r.status {
        Status::Fail(v) => (v.clone(), "reasons"),
        Status::Error(e) => (vec![e.clone()], "reasons"),
        Status::Skipped(e) => (vec![format!("SKIPPED (no GPU adapter): {e}")], "reasons skip"),
        Status::Blessed(prev) => match prev.as_ref() {
            Status::Fail(v) => (
                v.iter().map(|s| format!("before --bless: {s}")).collect(),
                "reasons skip",
            ),
            _ => (
                vec!["rewritten by --bless (it was named by --filter)".into()],
                "reasons skip",
            ),
        },
        Status::Pass => (vec![], "reasons"),
    };
    if !reasons.is_empty() {
        let _ = write!(h, "<ul class=\"{class}\">");
        for reason in reasons {
            let _ = write!(h, "<li class=\"mono\">{}</li>", esc(&reason));
        }
        h.push_str("</ul>\n");
    }

    if let Some(m) = &r.metrics {
        h.push_str("<div class=\"details\">\n<table>\n<tr><th>metric</th><th class=\"num\">value</th><th class=\"num\">bound</th><th></th></tr>\n");
        let _ = writeln!(h, "<p>Bounds from <code>{}</code>.</p>", esc(&r.tolerance_from));
        for (name, bound) in r.tolerance.bounds() {
            let v = m.get(name);
            let ok = v <= bound;
            let _ = writeln!(
                h,
                "<tr><td><code>{name}</code></td><td class=\"num{}\">{}</td><td class=\"num\">{}</td><td>{}</td></tr>",
                if ok { "" } else { " over" },
                fmt_metric(name, v),
                fmt_metric(name, bound),
                if ok { "✓" } else { "✗" }
            );
        }
        let _ = write!(
            h,
            "<tr><td><code>flip_max</code></td><td class=\"num\">{:.5}</td><td></td><td></td></tr>\n\
             <tr><td>differing pixels</td><td class=\"num\">{}</td><td></td><td></td></tr>\n\
             <tr><td>max abs R, G, B</td><td class=\"num\">{}, {}, {}</td><td></td><td></td></tr>\n\
             <tr><td>mean abs R, G, B</td><td class=\"num\">{:.3}, {:.3}, {:.3}</td><td></td><td></td></tr>\n</table>\n",
            m.flip_max,
            m.differing_pixels,
            m.max_abs_rgb[0],
            m.max_abs_rgb[1],
            m.max_abs_rgb[2],
            m.mean_abs_rgb[0],
            m.mean_abs_rgb[1],
            m.mean_abs_rgb[2],
        );
        // Histogram of per-channel absolute error.
        h.push_str("<table class=\"hist\">\n<tr><th>|error| (8-bit)</th>");
        for i in 0..HISTOGRAM_BUCKETS.len() {
            let _ = write!(h, "<th class=\"num\">{}</th>", bucket_label(i));
        }
        h.push_str("</tr>\n");
        let total: u64 = m.histogram[0].iter().sum::<u64>().max(1);
        for (ch, counts) in ["R", "G", "B"].iter().zip(&m.histogram) {
            let _ = write!(h, "<tr><td>{ch}</td>");
            for (i, &n) in counts.iter().enumerate() {
                // Shade by log share; error buckets red, the zero bucket green.
                let share = if n == 0 {
                    0.0
                } else {
                    ((n as f64).ln() + 1.0) / ((total as f64).ln() + 1.0)
                };
                let colour = if i == 0 { "31,122,58" } else { "179,38,30" };
                let _ = write!(
                    h,
                    "<td class=\"num\" style=\"background:rgba({colour},{:.2})\">{n}</td>",
                    share * 0.45
                );
            }
            h.push_str("</tr>\n");
        }
        h.push_str("</table>\n</div>\n");
    }
    h.push_str("</section>\n");
}

fn figure(h: &mut String, img: Option<&RgbImage>, caption: &str, missing: &str) {
    match img.and_then(png_data_uri) {
        Some(uri) => {
            let _ = writeln!(
                h,
                "<figure><img src=\"{uri}\" alt=\"{caption}\"><figcaption>{caption}</figcaption></figure>"
            );
        }
        None => {
            let _ = writeln!(
                h,
                "<figure><div class=\"missing\">{missing}</div><figcaption>{caption}</figcaption></figure>"
            );
        }
    }
}

/// `data:image/png;base64,…` for `img`.
fn png_data_uri(img: &RgbImage) -> Option<String> {
    let mut bytes = std::io::Cursor::new(Vec::new());
    img.write_to(&mut bytes, image::ImageFormat::Png).ok()?;
    Some(format!("data:image/png;base64,{}", base64(bytes.get_ref())))
}

/// Standard base64 with padding.
pub fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [chunk[0], *chunk.get(1).unwrap_or(&0), *chunk.get(2).unwrap_or(&0)];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for i in 0..4 {
            if i <= chunk.len() {
                out.push(ALPHABET[(n >> (18 - 6 * i) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// Escapes text for HTML.
fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc4648_vectors() {
        for (input, expected) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(input.as_bytes()), expected);
        }
    }

    #[test]
    fn escapes_markup() {
        assert_eq!(
            esc("<a href=\"x\">&</a>"),
            "&lt;a href=&quot;x&quot;&gt;&amp;&lt;/a&gt;"
        );
    }
}
