//! The CPU level of the MIRE kernels: detected once, overridable.
//!
//! The kernels that compute MIRE's targets (`mire.rs`) exist in a portable build and in an
//! AVX2 build that performs the very same operations in the same order (no FMA), so both give
//! the same bits; the AVX2 build is only faster. Which one runs is decided here, once per
//! process, not at every kernel call:
//!
//! 1. [`set_level`] (an API switch for programs and tests), if called;
//! 2. else the environment variable **`PHOTONLAB_SIMD`** = `portable` | `avx2` | `auto`
//!    (the convention of rav1e's and RustFFT's CPU overrides), read once, at the first kernel
//!    call. **This is the one place where the library reads the environment**: it exists so
//!    that a test suite or a user can run the portable build on a machine that has AVX2
//!    (`PHOTONLAB_SIMD=portable cargo test -p photonlab-nuc --release`) without recompiling;
//! 3. else (`auto`, unset, or a value that is none of the three) the CPU's own capability.
//!
//! A request for AVX2 on a CPU without it falls back to the portable build (the AVX2 build
//! cannot run there); [`level`] reports what actually runs, and [`env_request`] lets a front
//! end refuse a misspelt `PHOTONLAB_SIMD` with a message instead of ignoring it.

use crate::error::{NucError, Result};
use std::sync::atomic::{AtomicU8, Ordering};
use std::sync::OnceLock;

/// The environment variable of the override (see the module docs).
pub const ENV_VAR: &str = "PHOTONLAB_SIMD";

/// A build of the MIRE kernels.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum SimdLevel {
    /// Plain Rust, any CPU (four-wide blocks the compiler vectorises for the baseline ISA).
    Portable,
    /// x86-64 with AVX2: eight lanes, the same operations in the same order.
    Avx2,
}

impl SimdLevel {
    /// `"portable"` or `"avx2"`.
    ///
    /// ```
    /// use photonlab_nuc::simd::SimdLevel;
    /// assert_eq!(SimdLevel::Portable.name(), "portable");
    /// assert_eq!(SimdLevel::Avx2.name(), "avx2");
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            SimdLevel::Portable => "portable",
            SimdLevel::Avx2 => "avx2",
        }
    }
}

impl std::fmt::Display for SimdLevel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// True when this CPU can run the AVX2 build (asked of the CPU once per process).
///
/// ```
/// use photonlab_nuc::simd::{avx2_available, best_available, SimdLevel};
/// assert_eq!(best_available() == SimdLevel::Avx2, avx2_available());
/// ```
pub fn avx2_available() -> bool {
    static AVX2: OnceLock<bool> = OnceLock::new();
    *AVX2.get_or_init(|| {
        #[cfg(target_arch = "x86_64")]
        {
            std::arch::is_x86_feature_detected!("avx2")
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            false
        }
    })
}

/// The best build this CPU can run.
///
/// ```
/// use photonlab_nuc::simd::{best_available, level};
/// // Without an override or PHOTONLAB_SIMD, the kernels run the best level the CPU has.
/// if std::env::var_os("PHOTONLAB_SIMD").is_none() {
///     assert_eq!(level(), best_available());
/// }
/// ```
pub fn best_available() -> SimdLevel {
    if avx2_available() {
        SimdLevel::Avx2
    } else {
        SimdLevel::Portable
    }
}

/// Parses a `PHOTONLAB_SIMD` value: `Some(level)`, `None` for `auto` (case-insensitive,
/// surrounding blanks ignored).
///
/// ```
/// use photonlab_nuc::simd::{parse_request, SimdLevel};
/// assert_eq!(parse_request(" Portable ")?, Some(SimdLevel::Portable));
/// assert_eq!(parse_request("auto")?, None);
/// assert!(parse_request("sse9").is_err());
/// # Ok::<(), photonlab_nuc::NucError>(())
/// ```
pub fn parse_request(value: &str) -> Result<Option<SimdLevel>> {
    match value.trim().to_ascii_lowercase().as_str() {
        "portable" => Ok(Some(SimdLevel::Portable)),
        "avx2" => Ok(Some(SimdLevel::Avx2)),
        "auto" | "" => Ok(None),
        other => Err(NucError::param(
            "simd",
            format!("{other:?}: use portable, avx2 or auto"),
        )),
    }
}

/// What `PHOTONLAB_SIMD` asks for, now: `Ok(None)` when unset or `auto`, an error naming the
/// accepted values when it is set to anything else (the kernels then ignore it).
///
/// ```
/// use photonlab_nuc::simd::{env_request, parse_request};
/// match std::env::var("PHOTONLAB_SIMD") {
///     Err(_) => assert_eq!(env_request()?, None),
///     Ok(v) => assert_eq!(env_request().ok(), parse_request(&v).ok()),
/// }
/// # Ok::<(), photonlab_nuc::NucError>(())
/// ```
pub fn env_request() -> Result<Option<SimdLevel>> {
    match std::env::var(ENV_VAR) {
        Ok(v) => parse_request(&v),
        Err(std::env::VarError::NotPresent) => Ok(None),
        Err(std::env::VarError::NotUnicode(_)) => Err(NucError::param(
            "simd",
            "the value is not valid UTF-8: use portable, avx2 or auto",
        )),
    }
}

/// `request` clamped to what the CPU can run.
fn runnable(request: Option<SimdLevel>) -> SimdLevel {
    match request {
        Some(SimdLevel::Portable) => SimdLevel::Portable,
        Some(SimdLevel::Avx2) | None => best_available(),
    }
}

/// The level chosen from the environment and the CPU, once per process.
fn detected() -> SimdLevel {
    static DETECTED: OnceLock<SimdLevel> = OnceLock::new();
    *DETECTED.get_or_init(|| runnable(env_request().unwrap_or(None)))
}

/// The [`set_level`] override: 0 none, 1 portable, 2 AVX2.
static OVERRIDE: AtomicU8 = AtomicU8::new(0);

/// The build the kernels use now (the override, else the detected level).
///
/// ```
/// use photonlab_nuc::simd::{level, set_level, SimdLevel};
/// set_level(Some(SimdLevel::Portable))?;
/// assert_eq!(level(), SimdLevel::Portable);
/// set_level(None)?; // back to PHOTONLAB_SIMD and the CPU
/// # Ok::<(), photonlab_nuc::NucError>(())
/// ```
pub fn level() -> SimdLevel {
    match OVERRIDE.load(Ordering::Relaxed) {
        1 => SimdLevel::Portable,
        2 => SimdLevel::Avx2,
        _ => detected(),
    }
}

/// Overrides the level for the whole process (`None`: back to the environment and the CPU).
/// Refuses AVX2 on a CPU without it. Results do not depend on the level, only speed does.
///
/// ```
/// use photonlab_core::Image;
/// use photonlab_nuc::simd::{avx2_available, set_level, SimdLevel};
/// use photonlab_nuc::{mire_at, Axis};
/// // The level changes the speed, never the bits.
/// let img = Image::grey(16, 8, (0..128).map(|i| ((i * 37) % 101) as f32).collect())?;
/// set_level(Some(SimdLevel::Portable))?;
/// let portable = mire_at(&img, Axis::Columns, 1.5)?;
/// if avx2_available() {
///     set_level(Some(SimdLevel::Avx2))?;
///     assert_eq!(mire_at(&img, Axis::Columns, 1.5)?.planes(), portable.planes());
/// } else {
///     assert!(set_level(Some(SimdLevel::Avx2)).is_err());
/// }
/// set_level(None)?;
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn set_level(level: Option<SimdLevel>) -> Result<()> {
    let code = match level {
        None => 0,
        Some(SimdLevel::Portable) => 1,
        Some(SimdLevel::Avx2) if avx2_available() => 2,
        Some(SimdLevel::Avx2) => {
            return Err(NucError::param(
                "simd",
                "avx2: this CPU does not have AVX2; use portable or auto",
            ))
        }
    };
    OVERRIDE.store(code, Ordering::Relaxed);
    Ok(())
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn requests_parse_and_misspellings_are_refused() {
        assert_eq!(
            parse_request("portable").unwrap(),
            Some(SimdLevel::Portable)
        );
        assert_eq!(parse_request(" AVX2 ").unwrap(), Some(SimdLevel::Avx2));
        assert_eq!(parse_request("auto").unwrap(), None);
        let e = parse_request("avx512").unwrap_err();
        assert!(matches!(e, NucError::Parameter { name: "simd", .. }), "{e}");
        assert_eq!(runnable(Some(SimdLevel::Portable)), SimdLevel::Portable);
        assert_eq!(runnable(None), best_available());
    }

    #[test]
    fn the_api_switch_overrides_and_restores() {
        // The only test that touches the process-wide switch (results do not depend on the
        // level, so tests running meanwhile are unaffected).
        set_level(Some(SimdLevel::Portable)).unwrap();
        assert_eq!(level(), SimdLevel::Portable);
        if avx2_available() {
            set_level(Some(SimdLevel::Avx2)).unwrap();
            assert_eq!(level(), SimdLevel::Avx2);
        } else {
            assert!(set_level(Some(SimdLevel::Avx2)).is_err());
            assert_eq!(level(), SimdLevel::Portable);
        }
        set_level(None).unwrap();
        assert_eq!(level(), detected());
    }

    #[test]
    fn the_detected_level_follows_the_environment() {
        // The CI runs the suite with PHOTONLAB_SIMD=portable and without it: check that the
        // kernels really took the level that was asked for (and fail on a misspelt value,
        // which the kernels would silently ignore).
        let request = env_request().expect("PHOTONLAB_SIMD must be portable, avx2 or auto");
        let expected = match request {
            Some(SimdLevel::Portable) => SimdLevel::Portable,
            _ => best_available(),
        };
        assert_eq!(detected(), expected);
    }
}
