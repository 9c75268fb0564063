//! Shared helpers of photonlab's research harnesses (`src/bin/*`): argument reading, the
//! repository's paths and `.npy` files ([`io`]), and the scenes and NU families of the NUC
//! benchmark ([`nuc_bench`]). Not a public API; the harnesses regenerate the figures in
//! `docs/` and `bench/`.

pub mod args;
pub mod io;
pub mod nuc_bench;

pub use args::{args, parse_or, parse_size};

/// The result of a harness: any error, printed by `main`.
pub type Res<T> = Result<T, Box<dyn std::error::Error>>;
