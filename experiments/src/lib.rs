//! Shared helpers of photonlab's research harnesses (`src/bin/*`): argument reading and
//! result files. Not a public API; the harnesses regenerate the figures in `docs/`.
