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
    sort_line_choosing(
        keys,
        sorted,
        ranks,
        groups,
        scratch,
        long,
        COUNTING_RANGE_PER_SAMPLE,
    );
}

/// The line's minimum key, the common trailing zeros of the keys minus it, and the number of
/// reduced values `(k − kmin) >> shift` (their maximum plus one).
///
/// 16-bit counts stored as f32 share their exponent bytes and low mantissa bits: the keys
/// minus the line's minimum, shifted by their common trailing zeros, are an order-preserving
/// bijection onto a short range (about 11 bits for a column of raw infrared counts).
pub(crate) fn reduced_range(keys: &[u32]) -> (u32, u32, usize) {
    let (mut kmin, mut kmax) = (u32::MAX, 0u32);
    for &k in keys {
        kmin = kmin.min(k);
        kmax = kmax.max(k);
    }
    let spread = keys.iter().fold(0u32, |acc, &k| acc | (k - kmin));
    let shift = if spread == 0 {
        0
    } else {
        spread.trailing_zeros()
    };
    (kmin, shift, ((kmax - kmin) >> shift) as usize + 1)
}

/// [`sort_line`] with the counting sort's range limit given (0: never count; the tests
/// compare the paths).
pub(crate) fn sort_line_choosing<R: Rank>(
    keys: &[u32],
    sorted: &mut [f32],
    ranks: &mut [R],
    groups: &mut Vec<(u32, u32)>,
    scratch: &mut (Vec<u32>, Vec<u32>),
    long: &mut (Vec<u64>, Vec<u64>),
    counting_range_per_sample: usize,
) {
    let nr = keys.len();
    let (kmin, shift, range) = reduced_range(keys);
    let bits = usize::BITS - (range - 1).leading_zeros();
    if nr <= 1 << 16 && range <= counting_range_per_sample * nr {
        counting_sort_line(
            keys,
            kmin,
            shift,
            range,
            sorted,
            ranks,
            groups,
            &mut scratch.0,
        );
    } else if nr <= 1 << 16 && bits <= 16 {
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

/// The counting sort is used when the line's keys, once reduced, span at most this many values
/// per sample: integer counts of a calm scene then need one histogram and one look-up per
/// sample, where the radix sort moves every sample twice and then scatters the ranks and the
/// ties. Wider ranges make the histogram itself the cost, and the radix sort wins again (the
/// benchmarks `nuc` and `video_hd` compare them).
pub(crate) const COUNTING_RANGE_PER_SAMPLE: usize = 4;

/// [`sort_line`] by counting, for keys whose reduced values `(k − kmin) >> shift` lie in
/// `0..range`: the same sorted values, ranks and tie groups as the stable radix sort. A
/// reduced value's bin starts at the first rank of its samples, which is the rank of a lone
/// sample and the group's first rank for tied ones (what the ranks of ties point to), and the
/// bins are visited in increasing order, so the groups come out in rank order.
#[allow(clippy::too_many_arguments)]
pub(crate) fn counting_sort_line<R: Rank>(
    keys: &[u32],
    kmin: u32,
    shift: u32,
    range: usize,
    sorted: &mut [f32],
    ranks: &mut [R],
    groups: &mut Vec<(u32, u32)>,
    bins: &mut Vec<u32>,
) {
    bins.clear();
    bins.resize(range, 0);
    for &k in keys {
        bins[((k - kmin) >> shift) as usize] += 1;
    }
    let mut first = 0u32;
    for (b, bin) in bins.iter_mut().enumerate() {
        let c = *bin;
        if c > 0 {
            let v = from_order_key(kmin + ((b as u32) << shift));
            sorted[first as usize..(first + c) as usize].fill(v);
            if c > 1 {
                groups.push((first, c));
            }
        }
        *bin = first;
        first += c;
    }
    for (r, &k) in ranks.iter_mut().zip(keys) {
        *r = R::new(bins[((k - kmin) >> shift) as usize] as usize);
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

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// A sorted line: the sorted values' bits, the ranks, the tie groups.
    type SortedLine = (Vec<u32>, Vec<u32>, Vec<(u32, u32)>);

    /// The line sorted by both paths.
    fn both(values: &[f32]) -> [SortedLine; 2] {
        let keys: Vec<u32> = values.iter().map(|&v| order_key(v)).collect();
        [COUNTING_RANGE_PER_SAMPLE, 0].map(|limit| {
            let mut sorted = vec![0.0f32; keys.len()];
            let mut ranks = vec![0u32; keys.len()];
            let mut groups = Vec::new();
            sort_line_choosing(
                &keys,
                &mut sorted,
                &mut ranks,
                &mut groups,
                &mut Default::default(),
                &mut Default::default(),
                limit,
            );
            (sorted.iter().map(|v| v.to_bits()).collect(), ranks, groups)
        })
    }

    #[test]
    fn counting_and_radix_agree_on_typical_lines() {
        // Raw 16-bit counts (range ~2^11 over 1024 samples: the counting path), a constant
        // line, signed zeros, a wide-range float line (the radix path for both), one sample.
        let counts: Vec<f32> = (0..1024u32)
            .map(|i| (17_000 + (i * 7919) % 2000) as f32)
            .collect();
        let zeros = vec![0.0, -0.0, 0.0, -0.0, 1.0, -1.0];
        let wide: Vec<f32> = (0..300).map(|i| (i as f32 * 0.731).sin() * 1e6).collect();
        for line in [counts, vec![5.0; 64], zeros, wide, vec![3.0]] {
            let [a, b] = both(&line);
            assert_eq!(a, b, "{:?}", &line[..line.len().min(8)]);
        }
        // The counting path was taken for the counts (its reduced range is small).
        let keys: Vec<u32> = (0..1024u32)
            .map(|i| order_key((17_000 + i % 2000) as f32))
            .collect();
        let (_, shift, range) = reduced_range(&keys);
        assert_eq!((shift, range), (9, 1024));
        assert!(range <= COUNTING_RANGE_PER_SAMPLE * 1024);
    }

    proptest! {
        #[test]
        fn the_short_radix_sort_is_a_sort(
            bits in 1u32..=16,
            raw in proptest::collection::vec(any::<u16>(), 0..700),
        ) {
            // (key << 16 | position) words with distinct positions: one sorted order exists.
            let mask = (1u32 << bits) - 1;
            let mut words: Vec<u32> = raw
                .iter()
                .enumerate()
                .map(|(p, &k)| ((u32::from(k) & mask) << 16) | p as u32)
                .collect();
            let mut want = words.clone();
            want.sort_unstable();
            radix_sort_short(&mut words, &mut Vec::new(), bits);
            prop_assert_eq!(words, want);
        }

        #[test]
        fn counting_and_radix_agree(
            base in -3000i32..3000,
            step in prop_oneof![Just(1.0f32), Just(0.5), Just(0.25), Just(3.0)],
            offsets in proptest::collection::vec(0u32..600, 1..400),
        ) {
            let line: Vec<f32> = offsets.iter().map(|&o| (base as f32 + o as f32) * step).collect();
            let [a, b] = both(&line);
            prop_assert_eq!(a, b);
        }
    }
}
