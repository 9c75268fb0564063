//! The sorted lines of a plane (quantile functions and ranks) and the fused scan that sums
//! TV(MIRE_s) for a group of scales straight from the targets, rendering nothing.

use super::*;

/// One plane ranked once for every scale: the sorted lines (line-major: line l's quantile
/// function is contiguous), the tie groups of each line and the rank of every pixel.
pub(crate) struct SortedLines {
    pub(crate) lines: Lines,
    pub(crate) width: usize,
    pub(crate) height: usize,
    /// Distance between consecutive lines in `sorted` and in the target buffers: the line
    /// length padded by 16 samples, so that the same ranks of neighbouring lines do not all
    /// fall into the same few L1 cache sets (a 512-sample line is 2 KiB, a power of two).
    pub(crate) pitch: usize,
    /// `count` lines of `len` sorted values, `pitch` apart.
    pub(crate) sorted: Vec<f32>,
    /// Tie groups of two or more pixels, line by line: (first rank, number of ranks).
    pub(crate) groups: Vec<(u32, u32)>,
    /// Line l's groups are `groups[group_start[l]..group_start[l + 1]]`.
    pub(crate) group_start: Vec<usize>,
    /// Line-major ranks, so that the sort writes them in parallel and the scan's blocks of
    /// lines read them contiguously.
    pub(crate) ranks: Ranks,
}

/// Lines per parallel task of the sort and of the targets.
pub(crate) const LINES_PER_TASK: usize = 16;

impl SortedLines {
    /// An empty ranking, filled by [`Self::rank`] (its buffers are kept across frames).
    pub(crate) fn empty() -> Self {
        SortedLines {
            lines: Axis::Columns.lines(0, 0),
            width: 0,
            height: 0,
            pitch: 0,
            sorted: Vec::new(),
            groups: Vec::new(),
            group_start: Vec::new(),
            ranks: Ranks::Short(Vec::new()),
        }
    }

    /// Ranks every line of `plane` (finite samples).
    pub(crate) fn new(plane: &[f32], width: usize, height: usize, axis: Axis) -> Self {
        let mut s = Self::empty();
        s.rank(plane, width, height, axis);
        s
    }

    /// Ranks every line of `plane` (finite samples), reusing the buffers.
    pub(crate) fn rank(&mut self, plane: &[f32], width: usize, height: usize, axis: Axis) {
        let lines = axis.lines(width, height);
        let n = lines.count * lines.len;
        self.lines = lines;
        self.width = width;
        self.height = height;
        self.pitch = lines.len.next_multiple_of(16) + 16;
        self.sorted.resize(lines.count * self.pitch, 0.0);
        let per_task = match self.ranks.sized(n, lines.len <= 1 << 16) {
            Ranks::Short(r) => sort_lines(plane, lines, self.pitch, &mut self.sorted, r),
            Ranks::Long(r) => sort_lines(plane, lines, self.pitch, &mut self.sorted, r),
        };
        self.groups.clear();
        self.group_start.clear();
        self.group_start.push(0);
        for (g, counts) in per_task {
            self.groups.extend(g);
            for c in counts {
                let last = self.group_start[self.group_start.len() - 1];
                self.group_start.push(last + c);
            }
        }
    }

    /// The length of the target buffer [`Self::targets`] fills.
    pub(crate) fn buffer_len(&self) -> usize {
        self.sorted.len()
    }

    /// The targets `T_l[r]` of the consecutive lines `l0, l0 + 1, …` into `dsts` (one slice
    /// per line) for the half kernel `g`, the first rank of each tie group holding the mean of
    /// the group's targets.
    pub(crate) fn target_lines(&self, l0: usize, g: &[f32], dsts: &mut [&mut [f32]]) {
        let nl = self.lines.count;
        let taps: Vec<(usize, usize)> = (l0..l0 + dsts.len())
            .flat_map(|l| neighbour_pairs(l, g.len() - 1, nl))
            .collect();
        let groups: Vec<&[(u32, u32)]> = (l0..l0 + dsts.len())
            .map(|l| &self.groups[self.group_start[l]..self.group_start[l + 1]])
            .collect();
        let job = LineJob {
            sorted: &self.sorted,
            pitch: self.pitch,
            nr: self.lines.len,
            l0,
            g,
            taps: &taps,
            groups: &groups,
        };
        target_lines(&job, dsts);
    }

    /// Fills `buf` (line-major) with the midway targets `T_l[r]` for the half kernel `g`,
    /// the first rank of each tie group holding the mean of the group's targets (the other
    /// ranks of a group are read by no pixel).
    pub(crate) fn targets(&self, g: &[f32], buf: &mut [f32]) {
        let pitch = self.pitch;
        debug_assert_eq!(buf.len(), self.sorted.len());
        buf.par_chunks_mut(pitch * LINES_PER_TASK)
            .enumerate()
            .for_each(|(t, chunk)| {
                let mut dsts: Vec<&mut [f32]> = chunk.chunks_mut(pitch).collect();
                self.target_lines(t * LINES_PER_TASK, g, &mut dsts);
            });
    }

    /// Writes the specified plane (row-major) from a target buffer.
    pub(crate) fn render(&self, buf: &[f32], out: &mut [f32]) {
        match &self.ranks {
            Ranks::Short(r) => self.render_with(r, buf, out),
            Ranks::Long(r) => self.render_with(r, buf, out),
        }
    }

    pub(crate) fn render_with<R: Rank>(&self, ranks: &[R], buf: &[f32], out: &mut [f32]) {
        let (w, h, pitch) = (self.width, self.height, self.pitch);
        match self.lines.pos_stride {
            // Rows: pixel (i, p) reads rank (i, p) and target (i, rank), all in row i.
            1 => out.par_chunks_mut(w).enumerate().for_each(|(i, o)| {
                let (t, rk) = (&buf[i * pitch..][..w], &ranks[i * w..(i + 1) * w]);
                for (v, &r) in o.iter_mut().zip(rk) {
                    *v = t[r.get()];
                }
            }),
            // Columns: bands of rows, tiles of 16 columns, so that the ranks and targets read
            // (16 lines) stay in the L1 cache across the band.
            _ => {
                const ROWS: usize = 32;
                const TILE: usize = 16;
                out.par_chunks_mut(w * ROWS).enumerate().for_each(|(b, o)| {
                    let i0 = b * ROWS;
                    for j0 in (0..w).step_by(TILE) {
                        for (di, orow) in o.chunks_mut(w).enumerate() {
                            let i = i0 + di;
                            for (j, v) in
                                orow.iter_mut().enumerate().take(w.min(j0 + TILE)).skip(j0)
                            {
                                *v = buf[j * pitch + ranks[j * h + i].get()];
                            }
                        }
                    }
                });
            }
        }
    }

    /// TV-line of MIRE_s for every half kernel of `kernels` (at most [`GROUP`], each of two
    /// taps or more), without rendering any of them (thesis §4.3: the scan only needs
    /// TV(MIRE_s)).
    ///
    /// Line by line, the targets of all the scales are computed together (the pair sums
    /// `S_{l+k} + S_{l−k}` are shared) into one cache line per rank, so that each pixel's
    /// values at every scale are one gather; the differences with the previous line are
    /// summed at once. The per-scale operations are those of [`Self::targets`] and the sum is
    /// that of [`tv_line_plane`] on the rendered plane, term by term and in the same order, so
    /// the values are equal to it bit for bit, whatever the thread count.
    pub(crate) fn tv_scan(&self, kernels: &[Vec<f32>], scratch: &mut Vec<ScanScratch>) -> Vec<f64> {
        match &self.ranks {
            Ranks::Short(r) => self.tv_scan_with(r, kernels, scratch),
            Ranks::Long(r) => self.tv_scan_with(r, kernels, scratch),
        }
    }

    pub(crate) fn tv_scan_with<R: Rank>(
        &self,
        ranks: &[R],
        kernels: &[Vec<f32>],
        scratch: &mut Vec<ScanScratch>,
    ) -> Vec<f64> {
        debug_assert!(kernels.len() <= GROUP && kernels.iter().all(|g| g.len() > 1));
        let (nl, nr) = (self.lines.count, self.lines.len);
        let diffs = nl - 1;
        // Task t owns the differences `span t..` (whole runs of TV_RUN) and returns the f64
        // total of each of its runs, per scale; the runs are added in order, so the split,
        // sized to the thread count (each task computes one line more than it owns, and
        // keeps buffers of three lines), does not change the result.
        let runs = diffs.div_ceil(TV_RUN);
        let span =
            runs.div_ceil(runs.min(TASKS_PER_THREAD * rayon::current_num_threads())) * TV_RUN;
        let tasks = diffs.div_ceil(span);
        if scratch.len() < tasks {
            scratch.resize_with(tasks, ScanScratch::default);
        }
        let per_task: Vec<Vec<[f64; GROUP]>> = scratch[..tasks]
            .par_iter_mut()
            .enumerate()
            .map(|(t, sc)| {
                let (d0, d1) = (t * span, ((t + 1) * span).min(diffs));
                sc.slot.resize(nr, Lanes::default());
                sc.prev.resize(nr, Lanes::default());
                sc.acc.clear();
                sc.acc.resize(nr, Lanes::default());
                self.multi_targets(d0, kernels, sc);
                for (p, &r) in sc.prev.iter_mut().zip(&ranks[d0 * nr..][..nr]) {
                    *p = sc.slot[r.get()];
                }
                let mut totals = Vec::with_capacity((d1 - d0).div_ceil(TV_RUN));
                for l in d0 + 1..=d1 {
                    self.multi_targets(l, kernels, sc);
                    let ScanScratch {
                        slot, prev, acc, ..
                    } = sc;
                    let rk = &ranks[l * nr..][..nr];
                    for ((pv, a), &r) in prev.iter_mut().zip(acc.iter_mut()).zip(rk) {
                        let v = slot[r.get()];
                        for s in 0..GROUP {
                            a.0[s] += (v.0[s] - pv.0[s]).abs();
                        }
                        *pv = v;
                    }
                    // Difference l − 1 ends a run.
                    if l % TV_RUN == 0 || l == diffs {
                        let mut total = [0.0f64; GROUP];
                        for a in acc.iter_mut() {
                            for s in 0..GROUP {
                                total[s] += f64::from(a.0[s]);
                            }
                            *a = Lanes::default();
                        }
                        totals.push(total);
                    }
                }
                totals
            })
            .collect();
        let mut tv = vec![0.0f64; kernels.len()];
        for total in per_task.iter().flatten() {
            for (t, &v) in tv.iter_mut().zip(total) {
                *t += v;
            }
        }
        tv
    }

    /// The targets of line `l` for every kernel of `kernels` into `sc.slot` (lane s of rank r
    /// is `T_l[r]` at scale s), tie groups averaged.
    pub(crate) fn multi_targets(&self, l: usize, kernels: &[Vec<f32>], sc: &mut ScanScratch) {
        let nl = self.lines.count;
        let n = kernels.iter().map(|g| g.len() - 1).max().unwrap_or(0);
        sc.taps.clear();
        sc.taps.extend(neighbour_pairs(l, n, nl));
        let job = ScalesJob {
            sorted: &self.sorted,
            pitch: self.pitch,
            nr: self.lines.len,
            l,
            kernels,
            taps: &sc.taps,
        };
        run_kernel(Kernel::Scales(&job, &mut sc.pairs, &mut sc.slot));
        let groups = &self.groups[self.group_start[l]..self.group_start[l + 1]];
        average_tie_lanes(groups, &mut sc.slot);
    }
}

/// The number of scales the fused scan computes together: the targets of one rank at every
/// scale fill one 64-byte cache line, so one gather per pixel reads them all.
pub(crate) const GROUP: usize = 16;
/// Tasks per thread of the fused scan (load balance against one redundant line per task).
pub(crate) const TASKS_PER_THREAD: usize = 4;

/// The targets of one rank at the [`GROUP`] scales of a scan (one cache line).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C, align(64))]
pub(crate) struct Lanes(pub(crate) [f32; GROUP]);

/// Per-task buffers of the fused scan, kept across frames by [`MireContext`].
#[derive(Default)]
pub(crate) struct ScanScratch {
    /// The mirrored neighbour lines `(l + k, l − k)` of the current line.
    pub(crate) taps: Vec<(usize, usize)>,
    /// The pair sums of a block of ranks.
    pub(crate) pairs: Vec<f32>,
    /// The targets of the current line.
    pub(crate) slot: Vec<Lanes>,
    /// The rendered values of the previous line, per position.
    pub(crate) prev: Vec<Lanes>,
    /// The running f32 sums of the current run of differences, per position.
    pub(crate) acc: Vec<Lanes>,
}

/// The tie groups of a block of lines and the number of groups of each of its lines.
pub(crate) type BlockTies = (Vec<(u32, u32)>, Vec<usize>);

/// Sorts every line of `plane` into `sorted` and `ranks` (line-major), in parallel blocks of
/// lines; returns each block's tie groups and the number of groups of each of its lines.
pub(crate) fn sort_lines<R: Rank>(
    plane: &[f32],
    lines: Lines,
    pitch: usize,
    sorted: &mut [f32],
    ranks: &mut [R],
) -> Vec<BlockTies> {
    let nr = lines.len;
    sorted
        .par_chunks_mut(pitch * LINES_PER_TASK)
        .zip(ranks.par_chunks_mut(nr * LINES_PER_TASK))
        .enumerate()
        .map_init(SortScratch::default, |scratch, (t, (chunk, rk))| {
            let nq = rk.len() / nr;
            let l0 = t * LINES_PER_TASK;
            let keys = &mut scratch.keys;
            keys.resize(nq * nr, 0);
            let at =
                |q: usize, p: usize| plane[(l0 + q) * lines.line_stride + p * lines.pos_stride];
            if lines.pos_stride == 1 {
                for q in 0..nq {
                    for p in 0..nr {
                        keys[q * nr + p] = order_key(at(q, p));
                    }
                }
            } else {
                // Column lines: each image row contributes a contiguous run of `nq` samples.
                for p in 0..nr {
                    for q in 0..nq {
                        keys[q * nr + p] = order_key(at(q, p));
                    }
                }
            }
            let mut groups = Vec::new();
            let mut counts = Vec::with_capacity(nq);
            for q in 0..nq {
                let before = groups.len();
                sort_line(
                    &scratch.keys[q * nr..(q + 1) * nr],
                    &mut chunk[q * pitch..q * pitch + nr],
                    &mut rk[q * nr..(q + 1) * nr],
                    &mut groups,
                    &mut scratch.short,
                    &mut scratch.long,
                );
                counts.push(groups.len() - before);
            }
            (groups, counts)
        })
        .collect()
}
