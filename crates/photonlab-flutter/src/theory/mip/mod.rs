//! The motion-invariant camera of Levin et al. analysed as an analog flutter shutter
//! (Thm V.2.1): the camera and its kernel, the closed-form transform (Fresnel integrals),
//! the report and the grid of Table V.A.1.

pub mod analytic;
pub mod camera;
pub mod fresnel;
pub mod report;
pub mod table;

pub use camera::{MipCamera, MipReport, MAX_PIECES, MAX_UNIFORM_SWEEP};
pub use report::{mip_camera_report, mip_camera_report_direct, MAX_GRID, MAX_PATH_LENGTH};
