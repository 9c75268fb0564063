//! The grid of Table V.A.1: the accelerating camera's gain over the best snapshot for
//! exposures × ratios `|v/a|`, from the closed form of [`super::analytic`] (Thm V.2.1).

use super::analytic::{mip_camera_report_analytic, MipIntegration};
use super::camera::{MipCamera, MipReport};
use crate::code::spectrum::check_velocity;
use crate::error::{FlutterError, Result};
use photonlab_core::number::Num;

/// The exposures `T` of the rows of Table V.A.1.
pub const THESIS_MIP_EXPOSURES: [f64; 5] = [1.0, 10.0, 100.0, 1000.0, 10000.0];

/// The ratios `|v/a|` of the columns of Table V.A.1.
pub const THESIS_MIP_RATIOS: [f64; 5] = [1.0, 0.1, 0.01, 1e-3, 1e-4];

/// Table V.A.1 as printed: the gain of the motion-invariant camera over the best snapshot,
/// rows `T = 1 … 10⁴`, columns `|v/a| = 1 … 10⁻⁴`. The `T = 1, |v/a| = 1` cell is also the
/// MIP row of Table VI.A.2.
pub const THESIS_TABLE_V_A_1: [[f64; 5]; 5] = [
    [0.6233, 0.4538, 0.1743, 0.1451, 0.0550],
    [0.0812, 0.1080, 0.0338, 0.0157, 0.0017],
    [6.8270e-2, 8.9420e-3, 3.9406e-4, 2.9002e-4, 4.7470e-6],
    [4.4610e-3, 6.0796e-4, 4.6485e-5, 6.9466e-6, 1.3826e-6],
    [1.7162e-4, 3.9338e-6, 7.3618e-8, 1.3089e-9, 2.4434e-11],
];

/// Which of `v` and `a` a table keeps fixed (the thesis does not say; both are tried in
/// `docs/flutter/fidelity.md`).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum MipTableParametrisation {
    /// `v` fixed, `a = v / ratio` (the landscape's speed given, the camera accelerates more
    /// for smaller ratios); the best snapshot is tuned for `|v|`.
    FixedVelocity {
        /// `v`.
        velocity: f64,
    },
    /// `a` fixed, `v = a · ratio`; the best snapshot is tuned for `|v|`.
    FixedAccel {
        /// `a`.
        accel: f64,
    },
}

/// Which of `v` and `a` a table keeps at 1, by name (`velocity`, `accel`): the choice of
/// `mip-camera --table --fixed`, parsed, displayed and serialised as [`MipTableFixed::name`].
///
/// ```
/// use photonlab_flutter::{MipTableFixed, MipTableParametrisation};
/// let f: MipTableFixed = "accel".parse()?;
/// assert_eq!(f.parametrisation(), MipTableParametrisation::FixedAccel { accel: 1.0 });
/// assert_eq!(f.to_string(), "accel");
/// let e = "exposure".parse::<MipTableFixed>().unwrap_err().to_string();
/// assert_eq!(e, "invalid fixed: \"exposure\": use \"velocity\" or \"accel\"");
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum MipTableFixed {
    /// `v = 1`, `a = 1/ratio`.
    Velocity,
    /// `a = 1`, `v = ratio`.
    Accel,
}

impl MipTableFixed {
    /// Both choices, velocity first (the default of the thesis' table).
    pub const ALL: [MipTableFixed; 2] = [MipTableFixed::Velocity, MipTableFixed::Accel];

    /// `"velocity"` or `"accel"`.
    pub fn name(self) -> &'static str {
        match self {
            MipTableFixed::Velocity => "velocity",
            MipTableFixed::Accel => "accel",
        }
    }

    /// What the choice keeps at 1 (`v = 1, a = 1/ratio`, `a = 1, v = ratio`).
    ///
    /// ```
    /// use photonlab_flutter::MipTableFixed;
    /// assert_eq!(MipTableFixed::Velocity.description(), "v = 1, a = 1/ratio");
    /// ```
    pub fn description(self) -> &'static str {
        match self {
            MipTableFixed::Velocity => "v = 1, a = 1/ratio",
            MipTableFixed::Accel => "a = 1, v = ratio",
        }
    }

    /// The parametrisation of the table with the kept quantity at 1.
    pub fn parametrisation(self) -> MipTableParametrisation {
        match self {
            MipTableFixed::Velocity => MipTableParametrisation::FixedVelocity { velocity: 1.0 },
            MipTableFixed::Accel => MipTableParametrisation::FixedAccel { accel: 1.0 },
        }
    }
}

impl std::str::FromStr for MipTableFixed {
    type Err = FlutterError;

    /// Parses a [`MipTableFixed::name`] exactly (lowercase).
    fn from_str(s: &str) -> Result<Self> {
        MipTableFixed::ALL
            .into_iter()
            .find(|f| f.name() == s)
            .ok_or_else(|| {
                FlutterError::param("fixed", format!("{s:?}: use \"velocity\" or \"accel\""))
            })
    }
}

impl std::fmt::Display for MipTableFixed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// One cell of a motion-invariant camera table.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct MipTableCell {
    /// The exposure `T`.
    pub exposure: f64,
    /// `|v/a|`.
    pub ratio: f64,
    /// The report (gain over the best snapshot at `|v|`).
    pub report: MipReport,
    /// How its band integral was computed.
    pub integration: MipIntegration,
    /// The swept path `∫|p'| dt` in pixels.
    pub path_length: f64,
}

/// The grid of [`mip_camera_report_analytic`] over `exposures × ratios` (rows × columns),
/// Table V.A.1 for the thesis' values ([`THESIS_MIP_EXPOSURES`], [`THESIS_MIP_RATIOS`]).
///
/// ```
/// use photonlab_flutter::{mip_camera_table, MipTableParametrisation};
/// let table = mip_camera_table(
///     &[1.0, 2.0],
///     &[0.5, 1.0, 2.0],
///     MipTableParametrisation::FixedVelocity { velocity: 1.0 },
/// )?;
/// // One row per exposure, one cell per ratio a/v.
/// assert_eq!((table.len(), table[0].len()), (2, 3));
/// assert_eq!((table[1][2].exposure, table[1][2].ratio), (2.0, 2.0));
/// # Ok::<(), photonlab_flutter::FlutterError>(())
/// ```
pub fn mip_camera_table(
    exposures: &[f64],
    ratios: &[f64],
    parametrisation: MipTableParametrisation,
) -> Result<Vec<Vec<MipTableCell>>> {
    for &r in ratios {
        if !(r.is_finite() && r > 0.0) {
            return Err(FlutterError::param(
                "ratio",
                format!("|v/a| must be finite and positive, got {r}", r = Num(r)),
            ));
        }
    }
    exposures
        .iter()
        .map(|&t| {
            ratios
                .iter()
                .map(|&r| {
                    let (a, v) = match parametrisation {
                        MipTableParametrisation::FixedVelocity { velocity } => {
                            check_velocity(velocity)?;
                            (velocity.abs() / r, velocity)
                        }
                        MipTableParametrisation::FixedAccel { accel } => {
                            if !(accel.is_finite() && accel != 0.0) {
                                return Err(FlutterError::param(
                                    "accel",
                                    format!(
                                        "must be finite and non-zero, got {accel}",
                                        accel = Num(accel)
                                    ),
                                ));
                            }
                            (accel, accel.abs() * r)
                        }
                    };
                    let cam = MipCamera::new(a, t, v)?;
                    let (report, b) = mip_camera_report_analytic(&cam, v.abs())?;
                    Ok(MipTableCell {
                        exposure: t,
                        ratio: r,
                        report,
                        integration: b.integration,
                        path_length: cam.path_length(),
                    })
                })
                .collect()
        })
        .collect()
}
