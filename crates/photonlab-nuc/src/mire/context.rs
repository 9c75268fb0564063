//! The buffers MIRE keeps across frames ([`MireContext`]) and the multi-scale renderer of
//! ADMIRE ([`MireScan`]).

use super::*;
use photonlab_core::parallel::on_worker;

/// The rankings of every plane of an image and the target buffers of the scan: everything
/// MIRE allocates, kept across frames by video NUC (no per-frame allocation but the output).
#[derive(Default)]
pub struct MireContext {
    pub(crate) sorted: Vec<SortedLines>,
    pub(crate) buffers: Vec<Vec<f32>>,
    pub(crate) scan: Vec<ScanScratch>,
}

impl std::fmt::Debug for MireContext {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "MireContext({} planes)", self.sorted.len())
    }
}

impl MireContext {
    /// An empty context; its buffers grow to the first image's size.
    ///
    /// ```
    /// use photonlab_core::Image;
    /// use photonlab_nuc::{mire::MireContext, MireConfig};
    /// let mut ctx = MireContext::new();
    /// let r = ctx.mire(&Image::constant(8, 4, 3.0)?, &MireConfig::default())?;
    /// assert_eq!((r.s_star, r.tv_after), (0.0, 0.0)); // nothing to equalise
    /// # Ok::<(), photonlab_nuc::NucError>(())
    /// ```
    pub fn new() -> Self {
        Self::default()
    }

    /// Ranks every plane of `image` along `axis`, reusing the buffers.
    pub(crate) fn rank(&mut self, image: &Image, axis: Axis) {
        let ch = image.channels();
        self.sorted.truncate(ch);
        while self.sorted.len() < ch {
            self.sorted.push(SortedLines::empty());
        }
        self.buffers.resize_with(ch, Vec::new);
        for c in 0..ch {
            let s = &mut self.sorted[c];
            s.rank(image.plane(c), image.width(), image.height(), axis);
            self.buffers[c].resize(s.buffer_len(), 0.0);
        }
    }

    /// [`mire`] with this context's buffers.
    ///
    /// ```
    /// use photonlab_core::Image;
    /// use photonlab_nuc::mire::MireContext;
    /// use photonlab_nuc::{mire, MireConfig};
    /// // Frame after frame with the same buffers: the same results as the one-shot call.
    /// let mut ctx = MireContext::new();
    /// for k in 0..3 {
    ///     let img = Image::grey(16, 8, (0..128).map(|i| ((i * (37 + k)) % 101) as f32).collect())?;
    ///     let a = ctx.mire(&img, &MireConfig::default())?;
    ///     let b = mire(&img, &MireConfig::default())?;
    ///     assert_eq!((a.s_star, a.image.planes()), (b.s_star, b.image.planes()));
    /// }
    /// # Ok::<(), photonlab_nuc::NucError>(())
    /// ```
    pub fn mire(&mut self, image: &Image, config: &MireConfig) -> Result<MireResult> {
        let rule = IdentityRule::of(config);
        Self::check_scan(image, config.axis, rule)?;
        let scales = config.scale.scales()?;
        // Dozens of parallel loops follow: start them from a rayon worker (core::parallel).
        on_worker(|| self.mire_on_scales(image, config.axis, rule, &scales))
    }

    /// [`mire_at`] with this context's buffers.
    ///
    /// ```
    /// use photonlab_core::Image;
    /// use photonlab_nuc::mire::MireContext;
    /// use photonlab_nuc::{mire_at, Axis};
    /// let img = Image::grey(16, 8, (0..128).map(|i| ((i * 37) % 101) as f32).collect())?;
    /// let mut ctx = MireContext::new();
    /// assert_eq!(ctx.mire_at(&img, Axis::Rows, 2.0)?.planes(), mire_at(&img, Axis::Rows, 2.0)?.planes());
    /// # Ok::<(), photonlab_nuc::NucError>(())
    /// ```
    pub fn mire_at(&mut self, image: &Image, axis: Axis, s: f64) -> Result<Image> {
        check_input(image, axis)?;
        Scale::Fixed(s).scales()?;
        let (w, h) = (image.width(), image.height());
        let g = gaussian_weights(s);
        if g.len() == 1 {
            return Ok(image.clone());
        }
        // The rank, target and render loops start from a rayon worker (core::parallel).
        on_worker(|| {
            self.rank(image, axis);
            let mut planes = Vec::with_capacity(image.channels());
            for c in 0..image.channels() {
                let mut out = vec![0.0; w * h];
                self.sorted[c].targets(&g, &mut self.buffers[c]);
                self.sorted[c].render(&self.buffers[c], &mut out);
                planes.push(out);
            }
            Ok(Image::new(w, h, planes)?)
        })
    }
}

/// All MIRE outputs of one image for a list of scales, computed from one sort per line.
pub(crate) struct MireScan {
    pub(crate) sorted: Vec<SortedLines>,
    pub(crate) buffers: Vec<Vec<f32>>,
}

impl MireScan {
    /// Ranks every plane of `image`.
    pub(crate) fn new(image: &Image, axis: Axis) -> Self {
        let sorted: Vec<SortedLines> = (0..image.channels())
            .map(|c| SortedLines::new(image.plane(c), image.width(), image.height(), axis))
            .collect();
        let buffers = sorted.iter().map(|s| vec![0.0; s.buffer_len()]).collect();
        MireScan { sorted, buffers }
    }

    /// Writes MIRE_s of plane `c` into `out` (`s = 0` copies `plane`, the identity).
    pub(crate) fn apply(&mut self, c: usize, plane: &[f32], s: f64, out: &mut [f32]) {
        let g = gaussian_weights(s);
        if g.len() == 1 {
            out.copy_from_slice(plane);
            return;
        }
        self.sorted[c].targets(&g, &mut self.buffers[c]);
        self.sorted[c].render(&self.buffers[c], out);
    }
}

impl MireContext {
    /// Plane by plane, the geometry of the lines, the distance between them, their sorted
    /// values and their targets after the last correction at scale `s` (`None`: `s` is the
    /// identity, which has no targets): what video NUC's key frames learn their per-line maps
    /// from. Valid right after [`Self::mire_at`] or a scan that chose `s` (the target buffers
    /// then hold the targets of `s`).
    pub(crate) fn targets_at(
        &self,
        s: f64,
    ) -> Option<impl Iterator<Item = (Lines, usize, &[f32], &[f32])> + '_> {
        if gaussian_weights(s).len() == 1 {
            return None;
        }
        Some(
            self.sorted
                .iter()
                .zip(&self.buffers)
                .map(|(sl, buf)| (sl.lines, sl.pitch, sl.sorted.as_slice(), buf.as_slice())),
        )
    }
}
