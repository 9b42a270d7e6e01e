//! Recursive division of an image into rectangles of equal ink (Ahmed, NPAR 2014, Sec. 3).
//!
//! The density ρ (1 − intensity, the README's Conventions) is piecewise constant over pixels: pixel (r, c)
//! covers [c, c+1) × [r, r+1). Its cumulative integral F(x, y) = ∫₀ˣ∫₀ʸ ρ is therefore bilinear
//! inside every pixel and equals the 2-D prefix sum S at pixel corners, so bilinear
//! interpolation of S gives the exact mass of any rectangle, fractional bounds included. A split
//! position is found by binary search over the pixel columns (or rows) of the cumulative sums and
//! then solved exactly inside the one column where the mass is linear in x.
//!
//! References: Abdalla G. M. Ahmed, "Modular Line-based Halftoning via Recursive Division",
//! NPAR 2014, pp. 41–48, doi:10.1145/2630397.2630403 (the cumulative density table and the
//! binary search are the paper's suggestion).

use ndarray::{Array2, ArrayView2};

/// The deepest subdivision [`subdivide`] accepts: 2^24 ≈ 16.8 million regions.
pub const MAX_DEPTH: u32 = 24;

/// Relative size (to the total mass) under which a region counts as empty (zero mass): the
/// rounding noise of the prefix sums is about 1e-16 of the total, far below it.
const ZERO_MASS: f64 = 1e-12;

/// Orientation of the cut that created a region.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Cut {
    /// A vertical line x = const: the parent was split into a left and a right half.
    Vertical,
    /// A horizontal line y = const: the parent was split into a top and a bottom half.
    Horizontal,
}

/// One rectangle of the subdivision, in pixel coordinates (x = column, y = row, origin at the
/// top-left corner of the image): it covers [x0, x1] × [y0, y1].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Region {
    /// Left edge.
    pub x0: f64,
    /// Top edge.
    pub y0: f64,
    /// Right edge.
    pub x1: f64,
    /// Bottom edge.
    pub y1: f64,
    /// The cut that separated this region from its sibling; `None` only for depth 0 (the whole
    /// image).
    pub last_cut: Option<Cut>,
}

impl Region {
    /// The whole `width` × `height` image, [0, W] × [0, H]: depth 0 of the subdivision.
    pub fn whole(width: usize, height: usize) -> Self {
        Region {
            x0: 0.0,
            y0: 0.0,
            x1: width as f64,
            y1: height as f64,
            last_cut: None,
        }
    }

    /// The centre ((x0 + x1) / 2, (y0 + y1) / 2) as `(x, y)`: where the region's dot goes.
    pub fn centre(&self) -> (f64, f64) {
        (0.5 * (self.x0 + self.x1), 0.5 * (self.y0 + self.y1))
    }

    /// Width × height in px².
    pub fn area(&self) -> f64 {
        (self.x1 - self.x0) * (self.y1 - self.y0)
    }
}

/// The cumulative density table S, `(H + 1, W + 1)` float64, S[r][c] = Σ ρ over rows < r and
/// columns < c, with the exact integral of the piecewise-constant density over any rectangle.
#[derive(Debug, Clone)]
pub struct PrefixSums {
    /// S row-major, `(h + 1) · (w + 1)` values (a flat vector: the split search reads it in its
    /// innermost loop, where 2-D indexing costs a third of the time).
    s: Vec<f64>,
    w: usize,
    h: usize,
}

impl PrefixSums {
    /// Builds S from an `(H, W)` density image.
    pub fn new(density: ArrayView2<'_, f64>) -> Self {
        let (h, w) = density.dim();
        let w1 = w + 1;
        let mut s = vec![0.0; (h + 1) * w1];
        for (r, row) in density.rows().into_iter().enumerate() {
            let (done, rest) = s.split_at_mut((r + 1) * w1);
            let prev = &done[r * w1..];
            let cur = &mut rest[..w1];
            let mut acc = 0.0;
            for (c, &v) in row.iter().enumerate() {
                acc += v;
                cur[c + 1] = prev[c + 1] + acc;
            }
        }
        Self { s, w, h }
    }

    /// S as an `(H + 1, W + 1)` float64 array.
    pub fn table(&self) -> Array2<f64> {
        Array2::from_shape_fn((self.h + 1, self.w + 1), |(r, c)| {
            self.s[r * (self.w + 1) + c]
        })
    }

    /// The total mass Σ ρ of the image.
    pub fn total(&self) -> f64 {
        self.s[self.s.len() - 1]
    }

    /// F(x, y) = ∫₀ˣ∫₀ʸ ρ, the bilinear interpolation of S (exact for piecewise-constant
    /// pixels). `x` in [0, W], `y` in [0, H]; values outside are clamped.
    pub fn cumulative(&self, x: f64, y: f64) -> f64 {
        let (h, w) = (self.h, self.w);
        if h == 0 || w == 0 {
            return 0.0;
        }
        let (c, u) = cell(x, w);
        let (r, t) = cell(y, h);
        let i = r * (w + 1) + c;
        let j = i + w + 1;
        let top = (1.0 - u) * self.s[i] + u * self.s[i + 1];
        let bottom = (1.0 - u) * self.s[j] + u * self.s[j + 1];
        (1.0 - t) * top + t * bottom
    }

    /// The mass ∫∫ ρ over [x0, x1] × [y0, y1] in ink·px² (a fully black pixel has mass 1).
    pub fn mass(&self, x0: f64, y0: f64, x1: f64, y1: f64) -> f64 {
        self.cumulative(x1, y1) - self.cumulative(x0, y1) - self.cumulative(x1, y0)
            + self.cumulative(x0, y0)
    }

    /// The mass of `region`.
    pub fn region_mass(&self, region: &Region) -> f64 {
        self.mass(region.x0, region.y0, region.x1, region.y1)
    }
}

/// The pixel index holding coordinate `v` and the fraction of the way through it, for `n`
/// pixels: `v` is clamped to [0, n] and `v = n` maps to (n − 1, 1).
fn cell(v: f64, n: usize) -> (usize, f64) {
    let v = v.clamp(0.0, n as f64);
    // In [0, n − 1] after the clamp and `min`, so the cast is exact.
    let i = (v.floor() as usize).min(n - 1);
    (i, v - i as f64)
}

/// Recursively divides the `(H, W)` density image into 2^`depth` rectangles of equal mass.
///
/// Each region is split along its longer side (ties, i.e. squares, are cut by a vertical line
/// x = const) at the position where the two halves have equal mass; the position is exact (see
/// the module doc). A region whose mass is below 1e-12 of the image's total (a white region, or
/// an all-white image) is split at its geometric midpoint instead. `depth` 0 returns the whole
/// image; the documented default is 12 (4,096 regions).
///
/// Returns the 2^`depth` leaves in depth-first order, first half (left, or top) first, so that
/// leaves `2k` and `2k + 1` are siblings and consecutive leaves are spatially close. The regions
/// tile [0, W] × [0, H] exactly. Refuses `depth` above [`MAX_DEPTH`] and a density with NaN or
/// infinite values.
///
/// References: Ahmed, NPAR 2014, Sec. 3 (recursive division into rectangles of equal ink).
pub fn subdivide(density: ArrayView2<'_, f64>, depth: u32) -> Result<Vec<Region>, String> {
    if depth > MAX_DEPTH {
        return Err(format!(
            "depth {depth} is too deep: at most {MAX_DEPTH} (2^{MAX_DEPTH} regions)"
        ));
    }
    // The fast scan first; the (slower) indexed search only to name the bad value.
    if density.iter().any(|v| !v.is_finite()) {
        return Err(match density.indexed_iter().find(|(_, v)| !v.is_finite()) {
            Some(((r, c), v)) => format!("density at row {r}, column {c} is {v}, not finite"),
            None => "density has a value that is not finite".into(),
        });
    }
    let table = PrefixSums::new(density);
    let (h, w) = density.dim();
    let whole = Region::whole(w, h);
    let tol = ZERO_MASS * table.total();
    let mut leaves = Vec::with_capacity(1 << depth);
    divide(&table, whole, depth, tol, &mut leaves);
    Ok(leaves)
}

fn divide(table: &PrefixSums, region: Region, depth: u32, tol: f64, leaves: &mut Vec<Region>) {
    if depth == 0 {
        leaves.push(region);
        return;
    }
    let (first, second) = split(table, &region, tol);
    divide(table, first, depth - 1, tol, leaves);
    divide(table, second, depth - 1, tol, leaves);
}

/// Splits `region` into two halves of equal mass across its longer side.
fn split(table: &PrefixSums, region: &Region, tol: f64) -> (Region, Region) {
    let Region { x0, y0, x1, y1, .. } = *region;
    if x1 - x0 >= y1 - y0 {
        // Mass left of x: a piecewise-linear function of x with knots at integer columns.
        let g = |x: f64| table.cumulative(x, y1) - table.cumulative(x, y0);
        let x = equal_split(g, x0, x1, tol);
        let cut = Some(Cut::Vertical);
        (
            Region {
                x1: x,
                last_cut: cut,
                ..*region
            },
            Region {
                x0: x,
                last_cut: cut,
                ..*region
            },
        )
    } else {
        let g = |y: f64| table.cumulative(x1, y) - table.cumulative(x0, y);
        let y = equal_split(g, y0, y1, tol);
        let cut = Some(Cut::Horizontal);
        (
            Region {
                y1: y,
                last_cut: cut,
                ..*region
            },
            Region {
                y0: y,
                last_cut: cut,
                ..*region
            },
        )
    }
}

/// The position p in [lo, hi] with g(p) − g(lo) = (g(hi) − g(lo)) / 2, for g non-decreasing and
/// linear between consecutive integers: binary search for the first integer knot at or past the
/// target, then the linear solve inside the last interval. Midpoint when the mass is ≤ `tol`.
fn equal_split(g: impl Fn(f64) -> f64, lo: f64, hi: f64, tol: f64) -> f64 {
    let (g_lo, g_hi) = (g(lo), g(hi));
    if g_hi - g_lo <= tol {
        return 0.5 * (lo + hi);
    }
    let target = g_lo + 0.5 * (g_hi - g_lo);
    // Integer knots strictly inside (lo, hi): first..=last (empty when first > last). Bounds
    // are within [0, W] or [0, H], so the casts are exact.
    let first = lo.floor() as i64 + 1;
    let last = hi.ceil() as i64 - 1;
    // Binary search: smallest k in [first, last + 1) with g(k) ≥ target (last + 1 = none).
    let (mut a, mut b) = (first, last + 1);
    while a < b {
        let mid = a + (b - a) / 2;
        if g(mid as f64) >= target {
            b = mid;
        } else {
            a = mid + 1;
        }
    }
    let right = if a <= last { a as f64 } else { hi };
    let left = if a > first { (a - 1) as f64 } else { lo };
    let (g_left, g_right) = (g(left), g(right));
    let slope = g_right - g_left;
    if slope <= 0.0 {
        return right;
    }
    (left + (target - g_left) / slope * (right - left)).clamp(left, right)
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::{array, Array2};

    fn bounds(r: &Region) -> [f64; 4] {
        [r.x0, r.y0, r.x1, r.y1]
    }

    #[test]
    fn uniform_4x4_at_depth_2_gives_quadrants() {
        // Square → vertical cut at x = 2; each 2×4 half is taller → horizontal cut at y = 2.
        let regions = subdivide(Array2::from_elem((4, 4), 0.5).view(), 2).unwrap();
        let got: Vec<_> = regions.iter().map(bounds).collect();
        assert_eq!(
            got,
            vec![
                [0.0, 0.0, 2.0, 2.0],
                [0.0, 2.0, 2.0, 4.0],
                [2.0, 0.0, 4.0, 2.0],
                [2.0, 2.0, 4.0, 4.0],
            ]
        );
        assert_eq!(regions[0].last_cut, Some(Cut::Horizontal));
    }

    #[test]
    fn black_white_pair_splits_inside_the_black_pixel() {
        // Densities (1, 0): all mass in [0, 1); half of it lies left of x = 0.5.
        let regions = subdivide(array![[1.0, 0.0]].view(), 1).unwrap();
        assert_eq!(regions[0].x1, 0.5);
        assert_eq!(regions[1].x0, 0.5);
        assert_eq!(regions[0].last_cut, Some(Cut::Vertical));
    }

    #[test]
    fn one_dark_pixel_gets_the_split_at_the_right_fraction() {
        // Row densities (0.2, 1.0, 0.2, 0.2): total 1.6, half 0.8. Left of x = 1 lies 0.2, so
        // the split is 0.6 of the way into pixel 1: x = 1.6.
        let regions = subdivide(array![[0.2, 1.0, 0.2, 0.2]].view(), 1).unwrap();
        assert!((regions[0].x1 - 1.6).abs() < 1e-12, "{}", regions[0].x1);
    }

    #[test]
    fn zero_mass_splits_at_the_midpoint() {
        let regions = subdivide(Array2::zeros((2, 6)).view(), 1).unwrap();
        assert_eq!(bounds(&regions[0]), [0.0, 0.0, 3.0, 2.0]);
    }

    #[test]
    fn table_is_the_prefix_sum() {
        // [[1, 2], [3, 4]]: S = [[0, 0, 0], [0, 1, 3], [0, 4, 10]].
        let t = PrefixSums::new(array![[1.0, 2.0], [3.0, 4.0]].view());
        assert_eq!(
            t.table(),
            array![[0.0, 0.0, 0.0], [0.0, 1.0, 3.0], [0.0, 4.0, 10.0]]
        );
        assert_eq!(t.total(), 10.0);
    }

    #[test]
    fn fractional_mass_is_the_integral() {
        // [0.5, 1.5] × [0, 1] over densities (1, 3): 0.5·1 + 0.5·3 = 2.
        let t = PrefixSums::new(array![[1.0, 3.0]].view());
        assert!((t.mass(0.5, 0.0, 1.5, 1.0) - 2.0).abs() < 1e-12);
        assert!((t.mass(0.0, 0.25, 2.0, 0.75) - 2.0).abs() < 1e-12);
    }

    #[test]
    fn refuses_excessive_depth_and_non_finite_density() {
        assert!(subdivide(Array2::zeros((2, 2)).view(), MAX_DEPTH + 1).is_err());
        assert!(subdivide(array![[0.5, f64::NAN]].view(), 1).is_err());
    }

    /// A deterministic non-uniform "photo" crop with smooth and sharp features.
    fn photo() -> Array2<f64> {
        Array2::from_shape_fn((37, 53), |(r, c)| {
            let v = 0.5 + 0.4 * ((r as f64 * 0.31).sin() * (c as f64 * 0.17).cos());
            if (10..14).contains(&r) {
                0.0
            } else {
                v
            }
        })
    }

    #[test]
    fn leaves_have_equal_mass_and_tile_the_image() {
        let density = photo();
        let depth = 8;
        let regions = subdivide(density.view(), depth).unwrap();
        assert_eq!(regions.len(), 1 << depth);
        let t = PrefixSums::new(density.view());
        let expected = t.total() / regions.len() as f64;
        for r in &regions {
            let m = t.region_mass(r);
            assert!((m - expected).abs() <= 1e-9 * expected, "{m} vs {expected}");
            assert!(r.x0 >= 0.0 && r.x1 <= 53.0 && r.y0 >= 0.0 && r.y1 <= 37.0);
            assert!(r.x0 <= r.x1 && r.y0 <= r.y1);
        }
        let area: f64 = regions.iter().map(Region::area).sum();
        assert!((area - 53.0 * 37.0).abs() < 1e-9);
        // Pairwise interiors disjoint: with areas summing to W·H, the regions tile the image.
        for (i, a) in regions.iter().enumerate() {
            for b in &regions[i + 1..] {
                let dx = a.x1.min(b.x1) - a.x0.max(b.x0);
                let dy = a.y1.min(b.y1) - a.y0.max(b.y0);
                assert!(dx <= 1e-12 || dy <= 1e-12, "{a:?} overlaps {b:?}");
            }
        }
    }

    #[test]
    fn siblings_share_their_cut() {
        let regions = subdivide(photo().view(), 6).unwrap();
        for pair in regions.chunks(2) {
            match pair[0].last_cut {
                Some(Cut::Vertical) => assert_eq!(pair[0].x1, pair[1].x0),
                Some(Cut::Horizontal) => assert_eq!(pair[0].y1, pair[1].y0),
                None => panic!("a leaf below depth 0 has a cut"),
            }
            assert_eq!(pair[0].last_cut, pair[1].last_cut);
        }
    }

    #[test]
    fn deterministic() {
        let a = subdivide(photo().view(), 10).unwrap();
        let b = subdivide(photo().view(), 10).unwrap();
        assert_eq!(a, b);
    }
}
