//! Deconvolution of flutter-shutter observations along image rows: the inverse filter
//! `1_[-π,π](ξ) / α̂(vξ)` (III.15), an optional Wiener filter, and two boundary treatments.
//!
//! The FFT periodises, so the part of the acquisition that wrapped around is cropped first
//! (a margin of at least ⌈L|v|Δt⌉ pixels on each side of the blur direction). Then either
//! - [`Boundary::Mirror`] (the thesis' method): the cropped rows are extended by half-sample
//!   mirror symmetry to twice their length, deconvolved, and cropped back; or
//! - [`Boundary::Lsq`]: the rows are restored as the least-squares solution of
//!   `min_x ‖M(h ∗ x) − o‖²` on a domain that also holds the pixels the window sees through
//!   the kernel (the unseen border), the border being fixed by a first-difference prior. No
//!   artificial symmetry is imposed, so the deterministic boundary error that mirror
//!   extension spreads through the image disappears. [`LsqPlan`] computes it with one FFT
//!   pair and one small matrix product per row (see there); the dense normal-equation solver
//!   it replaced is kept as [`deconvolve_rows_lsq_reference`] to check it against.

use crate::code::spectrum::{alpha_hat, invertibility};
use crate::code::Code;
use crate::error::{FlutterError, Result};
use num_complex::Complex64;
use photonlab_core::fft::Fft1d;
use rayon::prelude::*;
use std::sync::Arc;

/// How the cropped observation is extended before deconvolution.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Boundary {
    /// Half-sample mirror extension (thesis VIII §1).
    Mirror,
    /// Least-squares deconvolution of the valid window ([`LsqPlan`]); the default.
    Lsq,
}

impl Boundary {
    /// The boundary used when none is asked for: the least-squares one, whose total RMSE is
    /// the photon noise the theory predicts (Thm III.1.3; issue 16 §3). [`Boundary::Mirror`]
    /// stays available as the thesis' method (ch. VIII §1), whose boundary bias adds to it.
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

fn restoration_gains(h: &[Complex64], filter: Filter, scale: f64) -> Vec<Complex64> {
    h.iter()
        .map(|&z| match filter {
            Filter::Inverse => 1.0 / z,
            Filter::Wiener(k) => z.conj() / (z.norm_sqr() + k * scale * scale),
        })
        .collect()
}

/// Deconvolves every row of a `width`-wide plane of cropped observations (the valid window
/// only) and returns the restored rows, same size.
///
/// ```
/// use photonlab_flutter::deconvolve::{deconvolve_rows, Boundary, Filter};
/// use photonlab_flutter::BuiltinCode;
/// // A flat landscape u = 100 is observed as 100 ∫α (∫α = 26 for Agrawal at Δt = 1): both
/// // boundaries restore it.
/// let code = BuiltinCode::Agrawal.code(1.0)?;
/// let obs = vec![2600.0f32; 3 * 64];
/// for boundary in [Boundary::Mirror, Boundary::Lsq] {
///     let out = deconvolve_rows(&obs, 64, &code, 1.0, Filter::Inverse, boundary)?;
///     assert_eq!(out.len(), obs.len());
///     assert!(out.iter().all(|v| (v - 100.0).abs() < 1e-2), "{boundary:?}");
/// }
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
pub fn deconvolve_rows(
    obs: &[f32],
    width: usize,
    code: &Code,
    velocity: f64,
    filter: Filter,
    boundary: Boundary,
) -> Result<Vec<f32>> {
    if width < 2 || !obs.len().is_multiple_of(width) {
        return Err(FlutterError::param(
            "observation",
            format!("{} samples do not form rows of {width} pixels", obs.len()),
        ));
    }
    if let Filter::Wiener(k) = filter {
        if !(k.is_finite() && k >= 0.0) {
            return Err(FlutterError::param(
                "wiener",
                format!("{k}: must be a finite K >= 0"),
            ));
        }
    }
    check_kernel_gain(code)?;
    if filter == Filter::Inverse {
        check_invertible(code, velocity)?;
    }
    let scale = code.l1_norm();
    match boundary {
        Boundary::Mirror => {
            let n = 2 * width;
            let fft = Fft1d::new(n)?;
            let gains = restoration_gains(&blur_transfer(code, velocity, n), filter, scale);
            let mut out = vec![0.0f32; obs.len()];
            out.par_chunks_mut(width)
                .zip(obs.par_chunks(width))
                .for_each_init(
                    || fft.scratch(),
                    |s, (dst, src)| {
                        // Half-sample symmetric extension: o0..o_{w-1}, o_{w-1}..o0.
                        for (i, &v) in src.iter().enumerate() {
                            s.real[i] = f64::from(v);
                            s.real[n - 1 - i] = f64::from(v);
                        }
                        fft.forward(s);
                        for (z, g) in s.spectrum.iter_mut().zip(&gains) {
                            *z *= g;
                        }
                        fft.inverse(s);
                        for (d, &r) in dst.iter_mut().zip(&s.real) {
                            *d = r as f32;
                        }
                    },
                );
            if !out.iter().all(|x| x.is_finite()) {
                // The observation was finite and the kernel's gain checked: samples near
                // f32's limit times the inverse filter's gain (up to 1e9/‖α‖₁) overflowed.
                let largest = gains.iter().map(|g| g.norm()).fold(0.0, f64::max);
                return Err(FlutterError::param(
                    "input",
                    format!(
                        "the restored image overflows f32 (the inverse filter's largest gain \
                         is {largest:.3e} for `dt` = {:e}, `velocity` = {velocity}): scale the \
                         input down",
                        code.dt()
                    ),
                ));
            }
            Ok(out)
        }
        Boundary::Lsq => LsqPlan::new(code, velocity, width, 0, filter)?.restore(obs),
    }
}

/// Guard pixels added to the blur support ⌈L|v|Δt⌉ on each side of the observed rows: the
/// unseen border also holds the band-limited kernel's tails.
const LSQ_GUARD: usize = 16;

/// The largest fill matrix (`gap × width` entries) an [`LsqPlan`] builds.
pub const MAX_LSQ_FILL: usize = 1 << 26;

/// Rows restored together by one matrix product in [`LsqPlan::restore`]. Fixed, so that the
/// work split, hence every rounding, is the same whatever the thread count.
const LSQ_BLOCK: usize = 32;

/// The smallest odd `n ≥ m` whose prime factors are 3, 5 and 7 (a fast FFT length without a
/// Nyquist bin; see [`LsqPlan`]).
fn odd_smooth_len(m: usize) -> usize {
    let mut n = m.max(1) | 1;
    loop {
        let mut k = n;
        for p in [3, 5, 7] {
            while k.is_multiple_of(p) {
                k /= p;
            }
        }
        if k == 1 {
            return n;
        }
        n += 2;
    }
}

/// The least-squares restoration of rows of `width` observed pixels, planned once for a
/// code, a velocity and a row width and then applied to any number of rows (every row of
/// every plane, the noisy and the noiseless acquisitions alike).
///
/// # The problem
///
/// The row `u` lives on the observed pixels plus an unseen border of `g = 2(⌈L|v|Δt⌉ + 16)`
/// pixels that the kernel reaches, laid on a circle of `P = width + g` pixels (the border
/// closes the circle, so the one unknown border serves both ends, as the kernel's tails do
/// through the periodic band-limited model of the simulator). Every row `u` whose blur
/// `h ∗ u` (III.18, the centred transfer [`blur_transfer`] on the `P` grid) equals the
/// observation `o` on the window is `u = C⁻¹[o; z]`, with `C⁻¹` the inverse filter
/// `1/α̂(vξ)` (III.15) and `z ∈ ℝ^g` the blurred values on the border, which nothing
/// observes. Among them the restoration is the one of least `‖Du‖²`, `D` the first
/// difference along the row cut in the middle of the border (no difference links the two
/// ends): the limit `μ → 0` of `min ‖M(h ∗ u) − o‖² + μ‖Du‖²`, the problem of the dense
/// solver ([`deconvolve_rows_lsq_reference`]).
///
/// # Why it is cheap
///
/// `‖Du‖² = yᵀTy` with `y = [o; z]` and `T = C⁻ᵀDᵀDC⁻¹`: the cyclic part is the circulant
/// of symbol `|1/α̂(vξ)|²·(2 − 2cos ξ)` (one FFT) and the cut removes a rank-one term, so
/// `T` costs O(P log P + g·width) to build. The optimal border is linear in the data,
/// `z = −T_zz⁻¹T_zo·o =: F o`, with one `g × g` Cholesky factorisation per plan. Each row
/// then costs one `g × width` product (done for blocks of rows as one matrix product, in
/// `f32`: `z` is a blurred grey level, and `f32` keeps it to about 1e-6 of its size, far
/// below the photon noise) and one FFT pair of length `P` in `f64`, as the mirror boundary's
/// inverse filter does.
///
/// The Wiener filter has no exact fit; with it the plan keeps the dense normal-equation
/// solver, `min ‖M(h ∗ x) − o‖² + μ‖Dx‖² + K‖α‖₁²‖x‖²`, factored once per plan.
#[derive(Debug)]
pub struct LsqPlan {
    width: usize,
    margin: usize,
    method: LsqMethod,
}

#[derive(Debug)]
enum LsqMethod {
    Periodic(Box<PeriodicLsq>),
    Dense(Box<LsqSolver>),
}

impl LsqPlan {
    /// Plans the restoration of rows of `width` observed pixels; [`LsqPlan::restore`] returns
    /// the pixels `margin..width − margin` of each row.
    ///
    /// ```
    /// use photonlab_flutter::deconvolve::{Filter, LsqPlan};
    /// use photonlab_flutter::Code;
    /// let code = Code::new(vec![1.0, 0.0, 1.0, 1.0], 1.0)?;
    /// let plan = LsqPlan::new(&code, 1.0, 32, 4, Filter::Inverse)?;
    /// assert_eq!((plan.width(), plan.output_width()), (32, 24));
    /// assert!(LsqPlan::new(&code, 1.0, 8, 4, Filter::Inverse).is_err()); // no window left
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn new(
        code: &Code,
        velocity: f64,
        width: usize,
        margin: usize,
        filter: Filter,
    ) -> Result<Self> {
        check_kernel_gain(code)?;
        let inner_ok = margin
            .checked_mul(2)
            .and_then(|m| m.checked_add(1))
            .is_some_and(|m| m <= width);
        if width < 2 || !inner_ok {
            return Err(FlutterError::param(
                "observation",
                format!(
                    "rows of {width} pixels cannot keep a window inside a {margin}-pixel margin"
                ),
            ));
        }
        let method = match filter {
            Filter::Inverse => {
                check_invertible(code, velocity)?;
                LsqMethod::Periodic(Box::new(PeriodicLsq::new(code, velocity, width)?))
            }
            Filter::Wiener(k) => {
                if !(k.is_finite() && k >= 0.0) {
                    return Err(FlutterError::param(
                        "wiener",
                        format!("{k}: must be a finite K >= 0"),
                    ));
                }
                LsqMethod::Dense(Box::new(LsqSolver::new(code, velocity, width, filter)?))
            }
        };
        Ok(LsqPlan {
            width,
            margin,
            method,
        })
    }

    /// The observed row length.
    ///
    /// ```
    /// use photonlab_flutter::deconvolve::{Filter, LsqPlan};
    /// use photonlab_flutter::Code;
    /// let code = Code::new(vec![1.0, 0.0, 1.0, 1.0], 1.0)?;
    /// let plan = LsqPlan::new(&code, 1.0, 20, 2, Filter::Inverse)?;
    /// assert_eq!(plan.width(), 20);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn width(&self) -> usize {
        self.width
    }

    /// The restored row length, `width − 2·margin`.
    ///
    /// ```
    /// use photonlab_flutter::deconvolve::{Filter, LsqPlan};
    /// use photonlab_flutter::Code;
    /// let code = Code::new(vec![1.0, 0.0, 1.0, 1.0], 1.0)?;
    /// let plan = LsqPlan::new(&code, 1.0, 20, 3, Filter::Inverse)?;
    /// assert_eq!(plan.output_width(), plan.width() - 2 * 3);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn output_width(&self) -> usize {
        self.width - 2 * self.margin
    }

    fn check_rows(&self, obs: &[f32]) -> Result<()> {
        if obs.len().is_multiple_of(self.width) {
            Ok(())
        } else {
            Err(FlutterError::param(
                "observation",
                format!(
                    "{} samples do not form rows of {} pixels",
                    obs.len(),
                    self.width
                ),
            ))
        }
    }

    /// Restores every row of `obs` (rows of [`LsqPlan::width`] pixels); returns rows of
    /// [`LsqPlan::output_width`] pixels. The border fill is computed in `f32`.
    ///
    /// ```
    /// use photonlab_flutter::deconvolve::{Filter, LsqPlan};
    /// use photonlab_flutter::Code;
    /// // A flat landscape of level 10 is observed as 10 ∫α: its restoration is flat at 10.
    /// let code = Code::new(vec![1.0, 0.0, 1.0, 1.0], 1.0)?;
    /// let plan = LsqPlan::new(&code, 1.0, 32, 4, Filter::Inverse)?;
    /// let obs = vec![(10.0 * code.integral()) as f32; 2 * 32]; // two rows
    /// let out = plan.restore(&obs)?;
    /// assert_eq!(out.len(), 2 * 24);
    /// assert!(out.iter().all(|x| (x - 10.0).abs() < 1e-3));
    /// assert!(plan.restore(&obs[..31]).is_err()); // not whole rows
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn restore(&self, obs: &[f32]) -> Result<Vec<f32>> {
        self.run(obs, false)
    }

    /// As [`LsqPlan::restore`] with every step in `f64` (one matrix-vector product per row):
    /// the reference that bounds the error of the `f32` fill.
    ///
    /// ```
    /// use photonlab_flutter::deconvolve::{Filter, LsqPlan};
    /// use photonlab_flutter::Code;
    /// let code = Code::new(vec![1.0, 0.0, 1.0, 1.0], 1.0)?;
    /// let plan = LsqPlan::new(&code, 1.0, 32, 4, Filter::Inverse)?;
    /// let obs: Vec<f32> = (0..32).map(|i| 20.0 + (i % 5) as f32).collect();
    /// let (a, b) = (plan.restore(&obs)?, plan.restore_f64(&obs)?);
    /// assert_eq!(a.len(), b.len());
    /// assert!(a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-3));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn restore_f64(&self, obs: &[f32]) -> Result<Vec<f32>> {
        self.run(obs, true)
    }

    fn run(&self, obs: &[f32], exact: bool) -> Result<Vec<f32>> {
        self.check_rows(obs)?;
        let (w, inner) = (self.width, self.output_width());
        let mut out = vec![0.0f32; obs.len() / w * inner];
        match &self.method {
            LsqMethod::Dense(solver) => {
                out.par_chunks_mut(inner)
                    .zip(obs.par_chunks(w))
                    .for_each(|(dst, src)| solver.solve(src, self.margin, dst));
            }
            LsqMethod::Periodic(p) => {
                out.par_chunks_mut(inner * LSQ_BLOCK)
                    .zip(obs.par_chunks(w * LSQ_BLOCK))
                    .for_each_init(
                        || p.scratch(),
                        |s, (dst, src)| p.restore_block(src, w, self.margin, dst, s, exact),
                    );
            }
        }
        Ok(out)
    }
}

struct PeriodicLsq {
    period: usize,
    fwd: Arc<dyn rustfft::Fft<f64>>,
    inv: Arc<dyn rustfft::Fft<f64>>,
    /// `1/(P α̂(vξ_k))`, k = 0..P (the whole Hermitian spectrum; 1/P normalises the inverse).
    gains: Vec<Complex64>,
    /// The border `z = F o`: `gap × width`, column-major, in `f32` and `f64`.
    fill: nalgebra::DMatrix<f32>,
    fill64: nalgebra::DMatrix<f64>,
}

impl std::fmt::Debug for PeriodicLsq {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PeriodicLsq")
            .field("period", &self.period)
            .field("gap", &self.fill.nrows())
            .finish()
    }
}

/// Per-thread buffers of [`PeriodicLsq::restore_block`].
struct RowScratch {
    buf: Vec<Complex64>,
    work: Vec<Complex64>,
}

impl PeriodicLsq {
    fn new(code: &Code, velocity: f64, width: usize) -> Result<Self> {
        use nalgebra::DMatrix;
        let too_big = || {
            FlutterError::param(
                "velocity",
                format!(
                    "the least-squares border of a {}-pixel blur on rows of {width} pixels \
                     exceeds {MAX_LSQ_FILL} unknowns x pixels; use a smaller velocity or a \
                     shorter code",
                    min_margin(code, velocity)
                ),
            )
        };
        let gap0 = min_margin(code, velocity)
            .checked_add(LSQ_GUARD)
            .and_then(|m| m.checked_mul(2))
            .ok_or_else(too_big)?;
        // An odd period has no Nyquist bin, where `blur_transfer` must replace α̂(vπ) by its
        // modulus (a real signal's Nyquist coefficient only takes a real gain): every bin of
        // the P grid then samples the band-limited transfer itself. (With an even P the
        // replaced bin leaves an alternating error of about 0.2 grey levels over the whole
        // row on the camera image, Agrawal v = 1.)
        let period = odd_smooth_len(width.checked_add(gap0).ok_or_else(too_big)?);
        let gap = period - width;
        if gap.checked_mul(width).is_none_or(|n| n > MAX_LSQ_FILL) {
            return Err(too_big());
        }
        let fft = Fft1d::new(period)?;
        let h = blur_transfer(code, velocity, period);
        if let Some(z) = h.iter().find(|z| z.norm().is_nan() || z.norm() <= 0.0) {
            return Err(FlutterError::NotInvertible {
                min_abs_ft: z.norm(),
                reason: "the blur kernel vanishes on the least-squares grid".into(),
            });
        }
        let half: Vec<Complex64> = h.iter().map(|&z| 1.0 / z).collect();
        let mut s = fft.scratch();
        // c⁻¹: the inverse filter's impulse response, (C⁻¹y)_p = Σ_q c⁻¹[p − q] y_q.
        s.spectrum.copy_from_slice(&half);
        fft.inverse(&mut s);
        let c_inv = s.real.clone();
        // t: the circulant C⁻ᵀ D_cycᵀ D_cyc C⁻¹, symbol |1/α̂|²·|1 − e^{−iξ}|².
        for (k, (z, g)) in s.spectrum.iter_mut().zip(&half).enumerate() {
            let xi = fft.frequency(k);
            *z = Complex64::new(g.norm_sqr() * (2.0 - 2.0 * xi.cos()), 0.0);
        }
        fft.inverse(&mut s);
        let t = s.real.clone();
        // Cutting the circle between c − 1 and c, in the middle of the border, removes the
        // difference u_c − u_{c−1} = fᵀy, f_q = c⁻¹[c − q] − c⁻¹[c − 1 − q].
        let cut = width + gap / 2;
        let at = |v: &[f64], d: isize| v[d.rem_euclid(period as isize) as usize];
        let f: Vec<f64> = (0..period as isize)
            .map(|q| at(&c_inv, cut as isize - q) - at(&c_inv, cut as isize - 1 - q))
            .collect();
        let tmat = |p: usize, q: usize| at(&t, p as isize - q as isize) - f[p] * f[q];
        let tzz = DMatrix::from_fn(gap, gap, |a, b| tmat(width + a, width + b));
        let tzo = DMatrix::from_fn(gap, width, |a, i| tmat(width + a, i));
        let factor = tzz.cholesky().ok_or_else(|| FlutterError::NotInvertible {
            min_abs_ft: 0.0,
            reason: "the least-squares border system is singular; use the mirror boundary".into(),
        })?;
        // F = −T_zz⁻¹ T_zo through the explicit g × g inverse and one matrix product: 10x
        // faster than g-by-g column solves for 512 right-hand sides, and T_zz (condition
        // about 1e7 at Agrawal v = 1) loses nothing in f64 that the f32 fill would keep.
        let fill64 = -(factor.inverse() * tzo);
        let fill = fill64.map(|v| v as f32);
        // The full Hermitian spectrum of the gains, for complex transforms of two rows at
        // once (the real and the imaginary part of one signal).
        let scale = 1.0 / period as f64;
        let gains = (0..period)
            .map(|k| {
                if k < half.len() {
                    half[k] * scale
                } else {
                    half[period - k].conj() * scale
                }
            })
            .collect();
        let mut planner = rustfft::FftPlanner::new();
        Ok(PeriodicLsq {
            period,
            fwd: planner.plan_fft_forward(period),
            inv: planner.plan_fft_inverse(period),
            gains,
            fill,
            fill64,
        })
    }

    fn scratch(&self) -> RowScratch {
        let n = self
            .fwd
            .get_inplace_scratch_len()
            .max(self.inv.get_inplace_scratch_len());
        RowScratch {
            buf: vec![Complex64::new(0.0, 0.0); self.period],
            work: vec![Complex64::new(0.0, 0.0); n],
        }
    }

    /// Restores a block of rows: the border of every row by one matrix product, then one
    /// complex FFT pair per two rows (the filter is real, so the real and imaginary parts of
    /// `C⁻¹(y_a + i y_b)` are `C⁻¹y_a` and `C⁻¹y_b`).
    fn restore_block(
        &self,
        src: &[f32],
        width: usize,
        margin: usize,
        dst: &mut [f32],
        s: &mut RowScratch,
        exact: bool,
    ) {
        let rows = src.len() / width;
        let gap = self.fill.nrows();
        // Column r of `z` is the border of row r.
        let z: nalgebra::DMatrix<f64> = if exact {
            let o = nalgebra::DMatrix::from_fn(width, rows, |i, r| f64::from(src[r * width + i]));
            &self.fill64 * o
        } else {
            let o = nalgebra::DMatrixView::from_slice(src, width, rows);
            (&self.fill * o).map(f64::from)
        };
        let inner = width - 2 * margin;
        for r in (0..rows).step_by(2) {
            let second = r + 1 < rows;
            let row_a = &src[r * width..(r + 1) * width];
            for (i, d) in s.buf[..width].iter_mut().enumerate() {
                let b = if second {
                    src[(r + 1) * width + i]
                } else {
                    0.0
                };
                *d = Complex64::new(f64::from(row_a[i]), f64::from(b));
            }
            for (a, d) in s.buf[width..width + gap].iter_mut().enumerate() {
                let b = if second { z[(a, r + 1)] } else { 0.0 };
                *d = Complex64::new(z[(a, r)], b);
            }
            self.fwd.process_with_scratch(&mut s.buf, &mut s.work);
            for (y, g) in s.buf.iter_mut().zip(&self.gains) {
                *y *= g;
            }
            self.inv.process_with_scratch(&mut s.buf, &mut s.work);
            let rest = &s.buf[margin..margin + inner];
            for (d, y) in dst[r * inner..(r + 1) * inner].iter_mut().zip(rest) {
                *d = y.re as f32;
            }
            if second {
                for (d, y) in dst[(r + 1) * inner..(r + 2) * inner].iter_mut().zip(rest) {
                    *d = y.im as f32;
                }
            }
        }
    }
}

/// Least-squares restoration of one row window.
///
/// Unknowns: the row on a domain made of the window, the pixels on both sides that enter it
/// through the (centred) kernel, and guard pixels for the band-limited kernel's tails. The
/// valid window only determines the domain up to the null space of `M·H` (about two blur
/// lengths of invisible combinations), so the solution minimises
/// `‖M(h ∗ x) − o‖² + μ‖Dx‖²` with `D` the first difference and a small `μ`: among the
/// solutions that explain the data, the one without spurious oscillations outside it. The
/// normal matrix is the same for every row, so it is built and Cholesky-factored once and
/// each row costs two triangular solves.
#[derive(Debug)]
struct LsqSolver {
    /// Cholesky factor of `AᵀA + μDᵀD (+ τI for Wiener)`.
    factor: nalgebra::linalg::Cholesky<f64, nalgebra::Dyn>,
    /// The dense `width × n` operator `A = M H` (row-major rows of A).
    a: nalgebra::DMatrix<f64>,
    offset: usize,
}

impl LsqSolver {
    fn new(code: &Code, velocity: f64, width: usize, filter: Filter) -> Result<Self> {
        use nalgebra::DMatrix;
        let support = min_margin(code, velocity);
        let guard = LSQ_GUARD;
        let offset = support + guard;
        let n = width + 2 * offset;
        // The kernel's impulse response on a long grid: the infinite-domain band-limited
        // kernel, whose 1/x tails a short periodic grid would alias.
        let long = (4 * n).max(8192);
        let fft = Fft1d::new(long)?;
        let mut s = fft.scratch();
        s.spectrum
            .copy_from_slice(&blur_transfer(code, velocity, long));
        fft.inverse(&mut s);
        let kernel = s.real.clone();
        // A[i][j] = h[offset + i − j]: observation i of the window from unknown j.
        let a = DMatrix::from_fn(width, n, |i, j| kernel[(offset + i + long - j) % long]);
        let scale = code.l1_norm();
        let mut normal = a.transpose() * &a;
        // First-difference prior: ‖Dx‖² = Σ (x_{j+1} − x_j)².
        let mu = 1e-6 * scale * scale;
        for j in 0..n - 1 {
            normal[(j, j)] += mu;
            normal[(j + 1, j + 1)] += mu;
            normal[(j, j + 1)] -= mu;
            normal[(j + 1, j)] -= mu;
        }
        if let Filter::Wiener(k) = filter {
            for j in 0..n {
                normal[(j, j)] += k * scale * scale;
            }
        }
        let factor = normal
            .cholesky()
            .ok_or_else(|| FlutterError::NotInvertible {
                min_abs_ft: 0.0,
                reason: "the least-squares normal matrix is singular; use `boundary` mirror".into(),
            })?;
        Ok(LsqSolver { factor, a, offset })
    }

    /// Solves one row; writes the unknowns `skip..skip + dst.len()` of the observed span.
    fn solve(&self, obs: &[f32], skip: usize, dst: &mut [f32]) {
        let o = nalgebra::DVector::from_iterator(obs.len(), obs.iter().map(|&v| f64::from(v)));
        let x = self.factor.solve(&(self.a.tr_mul(&o)));
        for (i, d) in dst.iter_mut().enumerate() {
            *d = x[self.offset + skip + i] as f32;
        }
    }
}

/// Least-squares deconvolution that uses *every* observed pixel of the rows (`width` wide) and
/// returns the restoration of the window `margin..width − margin` ([`LsqPlan`]).
///
/// In a real camera (and in the simulator, whose scene continues beyond the frame) the pixels
/// next to the frame's edges are valid observations; only a periodic simulation corrupts them.
/// Using them moves the unseen border — whose guess is what the bias is made of — `margin`
/// pixels further from the window.
///
/// ```
/// use photonlab_flutter::deconvolve::{deconvolve_rows_lsq_full, Filter, LsqPlan};
/// use photonlab_flutter::Code;
/// let code = Code::new(vec![1.0, 0.0, 1.0, 1.0], 1.0)?;
/// let obs: Vec<f32> = (0..2 * 32).map(|i| 20.0 + (i % 5) as f32).collect();
/// let out = deconvolve_rows_lsq_full(&obs, 32, 4, &code, 1.0, Filter::Inverse)?;
/// // The same as the plan it builds.
/// assert_eq!(out, LsqPlan::new(&code, 1.0, 32, 4, Filter::Inverse)?.restore(&obs)?);
/// assert_eq!(out.len(), 2 * 24);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn deconvolve_rows_lsq_full(
    obs: &[f32],
    width: usize,
    margin: usize,
    code: &Code,
    velocity: f64,
    filter: Filter,
) -> Result<Vec<f32>> {
    check_lsq_window(obs, width, margin)?;
    LsqPlan::new(code, velocity, width, margin, filter)?.restore(obs)
}

fn check_lsq_window(obs: &[f32], width: usize, margin: usize) -> Result<()> {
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

/// The dense least-squares solver [`LsqPlan`] replaced, kept as a reference: the same rows
/// and window as [`deconvolve_rows_lsq_full`], restored by `min ‖M(h ∗ x) − o‖² + μ‖Dx‖²`
/// (`μ = 10⁻⁶‖α‖₁²`) on a line of `width + 2(⌈L|v|Δt⌉ + 16)` unknowns, the kernel truncated
/// to the line, by a dense Cholesky factorisation of the normal matrix in `f64` and two
/// triangular solves per row. About 10x slower than [`LsqPlan`] on 512-pixel rows.
///
/// ```
/// use photonlab_flutter::deconvolve::{
///     deconvolve_rows_lsq_full, deconvolve_rows_lsq_reference, Filter,
/// };
/// use photonlab_flutter::Code;
/// // A flat landscape of level 10, observed as 10 ∫α, restored flat by both solvers.
/// let code = Code::new(vec![1.0, 0.0, 1.0, 1.0], 1.0)?;
/// let obs = vec![(10.0 * code.integral()) as f32; 32];
/// let dense = deconvolve_rows_lsq_reference(&obs, 32, 4, &code, 1.0, Filter::Inverse)?;
/// let fast = deconvolve_rows_lsq_full(&obs, 32, 4, &code, 1.0, Filter::Inverse)?;
/// assert_eq!(dense.len(), 24);
/// assert!(dense.iter().zip(&fast).all(|(d, f)| (d - 10.0).abs() < 1e-2 && (d - f).abs() < 1e-2));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn deconvolve_rows_lsq_reference(
    obs: &[f32],
    width: usize,
    margin: usize,
    code: &Code,
    velocity: f64,
    filter: Filter,
) -> Result<Vec<f32>> {
    check_lsq_window(obs, width, margin)?;
    if filter == Filter::Inverse {
        check_invertible(code, velocity)?;
    }
    check_kernel_gain(code)?;
    let inner = width - 2 * margin;
    let solver = LsqSolver::new(code, velocity, width, filter)?;
    let mut out = vec![0.0f32; obs.len() / width * inner];
    out.par_chunks_mut(inner)
        .zip(obs.par_chunks(width))
        .for_each(|(dst, src)| solver.solve(src, margin, dst));
    Ok(out)
}

#[allow(clippy::unwrap_used)]
#[cfg(test)]
mod tests;
