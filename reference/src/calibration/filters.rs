//! Calibration cases of A1 filters (MATLAB conv2, imfilter, fspecial, imgradient, edge): the legitimate variants a correct
//! student may write and the typical bugs the grader must catch (see [`super`]).

use super::Case;

/// Every case, variants first.
pub fn cases() -> Vec<Case> {
    Vec::new()
}
