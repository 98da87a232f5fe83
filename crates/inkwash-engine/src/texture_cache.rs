//! The on-disk cache of the procedural textures: [`procedural`].
//!
//! Generating the paper grain, the turbulence and the paper normals at 1920×1080 takes about
//! a third of a second on two cores, a third of a one-frame `inkwash render`. They depend
//! only on the size, the seed and the generator's code, so a process that needs textures
//! it (or an earlier process) already made reads them back instead.
//!
//! - **Where.** `$INKWASH_CACHE_DIR` if set (`off` or empty: no cache), else
//!   `$XDG_CACHE_HOME/inkwash`, else `$HOME/.cache/inkwash`; with none of them, no cache.
//! - **Key.** The file name and the header hold the size, the seed and [`generator_key`]: a
//!   hash of the generator's source (`inkwash-math`'s `texture.rs`) and of the crate's
//!   version, so any change to how the textures are made misses every old file.
//! - **Trust nothing.** A file is used only if its header repeats the key and its FNV-1a
//!   checksum matches its bytes; anything else (truncated, corrupt, another version) is
//!   regenerated and rewritten. What is read is byte for byte what
//!   [`ProceduralTextures::generate`] returns (a test checks it).
//! - **Never in the way.** Every failure to read, create or write is silent and leaves the
//!   generated textures in use; a file is written to a temporary name and renamed, so a
//!   reader never sees half of one. At most [`KEEP`] files stay: the oldest are removed.

use std::path::{Path, PathBuf};

use inkwash_math::image::Image;
use inkwash_math::texture::{fnv1a64, ProceduralTextures};

/// How many cached texture sets are kept (the oldest, by modification time, go first).
pub const KEEP: usize = 8;

/// The file's first bytes.
const MAGIC: &[u8; 8] = b"IWTEXv1\n";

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

/// [`procedural`] with the cache in `dir`.
pub fn procedural_in(dir: &Path, width: u32, height: u32, seed: u64) -> ProceduralTextures {
    let path = dir.join(file_name(width, height, seed));
    if let Some(t) = std::fs::read(&path).ok().and_then(|b| decode(&b, width, height, seed)) {
        return t;
    }
    let t = ProceduralTextures::generate(width, height, seed);
    store(dir, &path, &encode(&t, seed));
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

/// Header, paper grain, turbulence, normals (4 bytes a texel), then the FNV-1a of all
/// of that.
fn encode(t: &ProceduralTextures, seed: u64) -> Vec<u8> {
    let (w, h) = (t.paper.width, t.paper.height);
    let mut b = header(w, h, seed);
    b.extend_from_slice(&t.paper.data);
    b.extend_from_slice(&t.turbulence.data);
    b.extend_from_slice(t.normals.data.as_flattened());
    let sum = fnv1a64(&b);
    b.extend_from_slice(&sum.to_le_bytes());
    b
}

/// The textures in `bytes` if they are a whole, intact file for exactly this key.
fn decode(bytes: &[u8], width: u32, height: u32, seed: u64) -> Option<ProceduralTextures> {
    let head = header(width, height, seed);
    let n = width as usize * height as usize;
    let body = head.len() + 6 * n;
    if bytes.len() != body + 8 || bytes[..head.len()] != head[..] {
        return None;
    }
    let sum = u64::from_le_bytes(bytes[body..].try_into().ok()?);
    if fnv1a64(&bytes[..body]) != sum {
        return None;
    }
    let at = |k: usize, len: usize| &bytes[head.len() + k..head.len() + k + len];
    let grey = |k: usize| Image {
        width,
        height,
        data: at(k, n).to_vec(),
    };
    let normals = Image {
        width,
        height,
        data: at(2 * n, 4 * n)
            .chunks_exact(4)
            .map(|c| [c[0], c[1], c[2], c[3]])
            .collect(),
    };
    Some(ProceduralTextures {
        paper: grey(0),
        turbulence: grey(n),
        normals,
    })
}

/// Writes `bytes` to `path` through a temporary file in `dir`, then keeps the [`KEEP`]
/// newest texture files. Silent on every failure.
fn store(dir: &Path, path: &Path, bytes: &[u8]) {
    if std::fs::create_dir_all(dir).is_err() {
        return;
    }
    // Unique per process and per call, so two writers never share a temporary file.
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let tmp = dir.join(format!(".tmp-{}-{n}-{}", std::process::id(), file_name_of(path)));
    if std::fs::write(&tmp, bytes).is_err() || std::fs::rename(&tmp, path).is_err() {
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

    #[test]
    fn a_damaged_file_is_regenerated_and_rewritten() {
        let dir = tempdir("damaged");
        let fresh = ProceduralTextures::generate(30, 20, 3);
        procedural_in(&dir, 30, 20, 3);
        let path = dir.join(file_name(30, 20, 3));
        let good = std::fs::read(&path).unwrap();
        let mut flipped = good.clone();
        flipped[MAGIC.len() + 8 + 4 + 4 + 8 + 100] ^= 1; // one texel byte
        let truncated = good[..good.len() - 1].to_vec();
        let mut other_seed = good.clone();
        other_seed[MAGIC.len() + 16] ^= 1;
        for bad in [flipped, truncated, other_seed, Vec::new()] {
            std::fs::write(&path, &bad).unwrap();
            let t = procedural_in(&dir, 30, 20, 3);
            assert_eq!(t.paper, fresh.paper);
            assert_eq!(t.turbulence, fresh.turbulence);
            assert_eq!(t.normals, fresh.normals);
            assert_eq!(std::fs::read(&path).unwrap(), good, "the file is rewritten whole");
        }
        let _ = std::fs::remove_dir_all(&dir);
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
