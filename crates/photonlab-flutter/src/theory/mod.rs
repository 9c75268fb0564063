//! Layer 2, the noise theory: the best snapshot (Thm V.1.2), the SNR of one code at one
//! velocity (Thm III.1.3, IV.1.2), the truncated ideal shutter (Cor VI.1.8), the
//! accelerating camera (Thm V.2.1), velocity densities and the evaluation of a code against
//! one (ch. VII, VIII §1–§3).

pub mod density;
pub mod evaluation;
pub mod mip;
pub mod paradox;
pub mod snapshot;
pub mod snr;
