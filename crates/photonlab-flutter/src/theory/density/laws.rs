//! The continuous laws of a velocity density, truncated Gaussian and uniform, with their
//! weight `w(ξ)` (VII.2) in closed form through the exponential integral `E1`.

use std::f64::consts::PI;

#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Shape {
    /// Truncated Gaussian on `[-4σ, 4σ]`; `norm = ∫_{-4}^{4} e^{-u²/2} du`.
    Gaussian { sigma: f64, norm: f64 },
    /// Uniform on `[-h, h]`.
    Uniform { half_width: f64 },
}

impl Shape {
    pub(super) fn pdf(self, v: f64) -> f64 {
        match self {
            Shape::Gaussian { sigma, norm } => {
                if v.abs() <= 4.0 * sigma {
                    (-0.5 * (v / sigma).powi(2)).exp() / (sigma * norm)
                } else {
                    0.0
                }
            }
            Shape::Uniform { half_width } => {
                if v.abs() <= half_width {
                    0.5 / half_width
                } else {
                    0.0
                }
            }
        }
    }

    pub(super) fn support(self) -> f64 {
        match self {
            Shape::Gaussian { sigma, .. } => 4.0 * sigma,
            Shape::Uniform { half_width } => half_width,
        }
    }

    /// (VII.2) for the unit-mass shape, in closed form.
    pub(super) fn w(self, xi: f64) -> f64 {
        let a = xi.abs() / PI;
        if a >= self.support() {
            return 0.0;
        }
        if a == 0.0 {
            return f64::INFINITY;
        }
        match self {
            // w = 2∫_a^{4σ} e^{-v²/2σ²}/(σ Z v) dv = (E1(a²/2σ²) - E1(8)) / (σ Z).
            Shape::Gaussian { sigma, norm } => {
                let t = 0.5 * (a / sigma).powi(2);
                ((exp_integral_e1(t) - exp_integral_e1(8.0)) / (sigma * norm)).max(0.0)
            }
            // w = 2∫_a^h dv/(2h v) = ln(h/a)/h.
            Shape::Uniform { half_width } => (half_width / a).ln() / half_width,
        }
    }

    pub(super) fn scaled(self, s: f64) -> Shape {
        match self {
            Shape::Gaussian { sigma, norm } => Shape::Gaussian {
                sigma: sigma / s,
                norm,
            },
            Shape::Uniform { half_width } => Shape::Uniform {
                half_width: half_width / s,
            },
        }
    }
}

/// The exponential integral `E1(x) = ∫_x^∞ e^{-t}/t dt`, `x > 0` (power series below 1,
/// continued fraction above; relative accuracy ~1e-15).
///
/// ```
/// use photonlab_flutter::density::exp_integral_e1;
/// assert!((exp_integral_e1(1.0) - 0.219_383_934_395_520_3).abs() < 1e-15);
/// // Both branches (series below 1, continued fraction above) agree with E1(2) = 0.04890051…
/// assert!((exp_integral_e1(2.0) - 0.048_900_510_708_061_12).abs() < 1e-15);
/// assert_eq!(exp_integral_e1(0.0), f64::INFINITY);
/// assert!(exp_integral_e1(-1.0).is_nan());
/// ```
pub fn exp_integral_e1(x: f64) -> f64 {
    const EULER: f64 = 0.577_215_664_901_532_860_606_512_090_082_402_431;
    if x.is_nan() || x < 0.0 {
        return f64::NAN;
    }
    if x == 0.0 {
        return f64::INFINITY;
    }
    if x <= 1.0 {
        // E1(x) = -γ - ln x - Σ_{k≥1} (-x)^k / (k k!)
        let mut sum = 0.0;
        let mut term = 1.0;
        for k in 1..60 {
            term *= -x / k as f64;
            let add = term / k as f64;
            sum += add;
            if add.abs() < 1e-18 * sum.abs().max(1e-300) {
                break;
            }
        }
        -EULER - x.ln() - sum
    } else {
        // Modified Lentz for e^{-x} / (x + 1 - 1/(x + 3 - 4/(x + 5 - …))).
        let tiny = 1e-300;
        let mut b = x + 1.0;
        let mut c = 1.0 / tiny;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..200 {
            let an = -((i * i) as f64);
            b += 2.0;
            d = 1.0 / (an * d + b);
            c = b + an / c;
            let del = c * d;
            h *= del;
            if (del - 1.0).abs() < 1e-16 {
                break;
            }
        }
        h * (-x).exp()
    }
}
