//! The velocity density type: a continuous law and point masses, its constructors, and the
//! weight `w(ξ)` of the optimal code (thesis ch. VII §1, VII.2).

use super::laws::Shape;
use crate::error::{FlutterError, Result};
use photonlab_core::number::Num;
use photonlab_core::quad::{integrate_with, QuadOptions};
use std::f64::consts::PI;

/// Where a density came from (for reports).
#[derive(Clone, Debug, PartialEq)]
pub enum DensityKind {
    /// `ρ(v) ∝ exp(-v²/2σ²)` on `|v| ≤ 4σ`.
    Gaussian {
        /// `σ` (pixels per unit time).
        sigma: f64,
    },
    /// `ρ` uniform on `[-v_max, v_max]`.
    Uniform {
        /// `v_max` (pixels per unit time).
        vmax: f64,
    },
    /// `p0 δ_0 + (1-p0)/2 (δ_S + δ_{-S})`.
    Trimodal {
        /// The still mass `p0`.
        p0: f64,
        /// The speed `S` of the moving objects.
        speed: f64,
    },
    /// A known velocity `δ_S`.
    Delta {
        /// `S`.
        speed: f64,
    },
    /// `(1-ε) δ_0 + ε δ_{v_0}`: a still background and a fraction `ε` moving at `v_0`
    /// (thesis ch. VII §1, cause 3: "the background is static, the observed vehicles move").
    StillMixture {
        /// The moving fraction `ε`.
        epsilon: f64,
        /// The speed `v_0` of the moving fraction.
        speed: f64,
    },
    /// A user histogram: point masses `weight_i δ_{v_i}`, normalised.
    Histogram {
        /// The number of rows with a positive weight.
        rows: usize,
    },
    /// A mixture built in code (tests).
    Mixture,
}

/// A probability density of velocities: an optional continuous part and point masses.
///
/// Invariants (checked by the constructors): total mass 1, some mass at a non-zero velocity,
/// every parameter finite and positive where it must be.
#[derive(Clone, Debug, PartialEq)]
pub struct VelocityDensity {
    pub(super) kind: DensityKind,
    pub(super) shape: Option<Shape>,
    pub(super) shape_mass: f64,
    /// `(v_i, m_i)`, `m_i > 0`.
    pub(super) atoms: Vec<(f64, f64)>,
}

fn positive(name: &'static str, x: f64, what: &str) -> Result<()> {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        Err(FlutterError::param(
            name,
            format!(
                "{what} must be a finite positive number, got {x}",
                x = Num(x)
            ),
        ))
    }
}

impl VelocityDensity {
    /// `ρ(v) ∝ exp(-v²/2σ²)` truncated to `|v| ≤ 4σ` (`v_max = 4σ`).
    ///
    /// ```
    /// use photonlab_flutter::VelocityDensity;
    /// assert!(VelocityDensity::gaussian(0.25).is_ok());
    /// assert!(VelocityDensity::gaussian(-1.0).is_err()); // a ValueError-like parameter error
    /// ```
    pub fn gaussian(sigma: f64) -> Result<Self> {
        positive("sigma", sigma, "the standard deviation sigma")?;
        let norm = integrate_with(
            |u| (-0.5 * u * u).exp(),
            -4.0,
            4.0,
            QuadOptions {
                rel_tol: 1e-15,
                ..QuadOptions::default()
            },
        )?
        .value;
        Ok(VelocityDensity {
            kind: DensityKind::Gaussian { sigma },
            shape: Some(Shape::Gaussian { sigma, norm }),
            shape_mass: 1.0,
            atoms: Vec::new(),
        })
    }

    /// `ρ` uniform on `[-v_max, v_max]`.
    ///
    /// ```
    /// use photonlab_flutter::VelocityDensity;
    /// let d = VelocityDensity::uniform(2.0)?;
    /// assert_eq!((d.v_max(), d.continuous_mass()), (2.0, 1.0));
    /// assert!(VelocityDensity::uniform(0.0).is_err());
    /// # Ok::<(), photonlab_flutter::FlutterError>(())
    /// ```
    pub fn uniform(vmax: f64) -> Result<Self> {
        positive("vmax", vmax, "the largest velocity vmax")?;
        Ok(VelocityDensity {
            kind: DensityKind::Uniform { vmax },
            shape: Some(Shape::Uniform { half_width: vmax }),
            shape_mass: 1.0,
            atoms: Vec::new(),
        })
    }

    /// `p0 δ_0 + (1-p0)/2 (δ_S + δ_{-S})`: a still background with objects at `±S`.
    ///
    /// ```
    /// use photonlab_flutter::VelocityDensity;
    /// let rho = VelocityDensity::trimodal(0.5, -2.0)?;
    /// assert_eq!(rho.atoms(), &[(0.0, 0.5), (-2.0, 0.25), (2.0, 0.25)]);
    /// assert_eq!((rho.mass_at_zero(), rho.v_max()), (0.5, 2.0));
    /// assert!(VelocityDensity::trimodal(1.0, 2.0).is_err()); // p0 = 1: nothing moves
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn trimodal(p0: f64, speed: f64) -> Result<Self> {
        if !(p0.is_finite() && (0.0..1.0).contains(&p0)) {
            return Err(FlutterError::param(
                "p0",
                format!(
                    "the still mass p0 must lie in [0, 1), got {p0} (p0 = 1 is a still scene: \
                     nothing moves, use a long exposure)"
                ),
            ));
        }
        if !(speed.is_finite() && speed != 0.0) {
            return Err(FlutterError::param(
                "speed",
                format!(
                    "the speed must be a finite non-zero number, got {speed}",
                    speed = Num(speed)
                ),
            ));
        }
        let s = speed.abs();
        let mut atoms = Vec::new();
        if p0 > 0.0 {
            atoms.push((0.0, p0));
        }
        atoms.push((-s, 0.5 * (1.0 - p0)));
        atoms.push((s, 0.5 * (1.0 - p0)));
        Ok(VelocityDensity {
            kind: DensityKind::Trimodal { p0, speed: s },
            shape: None,
            shape_mass: 0.0,
            atoms,
        })
    }

    /// `(1-ε) δ_0 + ε δ_{v_0}`: a still background with a fraction `ε ∈ (0, 1]` of the scene
    /// moving at `v_0 ≠ 0` (the setting in which ch. VII compares the flutter shutter with a
    /// registered burst). Only `|v_0|` matters for the noise.
    ///
    /// ```
    /// use photonlab_flutter::VelocityDensity;
    /// let rho = VelocityDensity::still_mixture(0.25, -3.0)?;
    /// assert_eq!(rho.mass_at_zero(), 0.75);
    /// assert_eq!(rho.v_max(), 3.0);
    /// assert!(rho.is_atomic());
    /// assert!(VelocityDensity::still_mixture(0.0, 3.0).is_err()); // ε = 0: nothing moves
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn still_mixture(epsilon: f64, speed: f64) -> Result<Self> {
        if !(epsilon.is_finite() && epsilon > 0.0 && epsilon <= 1.0) {
            return Err(FlutterError::param(
                "epsilon",
                format!(
                    "the moving fraction epsilon must lie in (0, 1], got {epsilon} (epsilon = 0 \
                     is a still scene: nothing moves, use a long exposure)",
                    epsilon = Num(epsilon)
                ),
            ));
        }
        if !(speed.is_finite() && speed != 0.0) {
            return Err(FlutterError::param(
                "speed",
                format!(
                    "the speed must be a finite non-zero number, got {speed}",
                    speed = Num(speed)
                ),
            ));
        }
        let mut atoms = Vec::new();
        if epsilon < 1.0 {
            atoms.push((0.0, 1.0 - epsilon));
        }
        atoms.push((speed, epsilon));
        Ok(VelocityDensity {
            kind: DensityKind::StillMixture { epsilon, speed },
            shape: None,
            shape_mass: 0.0,
            atoms,
        })
    }

    /// A known velocity: `δ_S`.
    ///
    /// ```
    /// use photonlab_flutter::VelocityDensity;
    /// let d = VelocityDensity::delta(-1.5)?;
    /// assert_eq!((d.v_max(), d.is_atomic()), (1.5, true));
    /// assert!(VelocityDensity::delta(0.0).is_err());
    /// # Ok::<(), photonlab_flutter::FlutterError>(())
    /// ```
    pub fn delta(speed: f64) -> Result<Self> {
        if !(speed.is_finite() && speed != 0.0) {
            return Err(FlutterError::param(
                "speed",
                format!(
                    "the speed must be a finite non-zero number, got {speed} (a still scene needs \
                     no flutter shutter)",
                    speed = Num(speed)
                ),
            ));
        }
        Ok(VelocityDensity {
            kind: DensityKind::Delta { speed },
            shape: None,
            shape_mass: 0.0,
            atoms: vec![(speed, 1.0)],
        })
    }

    /// A mixture: `shape_mass` of a continuous law plus point masses (normalised together).
    /// Used to check that Dirac masses are the limit of narrow boxes.
    #[cfg(test)]
    pub(crate) fn mixture_uniform(
        half_width: f64,
        mass: f64,
        atoms: Vec<(f64, f64)>,
    ) -> Result<Self> {
        positive("vmax", half_width, "the half width")?;
        let total = mass + atoms.iter().map(|a| a.1).sum::<f64>();
        Ok(VelocityDensity {
            kind: DensityKind::Mixture,
            shape: Some(Shape::Uniform { half_width }),
            shape_mass: mass / total,
            atoms: atoms.into_iter().map(|(v, m)| (v, m / total)).collect(),
        })
    }

    /// Where the density came from.
    pub fn kind(&self) -> &DensityKind {
        &self.kind
    }

    /// A short description, e.g. `gaussian(sigma=0.25)`.
    pub fn label(&self) -> String {
        match &self.kind {
            DensityKind::Gaussian { sigma } => format!("gaussian(sigma={sigma})"),
            DensityKind::Uniform { vmax } => format!("uniform(vmax={vmax})"),
            DensityKind::Trimodal { p0, speed } => format!("trimodal(p0={p0}, speed={speed})"),
            DensityKind::Delta { speed } => format!("delta(speed={speed})"),
            DensityKind::StillMixture { epsilon, speed } => {
                format!("still-mixture(epsilon={epsilon}, speed={speed})")
            }
            DensityKind::Histogram { rows } => format!("histogram({rows} point masses)"),
            DensityKind::Mixture => "mixture".to_string(),
        }
    }

    /// `v_max`: the largest `|v|` carrying mass (`ρ = 0` beyond, ch. VII §1).
    pub fn v_max(&self) -> f64 {
        let s = self.shape.map_or(0.0, |s| s.support());
        self.atoms.iter().fold(s, |m, a| m.max(a.0.abs()))
    }

    /// The density of the continuous part at `v` (0 for purely atomic densities).
    pub fn pdf(&self, v: f64) -> f64 {
        self.shape.map_or(0.0, |s| self.shape_mass * s.pdf(v))
    }

    /// The mass of the continuous part.
    pub fn continuous_mass(&self) -> f64 {
        if self.shape.is_some() {
            self.shape_mass
        } else {
            0.0
        }
    }

    /// The upper end of the continuous part's support `[0, s]` in `|v|` (0 if none).
    pub fn continuous_support(&self) -> f64 {
        self.shape.map_or(0.0, |s| s.support())
    }

    /// The point masses `(v_i, m_i)`.
    pub fn atoms(&self) -> &[(f64, f64)] {
        &self.atoms
    }

    /// The mass at `v = 0` (a still background).
    pub fn mass_at_zero(&self) -> f64 {
        self.atoms.iter().filter(|a| a.0 == 0.0).map(|a| a.1).sum()
    }

    /// The distinct non-zero speeds `|v_i|` of the point masses with their total masses,
    /// increasing.
    pub fn atom_speeds(&self) -> Vec<(f64, f64)> {
        let mut s: Vec<(f64, f64)> = self
            .atoms
            .iter()
            .filter(|a| a.0 != 0.0)
            .map(|a| (a.0.abs(), a.1))
            .collect();
        s.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut out: Vec<(f64, f64)> = Vec::with_capacity(s.len());
        for (v, m) in s {
            match out.last_mut() {
                Some(last) if last.0 == v => last.1 += m,
                _ => out.push((v, m)),
            }
        }
        out
    }

    /// True when the density is made of point masses only.
    pub fn is_atomic(&self) -> bool {
        self.shape.is_none()
    }

    /// The weight (VII.2) `w(ξ) = ∫ ρ(v)/|v| 1_{|ξ| ≤ π|v|} dv` without the Dirac mass at
    /// `ξ = 0` of a still background ([`VelocityDensity::w_atom_at_zero`]). Even, zero for
    /// `|ξ| > π v_max`; `+∞` at `ξ = 0` when there is a continuous part (log singularity).
    pub fn w(&self, xi: f64) -> f64 {
        let a = xi.abs();
        let mut w = match self.shape {
            Some(s) => self.shape_mass * s.w(a),
            None => 0.0,
        };
        for &(v, m) in &self.atoms {
            if v != 0.0 && a <= PI * v.abs() {
                w += m / v.abs();
            }
        }
        w
    }

    /// The Dirac mass of `w` at `ξ = 0`: `2π · ρ({0})`.
    ///
    /// (VII.2) `w(ξ) = ∫ ρ(v)/|v| 1_{|ξ| ≤ π|v|} dv`. A mass `m δ_{v_i}`, `v_i ≠ 0`, gives the
    /// box `m/|v_i| · 1_{|ξ| ≤ π|v_i|}` (integral `2πm`). A mass `m δ_0` (a still background)
    /// is the limit of the narrow boxes `m/(2ε) 1_{[-ε, ε]}`, whose weights
    /// `w_ε(ξ) = (m/ε) ln(πε/|ξ|) 1_{|ξ| < πε}` tend to the Dirac mass `2πm δ_0(ξ)`. It is kept
    /// as such and enters the expected noise (VII.1) through `2πm ‖α‖² / |α̂(0)|²`, the
    /// `v → 0` limit of `N(α, v)`. Its fourth root, however, contributes nothing to the code of
    /// Cor VII.1.2: `∫ w_ε^{1/4} = O(ε^{3/4}) → 0`, so the numerical design of a density with a
    /// still part is the limit of the designs of the narrow boxes (checked by the design
    /// tests), and at a finite length that closed form does not exploit a still background.
    pub fn w_atom_at_zero(&self) -> f64 {
        2.0 * PI * self.mass_at_zero()
    }

    /// The places `ξ ≥ 0` where `w` is not smooth: `π|v_i|` for the point masses and `π`
    /// times the end of the continuous support, increasing, without duplicates.
    pub fn w_breaks(&self) -> Vec<f64> {
        let mut b: Vec<f64> = self
            .atom_speeds()
            .iter()
            .map(|a| PI * a.0)
            .chain(self.shape.map(|s| PI * s.support()))
            .collect();
        b.sort_by(f64::total_cmp);
        b.dedup();
        b
    }

    /// `ρ_s(v) = s ρ(sv)` (Thm VII.3.1): every velocity divided by `s > 0`.
    pub fn scaled(&self, s: f64) -> Result<Self> {
        positive("scale", s, "the scale")?;
        let kind = match self.kind {
            DensityKind::Gaussian { sigma } => DensityKind::Gaussian { sigma: sigma / s },
            DensityKind::Uniform { vmax } => DensityKind::Uniform { vmax: vmax / s },
            DensityKind::Trimodal { p0, speed } => DensityKind::Trimodal {
                p0,
                speed: speed / s,
            },
            DensityKind::Delta { speed } => DensityKind::Delta { speed: speed / s },
            DensityKind::StillMixture { epsilon, speed } => DensityKind::StillMixture {
                epsilon,
                speed: speed / s,
            },
            ref k => k.clone(),
        };
        Ok(VelocityDensity {
            kind,
            shape: self.shape.map(|sh| sh.scaled(s)),
            shape_mass: self.shape_mass,
            atoms: self.atoms.iter().map(|&(v, m)| (v / s, m)).collect(),
        })
    }
}
