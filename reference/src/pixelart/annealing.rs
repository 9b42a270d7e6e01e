//! The palette of pixel art by mass-constrained deterministic annealing (Rose 1998), as
//! Gerstner et al. 2012 use it (§4.1, §4.3, §4.4).
//!
//! The palette holds colours c_k with masses P(c_k). Until it reaches K colours, every colour
//! is a *cluster* of two sub-clusters (c_k, c_k') kept δ apart along the principal direction
//! of the cluster's colour covariance. At temperature T:
//!
//! - **Associate** (§4.3; Rose §III): P(c_k | p_s) = P(c_k)·exp(−‖m_s − c_k‖ / T) / Z_s for
//!   every superpixel s with mean colour m_s; then P(c_k) = Σ_s P(c_k | p_s)·P(p_s). Each
//!   superpixel is drawn with the colour of highest P(c_k | p_s).
//! - **Refine** (§4.3): c_k = Σ_s m_s·P(c_k | p_s)·P(p_s) / P(c_k); the palette has converged
//!   when Σ_k ‖Δc_k‖ < ε_palette.
//! - **Expand** (§4.4), after each convergence, once T has been lowered to max(αT, T_f): a
//!   cluster whose sub-clusters are more than ε_cluster apart has passed its critical
//!   temperature and splits into two clusters, each of one former sub-cluster and a new one δ
//!   from it along its principal direction, masses halved (farthest pairs first); the others
//!   are re-perturbed, c_k' = c_k + δ·v_k. When K clusters exist, each pair is merged into one
//!   colour (mass-weighted mean) and the palette is final.
//!
//! It starts (§4.1) from one cluster at the mean colour, at T = 1.1·T_c with T_c = √(2·λ_max),
//! λ_max the largest eigenvalue of the covariance of the superpixel colours: Rose's critical
//! temperature 2λ_max for squared distances, in the Lab units of the un-squared distances the
//! paper's probabilities use (as the authors' implementation does).
//!
//! References: K. Rose, "Deterministic Annealing for Clustering, Compression, Classification,
//! Regression, and Related Optimization Problems", Proc. IEEE 86(11), 1998, §III
//! (mass-constrained clustering, the critical temperature); T. Gerstner et al., "Pixelated Image Abstraction", NPAR 2012,
//! §4.1–4.4; δ = 0.8, ε_cluster = 1.6 and the safety factor 1.1 from the authors' implementation
//! (github.com/timgerst/pix).

use rayon::prelude::*;

use super::lab::{delta_e, Color};

/// The constants of the annealing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnnealingOptions {
    /// K: the number of colours wanted.
    pub colors: usize,
    /// ε_palette: total colour change under which the palette has converged (default 1).
    pub epsilon_palette: f64,
    /// ε_cluster: sub-cluster distance above which a cluster splits (default 1.6).
    pub epsilon_cluster: f64,
    /// δ: distance of a new sub-cluster from its twin, Lab units (default 0.8).
    pub perturbation: f64,
}

/// The palette during annealing.
#[derive(Debug, Clone, PartialEq)]
pub struct Palette {
    /// Colours c_k (sub-clusters until [`Palette::is_final`]).
    pub colors: Vec<Color>,
    /// Masses P(c_k), summing to 1.
    pub mass: Vec<f64>,
    /// Sub-cluster pairs (indices into `colors`); empty once the palette is final.
    pub pairs: Vec<(usize, usize)>,
    /// `conditional[k][s]` = P(c_k | p_s) from the last association.
    pub conditional: Vec<Vec<f64>>,
    /// The colour each superpixel is drawn with (index into `colors`).
    pub drawn: Vec<usize>,
}

impl Palette {
    /// One cluster at the mass-weighted mean of `colors` (the superpixels' m_s with masses
    /// `weight` = P(p_s)), its twin δ along the principal direction; returns the palette and the
    /// starting temperature 1.1·√(2·λ_max).
    pub fn new(colors: &[Color], weight: &[f64], perturbation: f64) -> (Self, f64) {
        let n = colors.len();
        let mean = weighted_mean(colors, weight);
        let (lambda, v) = principal_axis(colors, weight, mean);
        let twin = add(mean, v, perturbation);
        let palette = Self {
            colors: vec![mean, twin],
            mass: vec![0.5, 0.5],
            pairs: vec![(0, 1)],
            conditional: vec![vec![0.5; n]; 2],
            drawn: vec![0; n],
        };
        (palette, 1.1 * (2.0 * lambda).sqrt())
    }

    /// Whether the palette has been condensed to its final colours.
    pub fn is_final(&self) -> bool {
        self.pairs.is_empty()
    }

    /// The colours superpixels are drawn with: while sub-clusters exist, each sub-cluster is
    /// shown as the mass-weighted mean of its pair (the cluster's colour).
    pub fn shown_colors(&self) -> Vec<Color> {
        let mut shown = self.colors.clone();
        for &(a, b) in &self.pairs {
            let c = self.merged(a, b);
            shown[a] = c;
            shown[b] = c;
        }
        shown
    }

    /// Associate: P(c_k | p_s), P(c_k) and the colour each superpixel is drawn with. The
    /// superpixels' probabilities are computed in parallel, P(c_k) summed in superpixel order.
    pub fn associate(&mut self, sp_colors: &[Color], sp_weight: &[f64], temperature: f64) {
        let k_n = self.colors.len();
        let (colors, mass) = (&self.colors, &self.mass);
        // probs[s·K + k] = P(c_k | p_s).
        let mut probs = vec![0.0; sp_colors.len() * k_n];
        probs
            .par_chunks_mut(k_n.max(1))
            .zip(sp_colors.par_iter())
            .for_each(|(probs, &m)| {
                for (p, &c) in probs.iter_mut().zip(colors) {
                    *p = delta_e(m, c);
                }
                // Factor out the nearest colour's exponential so that exp never underflows
                // to 0/0.
                let d_min = probs.iter().copied().fold(f64::INFINITY, f64::min);
                let mut z = 0.0;
                for (p, &mass) in probs.iter_mut().zip(mass) {
                    *p = mass * (-(*p - d_min) / temperature).exp();
                    z += *p;
                }
                for p in probs.iter_mut() {
                    *p = if z > 0.0 { *p / z } else { 0.0 };
                }
            });
        let mut mass = vec![0.0; k_n];
        for (s, probs) in probs.chunks(k_n.max(1)).enumerate() {
            let mut best = 0;
            for (k, &p) in probs.iter().enumerate() {
                self.conditional[k][s] = p;
                mass[k] += p * sp_weight[s];
                if p > probs[best] {
                    best = k;
                }
            }
            self.drawn[s] = best;
        }
        self.mass = mass;
    }

    /// Refine: every colour of positive mass to the mean of the superpixel colours it is
    /// associated with. Returns Σ_k ‖Δc_k‖.
    pub fn refine(&mut self, sp_colors: &[Color], sp_weight: &[f64]) -> f64 {
        let mut change = 0.0;
        for k in 0..self.colors.len() {
            if self.mass[k] <= 0.0 {
                continue;
            }
            let mut sum = [0.0; 3];
            for (s, &m) in sp_colors.iter().enumerate() {
                let w = self.conditional[k][s] * sp_weight[s];
                sum = add(sum, m, w);
            }
            let new = sum.map(|v| v / self.mass[k]);
            change += delta_e(new, self.colors[k]);
            self.colors[k] = new;
        }
        change
    }

    /// Expand: split the clusters past their critical temperature (farthest first), re-perturb
    /// the others, and condense to single colours once `opts.colors` clusters exist. Does
    /// nothing once the palette is final.
    pub fn expand(&mut self, sp_colors: &[Color], sp_weight: &[f64], opts: &AnnealingOptions) {
        if self.is_final() {
            return;
        }
        let mut splits: Vec<(f64, usize)> = Vec::new();
        for (i, &(a, b)) in self.pairs.iter().enumerate() {
            let d = delta_e(self.colors[a], self.colors[b]);
            if d > opts.epsilon_cluster {
                splits.push((d, i));
            } else {
                let v = self.axis(a, sp_colors, sp_weight);
                self.colors[b] = add(self.colors[a], v, opts.perturbation);
            }
        }
        // Farthest first; equal distances in pair order.
        splits.sort_by(|x, y| y.0.total_cmp(&x.0).then(x.1.cmp(&y.1)));
        for (_, i) in splits {
            if self.pairs.len() >= opts.colors {
                break;
            }
            self.split(i, sp_colors, sp_weight, opts.perturbation);
        }
        if self.pairs.len() >= opts.colors {
            self.condense();
        }
    }

    /// Splits pair `i` = (a, b) into clusters (a, a') and (b, b').
    fn split(&mut self, i: usize, sp_colors: &[Color], sp_weight: &[f64], perturbation: f64) {
        let (a, b) = self.pairs[i];
        for (j, old) in [a, b].into_iter().enumerate() {
            let v = self.axis(old, sp_colors, sp_weight);
            let new = self.colors.len();
            self.colors.push(add(self.colors[old], v, perturbation));
            self.mass[old] *= 0.5;
            self.mass.push(self.mass[old]);
            self.conditional.push(self.conditional[old].clone());
            if j == 0 {
                self.pairs[i] = (a, new);
            } else {
                self.pairs.push((b, new));
            }
        }
    }

    /// Merges every pair into its mass-weighted mean; the palette becomes final.
    fn condense(&mut self) {
        let mut colors = Vec::with_capacity(self.pairs.len());
        let mut mass = Vec::with_capacity(self.pairs.len());
        let mut conditional = Vec::with_capacity(self.pairs.len());
        let mut new_index = vec![0; self.colors.len()];
        for (j, &(a, b)) in self.pairs.iter().enumerate() {
            colors.push(self.merged(a, b));
            mass.push(self.mass[a] + self.mass[b]);
            conditional.push(
                self.conditional[a]
                    .iter()
                    .zip(&self.conditional[b])
                    .map(|(p, q)| p + q)
                    .collect(),
            );
            new_index[a] = j;
            new_index[b] = j;
        }
        for d in &mut self.drawn {
            *d = new_index[*d];
        }
        self.colors = colors;
        self.mass = mass;
        self.conditional = conditional;
        self.pairs.clear();
    }

    /// The mass-weighted mean of colours `a` and `b` (their plain mean if both are massless).
    fn merged(&self, a: usize, b: usize) -> Color {
        let (wa, wb) = (self.mass[a], self.mass[b]);
        let (wa, wb) = if wa + wb > 0.0 {
            (wa / (wa + wb), wb / (wa + wb))
        } else {
            (0.5, 0.5)
        };
        let (ca, cb) = (self.colors[a], self.colors[b]);
        [0, 1, 2].map(|k| wa * ca[k] + wb * cb[k])
    }

    /// The principal direction of the colours associated with colour `k`: the covariance of
    /// m_s − c_k weighted by P(p_s | c_k) ∝ P(c_k | p_s)·P(p_s).
    fn axis(&self, k: usize, sp_colors: &[Color], sp_weight: &[f64]) -> Color {
        let w: Vec<f64> = self.conditional[k]
            .iter()
            .zip(sp_weight)
            .map(|(p, q)| p * q)
            .collect();
        principal_axis(sp_colors, &w, self.colors[k]).1
    }
}

/// `a + t·b`.
fn add(a: Color, b: Color, t: f64) -> Color {
    [a[0] + t * b[0], a[1] + t * b[1], a[2] + t * b[2]]
}

/// The weighted mean of `colors` (their plain mean when the weights sum to 0).
fn weighted_mean(colors: &[Color], weight: &[f64]) -> Color {
    let total: f64 = weight.iter().sum();
    let mut sum = [0.0; 3];
    for (c, &w) in colors.iter().zip(weight) {
        sum = add(sum, *c, if total > 0.0 { w } else { 1.0 });
    }
    let norm = if total > 0.0 {
        total
    } else {
        colors.len().max(1) as f64
    };
    sum.map(|v| v / norm)
}

/// The largest eigenvalue λ_max and its unit eigenvector of the weighted covariance of
/// `colors` about `centre` (weights normalised to sum to 1). A zero covariance gives
/// (0, the L axis).
pub fn principal_axis(colors: &[Color], weight: &[f64], centre: Color) -> (f64, Color) {
    let total: f64 = weight.iter().sum();
    let mut cov = [[0.0; 3]; 3];
    if total > 0.0 {
        for (c, &w) in colors.iter().zip(weight) {
            let d = [c[0] - centre[0], c[1] - centre[1], c[2] - centre[2]];
            for i in 0..3 {
                for j in 0..3 {
                    cov[i][j] += w / total * d[i] * d[j];
                }
            }
        }
    }
    let (values, vectors) = jacobi_eigen(cov);
    let top = (0..3).fold(0, |best, i| if values[i] > values[best] { i } else { best });
    if values[top] <= 0.0 {
        return (0.0, [1.0, 0.0, 0.0]);
    }
    let v = [vectors[0][top], vectors[1][top], vectors[2][top]];
    // Fix the sign (largest component positive) so the direction does not depend on rounding.
    let big = (0..3).fold(0, |b, i| if v[i].abs() > v[b].abs() { i } else { b });
    let sign = if v[big] < 0.0 { -1.0 } else { 1.0 };
    (values[top], v.map(|x| sign * x))
}

/// Eigen-decomposition of a symmetric 3×3 matrix by cyclic Jacobi rotations: eigenvalues and
/// the matrix whose columns are the unit eigenvectors.
///
/// References: G. H. Golub, C. F. Van Loan, *Matrix Computations*, 4th ed., §8.5.2
/// (Algorithm 8.5.3, cyclic Jacobi).
fn jacobi_eigen(mut a: [[f64; 3]; 3]) -> ([f64; 3], [[f64; 3]; 3]) {
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for _sweep in 0..50 {
        let off = a[0][1].powi(2) + a[0][2].powi(2) + a[1][2].powi(2);
        if off <= 1e-30 * (a[0][0].powi(2) + a[1][1].powi(2) + a[2][2].powi(2)) || off == 0.0 {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[p][q] == 0.0 {
                continue;
            }
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            // A ← Jᵀ A J, V ← V J with J the rotation in the (p, q) plane.
            for row in &mut a {
                let (akp, akq) = (row[p], row[q]);
                row[p] = c * akp - s * akq;
                row[q] = s * akp + c * akq;
            }
            let (rp, rq) = (a[p], a[q]);
            a[p] = [0, 1, 2].map(|k| c * rp[k] - s * rq[k]);
            a[q] = [0, 1, 2].map(|k| s * rp[k] + c * rq[k]);
            for row in &mut v {
                let (vp, vq) = (row[p], row[q]);
                row[p] = c * vp - s * vq;
                row[q] = s * vp + c * vq;
            }
        }
    }
    ([a[0][0], a[1][1], a[2][2]], v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jacobi_finds_the_principal_axis() {
        // Covariance of points spread along (1, 1, 0)/√2 with variance 8, plus 1 on z:
        // [[4, 4, 0], [4, 4, 0], [0, 0, 1]] has eigenvalues 8, 1, 0.
        let (values, vectors) = jacobi_eigen([[4.0, 4.0, 0.0], [4.0, 4.0, 0.0], [0.0, 0.0, 1.0]]);
        let mut sorted = values;
        sorted.sort_by(f64::total_cmp);
        for (got, want) in sorted.iter().zip([0.0, 1.0, 8.0]) {
            assert!((got - want).abs() < 1e-12, "{values:?}");
        }
        let top = (0..3).find(|&i| (values[i] - 8.0).abs() < 1e-9).unwrap();
        let r = std::f64::consts::FRAC_1_SQRT_2;
        assert!((vectors[0][top].abs() - r).abs() < 1e-12);
        assert!((vectors[1][top].abs() - r).abs() < 1e-12);
    }

    #[test]
    fn principal_axis_of_two_colours() {
        // Two equal-mass colours 10 apart in a: variance 25 along a.
        let colors = [[50.0, -5.0, 0.0], [50.0, 5.0, 0.0]];
        let (lambda, v) = principal_axis(&colors, &[1.0, 1.0], [50.0, 0.0, 0.0]);
        assert!((lambda - 25.0).abs() < 1e-12);
        assert!((v[1] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn two_groups_split_into_two_colours_when_cold() {
        // Ten superpixels: five at L = 20, five at L = 80. T_c = √(2·900) ≈ 42.4.
        let colors: Vec<Color> = (0..10)
            .map(|i| [if i < 5 { 20.0 } else { 80.0 }, 0.0, 0.0])
            .collect();
        let weight = vec![0.1; 10];
        let opts = AnnealingOptions {
            colors: 2,
            epsilon_palette: 1.0,
            epsilon_cluster: 1.6,
            perturbation: 0.8,
        };
        let (mut palette, t0) = Palette::new(&colors, &weight, opts.perturbation);
        assert!((t0 - 1.1 * 1800f64.sqrt()).abs() < 1e-9);
        // Above T_c the twins merge back; below it they separate and split.
        let mut t = t0;
        for _ in 0..200 {
            palette.associate(&colors, &weight, t);
            if palette.refine(&colors, &weight) < opts.epsilon_palette {
                if palette.is_final() && t <= 1.0 {
                    break;
                }
                t = (0.7 * t).max(1.0);
                palette.expand(&colors, &weight, &opts);
            }
        }
        assert!(palette.is_final());
        let mut ls: Vec<f64> = palette.colors.iter().map(|c| c[0]).collect();
        ls.sort_by(f64::total_cmp);
        assert!(
            (ls[0] - 20.0).abs() < 0.5 && (ls[1] - 80.0).abs() < 0.5,
            "{ls:?}"
        );
        assert_eq!(palette.drawn[0], palette.drawn[4]);
        assert_ne!(palette.drawn[0], palette.drawn[9]);
    }
}
