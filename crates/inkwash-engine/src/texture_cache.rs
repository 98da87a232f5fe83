//! The on-disk cache of the procedural textures: [`procedural`], and [`tile`], the default
//! set that every frame reads.
//!
//! Generating the paper grain, the turbulence and the paper normals at their 1024² tile takes
//! 130 to 200 ms in a release `inkwash` process on two cores, and reading them back 6 to 8 ms.
//! They depend only on the size, the seed and the generator's code, so a process that needs
//! textures it (or an earlier process) already made reads them back instead.
//!
//! - **Where.** `$INKWASH_CACHE_DIR` if set (`off` or empty: no cache), else
//!   `$XDG_CACHE_HOME/inkwash`, else `$HOME/.cache/inkwash`; with none of them, no cache.
//! - **Key.** The file name and the header hold the size, the seed and [`generator_key`]: a
//!   hash of the generator's source (`inkwash-math`'s `texture.rs`) and of the crate's
//!   version, so any change to how the textures are made misses every old file.
//! - **Trust nothing.** A file is used only if its header repeats the key and its checksum
//!   (FNV-1a over 64-bit words) matches its bytes; anything else (truncated, corrupt, another version) is
//!   regenerated and rewritten. What is read is byte for byte what
//!   [`ProceduralTextures::generate`] returns (a test checks it).
//! - **Never in the way.** Every failure to read, create or write is silent and leaves the
//!   generated textures in use; a file is written to a temporary name and renamed, so a
//!   reader never sees half of one. At most [`KEEP`] files stay: the oldest are removed.

use std::path::{Path, PathBuf};

use inkwash_math::image::Image;
use inkwash_math::texture::{fnv1a64, fnv1a64_step, ProceduralTextures, FNV1A64_BASIS, TILE};

/// How many cached texture sets are kept (the oldest, by modification time, go first).
pub const KEEP: usize = 8;

/// The file's first bytes.
const MAGIC: &[u8; 8] = b"IWTEXv2\n";

/// A hash of everything the textures' bytes depend on besides size and seed: the
/// generator's source ([`inkwash_math::texture::GENERATOR_KEY`]) and the crate version.
pub fn generator_key() -> u64 {
    inkwash_math::texture::GENERATOR_KEY ^ fnv1a64(env!("CARGO_PKG_VERSION").as_bytes()).rotate_left(17)
}

/// The cache directory, if there is one (see the module doc).
pub fn cache_dir() -> Option<PathBuf> {
    match std::env::var_os("INKWASH_CACHE_DIR") {
        Some(d) if d.is_empty() || d == "off" => return None,
        Some(d) => return Some(PathBuf::from(d)),
        None => {}
    }
    if let Some(x) = std::env::var_os("XDG_CACHE_HOME").filter(|x| !x.is_empty()) {
        return Some(PathBuf::from(x).join("inkwash"));
    }
    std::env::var_os("HOME")
        .filter(|h| !h.is_empty())
        .map(|h| PathBuf::from(h).join(".cache").join("inkwash"))
}

/// [`ProceduralTextures::generate`]`(width, height, seed)`, read from the cache in
/// [`cache_dir`] when it holds them, generated (and stored there) otherwise.
///
/// Preconditions: none; an empty size is generated (and not cached).
pub fn procedural(width: u32, height: u32, seed: u64) -> ProceduralTextures {
    match cache_dir() {
        Some(dir) if width > 0 && height > 0 => procedural_in(&dir, width, height, seed),
        _ => ProceduralTextures::generate(width, height, seed),
    }
}

/// The default textures of `seed`, [`ProceduralTextures::tile`]: [`procedural`] at the fixed
/// [`TILE`] square, whatever the frame's size, so one cached file serves every size.
///
/// Preconditions: none.
pub fn tile(seed: u64) -> ProceduralTextures {
    procedural(TILE, TILE, seed)
}

/// [`procedural`] with the cache in `dir`.
pub fn procedural_in(dir: &Path, width: u32, height: u32, seed: u64) -> ProceduralTextures {
    let path = dir.join(file_name(width, height, seed));
    if let Some(t) = read(&path, width, height, seed) {
        return t;
    }
    let t = ProceduralTextures::generate(width, height, seed);
    store(dir, &path, &t, seed);
    t
}

/// `textures-<key>-<W>x<H>-<seed>.bin`.
fn file_name(width: u32, height: u32, seed: u64) -> String {
    format!("textures-{:016x}-{width}x{height}-{seed}.bin", generator_key())
}

/// The header: magic, key, width, height, seed.
fn header(width: u32, height: u32, seed: u64) -> Vec<u8> {
    let mut h = MAGIC.to_vec();
    h.extend_from_slice(&generator_key().to_le_bytes());
    h.extend_from_slice(&width.to_le_bytes());
    h.extend_from_slice(&height.to_le_bytes());
    h.extend_from_slice(&seed.to_le_bytes());
    h
}

/// The file's sections, in order: header, paper grain, turbulence, normals (4 bytes a
/// texel); the [`checksum`] of them follows.
fn sections<'a>(head: &'a [u8], t: &'a ProceduralTextures) -> [&'a [u8]; 4] {
    [head, &t.paper.data, &t.turbulence.data, t.normals.data.as_flattened()]
}

/// The checksum of the sections: FNV-1a over each section's 64-bit little-endian words (its
/// last word zero-padded), in order; eight times fewer steps than FNV-1a over the bytes.
fn checksum(sections: &[&[u8]]) -> u64 {
    let mut h = FNV1A64_BASIS;
    for s in sections {
        for w in s.chunks(8) {
            let mut word = [0u8; 8];
            word[..w.len()].copy_from_slice(w);
            h = fnv1a64_step(h, u64::from_le_bytes(word));
        }
    }
    h
}

/// The textures in the file at `path` if it is a whole, intact file for exactly this key,
/// read straight into the three images (no copy of the file in memory).
fn read(path: &Path, width: u32, height: u32, seed: u64) -> Option<ProceduralTextures> {
    use std::io::Read;
    let head = header(width, height, seed);
    let n = width as usize * height as usize;
    let mut f = std::fs::File::open(path).ok()?;
    if f.metadata().ok()?.len() != (head.len() + 6 * n + 8) as u64 {
        return None;
    }
    let mut got = vec![0u8; head.len()];
    f.read_exact(&mut got).ok()?;
    if got != head {
        return None;
    }
    let grey = |f: &mut std::fs::File| -> Option<Image<u8>> {
        let mut data = vec![0u8; n];
        f.read_exact(&mut data).ok()?;
        Some(Image { width, height, data })
    };
    let paper = grey(&mut f)?;
    let turbulence = grey(&mut f)?;
    let mut normals = Image {
        width,
        height,
        data: vec![[0u8; 4]; n],
    };
    f.read_exact(normals.data.as_flattened_mut()).ok()?;
    let mut sum = [0u8; 8];
    f.read_exact(&mut sum).ok()?;
    let t = ProceduralTextures {
        paper,
        turbulence,
        normals,
    };
    (checksum(&sections(&head, &t)) == u64::from_le_bytes(sum)).then_some(t)
}

/// Writes the textures `t` to `path` (their [`sections`], then the [`checksum`]) through a
/// temporary file in `dir`, then keeps the [`KEEP`] newest texture files. Silent on every
/// failure.
fn store(dir: &Path, path: &Path, t: &ProceduralTextures, seed: u64) {
    use std::io::Write;
    if std::fs::create_dir_all(dir).is_err() {
        return;
    }
    // Unique per process and per call, so two writers never share a temporary file.
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let tmp = dir.join(format!(".tmp-{}-{n}-{}", std::process::id(), file_name_of(path)));
    let head = header(t.paper.width, t.paper.height, seed);
    let parts = sections(&head, t);
    let written = std::fs::File::create(&tmp).and_then(|mut f| {
        for part in parts {
            f.write_all(part)?;
        }
        f.write_all(&checksum(&parts).to_le_bytes())
    });
    if written.is_err() || std::fs::rename(&tmp, path).is_err() {
        let _ = std::fs::remove_file(&tmp);
        return;
    }
    trim(dir);
}

fn file_name_of(path: &Path) -> String {
    path.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// Removes all but the [`KEEP`] newest `textures-*.bin` files of `dir`.
fn trim(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut files: Vec<(std::time::SystemTime, PathBuf)> = entries
        .filter_map(Result::ok)
        .filter(|e| {
            let n = e.file_name();
            let n = n.to_string_lossy();
            n.starts_with("textures-") && n.ends_with(".bin")
        })
        .filter_map(|e| Some((e.metadata().ok()?.modified().ok()?, e.path())))
        .collect();
    files.sort_by_key(|f| std::cmp::Reverse(f.0));
    for (_, p) in files.into_iter().skip(KEEP) {
        let _ = std::fs::remove_file(p);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tempdir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("inkwash-texture-cache-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn a_cached_set_is_what_generate_makes() {
        let dir = tempdir("same");
        let fresh = ProceduralTextures::generate(67, 41, 9);
        let first = procedural_in(&dir, 67, 41, 9);
        let path = dir.join(file_name(67, 41, 9));
        assert!(path.exists(), "the first call stores the set");
        // Mark the file so the second call is seen to read it rather than regenerate.
        let stamp = std::fs::metadata(&path).unwrap().modified().unwrap();
        let second = procedural_in(&dir, 67, 41, 9);
        assert_eq!(std::fs::metadata(&path).unwrap().modified().unwrap(), stamp);
        for t in [&first, &second] {
            assert_eq!(t.paper, fresh.paper);
            assert_eq!(t.turbulence, fresh.turbulence);
            assert_eq!(t.normals, fresh.normals);
        }
        // Another seed or size is another file.
        let other = procedural_in(&dir, 67, 41, 10);
        assert_eq!(other.paper, ProceduralTextures::generate(67, 41, 10).paper);
        assert!(dir.join(file_name(67, 41, 10)).exists());
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// Stores the `w × h` set of `seed` in a fresh `dir`, then writes each damaged copy of
    /// its file that `damage` makes over it: each must read back as the generated set, with
    /// the file rewritten whole.
    fn damaged_files_are_rewritten(name: &str, (w, h, seed): (u32, u32, u64), damage: impl Fn(&[u8]) -> Vec<Vec<u8>>) {
        let dir = tempdir(name);
        let fresh = ProceduralTextures::generate(w, h, seed);
        procedural_in(&dir, w, h, seed);
        let path = dir.join(file_name(w, h, seed));
        let good = std::fs::read(&path).unwrap();
        for (i, bad) in damage(&good).into_iter().enumerate() {
            std::fs::write(&path, &bad).unwrap();
            let t = procedural_in(&dir, w, h, seed);
            assert_eq!(t.paper, fresh.paper, "damage {i}");
            assert_eq!(t.turbulence, fresh.turbulence, "damage {i}");
            assert_eq!(t.normals, fresh.normals, "damage {i}");
            assert_eq!(
                std::fs::read(&path).unwrap(),
                good,
                "damage {i}: the file is rewritten whole"
            );
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_damaged_file_is_regenerated_and_rewritten() {
        damaged_files_are_rewritten("damaged", (30, 20, 3), |good| {
            let mut flipped = good.to_vec();
            flipped[MAGIC.len() + 8 + 4 + 4 + 8 + 100] ^= 1; // one texel byte
            let truncated = good[..good.len() - 1].to_vec();
            let mut other_seed = good.to_vec();
            other_seed[MAGIC.len() + 16] ^= 1;
            vec![flipped, truncated, other_seed, Vec::new()]
        });
    }

    /// A flip in a section's last, zero-padded checksum word is caught too (7×5: 35-byte
    /// grey sections; the last byte of the paper grain and of the turbulence).
    #[test]
    fn a_flip_in_a_padded_tail_is_caught() {
        damaged_files_are_rewritten("tail", (7, 5, 2), |good| {
            let head = header(7, 5, 2).len();
            [head + 34, head + 35 + 34]
                .map(|at| {
                    let mut bad = good.to_vec();
                    bad[at] ^= 0x80;
                    bad
                })
                .to_vec()
        });
    }

    #[test]
    fn an_unusable_directory_still_gives_the_textures() {
        let dir = tempdir("unusable");
        std::fs::write(&dir, b"a file, not a directory").unwrap();
        let t = procedural_in(&dir, 16, 16, 1);
        assert_eq!(t.paper, ProceduralTextures::generate(16, 16, 1).paper);
        let _ = std::fs::remove_file(&dir);
    }

    #[test]
    fn only_the_newest_sets_are_kept() {
        let dir = tempdir("trim");
        for seed in 0..(KEEP as u64 + 3) {
            procedural_in(&dir, 8, 8, seed);
            // Distinct modification times, oldest first.
            std::thread::sleep(std::time::Duration::from_millis(15));
        }
        let names: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names.len(), KEEP, "{names:?}");
        assert!(!dir.join(file_name(8, 8, 0)).exists(), "the oldest went first");
        assert!(dir.join(file_name(8, 8, KEEP as u64 + 2)).exists());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
