//! `cargo xtask ci`: every CI step in order, one summary line each, e.g.
//!
//! ```text
//! validate: 19 passed, 0 failed (0.1 s)
//! tidy: 7 passed, 0 failed (0.1 s)
//! prop: 7 passed, 0 failed (70.2 s)
//! golden: 18 passed, 0 failed (9.8 s)
//! ci: 4 passed, 0 failed (80.3 s)
//! ```
//!
//! A step is a [`Step`]: a name and a function that runs it and returns its counts. All
//! steps run even when one fails (so one run shows everything), and the command fails if
//! any did. The order is the verification's own: `validate` (naga + layout reflection, then the parity
//! checks of `tidy`), `prop` at CI size ([`crate::prop::CI_CASES`] cases per pass, plus the
//! whole frame), then `golden`. To add a step, add its module and one entry to [`STEPS`].

use std::time::{Duration, Instant};

use anyhow::Result;

/// What a step reports: its own counts, with detail already printed to stderr.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Outcome {
    /// Checks, cases or properties that passed.
    pub passed: usize,
    /// Those that failed.
    pub failed: usize,
    /// Those skipped (GPU work without an adapter).
    pub skipped: usize,
}

/// One CI step.
pub struct Step {
    /// Its name, the summary line's prefix.
    pub name: &'static str,
    /// Runs it. An `Err` is a step that could not run at all (it counts as failed).
    pub run: fn() -> Result<Outcome>,
}

/// The steps, in order.
pub const STEPS: &[Step] = &[
    Step {
        name: "validate",
        run: validate_step,
    },
    Step {
        name: "tidy",
        run: tidy_step,
    },
    Step {
        name: "prop",
        run: prop_step,
    },
    Step {
        name: "golden",
        run: golden_step,
    },
];

/// The summary line of a step: `golden: 14 passed, 0 failed (2.3 s)`.
pub fn summary_line(name: &str, outcome: &Outcome, elapsed: Duration) -> String {
    let mut s = format!("{name}: {} passed, {} failed", outcome.passed, outcome.failed);
    if outcome.skipped > 0 {
        s += &format!(", {} skipped", outcome.skipped);
    }
    s + &format!(" ({:.1} s)", elapsed.as_secs_f64())
}

/// Runs every step in [`STEPS`]; prints one summary line per step and a last `ci:` line.
/// Returns whether all passed.
pub fn run() -> bool {
    let start = Instant::now();
    let mut lines = Vec::new();
    let mut total = Outcome::default();
    for step in STEPS {
        let t = Instant::now();
        let outcome = match (step.run)() {
            Ok(o) => o,
            Err(e) => {
                eprintln!("{}: error: {e:#}", step.name);
                Outcome {
                    failed: 1,
                    ..Outcome::default()
                }
            }
        };
        let line = summary_line(step.name, &outcome, t.elapsed());
        // Each step's line right away, and all of them together at the end, after the
        // steps' own detail.
        eprintln!("{line}");
        lines.push(line);
        if outcome.failed > 0 {
            total.failed += 1;
        } else {
            total.passed += 1;
        }
    }
    println!();
    for line in &lines {
        println!("{line}");
    }
    println!("{}", summary_line("ci", &total, start.elapsed()));
    total.failed == 0
}

fn tidy_step() -> Result<Outcome> {
    let results = crate::tidy::run_all(&crate::paths::root());
    let mut outcome = Outcome::default();
    for (name, problems) in results {
        if problems.is_empty() {
            outcome.passed += 1;
        } else {
            outcome.failed += 1;
            for p in problems {
                eprintln!("tidy {name}: {p}");
            }
        }
    }
    Ok(outcome)
}

fn validate_step() -> Result<Outcome> {
    let root = crate::paths::root();
    let report = crate::validate::run(&root, &crate::validate::default_shader_dir(&root));
    for p in report.problems() {
        eprintln!("validate {p}");
    }
    Ok(Outcome {
        passed: report.passed(),
        failed: report.failed(),
        skipped: 0,
    })
}

fn prop_step() -> Result<Outcome> {
    let summary = crate::prop::run(&crate::prop::Config::default())?;
    Ok(Outcome {
        passed: summary.passed(),
        failed: summary.failed(),
        skipped: summary.skipped(),
    })
}

fn golden_step() -> Result<Outcome> {
    let summary = crate::golden::run(&crate::golden::Options::default())?;
    eprintln!("golden report: {}", summary.report.display());
    Ok(Outcome {
        passed: summary.passed(),
        failed: summary.failed(),
        skipped: summary.skipped(),
    })
}
