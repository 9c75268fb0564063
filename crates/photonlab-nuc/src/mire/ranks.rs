//! The sort of one line: `total_cmp` order keys, stable radix sorts shortened to the line's
//! own key range, the rank table (`u16` or `u32`) and the tie groups.

/// A total order on finite `f32` as `u32` (the order of `f32::total_cmp`).
pub(crate) fn order_key(v: f32) -> u32 {
    let b = v.to_bits();
    if b >> 31 == 1 {
        !b
    } else {
        b | 0x8000_0000
    }
}

pub(crate) fn from_order_key(k: u32) -> f32 {
    f32::from_bits(if k >> 31 == 1 { k & 0x7fff_ffff } else { !k })
}

/// Stable LSD radix sort of `(key << 32 | position)` words by their key (4 passes of 8 bits,
/// passes where every key shares the byte skipped): the general path of [`sort_line`].
pub(crate) fn radix_sort(words: &mut Vec<u64>, tmp: &mut Vec<u64>) {
    let n = words.len();
    tmp.resize(n, 0);
    // All four byte histograms in one pass.
    let mut count = [[0u32; 256]; 4];
    for &w in words.iter() {
        let k = (w >> 32) as u32;
        count[0][(k & 0xff) as usize] += 1;
        count[1][((k >> 8) & 0xff) as usize] += 1;
        count[2][((k >> 16) & 0xff) as usize] += 1;
        count[3][(k >> 24) as usize] += 1;
    }
    for (pass, hist) in count.iter().enumerate() {
        if hist.iter().any(|&c| c as usize == n) {
            continue;
        }
        let shift = 32 + 8 * pass;
        let mut start = [0u32; 256];
        let mut acc = 0;
        for (s, &c) in start.iter_mut().zip(hist) {
            *s = acc;
            acc += c;
        }
        for &w in words.iter() {
            let b = ((w >> shift) & 0xff) as usize;
            tmp[start[b] as usize] = w;
            start[b] += 1;
        }
        std::mem::swap(words, tmp);
    }
}

/// Stable LSD radix sort of `(key << 16 | position)` words by keys of `bits` bits (at most
/// 16), in as few passes of at most 8 bits as possible, the digits balanced (11 bits: two
/// passes of 6 bits, so the bucket tables stay small next to a 512-sample line).
pub(crate) fn radix_sort_short(words: &mut Vec<u32>, tmp: &mut Vec<u32>, bits: u32) {
    if bits == 0 {
        return;
    }
    tmp.resize(words.len(), 0);
    let passes = bits.div_ceil(8);
    let digit = bits.div_ceil(passes);
    let mask = (1u32 << digit) - 1;
    let mut count = [[0u32; 256]; 2];
    for &w in words.iter() {
        let k = w >> 16;
        count[0][(k & mask) as usize] += 1;
        if passes == 2 {
            count[1][((k >> digit) & mask) as usize] += 1;
        }
    }
    for (pass, hist) in count.iter().take(passes as usize).enumerate() {
        let shift = 16 + digit * pass as u32;
        let mut start = [0u32; 256];
        let mut acc = 0;
        for (s, &c) in start.iter_mut().zip(&hist[..=mask as usize]) {
            *s = acc;
            acc += c;
        }
        for &w in words.iter() {
            let b = ((w >> shift) & mask) as usize;
            tmp[start[b] as usize] = w;
            start[b] += 1;
        }
        std::mem::swap(words, tmp);
    }
}

/// The rank of a sample inside its line: `u16` for lines of at most 65536 samples (half the
/// memory traffic of the scan's gathers), `u32` beyond.
pub(crate) trait Rank: Copy + Default + Send + Sync {
    fn new(r: usize) -> Self;
    fn get(self) -> usize;
}

impl Rank for u16 {
    fn new(r: usize) -> Self {
        r as u16
    }
    fn get(self) -> usize {
        usize::from(self)
    }
}

impl Rank for u32 {
    fn new(r: usize) -> Self {
        r as u32
    }
    fn get(self) -> usize {
        self as usize
    }
}

/// Line-major ranks: `ranks[l * len + p]` is the rank of position p in line l (for tied
/// pixels, the first rank of their tie group).
pub(crate) enum Ranks {
    Short(Vec<u16>),
    Long(Vec<u32>),
}

impl Ranks {
    /// The table resized to `n` ranks, `u16` if `short` (lines of at most 65536 samples) and
    /// `u32` otherwise; the buffer is kept when the width does not change.
    pub(crate) fn sized(&mut self, n: usize, short: bool) -> &mut Self {
        match (&*self, short) {
            (Ranks::Short(_), true) | (Ranks::Long(_), false) => {}
            (_, true) => *self = Ranks::Short(Vec::new()),
            (_, false) => *self = Ranks::Long(Vec::new()),
        }
        match self {
            Ranks::Short(r) => r.resize(n, 0),
            Ranks::Long(r) => r.resize(n, 0),
        }
        self
    }
}

/// Reusable per-task buffers of the sort.
#[derive(Default)]
pub(crate) struct SortScratch {
    pub(crate) keys: Vec<u32>,
    pub(crate) short: (Vec<u32>, Vec<u32>),
    pub(crate) long: (Vec<u64>, Vec<u64>),
}

/// Sorts one line given as `total_cmp` order keys: writes its sorted values, the rank of each
/// position (the first rank of its tie group) and appends its tie groups. The order is the stable sort by `total_cmp` (that of
/// the core's `midway::Ranking`), whatever path is taken.
pub(crate) fn sort_line<R: Rank>(
    keys: &[u32],
    sorted: &mut [f32],
    ranks: &mut [R],
    groups: &mut Vec<(u32, u32)>,
    scratch: &mut (Vec<u32>, Vec<u32>),
    long: &mut (Vec<u64>, Vec<u64>),
) {
    let nr = keys.len();
    let (mut kmin, mut kmax) = (u32::MAX, 0u32);
    for &k in keys {
        kmin = kmin.min(k);
        kmax = kmax.max(k);
    }
    // 16-bit counts stored as f32 share their exponent bytes and low mantissa bits: the keys
    // minus the line's minimum, shifted by their common trailing zeros, are an order-preserving
    // bijection onto a short range (about 11 bits for a column of raw infrared counts).
    let spread = keys.iter().fold(0u32, |acc, &k| acc | (k - kmin));
    let shift = if spread == 0 {
        0
    } else {
        spread.trailing_zeros()
    };
    let bits = 32 - ((kmax - kmin) >> shift).leading_zeros();
    if nr <= 1 << 16 && bits <= 16 {
        let (words, tmp) = scratch;
        words.clear();
        words.extend(
            keys.iter()
                .enumerate()
                .map(|(p, &k)| (((k - kmin) >> shift) << 16) | p as u32),
        );
        radix_sort_short(words, tmp, bits);
        for (r, (&w, v)) in words.iter().zip(sorted.iter_mut()).enumerate() {
            *v = from_order_key(kmin + ((w >> 16) << shift));
            ranks[(w & 0xffff) as usize] = R::new(r);
        }
        record_ties(sorted, |r| (words[r] & 0xffff) as usize, ranks, groups);
    } else {
        let (words, tmp) = long;
        words.clear();
        words.extend(
            keys.iter()
                .enumerate()
                .map(|(p, &k)| (u64::from(k) << 32) | p as u64),
        );
        radix_sort(words, tmp);
        for (r, (&w, v)) in words.iter().zip(sorted.iter_mut()).enumerate() {
            *v = from_order_key((w >> 32) as u32);
            ranks[(w & 0xffff_ffff) as usize] = R::new(r);
        }
        record_ties(sorted, |r| (words[r] & 0xffff_ffff) as usize, ranks, groups);
    }
}

/// Appends the tie groups of a sorted line, (first rank, count) for runs of two or more
/// equal values, and points the ranks of all their pixels to the group's first rank: only
/// that target receives the group's mean, so the averaging writes one value per group.
pub(crate) fn record_ties<R: Rank>(
    sorted: &[f32],
    position: impl Fn(usize) -> usize,
    ranks: &mut [R],
    groups: &mut Vec<(u32, u32)>,
) {
    let nr = sorted.len();
    let mut r0 = 0;
    while r0 < nr {
        let mut r1 = r0 + 1;
        while r1 < nr && sorted[r1] == sorted[r0] {
            r1 += 1;
        }
        if r1 - r0 > 1 {
            groups.push((r0 as u32, (r1 - r0) as u32));
            for r in r0 + 1..r1 {
                ranks[position(r)] = R::new(r0);
            }
        }
        r0 = r1;
    }
}
