//! The painted tiles: which `TILE × TILE` tiles of the frame the geometry can cover
//! ([`covered_tiles`]), grown by how far the post passes reach ([`TileMask::grown`]), as the
//! rectangles the GPU's post passes draw in ([`TileMask::spans`]).

use super::bounds::{screen_point, ScreenHull};
use super::Triangles;
use glam::{DMat4, DVec3};

/// The side of a painted tile, in pixels.
pub const TILE: u32 = 32;

/// A set of `tile × tile` tiles over a `width × height` image (the last column and row may
/// be cut by the image's edge), row-major.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TileMask {
    /// The tile side, in pixels (≥ 1).
    pub tile: u32,
    /// The image's width, in pixels.
    pub width: u32,
    /// The image's height, in pixels.
    pub height: u32,
    /// Tiles per row: `⌈width / tile⌉`.
    pub cols: u32,
    /// Tiles per column: `⌈height / tile⌉`.
    pub rows: u32,
    /// `cols × rows` flags, row-major: the tile is in the set.
    pub set: Vec<bool>,
}

impl TileMask {
    /// No tile of a `width × height` image (`tile` ≥ 1).
    pub fn empty(width: u32, height: u32, tile: u32) -> TileMask {
        let tile = tile.max(1);
        let (cols, rows) = (width.div_ceil(tile), height.div_ceil(tile));
        TileMask {
            tile,
            width,
            height,
            cols,
            rows,
            set: vec![false; cols as usize * rows as usize],
        }
    }

    /// Every tile.
    pub fn full(width: u32, height: u32, tile: u32) -> TileMask {
        let mut m = TileMask::empty(width, height, tile);
        m.set.fill(true);
        m
    }

    /// Adds every tile that the pixel rectangle `[x0, x1) × [y0, y1)` (inside the image)
    /// touches.
    pub fn add_rect(&mut self, [x0, y0, x1, y1]: [u32; 4]) {
        if x0 >= x1 || y0 >= y1 {
            return;
        }
        let t = self.tile;
        let (c1, r1) = ((x1 - 1) / t, (y1 - 1) / t);
        for r in y0 / t..=r1.min(self.rows - 1) {
            let row = (r * self.cols) as usize;
            for c in x0 / t..=c1.min(self.cols - 1) {
                self.set[row + c as usize] = true;
            }
        }
    }

    /// Adds every tile of `other`. Precondition: `other` has the same image and tile size.
    pub fn add(&mut self, other: &TileMask) {
        debug_assert_eq!(
            (self.width, self.height, self.tile),
            (other.width, other.height, other.tile)
        );
        for (s, &o) in self.set.iter_mut().zip(&other.set) {
            *s |= o;
        }
    }

    /// The tiles of the set that are not in `other`. Precondition: `other` has the same image
    /// and tile size.
    pub fn without(&self, other: &TileMask) -> TileMask {
        debug_assert_eq!(
            (self.width, self.height, self.tile),
            (other.width, other.height, other.tile)
        );
        TileMask {
            set: self.set.iter().zip(&other.set).map(|(&s, &o)| s && !o).collect(),
            ..self.clone()
        }
    }

    /// The tiles in the set.
    pub fn count(&self) -> usize {
        self.set.iter().filter(|&&s| s).count()
    }

    /// Every tile is in the set.
    pub fn is_full(&self) -> bool {
        self.set.iter().all(|&s| s)
    }

    /// The set grown by `margin` pixels: every tile within `⌈margin / tile⌉` tiles of one in
    /// the set, in x and in y (a square). It holds every pixel within `margin` pixels, in x
    /// and in y, of a pixel of the set's tiles.
    pub fn grown(&self, margin: u32) -> TileMask {
        let reach = margin.div_ceil(self.tile);
        let (cols, rows) = (self.cols as usize, self.rows as usize);
        let reach = reach.min(self.cols.max(self.rows)) as usize;
        // Separable: along the rows, then along the columns.
        let mut across = vec![false; self.set.len()];
        for r in 0..rows {
            for c in (0..cols).filter(|&c| self.set[r * cols + c]) {
                across[r * cols + c.saturating_sub(reach)..=r * cols + (c + reach).min(cols - 1)].fill(true);
            }
        }
        let mut out = TileMask {
            set: vec![false; self.set.len()],
            ..self.clone()
        };
        for c in 0..cols {
            for r in (0..rows).filter(|&r| across[r * cols + c]) {
                for rr in r.saturating_sub(reach)..=(r + reach).min(rows - 1) {
                    out.set[rr * cols + c] = true;
                }
            }
        }
        out
    }

    /// The set as pixel rectangles `[x0, y0, x1, y1]` (end exclusive, cut at the image's
    /// edge), disjoint, covering exactly the set's pixels: each row's runs of tiles, a run
    /// merged with the one below it when they span the same columns. Empty for an empty set;
    /// one rectangle, the whole image, for a full one.
    pub fn spans(&self) -> Vec<[u32; 4]> {
        let t = self.tile;
        let (cols, rows) = (self.cols as usize, self.rows as usize);
        let mut out: Vec<[u32; 4]> = Vec::new();
        // The spans that the previous row may extend: (first column, end column, index in out).
        let mut open: Vec<(usize, usize, usize)> = Vec::new();
        for r in 0..rows {
            let y0 = r as u32 * t;
            let y1 = (y0 + t).min(self.height);
            let mut next = Vec::new();
            let mut c = 0;
            while c < cols {
                if !self.set[r * cols + c] {
                    c += 1;
                    continue;
                }
                let start = c;
                while c < cols && self.set[r * cols + c] {
                    c += 1;
                }
                match open.iter().find(|o| o.0 == start && o.1 == c) {
                    Some(&(_, _, i)) => {
                        out[i][3] = y1;
                        next.push((start, c, i));
                    }
                    None => {
                        let x0 = start as u32 * t;
                        let x1 = (c as u32 * t).min(self.width);
                        out.push([x0, y0, x1, y1]);
                        next.push((start, c, out.len() - 1));
                    }
                }
            }
            open = next;
        }
        out
    }

    /// The smallest rectangle holding the set (`None` when it is empty): [`bounds_of`] its
    /// spans.
    pub fn bounds(&self) -> Option<[u32; 4]> {
        bounds_of(&self.spans())
    }

    /// The share of the image's pixels in the set (1 = all; 0 for an empty image):
    /// [`area_of`] its spans over the image's.
    pub fn fraction(&self) -> f64 {
        let total = u64::from(self.width) * u64::from(self.height);
        if total == 0 {
            0.0
        } else {
            area_of(&self.spans()) as f64 / total as f64
        }
    }
}

/// The smallest rectangle holding every rectangle of `spans` (`None` for none).
pub fn bounds_of(spans: &[[u32; 4]]) -> Option<[u32; 4]> {
    spans
        .iter()
        .copied()
        .reduce(|a, b| [a[0].min(b[0]), a[1].min(b[1]), a[2].max(b[2]), a[3].max(b[3])])
}

/// The pixels that the disjoint rectangles `spans` hold.
pub fn area_of(spans: &[[u32; 4]]) -> u64 {
    spans
        .iter()
        .map(|s| u64::from(s[2] - s[0]) * u64::from(s[3] - s[1]))
        .sum()
}

/// The tiles that `tris` can cover through `view_proj` on a `width × height` image: a
/// conservative binning of the projected triangles. Each drawable triangle (whole, its
/// indices in range of the three vertex slices, its positions finite: the ones the GPU upload
/// and the rasteriser keep) adds the tiles of its [`super::projected_bounds`] rectangle,
/// which holds every pixel whose centre it can cover, with half a pixel to spare for the
/// GPU's sub-pixel snapping. A triangle wholly behind the near plane (every clip z < 0) or
/// the eye (every clip w ≤ 0) adds nothing; one with some vertex behind, or with a clip
/// coordinate that is not finite, makes every tile covered (its clipped outline is not
/// bounded by its vertices' projections).
///
/// Preconditions: none; a zero-size image gives an empty mask.
///
/// See also: `inkwash_gpu::graph`'s painted region, which draws the post passes in
/// [`TileMask::grown`]'s [`TileMask::spans`].
pub fn covered_tiles(tris: &Triangles<'_>, view_proj: DMat4, width: u32, height: u32, tile: u32) -> TileMask {
    let mut mask = TileMask::empty(width, height, tile);
    if width == 0 || height == 0 {
        return mask;
    }
    let (wf, hf) = (f64::from(width), f64::from(height));
    let nv = tris.positions.len().min(tris.normals.len()).min(tris.colors.len());
    // Each vertex projected once: its clip point and its screen point (None: behind or not
    // finite, projected_bounds's rule).
    let clip: Vec<_> = tris.positions[..nv]
        .iter()
        .map(|p| view_proj * DVec3::from(p.map(f64::from)).extend(1.0))
        .collect();
    let screen: Vec<Option<(f64, f64)>> = clip.iter().map(|&c| screen_point(c, wf, hf)).collect();
    for t in tris.indices.chunks_exact(3) {
        if !t.iter().all(|&i| (i as usize) < nv) {
            continue;
        }
        if !t
            .iter()
            .all(|&i| tris.positions[i as usize].iter().all(|c| c.is_finite()))
        {
            continue;
        }
        let c = [clip[t[0] as usize], clip[t[1] as usize], clip[t[2] as usize]];
        // Wholly behind the near plane (every z < 0) or the eye (every w ≤ 0): every point of
        // the triangle is, so none is drawn.
        if c.iter().all(|c| c.z < 0.0) || c.iter().all(|c| c.w <= 0.0) {
            continue;
        }
        let mut hull = ScreenHull::EMPTY;
        for &i in t {
            match screen[i as usize] {
                Some(s) => hull.add(s),
                None => return TileMask::full(width, height, tile),
            }
        }
        if let Some(r) = hull.pixel_rect(wf, hf) {
            mask.add_rect(r);
        }
    }
    mask
}
