//! MIRE on an explicit list of scales: the engine of [`MireContext::mire`] (the whole grid)
//! and of the tracked scan of video NUC (a few scales around the previous frame's s*).

use super::*;

impl MireContext {
    /// MIRE scanning only `scales` (validated, increasing; at least one): the TV-line of
    /// every scale is the very value the full scan computes for it (each scale is one lane
    /// of the fused scan, whatever scales share its group), so the argmin over any subset
    /// containing the full scan's s* is that s* and the image is the same bit for bit.
    ///
    /// `tv_by_s` lists the scales of `scales` only.
    pub(crate) fn mire_on_scales(
        &mut self,
        image: &Image,
        axis: Axis,
        rule: IdentityRule,
        scales: &[f64],
    ) -> Result<MireResult> {
        self.rank(image, axis);
        let tv_before = tv_line(image, axis);
        let tv_by_s = self.scan_ranked(tv_before, scales);
        self.choose_and_render(image, axis, rule, tv_before, tv_by_s)
    }

    /// `[s, TV-line(MIRE_s)]` for every scale of `scales`, on the image [`Self::rank`]ed
    /// last, whose own TV-line is `tv_before`.
    pub(crate) fn scan_ranked(&mut self, tv_before: f64, scales: &[f64]) -> Vec<(f64, f64)> {
        // s = 0 (and s < 1/4, a one-tap kernel) is the identity, whose TV is the input's; the
        // other scales are scanned GROUP at a time, their TV summed over the planes in order.
        let mut tv_by_s: Vec<(f64, f64)> = scales.iter().map(|&s| (s, tv_before)).collect();
        let scanned: Vec<(usize, Vec<f32>)> = scales
            .iter()
            .enumerate()
            .map(|(i, &s)| (i, gaussian_weights(s)))
            .filter(|(_, g)| g.len() > 1)
            .collect();
        for group in scanned.chunks(GROUP) {
            let kernels: Vec<Vec<f32>> = group.iter().map(|(_, g)| g.clone()).collect();
            let mut tv = vec![0.0f64; kernels.len()];
            for sl in &self.sorted {
                for (t, v) in tv.iter_mut().zip(sl.tv_scan(&kernels, &mut self.scan)) {
                    *t += v;
                }
            }
            for (&(i, _), v) in group.iter().zip(tv) {
                tv_by_s[i].1 = v;
            }
        }
        tv_by_s
    }

    /// The argmin s* of `tv_by_s` (thesis §4.3, with the identity rules of
    /// [`MireConfig::margin`] and [`MireConfig::coherence`]) and MIRE_{s*} of the image
    /// [`Self::rank`]ed last.
    pub(crate) fn choose_and_render(
        &mut self,
        image: &Image,
        axis: Axis,
        rule: IdentityRule,
        tv_before: f64,
        tv_by_s: Vec<(f64, f64)>,
    ) -> Result<MireResult> {
        let (w, h) = (image.width(), image.height());
        let (s_star, tv_after) = argmin_tv(&tv_by_s)?;
        let (mut s_star, mut tv_after) = (s_star, tv_after);
        let mut g = gaussian_weights(s_star);
        let line_coherence = if rule.coherence > 0.0 {
            crate::metrics::coherence_of(image, axis)
        } else {
            None
        };
        if g.len() > 1 {
            let keep = margin_keeps_identity(&tv_by_s, tv_after, tv_before, rule.margin)
                .or_else(|| coherence_keeps_identity(&tv_by_s, line_coherence, rule.coherence));
            if let Some(s0) = keep {
                (s_star, tv_after, g) = (s0, tv_before, vec![1.0]);
            }
        }
        // Only MIRE_{s*} is rendered (its targets again: one scale of the scan's work).
        let planes = (0..image.channels())
            .map(|c| {
                if g.len() == 1 {
                    image.plane(c).to_vec()
                } else {
                    let mut out = vec![0.0; w * h];
                    self.sorted[c].targets(&g, &mut self.buffers[c]);
                    self.sorted[c].render(&self.buffers[c], &mut out);
                    out
                }
            })
            .collect();
        Ok(MireResult {
            image: Image::new(w, h, planes)?,
            s_star,
            tv_before,
            tv_after,
            tv_by_s,
            line_coherence,
            axis,
            width: w,
            height: h,
        })
    }

    /// Validates `image` and the identity rule for [`Self::mire_on_scales`].
    pub(crate) fn check_scan(image: &Image, axis: Axis, rule: IdentityRule) -> Result<()> {
        check_input(image, axis)?;
        rule.validate()
    }
}

/// When the automatic scan keeps the identity although another scale has less TV-line:
/// [`MireConfig::margin`] and [`MireConfig::coherence`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct IdentityRule {
    pub(crate) margin: f64,
    pub(crate) coherence: f64,
}

impl IdentityRule {
    /// The defaults of [`MireConfig`].
    pub(crate) const DEFAULT: IdentityRule = IdentityRule {
        margin: DEFAULT_MARGIN,
        coherence: crate::metrics::DEFAULT_COHERENCE,
    };

    /// The rule of a [`MireConfig`].
    pub(crate) fn of(config: &MireConfig) -> Self {
        IdentityRule {
            margin: config.margin,
            coherence: config.coherence,
        }
    }

    fn validate(self) -> Result<()> {
        self.validate_as("margin", "coherence")
    }

    /// Checks both values, naming them as the caller's parameters (ADMIRE's
    /// `scan_margin` and `scan_coherence`).
    pub(crate) fn validate_as(self, margin: &'static str, coherence: &'static str) -> Result<()> {
        if !(self.margin.is_finite() && (0.0..1.0).contains(&self.margin)) {
            return Err(NucError::param(
                margin,
                format!("{}: use a relative decrease in 0..1", self.margin),
            ));
        }
        if !(self.coherence.is_finite() && (0.0..1.0).contains(&self.coherence)) {
            return Err(NucError::param(
                coherence,
                format!(
                    "{}: use a line coherence in 0..1 (0 turns the test off)",
                    self.coherence
                ),
            ));
        }
        Ok(())
    }
}

/// The least TV-line of a scan, `(s, TV)`; strictly smaller wins, so ties go to the first
/// (smaller) scale: s = 0 on a constant image.
pub(crate) fn argmin_tv(tv_by_s: &[(f64, f64)]) -> Result<(f64, f64)> {
    tv_by_s
        .iter()
        .copied()
        .reduce(|best, cur| if cur.1 < best.1 { cur } else { best })
        .ok_or_else(|| NucError::param("s", "no scale to try"))
}
