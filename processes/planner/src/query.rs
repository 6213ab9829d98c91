//! The 12-D grasp query of the SDH2 hand (DESIGN section 4): where each part lives in x.

use std::ops::Range;

/// Query dimension.
pub const DIM: usize = 12;
/// Thumb fingertip target, metres (world frame).
pub const THUMB: Range<usize> = 0..3;
/// Finger-1 fingertip target, metres.
pub const FINGER1: Range<usize> = 3..6;
/// Finger-3 target in its 2-D knuckle plane, metres.
pub const FINGER3_PLANE: Range<usize> = 6..8;
/// Wrist Euler angles, radians.
pub const WRIST_EULER: Range<usize> = 8..11;
/// Approach offset along the palm normal, metres.
pub const APPROACH: usize = 11;
