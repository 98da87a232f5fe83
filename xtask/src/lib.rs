//! `cargo xtask`: inkwash's developer tasks, rust-analyzer style.
//!
//! The binary (`src/main.rs`) is a thin clap dispatcher; every command is a module here with
//! a plain `run`-style function, so `cargo test` (the tests in `xtask/tests/`) runs exactly
//! what `cargo xtask <command>` runs.
//!
//! | module | command | what |
//! |---|---|---|
//! | [`golden`] | `cargo xtask golden [--bless] [--filter NAME]` | render every case in `goldens/`, compare with FLIP + abs error, write `target/golden/report.html` |
//! | [`tidy`] | `cargo xtask tidy` | parity checks: passes ↔ shaders ↔ mirrors ↔ goldens, no duplicated WGSL fn, commented tolerances, README ↔ `.ci/run` |
//! | [`ci`] | `cargo xtask ci` | every step in order, one summary line each |
//!
//! Commands still to come slot in the same way — a module with a `run` function, a variant
//! in `main.rs`, and (for the ones CI runs) a [`ci::Step`]: `validate` (naga validation and
//! layout reflection), `prop` (GPU-vs-mirror differential properties), `mutate`, `bench`.
//!
//! Shared helpers: [`paths`] (workspace root, target dir, shared models) and [`gpu`] (the
//! "GPU required means required" rule).

pub mod ci;
pub mod golden;
pub mod gpu;
pub mod paths;
pub mod tidy;
