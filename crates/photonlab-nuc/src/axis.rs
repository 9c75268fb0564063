//! The readout axis and the line geometry every correction walks: which lines carry their own
//! transfer function, `o(i,j) = φ_j(u(i,j) + η(i,j))` (thesis Part II, I.1), and where the
//! pixels of each line lie in a row-major plane. The bottom of the crate: it uses no other
//! module.

/// The direction of the readout: which lines carry their own transfer function.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize, Default,
)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    /// Each column has its own transfer function (vertical stripes; most uncooled cameras).
    #[default]
    Columns,
    /// Each row has its own transfer function (horizontal stripes; line-readout sensors).
    Rows,
}

impl Axis {
    /// `"columns"` or `"rows"`.
    ///
    /// ```
    /// use photonlab_nuc::Axis;
    /// assert_eq!(Axis::Rows.name(), "rows");
    /// assert_eq!("cols".parse::<Axis>().unwrap(), Axis::Columns); // FromStr accepts the aliases
    /// assert!("diagonal".parse::<Axis>().is_err());
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            Axis::Columns => "columns",
            Axis::Rows => "rows",
        }
    }

    /// The other axis.
    pub(crate) fn other(self) -> Axis {
        match self {
            Axis::Columns => Axis::Rows,
            Axis::Rows => Axis::Columns,
        }
    }

    /// The axis of a name or one of its aliases (any case): `columns`, `column`, `cols`;
    /// `rows`, `row`, `lines`.
    pub(crate) fn from_name(name: &str) -> Option<Axis> {
        match name.to_ascii_lowercase().as_str() {
            "columns" | "column" | "cols" => Some(Axis::Columns),
            "rows" | "row" | "lines" => Some(Axis::Rows),
            _ => None,
        }
    }

    /// The geometry of the lines of a `width` x `height` row-major plane along this axis.
    pub(crate) fn lines(self, width: usize, height: usize) -> Lines {
        match self {
            // Line j = column j: pixels j, j + w, ...; neighbouring lines are adjacent in memory.
            Axis::Columns => Lines {
                count: width,
                len: height,
                line_stride: 1,
                pos_stride: width,
            },
            // Line i = row i.
            Axis::Rows => Lines {
                count: height,
                len: width,
                line_stride: width,
                pos_stride: 1,
            },
        }
    }
}

impl std::fmt::Display for Axis {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// With the `clap` feature, [`Axis`] is a command-line value: `columns` or `rows` (the names
/// of [`Axis::name`]), each with a one-line description, so a front end parses the library's
/// own enum rather than a copy of it.
///
/// ```
/// # #[cfg(feature = "clap")] {
/// use clap::ValueEnum;
/// use photonlab_nuc::Axis;
/// assert_eq!(Axis::from_str("rows", false), Ok(Axis::Rows));
/// assert_eq!(Axis::Columns.to_possible_value().unwrap().get_name(), "columns");
/// # }
/// ```
#[cfg(feature = "clap")]
impl clap::ValueEnum for Axis {
    fn value_variants<'a>() -> &'a [Self] {
        &[Axis::Columns, Axis::Rows]
    }

    fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
        let help = match self {
            Axis::Columns => "Vertical stripes (column readout, most uncooled cameras)",
            Axis::Rows => "Horizontal stripes (line-readout sensors)",
        };
        Some(clap::builder::PossibleValue::new(self.name()).help(help))
    }
}

/// How the lines of a plane are laid out: pixel `(line l, position p)` is at
/// `l * line_stride + p * pos_stride`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Lines {
    /// Number of lines (columns for [`Axis::Columns`]).
    pub count: usize,
    /// Pixels per line.
    pub len: usize,
    pub line_stride: usize,
    pub pos_stride: usize,
}
