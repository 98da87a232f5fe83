//! `cargo xtask`: inkwash's developer tasks, rust-analyzer style.
//!
//! The binary (`src/main.rs`) is a thin clap dispatcher; every command is a module here with
//! a plain `run`-style function, so `cargo test` (the tests in `xtask/tests/`) runs exactly
//! what `cargo xtask <command>` runs.
//!
//! | module | command | what |
//! |---|---|---|
//! | [`validate`] | `cargo xtask validate` | naga validation of every `shaders/*.wgsl` (composed, requested features' capabilities), reflection vs `passes::LAYOUTS`, parity (via [`tidy`]) |
//! | [`prop`] | `cargo xtask prop [--cases N] [--seed S] [--pass NAME] [--replay TOKEN]` | differential properties, GPU vs the CPU mirror pass by pass, and the whole frame by FLIP |
//! | [`golden`] | `cargo xtask golden [--bless] [--filter NAME]` | render every case in `goldens/`, compare with FLIP + abs error, write `target/golden/report.html` |
//! | [`mutate`] | `cargo xtask mutate [--budget N]` | mutants of the WGSL in a temporary copy, judged by validate, prop and the GPU goldens; the mutation score |
//! | [`tidy`] | `cargo xtask tidy` | parity checks: passes ↔ shaders ↔ mirrors ↔ goldens, no duplicated WGSL fn, commented tolerances, README ↔ `.ci/run` |
//! | [`flicker`] | `cargo xtask flicker [--frames N] [--scene S]` | the pigment layer's flicker over a turntable, screen vs object pigment space |
//! | [`ci`] | `cargo xtask ci` | every step in order (validate, tidy, prop, golden), one summary line each |
//!
//! A new command slots in the same way: a module with a `run` function, a variant in
//! `main.rs`, and (for the ones CI runs) a [`ci::Step`].
//!
//! Shared helpers: [`paths`] (workspace root, target dir, shared models) and [`gpu`] (the
//! "GPU required means required" rule).

pub mod bench;
pub mod ci;
pub mod flicker;
pub mod golden;
pub mod gpu;
pub mod mutate;
pub mod paths;
pub mod prop;
pub mod tidy;
pub mod validate;
