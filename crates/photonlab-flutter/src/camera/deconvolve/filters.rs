//! The choices of a deconvolution (boundary, filter), the blur's transfer function centred
//! at mid-exposure (III.18), and the checks every restoration makes first (III.15).

use crate::code::spectrum::{alpha_hat, invertibility};
use crate::code::Code;
use crate::error::{FlutterError, Result};
use num_complex::Complex64;

/// How the cropped observation is extended before deconvolution.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Boundary {
    /// Half-sample mirror extension (thesis VIII §1).
    Mirror,
    /// Least-squares deconvolution of the valid window (`LsqPlan`); the
    /// default.
    Lsq,
}

impl Boundary {
    /// The boundary used when none is asked for: the least-squares one, whose total RMSE is
    /// the photon noise the theory predicts (Thm III.1.3). [`Boundary::Mirror`] stays
    /// available as the thesis' method (ch. VIII §1), whose boundary bias adds to it.
    pub const DEFAULT: Boundary = Boundary::Lsq;

    /// Every boundary treatment, mirror first.
    pub const ALL: [Boundary; 2] = [Boundary::Mirror, Boundary::Lsq];

    /// The lowercase name (`mirror`, `lsq`), as serialised.
    ///
    /// ```
    /// use photonlab_flutter::deconvolve::Boundary;
    /// assert_eq!(Boundary::default().name(), "lsq");
    /// assert_eq!("mirror".parse::<Boundary>().unwrap(), Boundary::Mirror);
    /// assert!("periodic".parse::<Boundary>().is_err());
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            Boundary::Mirror => "mirror",
            Boundary::Lsq => "lsq",
        }
    }

    /// A one-line description (the trade-off of ch. VIII §1 against Thm III.1.3).
    ///
    /// ```
    /// use photonlab_flutter::deconvolve::Boundary;
    /// assert!(Boundary::Mirror.description().contains("mirror"));
    /// assert!(Boundary::DEFAULT.description().contains("default"));
    /// assert_ne!(Boundary::Mirror.description(), Boundary::Lsq.description());
    /// ```
    pub fn description(self) -> &'static str {
        match self {
            Boundary::Mirror => {
                "Half-sample mirror extension of the cropped observation (the thesis' method; \
                 its boundary bias adds to the photon noise)"
            }
            Boundary::Lsq => {
                "Least-squares deconvolution of the valid window (the default: the RMSE is the \
                 photon noise the theory predicts)"
            }
        }
    }
}

impl std::str::FromStr for Boundary {
    type Err = FlutterError;

    /// Parses a [`Boundary::name`] exactly (lowercase).
    fn from_str(s: &str) -> Result<Self> {
        Boundary::ALL
            .into_iter()
            .find(|b| b.name() == s)
            .ok_or_else(|| FlutterError::param("boundary", format!("{s:?}: use mirror or lsq")))
    }
}

impl std::fmt::Display for Boundary {
    /// The [`Boundary::name`].
    ///
    /// ```
    /// use photonlab_flutter::deconvolve::Boundary;
    /// assert_eq!(Boundary::Lsq.to_string(), "lsq");
    /// ```
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl Default for Boundary {
    fn default() -> Self {
        Boundary::DEFAULT
    }
}

/// The restoration filter.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Filter {
    /// `1 / α̂(vξ)` on the whole band (III.15).
    Inverse,
    /// `conj(α̂) / (|α̂|² + K·‖α‖₁²)`: regularised for nearly singular codes. `K` is relative
    /// to the transform's scale `‖α‖₁² = |α̂(0)|²` of a non-negative code.
    Wiener(f64),
}

/// The phase that registers an observation at the middle of the exposure: `e^{iξ s}`, a
/// translation by `s ≈ v t_c` pixels, `t_c` the middle of the open slots.
///
/// The code function lives on `[0, LΔt)`, so the raw kernel `(1/v)α(·/v)` is causal and
/// shifts the image. Registering the observation at the middle of the slots that are open
/// (`t_c = (k_first + k_last + 1)Δt/2`, so trailing zeros do not count) centres the kernel;
/// for a symmetric code it is then even, which the mirror extension respects. The shift is
/// rounded so that `s − vΔt/2` is an integer: when the slot blur vΔt is an integer, every
/// slot's box then starts on a pixel boundary and the transfer function is continuous at ±π,
/// so the sampled kernel's tails decay like 1/d² instead of 1/d.
///
/// ```
/// use photonlab_flutter::deconvolve::centring;
/// use photonlab_flutter::Code;
/// // One open slot of Δt = 1 at v = 1: the middle of the exposure is half a pixel away.
/// let c = Code::new(vec![1.0], 1.0)?;
/// let z = centring(&c, 1.0, 0.8);
/// assert!((z.norm() - 1.0).abs() < 1e-15); // a pure phase
/// assert!((z.arg() - 0.4).abs() < 1e-15); // e^{iξ/2}
/// // Trailing closed slots do not move it.
/// assert!((centring(&Code::new(vec![1.0, 0.0, 0.0], 1.0)?, 1.0, 0.8) - z).norm() < 1e-15);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn centring(code: &Code, velocity: f64, xi: f64) -> Complex64 {
    let c = code.coeffs();
    let first = c.iter().position(|&a| a != 0.0).unwrap_or(0);
    let last = c.iter().rposition(|&a| a != 0.0).unwrap_or(0);
    let t_c = (first + last + 1) as f64 * code.dt() / 2.0;
    let half_slot = velocity * code.dt() / 2.0;
    let shift = half_slot + (velocity * t_c - half_slot).round();
    Complex64::from_polar(1.0, xi * shift)
}

/// The blur's transfer function at frequency `ξ` (radians per pixel): `α̂(vξ)` (III.18)
/// times the mid-exposure [`centring`].
///
/// ```
/// use photonlab_flutter::deconvolve::centred_transfer;
/// use photonlab_flutter::{abs_alpha_hat, Code};
/// // A symmetric code has a real centred transfer function, of modulus |α̂(vξ)|.
/// let c = Code::new(vec![1.0, 0.5, 1.0], 0.5)?;
/// let h = centred_transfer(&c, 2.0, 1.1);
/// assert!(h.im.abs() < 1e-12);
/// assert!((h.norm() - abs_alpha_hat(&c, 2.0 * 1.1)).abs() < 1e-12);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn centred_transfer(code: &Code, velocity: f64, xi: f64) -> Complex64 {
    alpha_hat(code, velocity * xi) * centring(code, velocity, xi)
}

/// The transfer function of the blur on an `n`-point grid: `H[k]` = [`centred_transfer`] at
/// `ξ_k = 2πk/n`, k = 0..=n/2. At the Nyquist bin of an even grid a real signal can only carry
/// a real gain: the modulus `|α̂(vπ)|` is used, in the forward model and in the inverse alike.
///
/// ```
/// use photonlab_flutter::deconvolve::{blur_transfer, centred_transfer};
/// use photonlab_flutter::BuiltinCode;
/// let c = BuiltinCode::Agrawal.code(1.0)?;
/// let h = blur_transfer(&c, 1.0, 16);
/// assert_eq!(h.len(), 9); // k = 0..=n/2
/// let xi = 2.0 * std::f64::consts::PI * 3.0 / 16.0;
/// assert!((h[3] - centred_transfer(&c, 1.0, xi)).norm() < 1e-12);
/// // The Nyquist bin carries the real modulus.
/// let nyquist = centred_transfer(&c, 1.0, std::f64::consts::PI);
/// assert!(h[8].im == 0.0 && (h[8].re - nyquist.norm()).abs() < 1e-12);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn blur_transfer(code: &Code, velocity: f64, n: usize) -> Vec<Complex64> {
    let bins = n / 2 + 1;
    (0..bins)
        .map(|k| {
            let xi = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
            let h = centred_transfer(code, velocity, xi);
            if n.is_multiple_of(2) && k == bins - 1 {
                Complex64::new(h.norm(), 0.0)
            } else {
                h
            }
        })
        .collect()
}

/// The smallest margin that removes the wrap-around of a periodic blur: ⌈L|v|Δt⌉ pixels.
///
/// ```
/// use photonlab_flutter::deconvolve::min_margin;
/// use photonlab_flutter::BuiltinCode;
/// let c = BuiltinCode::Agrawal.code(1.0)?;
/// assert_eq!(min_margin(&c, 1.0), 52);
/// assert_eq!(min_margin(&c, 1.3), 68); // ⌈52 · 1.3⌉
/// assert_eq!(min_margin(&c, -1.3), 68); // the direction does not matter
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn min_margin(code: &Code, velocity: f64) -> usize {
    (code.len() as f64 * (velocity * code.dt()).abs()).ceil() as usize
}

/// The least total gain `‖α‖₁` a code may have for the image restorations: the acquisition
/// of a scene scales with it and is stored in `f32`, whose normal range ends at 1.2e-38, and
/// the inverse filter's gains (`1/|α̂|`, up to 1e9/‖α‖₁ on an invertible band) are squared in
/// the least-squares systems, which underflow in f64 below ~1e-154.
pub const MIN_KERNEL_GAIN: f64 = 1e-30;

/// Refuses a code whose total gain is below [`MIN_KERNEL_GAIN`], naming `dt` (which sets it).
pub(crate) fn check_kernel_gain(code: &Code) -> Result<()> {
    let l1 = code.l1_norm();
    if l1 >= MIN_KERNEL_GAIN {
        return Ok(());
    }
    Err(FlutterError::param(
        "dt",
        format!(
            "{:e}: the code's total gain ‖α‖₁ = {l1:.3e} is below {MIN_KERNEL_GAIN:e}, too small \
             for the f32 images and the restoring filter; use a longer `dt`",
            code.dt()
        ),
    ))
}

/// Refuses a code/velocity pair the theory cannot deconvolve (III.15 needs α̂(vξ) ≠ 0 on
/// the band; |v|Δt ≥ 2 puts a sinc zero inside it).
///
/// ```
/// use photonlab_flutter::deconvolve::check_invertible;
/// use photonlab_flutter::{BuiltinCode, Code};
/// assert!(check_invertible(&BuiltinCode::Agrawal.code(1.0)?, 1.0).is_ok());
/// // A one-slot snapshot blurred over 2.5 pixels has a sinc zero inside the band.
/// let e = check_invertible(&Code::new(vec![1.0], 1.0)?, 2.5).unwrap_err();
/// assert!(e.is_input_error());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn check_invertible(code: &Code, velocity: f64) -> Result<()> {
    let inv = invertibility(code, velocity)?;
    if inv.invertible {
        Ok(())
    } else {
        Err(FlutterError::NotInvertible {
            min_abs_ft: inv.min_abs_ft,
            reason: format!(
                "the blur kernel vanishes at xi = {:.4} (threshold {:.1e}) for `velocity` = {} \
                 and `dt` = {}: change either, or the code",
                inv.argmin_xi,
                inv.threshold,
                velocity,
                code.dt()
            ),
        })
    }
}

/// The restoration filter's gain at each bin of the transfer function `h`.
pub(super) fn restoration_gains(h: &[Complex64], filter: Filter, scale: f64) -> Vec<Complex64> {
    h.iter()
        .map(|&z| match filter {
            Filter::Inverse => 1.0 / z,
            Filter::Wiener(k) => z.conj() / (z.norm_sqr() + k * scale * scale),
        })
        .collect()
}

/// Refuses rows that cannot keep a window inside the margin.
pub(super) fn check_lsq_window(obs: &[f32], width: usize, margin: usize) -> Result<()> {
    if width < 2 * margin + 2 || !obs.len().is_multiple_of(width) {
        return Err(FlutterError::param(
            "observation",
            format!(
                "{} samples in rows of {width} cannot keep a window inside a {margin}-pixel margin",
                obs.len()
            ),
        ));
    }
    Ok(())
}
