//! What every correction checks before it starts (a finite image with at least two lines
//! along its axis) and the axis as a user spells it: the checks that turn user input into
//! [`NucError`]s, above the error type and the axis they name.

use crate::axis::Axis;
use crate::error::{NucError, Result};

impl std::str::FromStr for Axis {
    type Err = NucError;

    fn from_str(s: &str) -> Result<Self> {
        Axis::from_name(s)
            .ok_or_else(|| NucError::param("axis", format!("{s:?}: use columns or rows")))
    }
}

/// Checks that `image` is finite and has at least two lines along `axis`.
pub(crate) fn check_input(image: &photonlab_core::Image, axis: Axis) -> Result<()> {
    image.check_finite()?;
    let lines = axis.lines(image.width(), image.height());
    if lines.count < 2 {
        return Err(NucError::TooFewLines {
            axis,
            width: image.width(),
            height: image.height(),
        });
    }
    Ok(())
}
