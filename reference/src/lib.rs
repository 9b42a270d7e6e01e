//! Reference implementations of the NPAR course assignments.
//!
//! The data flow is the architecture: photo → algorithm → the files a student would write.
//! [`formats`] reads and writes those files (PNG, `.npy`, JSON); each assignment is one module
//! named for its technique.

pub mod assignment;
pub mod calibration;
pub mod edge;
pub mod filters;
pub mod fixtures;
pub mod formats;
pub mod halftone;
pub mod heap;
pub mod impressionist;
pub mod line_drawing;
pub mod oil;
pub mod pixelart;
pub mod stipple;
pub mod tessellation;
pub mod tsp;

#[cfg(test)]
mod testing;
