//! ADMIRE's settings (thesis Part II §5): the adaptive rule as a user names it
//! ([`AdmireRule`]), the fields it sets ([`AdmireConfig`]), and the optional overrides a front
//! end applies on top ([`AdmireOverrides`]).

use crate::axis::Axis;
use crate::error::{NucError, Result};
use crate::mire::Scale;

/// The default relative TV-line decrease a patch needs before it leaves its anchor (the
/// global s*, [`Anchor::Global`]): large enough that the chance dips of a textured strip's
/// TV-line do not move it off s*, small enough that a strip whose stripes differ from the
/// global estimate still takes its own scale (chosen on the benchmark grid,
/// `experiments/src/bin/nuc_adaptive.rs --grid`; docs/nuc/benchmark.md).
pub const DEFAULT_MARGIN: f64 = 0.02;

/// The default width of the adaptive step's strips, in lines (columns for
/// [`Axis::Columns`]); along the lines they span the whole image ([`DEFAULT_PATCH_ALONG`]):
/// wide enough for a strip's TV-line to tell stripes from content, narrow enough to follow
/// non-uniformity that changes across the frame (`experiments/src/bin/nuc_adaptive.rs`).
pub const DEFAULT_PATCH: usize = 32;

/// The default patch extent along the lines: the whole line (strips).
pub const DEFAULT_PATCH_ALONG: usize = usize::MAX;

/// The default cap on a patch's scale, as a multiple of the global MIRE scale s*.
///
/// The non-uniformity is a per-column transfer function, the same over the whole column, so
/// the global scan measures how far the columns must be mixed; a patch that prefers a larger
/// scale does so because of its content (equalising the histograms of columns that differ
/// by nature flattens it), not because of stripes. With the cap, a clean image (s* = 0) is
/// left unchanged by the adaptive step.
pub const DEFAULT_CAP_FACTOR: f64 = 1.0;

/// The stripe-threshold multiplier γ (`T_j = γ T`): γ > 1 pays because stripe residues
/// concentrate in the coefficients that vary only across the stripes; textured scenes
/// prefer a smaller γ, smooth ones a larger (the γ sweep of
/// `experiments/src/bin/nuc_gamma.rs`).
pub const DEFAULT_GAMMA: f32 = 3.0;

/// The scale a patch of the adaptive step falls back to when no scale is clearly better.
///
/// As a string (`FromStr`, `Display`, serde): `global` or `identity`.
///
/// ```
/// use photonlab_nuc::Anchor;
/// assert_eq!("identity".parse::<Anchor>()?, Anchor::Identity);
/// assert_eq!(Anchor::default().to_string(), "global");
/// assert!("s0".parse::<Anchor>().is_err());
/// # Ok::<(), photonlab_nuc::NucError>(())
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Anchor {
    /// The identity s = 0 (when the scan has it): a patch is corrected only if that lowers
    /// its TV-line by the margin (the 8x8 patch rule, [`AdmireRule::Patch`]).
    Identity,
    /// The global MIRE scale s*: a patch departs from MIRE only if another scale lowers its
    /// TV-line by the margin relative to s* (the default).
    #[default]
    Global,
}

impl Anchor {
    /// `"global"` or `"identity"`.
    pub fn name(self) -> &'static str {
        match self {
            Anchor::Identity => "identity",
            Anchor::Global => "global",
        }
    }
}

impl std::fmt::Display for Anchor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Anchor {
    type Err = NucError;

    fn from_str(s: &str) -> Result<Self> {
        match s {
            "global" => Ok(Anchor::Global),
            "identity" => Ok(Anchor::Identity),
            _ => Err(NucError::param(
                "anchor",
                format!("{s:?}: use global (the global s*) or identity (s = 0)"),
            )),
        }
    }
}

/// With the `clap` feature, [`Anchor`] is a command-line value (`global`, `identity`).
#[cfg(feature = "clap")]
impl clap::ValueEnum for Anchor {
    fn value_variants<'a>() -> &'a [Self] {
        &[Anchor::Global, Anchor::Identity]
    }

    fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
        let help = match self {
            Anchor::Global => "The global MIRE scale s*",
            Anchor::Identity => "The identity s = 0",
        };
        Some(clap::builder::PossibleValue::new(self.name()).help(help))
    }
}

/// ADMIRE's adaptive rule (§5.1), by the name a user gives it: the fields of
/// [`AdmireConfig`] it sets are those of [`AdmireConfig::with_rule`].
///
/// As a string (`FromStr`, `Display`, serde): `column-strip` (the default), `thesis` or
/// `patch`.
///
/// ```
/// use photonlab_nuc::admire::AdmireRule;
/// use photonlab_nuc::AdmireConfig;
/// let rule: AdmireRule = "patch".parse()?;
/// assert_eq!(rule.config(), AdmireConfig::default().patch_rule());
/// assert_eq!(AdmireRule::default().to_string(), "column-strip");
/// assert_eq!(AdmireConfig::for_rule(AdmireRule::ColumnStrip), AdmireConfig::default());
/// # Ok::<(), photonlab_nuc::NucError>(())
/// ```
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "kebab-case")]
pub enum AdmireRule {
    /// Column-strip ADMIRE, a variant of the thesis' rule ([`AdmireConfig::column_strip`]):
    /// strips [`DEFAULT_PATCH`] lines wide and as long as the lines, anchored at the global
    /// s*.
    #[default]
    ColumnStrip,
    /// The thesis' §5.1 rule as written ([`AdmireConfig::thesis`]): 8x8 patches, every
    /// scale, the least patch TV-line.
    Thesis,
    /// The 8x8 patch rule ([`AdmireConfig::patch_rule`]): scales s ≤ s*, the identity unless
    /// a patch gains 5%.
    Patch,
}

impl AdmireRule {
    /// Every rule.
    pub const ALL: [AdmireRule; 3] = [
        AdmireRule::ColumnStrip,
        AdmireRule::Thesis,
        AdmireRule::Patch,
    ];

    /// `"column-strip"`, `"thesis"` or `"patch"`.
    pub fn name(self) -> &'static str {
        match self {
            AdmireRule::ColumnStrip => "column-strip",
            AdmireRule::Thesis => "thesis",
            AdmireRule::Patch => "patch",
        }
    }

    /// The configuration of the rule with the library's other defaults
    /// ([`AdmireConfig::for_rule`]).
    pub fn config(self) -> AdmireConfig {
        AdmireConfig::for_rule(self)
    }
}

impl std::fmt::Display for AdmireRule {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for AdmireRule {
    type Err = NucError;

    fn from_str(s: &str) -> Result<Self> {
        AdmireRule::ALL
            .into_iter()
            .find(|r| r.name() == s)
            .ok_or_else(|| {
                NucError::param("rule", format!("{s:?}: use column-strip, thesis or patch"))
            })
    }
}

/// With the `clap` feature, [`AdmireRule`] is a command-line value (`column-strip`,
/// `thesis`, `patch`).
#[cfg(feature = "clap")]
impl clap::ValueEnum for AdmireRule {
    fn value_variants<'a>() -> &'a [Self] {
        &AdmireRule::ALL
    }

    fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
        let help = match self {
            AdmireRule::ColumnStrip => "Column-strip ADMIRE, the library default",
            AdmireRule::Thesis => "The thesis' §5.1 rule as written",
            AdmireRule::Patch => "8x8 patches, s ≤ s*, the identity unless a 5% decrease",
        };
        Some(clap::builder::PossibleValue::new(self.name()).help(help))
    }
}

/// ADMIRE's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdmireConfig {
    /// Which lines carry their own transfer function.
    pub axis: Axis,
    /// The scales of the scan (a fixed scale makes the adaptive step plain MIRE).
    pub scale: Scale,
    /// Patch side of the adaptive step across the lines ([`DEFAULT_PATCH`]), and along them
    /// unless [`AdmireConfig::patch_along`] says otherwise.
    pub patch: usize,
    /// Patch extent along the lines (down the columns for [`Axis::Columns`]), clamped to the
    /// image; `None`: square patches of side [`AdmireConfig::patch`], as the thesis.
    /// `Some(usize::MAX)` (the default): strips as long as the lines.
    pub patch_along: Option<usize>,
    /// The scale a patch keeps unless another lowers its TV-line by [`AdmireConfig::margin`].
    pub anchor: Anchor,
    /// Step between patch positions of the adaptive step (1 = every position).
    pub stride: usize,
    /// The relative TV-line decrease a patch must show over its anchor's before it takes
    /// another scale: `TV(MIRE_s) < (1 − margin) TV(MIRE_anchor)` on the patch (see
    /// [`DEFAULT_MARGIN`]).
    pub margin: f64,
    /// The global scan's margin, as [`crate::MireConfig::margin`].
    pub scan_margin: f64,
    /// The global scan's least line coherence, as [`crate::MireConfig::coherence`] (0: off).
    pub scan_coherence: f64,
    /// Patches choose among the scales `s ≤ cap_factor · s*` of the global scan
    /// (see [`DEFAULT_CAP_FACTOR`]; `f64::INFINITY`: every scale, the thesis' literal rule).
    pub cap_factor: f64,
    /// Whether to run the denoising step.
    pub denoise: bool,
    /// Noise standard deviation (`None`: estimated after the correction).
    pub sigma: Option<f64>,
    /// Stripe-threshold multiplier γ of the denoiser.
    pub gamma: f32,
    /// Patch side of the denoiser (8 or 16).
    pub dct_patch: usize,
}

impl Default for AdmireConfig {
    fn default() -> Self {
        AdmireConfig {
            axis: Axis::Columns,
            scale: Scale::default(),
            patch: DEFAULT_PATCH,
            patch_along: Some(DEFAULT_PATCH_ALONG),
            anchor: Anchor::Global,
            stride: 1,
            margin: DEFAULT_MARGIN,
            cap_factor: DEFAULT_CAP_FACTOR,
            scan_margin: crate::mire::DEFAULT_MARGIN,
            scan_coherence: crate::metrics::DEFAULT_COHERENCE,
            denoise: true,
            sigma: None,
            gamma: DEFAULT_GAMMA,
            dct_patch: 8,
        }
    }
}

impl AdmireConfig {
    /// The library's defaults with the fields of `rule`.
    pub fn for_rule(rule: AdmireRule) -> Self {
        AdmireConfig::default().with_rule(rule)
    }

    /// `self` with the fields `rule` sets: [`Self::column_strip`], [`Self::thesis`] or
    /// [`Self::patch_rule`].
    pub fn with_rule(self, rule: AdmireRule) -> Self {
        match rule {
            AdmireRule::ColumnStrip => self.column_strip(),
            AdmireRule::Thesis => self.thesis(),
            AdmireRule::Patch => self.patch_rule(),
        }
    }

    /// Column-strip ADMIRE (the default rule, a variant of the thesis') with the other fields
    /// of `self`: strips [`DEFAULT_PATCH`] lines wide and as long as the lines, scales up to
    /// s*, s* kept unless another scale lowers the strip's TV-line by [`DEFAULT_MARGIN`]; the
    /// global scan with MIRE's default margin and coherence test.
    ///
    /// ```
    /// use photonlab_nuc::AdmireConfig;
    /// assert_eq!(AdmireConfig::default().thesis().column_strip(), AdmireConfig::default());
    /// ```
    pub fn column_strip(self) -> Self {
        AdmireConfig {
            patch: DEFAULT_PATCH,
            patch_along: Some(DEFAULT_PATCH_ALONG),
            anchor: Anchor::Global,
            margin: DEFAULT_MARGIN,
            scan_margin: crate::mire::DEFAULT_MARGIN,
            scan_coherence: crate::metrics::DEFAULT_COHERENCE,
            cap_factor: DEFAULT_CAP_FACTOR,
            ..self
        }
    }

    /// The thesis' literal adaptive rule (§5.1) with the other fields of `self`: 8x8 patches,
    /// every scale of the scan, the least patch TV-line wins, no margin on the patches nor on
    /// the global scan, no coherence test. It alters clean images (content-driven patches
    /// choose large scales) and loses to MIRE on textured scenes
    /// (`experiments/src/bin/nuc_adaptive.rs`).
    ///
    /// ```
    /// use photonlab_nuc::{AdmireConfig, Anchor};
    /// let c = AdmireConfig::default().thesis();
    /// assert_eq!((c.patch, c.patch_along, c.anchor), (8, None, Anchor::Identity));
    /// assert_eq!((c.margin, c.scan_margin, c.scan_coherence), (0.0, 0.0, 0.0));
    /// assert!(c.cap_factor.is_infinite()); // every scale of the scan
    /// ```
    pub fn thesis(self) -> Self {
        AdmireConfig {
            patch: 8,
            patch_along: None,
            anchor: Anchor::Identity,
            margin: 0.0,
            scan_margin: 0.0,
            scan_coherence: 0.0,
            cap_factor: f64::INFINITY,
            ..self
        }
    }

    /// The 8x8 patch rule with the other fields of `self`: 8x8 patches, scales up to s*, the
    /// identity unless a scale lowers the patch TV-line by 5%. It leaves clean images
    /// unchanged but leaves stripes in textured patches, where the TV-line of 8x8 patches
    /// does not tell the scales apart.
    ///
    /// ```
    /// use photonlab_nuc::{AdmireConfig, Anchor};
    /// let c = AdmireConfig::default().patch_rule();
    /// assert_eq!((c.patch, c.patch_along, c.anchor), (8, None, Anchor::Identity));
    /// assert_eq!((c.margin, c.cap_factor), (0.05, 1.0)); // 5% gain needed, scales up to s*
    /// ```
    pub fn patch_rule(self) -> Self {
        AdmireConfig {
            patch: 8,
            patch_along: None,
            anchor: Anchor::Identity,
            margin: 0.05,
            scan_margin: crate::mire::DEFAULT_MARGIN,
            cap_factor: 1.0,
            ..self
        }
    }

    /// The patch the adaptive step (§5.1) actually slides over a `width` x `height` frame,
    /// `(across, along)` the lines: [`AdmireConfig::patch`] across and
    /// [`AdmireConfig::patch_along`] (or the patch side) along, each clamped to the frame.
    ///
    /// ```
    /// use photonlab_nuc::{AdmireConfig, Axis};
    /// // Column strips: 32 columns wide, as long as the columns of a 640x480 frame.
    /// assert_eq!(AdmireConfig::default().patch_extent(640, 480), (32, 480));
    /// // The thesis' 8x8 patches, along rows of a 4-pixel-high frame: clamped to 4 across.
    /// let rows = AdmireConfig { axis: Axis::Rows, ..AdmireConfig::default().thesis() };
    /// assert_eq!(rows.patch_extent(100, 4), (4, 8));
    /// ```
    pub fn patch_extent(&self, width: usize, height: usize) -> (usize, usize) {
        let (across_len, along_len) = match self.axis {
            Axis::Columns => (width, height),
            Axis::Rows => (height, width),
        };
        (
            self.patch.min(across_len),
            self.patch_along.unwrap_or(self.patch).min(along_len),
        )
    }
}

/// The largest patch extent along the lines [`PatchAlong`] accepts as a number of pixels.
pub const MAX_PATCH_ALONG: usize = 1_000_000;

/// The patch extent along the lines as a user gives it: the [`AdmireConfig::patch_along`] of
/// [`PatchAlong::extent`].
///
/// As a string (`FromStr`, `Display`, serde): `full`, `square` or a whole number of pixels
/// in 2..=1000000 (serde also takes the number itself).
///
/// ```
/// use photonlab_nuc::admire::PatchAlong;
/// assert_eq!("full".parse::<PatchAlong>()?.extent(), Some(usize::MAX));
/// assert_eq!("square".parse::<PatchAlong>()?.extent(), None);
/// assert_eq!("48".parse::<PatchAlong>()?, PatchAlong::Pixels(48));
/// assert!("1".parse::<PatchAlong>().is_err());
/// # Ok::<(), photonlab_nuc::NucError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PatchAlong {
    /// As long as the lines (strips).
    Full,
    /// Square patches of the patch side.
    Square,
    /// This many pixels.
    Pixels(usize),
}

impl PatchAlong {
    /// The [`AdmireConfig::patch_along`] it sets: `Some(usize::MAX)` for full lines, `None`
    /// for squares, `Some(n)` for `n` pixels.
    pub fn extent(self) -> Option<usize> {
        match self {
            PatchAlong::Full => Some(usize::MAX),
            PatchAlong::Square => None,
            PatchAlong::Pixels(n) => Some(n),
        }
    }

    /// `Pixels(n)` if `n` is in 2..=[`MAX_PATCH_ALONG`]; `text` is what the user wrote.
    fn pixels(n: Option<usize>, text: &str) -> Result<Self> {
        match n {
            Some(n) if (2..=MAX_PATCH_ALONG).contains(&n) => Ok(PatchAlong::Pixels(n)),
            _ => Err(NucError::param(
                "patch_along",
                format!(
                    "{text:?}: use full, square or a whole number of pixels in \
                     2..={MAX_PATCH_ALONG}"
                ),
            )),
        }
    }
}

impl std::fmt::Display for PatchAlong {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PatchAlong::Full => f.write_str("full"),
            PatchAlong::Square => f.write_str("square"),
            PatchAlong::Pixels(n) => write!(f, "{n}"),
        }
    }
}

impl std::str::FromStr for PatchAlong {
    type Err = NucError;

    /// Surrounding blanks ignored.
    fn from_str(text: &str) -> Result<Self> {
        match text.trim() {
            "full" => Ok(PatchAlong::Full),
            "square" => Ok(PatchAlong::Square),
            v => PatchAlong::pixels(v.parse().ok(), text),
        }
    }
}

impl serde::Serialize for PatchAlong {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

impl<'de> serde::Deserialize<'de> for PatchAlong {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        #[derive(serde::Deserialize)]
        #[serde(untagged)]
        enum Form {
            Text(String),
            Pixels(u64),
        }
        match Form::deserialize(d)? {
            Form::Text(t) => t.parse(),
            Form::Pixels(n) => PatchAlong::pixels(usize::try_from(n).ok(), &n.to_string()),
        }
        .map_err(serde::de::Error::custom)
    }
}

/// The largest finite cap factor [`parse_cap_factor`] accepts.
pub const MAX_CAP_FACTOR: f64 = 1e6;

/// A [`AdmireConfig::cap_factor`] as a user writes it: a factor in [0, 1e6], or `inf` /
/// `infinity` (every scale, the thesis' rule); surrounding blanks ignored.
///
/// ```
/// use photonlab_nuc::admire::parse_cap_factor;
/// assert_eq!(parse_cap_factor("1.5")?, 1.5);
/// assert!(parse_cap_factor("inf")?.is_infinite());
/// assert!(parse_cap_factor("-1").is_err());
/// # Ok::<(), photonlab_nuc::NucError>(())
/// ```
pub fn parse_cap_factor(text: &str) -> Result<f64> {
    let v = text.trim();
    if matches!(v, "inf" | "infinity") {
        return Ok(f64::INFINITY);
    }
    match v.parse::<f64>() {
        Ok(c) if c.is_finite() && (0.0..=MAX_CAP_FACTOR).contains(&c) => Ok(c),
        _ => Err(NucError::param(
            "cap_factor",
            format!("{text:?}: use a factor in [0, 1e6] or inf (every scale)"),
        )),
    }
}

/// The ADMIRE settings a front end spells out (`photonlab nuc admire`'s flags, the keywords of
/// `photonlab.nuc.admire`), each optional: [`AdmireOverrides::apply`] sets those given on a
/// configuration, typically [`AdmireRule::config`]'s, and leaves the others to it. The axis
/// and the scale, shared with MIRE, are set on the configuration itself.
///
/// Deserialised (serde) from an object of these fields, each optional; `cap_factor` is a
/// number or `"inf"`, `patch_along` as [`PatchAlong`].
///
/// ```
/// use photonlab_nuc::admire::{AdmireOverrides, AdmireRule, PatchAlong};
/// let o: AdmireOverrides = serde_json::from_str(r#"{"patch": 48, "patch_along": "square"}"#)?;
/// let c = o.apply(AdmireRule::ColumnStrip.config());
/// assert_eq!((c.patch, c.patch_along), (48, None));
/// assert_eq!(c.margin, AdmireRule::ColumnStrip.config().margin); // not given: the rule's
/// let none = AdmireOverrides { patch_along: Some(PatchAlong::Full), ..AdmireOverrides::default() };
/// assert_eq!(none.apply(AdmireRule::Thesis.config()).patch_along, Some(usize::MAX));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AdmireOverrides {
    /// [`AdmireConfig::patch`].
    pub patch: Option<usize>,
    /// [`AdmireConfig::patch_along`], through [`PatchAlong::extent`].
    pub patch_along: Option<PatchAlong>,
    /// [`AdmireConfig::anchor`].
    pub anchor: Option<Anchor>,
    /// [`AdmireConfig::stride`].
    pub stride: Option<usize>,
    /// [`AdmireConfig::cap_factor`] (`f64::INFINITY`: every scale).
    #[serde(deserialize_with = "cap_factor")]
    pub cap_factor: Option<f64>,
    /// [`AdmireConfig::margin`].
    pub margin: Option<f64>,
    /// [`AdmireConfig::scan_margin`].
    pub scan_margin: Option<f64>,
    /// [`AdmireConfig::scan_coherence`].
    pub scan_coherence: Option<f64>,
    /// [`AdmireConfig::denoise`].
    pub denoise: Option<bool>,
    /// [`AdmireConfig::sigma`] (given: not estimated).
    pub sigma: Option<f64>,
    /// [`AdmireConfig::gamma`] (rounded to `f32`).
    pub gamma: Option<f64>,
}

impl AdmireOverrides {
    /// `config` with every field given here replaced.
    pub fn apply(&self, config: AdmireConfig) -> AdmireConfig {
        AdmireConfig {
            patch: self.patch.unwrap_or(config.patch),
            patch_along: self
                .patch_along
                .map_or(config.patch_along, PatchAlong::extent),
            anchor: self.anchor.unwrap_or(config.anchor),
            stride: self.stride.unwrap_or(config.stride),
            cap_factor: self.cap_factor.unwrap_or(config.cap_factor),
            margin: self.margin.unwrap_or(config.margin),
            scan_margin: self.scan_margin.unwrap_or(config.scan_margin),
            scan_coherence: self.scan_coherence.unwrap_or(config.scan_coherence),
            denoise: self.denoise.unwrap_or(config.denoise),
            sigma: self.sigma.or(config.sigma),
            gamma: self.gamma.map_or(config.gamma, |g| g as f32),
            ..config
        }
    }
}

/// An optional cap factor: a number, or a string of [`parse_cap_factor`] (`"inf"`).
fn cap_factor<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> std::result::Result<Option<f64>, D::Error> {
    #[derive(serde::Deserialize)]
    #[serde(untagged)]
    enum Form {
        Factor(f64),
        Text(String),
    }
    match <Option<Form> as serde::Deserialize>::deserialize(d)? {
        None => Ok(None),
        Some(Form::Factor(c)) => Ok(Some(c)),
        Some(Form::Text(t)) => parse_cap_factor(&t)
            .map(Some)
            .map_err(serde::de::Error::custom),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rules_parse_their_names_only() {
        for rule in AdmireRule::ALL {
            assert_eq!(rule.name().parse::<AdmireRule>().unwrap(), rule);
            assert_eq!(rule.to_string(), rule.name());
            let json = serde_json::to_string(&rule).unwrap();
            assert_eq!(json, format!("\"{}\"", rule.name()));
            assert_eq!(serde_json::from_str::<AdmireRule>(&json).unwrap(), rule);
        }
        // The rules' names only, not the old name of the 8x8 patch rule.
        let old = format!("{}{}", "issue", 6);
        for bad in ["Thesis", "column_strip", old.as_str(), "8x8", ""] {
            let e = bad.parse::<AdmireRule>().unwrap_err().to_string();
            assert!(
                e.starts_with("invalid rule: ") && e.contains(&format!("{bad:?}")),
                "{e}"
            );
            assert!(e.contains("column-strip, thesis or patch"), "{e}");
            assert!(serde_json::from_str::<AdmireRule>(&format!("\"{bad}\"")).is_err());
        }
        assert_eq!(AdmireRule::default(), AdmireRule::ColumnStrip);
    }

    #[test]
    fn each_rule_is_its_configuration() {
        let d = AdmireConfig::default();
        assert_eq!(AdmireRule::ColumnStrip.config(), d);
        assert_eq!(AdmireRule::Thesis.config(), d.thesis());
        assert_eq!(AdmireRule::Patch.config(), d.patch_rule());
        // A rule sets its own fields and keeps the others.
        let rows = AdmireConfig {
            axis: Axis::Rows,
            stride: 4,
            gamma: 2.0,
            ..d
        };
        for rule in AdmireRule::ALL {
            let c = rows.with_rule(rule);
            assert_eq!((c.axis, c.stride, c.gamma), (Axis::Rows, 4, 2.0));
            assert_eq!(c.with_rule(AdmireRule::ColumnStrip), rows);
        }
    }

    #[test]
    fn anchors_and_patch_extents_parse() {
        assert_eq!("global".parse::<Anchor>().unwrap(), Anchor::Global);
        assert_eq!("identity".parse::<Anchor>().unwrap(), Anchor::Identity);
        for a in [Anchor::Global, Anchor::Identity] {
            assert_eq!(a.to_string().parse::<Anchor>().unwrap(), a);
            let json = serde_json::to_string(&a).unwrap();
            assert_eq!(serde_json::from_str::<Anchor>(&json).unwrap(), a);
        }
        let e = "Global".parse::<Anchor>().unwrap_err().to_string();
        assert!(e.contains("\"Global\"") && e.contains("global") && e.contains("identity"));
        for (text, want) in [
            ("full", PatchAlong::Full),
            (" square ", PatchAlong::Square),
            ("2", PatchAlong::Pixels(2)),
            ("1000000", PatchAlong::Pixels(1_000_000)),
        ] {
            let p = text.parse::<PatchAlong>().unwrap();
            assert_eq!(p, want);
            assert_eq!(p.to_string().parse::<PatchAlong>().unwrap(), p);
        }
        for bad in ["1", "0", "1000001", "-4", "long", "Full", "2.5"] {
            let e = bad.parse::<PatchAlong>().unwrap_err().to_string();
            assert!(
                e.starts_with("invalid patch_along: ") && e.contains(bad),
                "{e}"
            );
        }
        assert_eq!(
            serde_json::from_str::<PatchAlong>("64").unwrap(),
            PatchAlong::Pixels(64)
        );
        assert!(serde_json::from_str::<PatchAlong>("1").is_err());
    }

    #[test]
    fn cap_factors_parse() {
        assert_eq!(parse_cap_factor(" 0 ").unwrap(), 0.0);
        assert_eq!(parse_cap_factor("1e6").unwrap(), 1e6);
        assert!(parse_cap_factor("infinity").unwrap().is_infinite());
        for bad in ["1e7", "-0.5", "nan", "Inf", "x"] {
            let e = parse_cap_factor(bad).unwrap_err().to_string();
            assert!(
                e.starts_with("invalid cap_factor: ") && e.contains(bad),
                "{e}"
            );
        }
    }

    #[test]
    fn overrides_replace_only_what_they_give() {
        let base = AdmireRule::Thesis.config();
        assert_eq!(AdmireOverrides::default().apply(base), base);
        let o: AdmireOverrides = serde_json::from_str(
            r#"{"patch": 16, "patch_along": 40, "anchor": "global", "stride": 2,
                "cap_factor": "inf", "margin": 0.01, "scan_margin": 0.0, "scan_coherence": 0.2,
                "denoise": false, "sigma": 1.5, "gamma": 2.5}"#,
        )
        .unwrap();
        let c = o.apply(base);
        assert_eq!(
            c,
            AdmireConfig {
                patch: 16,
                patch_along: Some(40),
                anchor: Anchor::Global,
                stride: 2,
                cap_factor: f64::INFINITY,
                margin: 0.01,
                scan_margin: 0.0,
                scan_coherence: 0.2,
                denoise: false,
                sigma: Some(1.5),
                gamma: 2.5,
                ..base
            }
        );
        let nulls: AdmireOverrides =
            serde_json::from_str(r#"{"patch": null, "cap_factor": null}"#).unwrap();
        assert_eq!(nulls, AdmireOverrides::default());
        assert!(serde_json::from_str::<AdmireOverrides>(r#"{"rule": "thesis"}"#).is_err());
        assert!(serde_json::from_str::<AdmireOverrides>(r#"{"cap_factor": "lots"}"#).is_err());
    }
}
