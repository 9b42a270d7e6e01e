//! `npar-grade compare`: one metric for two images, so students can check a single output and
//! instructors can tune thresholds.

use std::path::Path;

use npar_ref::formats::png;

use crate::metrics;

/// The metric to print.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CompareMetric {
    /// SSIM (Wang et al. 2004) on gray, data range 1.
    Ssim,
    /// SSIM after a Gaussian blur of `sigma` px.
    LowpassSsim {
        /// Blur σ in px.
        sigma: f64,
    },
    /// F-measure of the lines of the two images, `b` the reference: a pixel is a line pixel
    /// when it has the ink's colour (black: gray ≤ 0.5; white: gray > 0.5).
    Fmeasure {
        /// Distance tolerance in px.
        tolerance: f64,
        /// The lines' colour; `None`: the minority colour of `b` (black lines on white paper
        /// for an A3 line drawing), so a blank page scores 0, not the paper's share.
        ink: Option<Ink>,
    },
}

/// The colour of the lines of a line drawing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ink {
    /// Black lines on white paper (gray ≤ 0.5 is a line).
    Black,
    /// White lines on black (gray > 0.5 is a line).
    White,
}

impl Ink {
    /// The minority colour of `gray` (ties: black, the course's line drawings).
    pub fn of(gray: &ndarray::Array2<f64>) -> Ink {
        let white = gray.iter().filter(|&&v| v > 0.5).count();
        if 2 * white >= gray.len() {
            Ink::Black
        } else {
            Ink::White
        }
    }

    fn is_line(self, v: f64) -> bool {
        match self {
            Ink::Black => v <= 0.5,
            Ink::White => v > 0.5,
        }
    }
}

/// Reads both PNGs as gray and measures them.
pub fn compare(a: &Path, b: &Path, metric: CompareMetric) -> Result<f64, String> {
    let ga = png::read_gray(a).map_err(|e| e.to_string())?;
    let gb = png::read_gray(b).map_err(|e| e.to_string())?;
    if ga.dim() != gb.dim() {
        return Err(format!(
            "{} is {}×{} but {} is {}×{} (width × height)",
            a.display(),
            ga.ncols(),
            ga.nrows(),
            b.display(),
            gb.ncols(),
            gb.nrows()
        ));
    }
    let value = match metric {
        CompareMetric::Ssim => metrics::ssim(ga.view(), gb.view(), 1.0),
        CompareMetric::LowpassSsim { sigma } => {
            metrics::lowpass_ssim(ga.view(), gb.view(), sigma, 1.0)
        }
        CompareMetric::Fmeasure { tolerance, ink } => {
            let ink = ink.unwrap_or_else(|| Ink::of(&gb));
            let (fa, fb) = (ga.mapv(|v| ink.is_line(v)), gb.mapv(|v| ink.is_line(v)));
            metrics::fmeasure(fa.view(), fb.view(), tolerance).map(|pr| pr.fmeasure)
        }
    };
    value.map_err(|e| e.to_string())
}
