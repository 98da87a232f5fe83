//! `cargo xtask`: inkwash's developer tasks. A thin clap front end; the work is in the
//! `xtask` library (one module per command), which `xtask/tests/` also runs.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// inkwash developer tasks (run as `cargo xtask <command>`).
#[derive(Parser, Debug)]
#[command(name = "cargo xtask", bin_name = "cargo xtask")]
struct Cli {
    #[command(subcommand)]
    command: Cmd,
}

#[derive(Subcommand, Debug)]
enum Cmd {
    /// Render every case in goldens/ and compare it with its golden PNG (FLIP + abs error);
    /// writes target/golden/report.html.
    Golden {
        /// Rewrite the goldens that fail or are missing (with --filter: every one selected).
        #[arg(long)]
        bless: bool,
        /// Only the cases whose name contains NAME.
        #[arg(long, value_name = "NAME")]
        filter: Option<String>,
        /// Regenerate goldens/inputs/*.png from their generator, then stop.
        #[arg(long, conflicts_with_all = ["bless", "filter"])]
        regen_inputs: bool,
    },
    /// Parity checks: passes ↔ shaders ↔ CPU mirrors ↔ goldens, duplicated WGSL functions,
    /// tolerance comments, README test command ↔ .ci/run.
    Tidy,
    /// Every CI step in order (tidy, golden), one summary line each.
    Ci,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let ok = match cli.command {
        Cmd::Golden {
            bless,
            filter,
            regen_inputs,
        } => golden(bless, filter, regen_inputs),
        Cmd::Tidy => tidy(),
        Cmd::Ci => Ok(xtask::ci::run()),
    };
    match ok {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::FAILURE,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn golden(bless: bool, filter: Option<String>, regen_inputs: bool) -> anyhow::Result<bool> {
    let opts = xtask::golden::Options {
        bless,
        filter,
        ..Default::default()
    };
    if regen_inputs {
        for path in xtask::golden::write_inputs(&opts.goldens, true)? {
            eprintln!("wrote {}", xtask::paths::display(&path));
        }
        return Ok(true);
    }
    let summary = xtask::golden::run(&opts)?;
    println!("golden: {}", summary.line());
    println!("report: {}", summary.report.display());
    if !bless && summary.blessable() {
        println!("to accept the new images (after looking at them in the report): cargo xtask golden --bless");
    }
    Ok(summary.ok())
}

fn tidy() -> anyhow::Result<bool> {
    let mut failed = 0;
    for (name, problems) in xtask::tidy::run_all(&xtask::paths::root()) {
        if problems.is_empty() {
            println!("tidy {name}: ok");
        } else {
            failed += 1;
            for p in &problems {
                println!("tidy {name}: {p}");
            }
        }
    }
    let total = xtask::tidy::CHECKS.len();
    println!("tidy: {} passed, {failed} failed", total - failed);
    Ok(failed == 0)
}
