//! Calibration cases of A2 halftoning by recursive density subdivision (Ahmed 2014): the legitimate variants a correct
//! student may write and the typical bugs the grader must catch (see [`super`]).

use super::Case;

/// Every case, variants first.
pub fn cases() -> Vec<Case> {
    Vec::new()
}
