//! Calibration cases of A5 weighted Voronoi stippling and mosaics (Secord 2002): the legitimate variants a correct
//! student may write and the typical bugs the grader must catch (see [`super`]).

use super::Case;

/// Every case, variants first.
pub fn cases() -> Vec<Case> {
    Vec::new()
}
