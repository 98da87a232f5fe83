//! `cargo xtask`: inkwash's developer tasks (see ARCHITECTURE.md).
fn main() -> anyhow::Result<()> {
    anyhow::bail!("no xtask commands yet")
}
