//! A compact, exact text form of a case (every float by its bits), so a failure prints a
//! one-line command that reruns exactly that case: `cargo xtask prop --replay <token>`.
//!
//! The token is `<pass>:<hex>`; the hex is a little-endian byte stream written by [`Enc`]
//! and read back by [`Dec`] in the same order (each case type's `encode`/`decode`).

use anyhow::{bail, Context, Result};

/// Writes a case.
#[derive(Default)]
pub struct Enc(Vec<u8>);

impl Enc {
    /// A byte.
    pub fn u8(&mut self, v: u8) {
        self.0.push(v);
    }
    /// A u32.
    pub fn u32(&mut self, v: u32) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    /// An f32, by its bits (NaN payloads kept).
    pub fn f32(&mut self, v: f32) {
        self.u32(v.to_bits());
    }
    /// An f64, by its bits.
    pub fn f64(&mut self, v: f64) {
        self.0.extend_from_slice(&v.to_bits().to_le_bytes());
    }
    /// Bytes with their length.
    pub fn bytes(&mut self, v: &[u8]) {
        self.u32(v.len() as u32);
        self.0.extend_from_slice(v);
    }
    /// The finished token for `pass`.
    pub fn token(&self, pass: &str) -> String {
        let mut s = format!("{pass}:");
        for b in &self.0 {
            s += &format!("{b:02x}");
        }
        s
    }
}

/// Reads a case.
pub struct Dec {
    bytes: Vec<u8>,
    pos: usize,
}

impl Dec {
    /// Splits a token into its pass name and a reader.
    pub fn parse(token: &str) -> Result<(String, Dec)> {
        let (pass, hex) = token.trim().split_once(':').context("a replay token is <pass>:<hex>")?;
        if hex.len() % 2 != 0 {
            bail!("replay token: odd number of hex digits");
        }
        let bytes = (0..hex.len())
            .step_by(2)
            .map(|i| u8::from_str_radix(&hex[i..i + 2], 16))
            .collect::<std::result::Result<Vec<u8>, _>>()
            .context("replay token: not hex")?;
        Ok((pass.to_string(), Dec { bytes, pos: 0 }))
    }
    fn take(&mut self, n: usize) -> Result<&[u8]> {
        if self.pos + n > self.bytes.len() {
            bail!("replay token is truncated");
        }
        let s = &self.bytes[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }
    /// A byte.
    pub fn u8(&mut self) -> Result<u8> {
        Ok(self.take(1)?[0])
    }
    /// A u32.
    pub fn u32(&mut self) -> Result<u32> {
        let b = self.take(4)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }
    /// An f32.
    pub fn f32(&mut self) -> Result<f32> {
        Ok(f32::from_bits(self.u32()?))
    }
    /// An f64.
    pub fn f64(&mut self) -> Result<f64> {
        let b = self.take(8)?;
        let mut a = [0u8; 8];
        a.copy_from_slice(b);
        Ok(f64::from_bits(u64::from_le_bytes(a)))
    }
    /// Bytes with their length.
    pub fn bytes(&mut self) -> Result<Vec<u8>> {
        let n = self.u32()? as usize;
        if n > 1 << 24 {
            bail!("replay token: implausible length {n}");
        }
        Ok(self.take(n)?.to_vec())
    }
    /// True when every byte has been read.
    pub fn at_end(&self) -> bool {
        self.pos == self.bytes.len()
    }

    /// Fails unless everything was read.
    pub fn finish(&self) -> Result<()> {
        if self.pos != self.bytes.len() {
            bail!("replay token has {} trailing bytes", self.bytes.len() - self.pos);
        }
        Ok(())
    }
}
