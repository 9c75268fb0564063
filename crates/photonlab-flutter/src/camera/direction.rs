//! The direction of the motion blur, shared by the simulator, the deblurring and the velocity
//! estimation (below all three: a column blur is a row blur of the transposed image).

use crate::error::{FlutterError, Result};
use photonlab_core::Image;

/// The direction of the motion blur.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Direction {
    /// Motion along image rows (horizontal).
    Rows,
    /// Motion along image columns (vertical).
    Columns,
}

impl Direction {
    /// Every direction, rows first.
    pub const ALL: [Direction; 2] = [Direction::Rows, Direction::Columns];

    /// The lowercase name (`rows`, `columns`), as serialised.
    ///
    /// ```
    /// use photonlab_flutter::Direction;
    /// assert_eq!(Direction::Columns.name(), "columns");
    /// assert_eq!("rows".parse::<Direction>().unwrap(), Direction::Rows);
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            Direction::Rows => "rows",
            Direction::Columns => "columns",
        }
    }

    /// A one-line description.
    ///
    /// ```
    /// use photonlab_flutter::Direction;
    /// assert!(Direction::Rows.description().contains("rows"));
    /// assert!(Direction::Columns.description().contains("columns"));
    /// ```
    pub fn description(self) -> &'static str {
        match self {
            Direction::Rows => "Motion along rows (horizontal)",
            Direction::Columns => "Motion along columns (vertical)",
        }
    }

    /// The image with the blur along its rows: the image itself for [`Direction::Rows`], its
    /// transpose for [`Direction::Columns`] (a column blur is a row blur of the transpose).
    /// Applying it twice gives the image back.
    ///
    /// ```
    /// use photonlab_core::Image;
    /// use photonlab_flutter::Direction;
    /// let img = Image::grey(3, 2, vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0]).unwrap();
    /// let t = Direction::Columns.along_rows(img.clone());
    /// assert_eq!((t.width(), t.height()), (2, 3));
    /// assert_eq!(t.planes()[0], vec![1.0, 4.0, 2.0, 5.0, 3.0, 6.0]);
    /// assert_eq!(Direction::Columns.along_rows(t), img);
    /// assert_eq!(Direction::Rows.along_rows(img.clone()), img);
    /// ```
    pub fn along_rows(self, img: Image) -> Image {
        match self {
            Direction::Rows => img,
            Direction::Columns => img.transpose(),
        }
    }
}

impl std::str::FromStr for Direction {
    type Err = FlutterError;

    /// Parses a [`Direction::name`] exactly (lowercase).
    fn from_str(s: &str) -> Result<Self> {
        Direction::ALL
            .into_iter()
            .find(|d| d.name() == s)
            .ok_or_else(|| FlutterError::param("direction", format!("{s:?}: use rows or columns")))
    }
}

impl std::fmt::Display for Direction {
    /// The [`Direction::name`].
    ///
    /// ```
    /// use photonlab_flutter::Direction;
    /// assert_eq!(Direction::Columns.to_string(), "columns");
    /// ```
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

#[allow(clippy::unwrap_used)]
#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_bad_names_are_refused() {
        for d in Direction::ALL {
            assert_eq!(d.name().parse::<Direction>().unwrap(), d);
        }
        let e = "diagonal".parse::<Direction>().unwrap_err().to_string();
        assert!(
            e.contains("direction") && e.contains("rows or columns"),
            "{e}"
        );
        assert!("Rows ".parse::<Direction>().is_err());
    }
}
