//! Layer 1, the code itself: the [`Code`] type and its parser, its Fourier transform and
//! invertibility (III.18), the discretisation of a continuous design (Thm III.2.1) and the
//! built-in codes of the thesis (ch. VIII §1.9).

pub mod catalog;
pub mod coeffs;
pub mod discretize;
pub mod spectrum;

// The code type at its historical path `code::Code`.
pub(crate) use coeffs::{check_dt, parse_finite, truncate};
pub use coeffs::{parse_coeffs, Code, MAX_CODE_FILE_BYTES, MAX_CODE_LENGTH, MAX_COEFFICIENT};
