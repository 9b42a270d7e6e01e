//! Calibration cases of A3 coherent line drawing (Kang, Lee, Chui 2007): the legitimate variants a correct
//! student may write and the typical bugs the grader must catch (see [`super`]).

use super::Case;

/// Every case, variants first.
pub fn cases() -> Vec<Case> {
    Vec::new()
}
