//! The gradient methods of MATLAB's `edge`: `sobel`, `prewitt`, `roberts`.
//!
//! Following MATLAB's `edge.m` (R2017a+, the same rules in its code-generation path):
//! 1. `bx = imfilter(I, x_mask, 'replicate')`, `by = imfilter(I, y_mask, 'replicate')`
//!    (correlation) with
//!    - sobel: `y_mask = fspecial('sobel') / 8 = [1 2 1; 0 0 0; -1 -2 -1] / 8`, `x_mask = y_mask'`;
//!    - prewitt: `y_mask = fspecial('prewitt') / 6 = [1 1 1; 0 0 0; -1 -1 -1] / 6`,
//!      `x_mask = y_mask'`;
//!    - roberts: `x_mask = [1 0; 0 -1] / 2` (45°), `y_mask = [0 1; -1 0] / 2` (135°).
//! 2. `b = kx·bx² + ky·by²` with `(kx, ky)` = (1, 1) `'both'`, (0, 1) `'horizontal'`,
//!    (1, 0) `'vertical'`.
//! 3. Threshold: given `t` → `cutoff = t²`; automatic → `cutoff = scale · mean(b)` with
//!    `scale = 4` (sobel, prewitt) or `6` (roberts), reported `t = sqrt(cutoff)` (Pratt, p. 514).
//! 4. `'nothinning'`: `b > cutoff`. `'thinning'`: MATLAB's `computeEdgesWithThinning` — a pixel is
//!    an edge when `b > cutoff` and either
//!    `|bx| ≥ kx·|by| − 100·eps` and it is a maximum against its two "horizontal" neighbours, or
//!    `|by| ≥ ky·|bx| − 100·eps` and it is a maximum against its two "vertical" neighbours; the
//!    neighbours are `b(r + o₁, c − 1) ≤ b(r, c) > b(r + o₂, c + 1)` and
//!    `b(r − 1, c + o₃) ≤ b(r, c) > b(r + 1, c + o₄)` with offsets `o = (0, 0, 0, 0)` for
//!    sobel/prewitt (left/right, up/down) and `(−1, 1, 1, −1)` for roberts (the two diagonals).
//!    A neighbour outside the image counts as satisfied.
//!
//! Octave (octave-image 2.14) computes the same `b` and automatic threshold, but its thinning
//! (`simple_thinning`) zeroes `b ≤ cutoff` and then keeps strict maxima horizontally OR
//! vertically, without the gradient-direction test, with `<` on both sides and zero outside the
//! image, and always along rows/columns (also for roberts); Octave's roberts takes no direction.
//! MATLAB's rule is used here.

use ndarray::{array, Array2, ArrayView2, Zip};

use super::{Direction, Thinning};
use crate::filters::{imfilter, Boundary, ImfilterOptions};

/// Which derivative masks are used.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Operator {
    /// `[1 2 1; 0 0 0; -1 -2 -1] / 8` and its transpose.
    Sobel,
    /// `[1 1 1; 0 0 0; -1 -1 -1] / 6` and its transpose.
    Prewitt,
    /// `[1 0; 0 -1] / 2` and `[0 1; -1 0] / 2`.
    Roberts,
}

/// MATLAB's `eps` (of `double`), as used in the thinning tolerance `100 * eps`.
const THINNING_TOLERANCE: f64 = 100.0 * f64::EPSILON;

/// The gradients `(bx, by)` of MATLAB's `edge` for `operator` (see the module documentation).
pub(super) fn gradients(a: ArrayView2<'_, f64>, operator: Operator) -> (Array2<f64>, Array2<f64>) {
    let (x_mask, y_mask) = match operator {
        Operator::Sobel => {
            let y = array![[1.0, 2.0, 1.0], [0.0, 0.0, 0.0], [-1.0, -2.0, -1.0]] / 8.0;
            (y.t().to_owned(), y)
        }
        Operator::Prewitt => {
            let y = array![[1.0, 1.0, 1.0], [0.0, 0.0, 0.0], [-1.0, -1.0, -1.0]] / 6.0;
            (y.t().to_owned(), y)
        }
        Operator::Roberts => (
            array![[1.0, 0.0], [0.0, -1.0]] / 2.0,
            array![[0.0, 1.0], [-1.0, 0.0]] / 2.0,
        ),
    };
    let opts = ImfilterOptions {
        boundary: Boundary::Replicate,
        ..Default::default()
    };
    (
        imfilter(a, x_mask.view(), &opts),
        imfilter(a, y_mask.view(), &opts),
    )
}

/// Edge map, threshold and the gradients `(bx, by)` of the gradient methods (MATLAB's four
/// outputs); `threshold` is the user's `t` (already checked `≥ 0`) or `None` for the automatic
/// one. `a` must not be empty.
pub(super) fn detect(
    a: ArrayView2<'_, f64>,
    operator: Operator,
    threshold: Option<f64>,
    direction: Direction,
    thinning: Thinning,
) -> Detected {
    let offsets = match operator {
        Operator::Roberts => [-1, 1, 1, -1],
        Operator::Sobel | Operator::Prewitt => [0, 0, 0, 0],
    };
    detect_with(a, operator, threshold, direction, thinning, offsets)
}

/// `edge(a, 'roberts')` thinned as sobel and prewitt are, against the neighbours along the
/// row and the column (offsets `(0, 0, 0, 0)`) instead of the diagonals: the mistake
/// [`super::roberts_thinned_along_axes`] names.
pub(super) fn roberts_along_axes(a: ArrayView2<'_, f64>) -> Array2<bool> {
    let (map, _, _) = detect_with(
        a,
        Operator::Roberts,
        None,
        Direction::Both,
        Thinning::On,
        [0, 0, 0, 0],
    );
    map
}

/// [`detect`] with the thinning's neighbour `offsets` given.
fn detect_with(
    a: ArrayView2<'_, f64>,
    operator: Operator,
    threshold: Option<f64>,
    direction: Direction,
    thinning: Thinning,
    offsets: [isize; 4],
) -> Detected {
    let (bx, by) = gradients(a, operator);
    let (kx, ky) = match direction {
        Direction::Both => (1.0, 1.0),
        Direction::Horizontal => (0.0, 1.0),
        Direction::Vertical => (1.0, 0.0),
    };
    let b = Zip::from(&bx)
        .and(&by)
        .map_collect(|&x, &y| kx * x * x + ky * y * y);
    let (cutoff, threshold) = match threshold {
        Some(t) => (t * t, t),
        None => {
            let scale = match operator {
                Operator::Roberts => 6.0,
                Operator::Sobel | Operator::Prewitt => 4.0,
            };
            let cutoff = scale * b.sum() / b.len() as f64;
            (cutoff, cutoff.sqrt())
        }
    };
    let map = match thinning {
        Thinning::Off => b.mapv(|v| v > cutoff),
        Thinning::On => thin(b.view(), bx.view(), by.view(), (kx, ky), offsets, cutoff),
    };
    (map, threshold, (bx, by))
}

/// What [`detect`] returns: edge map, threshold used, `(bx, by)`.
pub(super) type Detected = (Array2<bool>, f64, (Array2<f64>, Array2<f64>));

/// MATLAB's `computeEdgesWithThinning` (see the module documentation, step 4).
fn thin(
    b: ArrayView2<'_, f64>,
    bx: ArrayView2<'_, f64>,
    by: ArrayView2<'_, f64>,
    (kx, ky): (f64, f64),
    offsets: [isize; 4],
    cutoff: f64,
) -> Array2<bool> {
    let (m, n) = b.dim();
    // b at (r, c), or None outside the image.
    let at = |r: isize, c: isize| {
        (r >= 0 && c >= 0 && (r as usize) < m && (c as usize) < n)
            .then(|| b[(r as usize, c as usize)])
    };
    Array2::from_shape_fn((m, n), |(r, c)| {
        let v = b[(r, c)];
        if v <= cutoff {
            return false;
        }
        let (ri, ci) = (r as isize, c as isize);
        let left = at(ri + offsets[0], ci - 1).is_none_or(|w| w <= v);
        let right = at(ri + offsets[1], ci + 1).is_none_or(|w| v > w);
        let up = at(ri - 1, ci + offsets[2]).is_none_or(|w| w <= v);
        let down = at(ri + 1, ci + offsets[3]).is_none_or(|w| v > w);
        let (gx, gy) = (bx[(r, c)].abs(), by[(r, c)].abs());
        (gx >= kx * gy - THINNING_TOLERANCE && left && right)
            || (gy >= ky * gx - THINNING_TOLERANCE && up && down)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 7×7, columns 0–2 dark (0), columns 3–6 bright (1).
    fn vertical_step() -> Array2<f64> {
        Array2::from_shape_fn((7, 7), |(_, c)| if c >= 3 { 1.0 } else { 0.0 })
    }

    fn columns(map: &Array2<bool>) -> Vec<usize> {
        (0..map.ncols())
            .filter(|&c| map.column(c).iter().any(|&e| e))
            .collect()
    }

    #[test]
    fn sobel_and_prewitt_gradients_of_a_step() {
        // x_mask = [1 0 -1; 2 0 -2; 1 0 -1] / 8 correlated: bx(c) = 4 (A(c−1) − A(c+1)) / 8,
        // −0.5 at columns 2 and 3; prewitt 3 (A(c−1) − A(c+1)) / 6, the same up to rounding.
        // by = 0 (prewitt: 1/6 + 1/6 + 1/6 − 1/6 − 1/6 − 1/6 leaves a rounding residue).
        for op in [Operator::Sobel, Operator::Prewitt] {
            let (bx, by) = gradients(vertical_step().view(), op);
            for r in 0..7 {
                let expected = [0.0, 0.0, -0.5, -0.5, 0.0, 0.0, 0.0];
                for (got, want) in bx.row(r).iter().zip(expected) {
                    assert!((got - want).abs() < 1e-15, "{op:?} {got} vs {want}");
                }
            }
            assert!(by.iter().all(|&v| v.abs() < 1e-15), "{by:?}");
        }
    }

    #[test]
    fn thinning_keeps_the_first_bright_column() {
        // b = 0.25 at columns 2 and 3. Column 2 fails `b(2) > b(3)` (strict on the right), column 3
        // passes `b(2) <= b(3)` and `b(3) > b(4) = 0`: MATLAB's tie rule puts the edge at
        // column 3, every row (replicate padding makes the border rows equal).
        for op in [Operator::Sobel, Operator::Prewitt] {
            let (map, t, _) = detect(
                vertical_step().view(),
                op,
                Some(0.1),
                Direction::Both,
                Thinning::On,
            );
            assert_eq!(t, 0.1);
            assert_eq!(columns(&map), vec![3]);
            assert!(map.column(3).iter().all(|&e| e));
            // Without thinning both columns with b = 0.25 > 0.01.
            let (map, _, _) = detect(
                vertical_step().view(),
                op,
                Some(0.1),
                Direction::Both,
                Thinning::Off,
            );
            assert_eq!(columns(&map), vec![2, 3]);
            assert_eq!(map.iter().filter(|&&e| e).count(), 14);
        }
    }

    #[test]
    fn automatic_threshold_is_sqrt_of_4_mean_b() {
        // mean(b) = 14 · 0.25 / 49 = 1/14, cutoff = 4/14 > 0.25: no edge survives.
        let (map, t, _) = detect(
            vertical_step().view(),
            Operator::Sobel,
            None,
            Direction::Both,
            Thinning::On,
        );
        assert!((t - (4.0f64 / 14.0).sqrt()).abs() < 1e-15);
        assert!(map.iter().all(|&e| !e));
    }

    #[test]
    fn direction_selects_the_derivative() {
        // A vertical step has only bx: 'horizontal' (ky only) sees nothing.
        let run = |a: &Array2<f64>, direction| {
            detect(
                a.view(),
                Operator::Sobel,
                Some(0.1),
                direction,
                Thinning::On,
            )
            .0
        };
        assert!(run(&vertical_step(), Direction::Horizontal)
            .iter()
            .all(|&e| !e));
        // 'vertical' (kx = 1, ky = 0) finds column 3, and one more pixel: with ky = 0 MATLAB's
        // second test `|by| ≥ ky·|bx| − 100 eps` always holds, so column 2 qualifies wherever
        // its vertical comparisons hold — only in the last row, whose lower neighbour is outside
        // (`b(r, c) > b(r + 1, c)` counts as satisfied there; in the other rows 0.25 > 0.25 fails).
        let mut expected = column_map(3);
        expected[(6, 2)] = true;
        assert_eq!(run(&vertical_step(), Direction::Vertical), expected);
        // The transposed step, 'horizontal': the transposed answer.
        let step_t = vertical_step().t().to_owned();
        assert_eq!(run(&step_t, Direction::Horizontal), expected.t().to_owned());
    }

    fn column_map(c: usize) -> Array2<bool> {
        Array2::from_shape_fn((7, 7), |(_, j)| j == c)
    }

    #[test]
    fn roberts_on_a_step() {
        // bx = (A(r,c) − A(r+1,c+1)) / 2 = −0.5 and by = (A(r,c+1) − A(r+1,c)) / 2 = 0.5 at
        // column 2 only, so b = 0.5 there. Automatic: cutoff = 6 · (7 · 0.5 / 49) = 6/14 < 0.5.
        // Thinning compares the diagonal neighbours b(r−1,c−1) = 0 and b(r+1,c+1) = 0.
        let (map, t, _) = detect(
            vertical_step().view(),
            Operator::Roberts,
            None,
            Direction::Both,
            Thinning::On,
        );
        assert!((t - (6.0f64 / 14.0).sqrt()).abs() < 1e-15);
        assert_eq!(map, column_map(2));
    }

    #[test]
    fn roberts_thinning_uses_diagonals() {
        // A single bright pixel at (2, 2) of a 5×5 zero image. Roberts b = (bx² + by²):
        // (2,2): bx = 1/2, by = 0 → 0.25; (1,1): bx = −1/2 → 0.25; (1,2): by = −1/2 → 0.25;
        // (2,1): by = 1/2 → 0.25. All four equal; with the diagonal rule (offsets −1, 1, 1, −1)
        // (1,1) fails b(1,1) > b(2,2) and (2,2) passes b(1,1) <= b(2,2) > b(3,3) = 0; (1,2) and
        // (2,1) are diagonal neighbours of each other on the anti-diagonal: (2,1) passes
        // b(1,2) <= b(2,1) > b(3,0) = 0 and (1,2) fails b(1,2) > b(2,1).
        let mut a = Array2::zeros((5, 5));
        a[(2, 2)] = 1.0;
        let (map, _, _) = detect(
            a.view(),
            Operator::Roberts,
            Some(0.1),
            Direction::Both,
            Thinning::On,
        );
        let on: Vec<(usize, usize)> = map
            .indexed_iter()
            .filter(|(_, &e)| e)
            .map(|(p, _)| p)
            .collect();
        assert_eq!(on, vec![(2, 1), (2, 2)]);
    }
}
