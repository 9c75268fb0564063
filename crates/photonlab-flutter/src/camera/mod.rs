//! Layer 3, the camera: images blurred along one direction, their deconvolution (III.15),
//! the simulator (ch. II–IV, VIII §1), deblurring, velocity estimation (VIII §4) and the
//! simulated snapshot sweep (Fig. V.A.2).

pub mod deblur;
pub mod deconvolve;
pub mod direction;
pub mod estimate;
pub mod simulate;
pub mod snapshot_sweep;
