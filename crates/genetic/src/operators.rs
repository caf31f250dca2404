//! Selection, crossover and mutation operators.
//!
//! All operators draw from the generation's [`ChaCha8Rng`](rand_chacha::ChaCha8Rng) in a fixed
//! order, so a run is a pure function of its seed.

use crate::genome::{Gene, GenomeLayout};
use rand::Rng;

/// How parents are chosen from the population.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Selection {
    /// The fittest of `size` uniformly drawn individuals (with replacement); `size` ≥ 1.
    /// Size 2 is gentle, 4–7 strong. Works with any fitness, negative included.
    Tournament {
        /// Number of contestants, ≥ 1.
        size: usize,
    },
    /// Fitness-proportionate ("roulette wheel") selection. Fitnesses are shifted so the worst is 0
    /// when any is negative; non-finite fitness gets weight 0; an all-zero population is drawn
    /// uniformly.
    Roulette,
}

/// How two parents are recombined (applied with probability `crossover_rate`).
///
/// Cut points are *loci*: every bit of a [`Gene::Bits`] field and every [`Gene::Integer`] gene is
/// one locus, so a one-point crossover may split a binary field the way a classic binary GA does,
/// but never splits an integer gene into an invalid value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Crossover {
    /// One cut point: the children swap everything after it.
    OnePoint,
    /// Two cut points: the children swap the loci between them.
    TwoPoint,
    /// Every locus comes from either parent with probability ½.
    Uniform,
}

/// How a child is mutated (with per-locus probability `mutation_rate`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mutation {
    /// Flip each bit of a binary field with probability `mutation_rate`; integer genes (which have
    /// no meaningful bits) are reset to a uniform value with the same probability.
    BitFlip,
    /// Replace each gene with a uniformly drawn value with probability `mutation_rate`.
    RandomReset,
}

/// A probability, prepared for fast Bernoulli draws (one `next_u32` and a compare).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Chance {
    threshold: u64,
}

impl Chance {
    pub(crate) fn new(p: f64) -> Self {
        Chance {
            threshold: (p.clamp(0.0, 1.0) * 4_294_967_296.0) as u64,
        }
    }

    #[inline]
    pub(crate) fn hit(self, rng: &mut impl Rng) -> bool {
        u64::from(rng.next_u32()) < self.threshold
    }
}

/// `rng.random_range(0..n)` for `n` ≥ 1, drawn exactly as rand 0.9 draws it (one `next_u32` and
/// a widening multiply; a second draw only in the rare case the first lands in the biased zone),
/// without its range checks and error path. Kept bit-identical so seeded runs do not change; the
/// `below_matches_random_range` test pins it to rand.
#[inline]
pub(crate) fn below(rng: &mut impl Rng, n: u32) -> u32 {
    let m = u64::from(rng.next_u32()) * u64::from(n);
    let (hi, lo) = ((m >> 32) as u32, m as u32);
    if lo > n.wrapping_neg() {
        let next_hi = ((u64::from(rng.next_u32()) * u64::from(n)) >> 32) as u32;
        return hi + u32::from(lo.checked_add(next_hi).is_none());
    }
    hi
}

/// Per-locus mutation with probability `p`, drawn as geometric gaps between mutated loci.
///
/// Drawing the gap to the next hit gives exactly the distribution of independent per-locus coin
/// flips at a fraction of the draws: at the usual rate of one hit per genome, two draws instead of
/// one per bit. The gap is inverted from a table of `(1 − p)^k` rather than with a logarithm, so a
/// draw is one `next_u32` and a short search. The table is kept in integers: with `u = (x + 1) /
/// 2^32` for a draw `x`, `(1 − p)^k ≥ u` exactly when `x < ⌊(1 − p)^k · 2^32⌋` (scaling by a power
/// of two is exact), so the integer compares decide exactly what the float compares did.
#[derive(Debug, Clone)]
pub(crate) struct MutationPlan {
    /// `below[k] = ⌊(1 − p)^k · 2^32⌋` for k = 0 ..= loci; empty when p = 0.
    below: Vec<u64>,
    /// Guide table: for u in bucket `j` = [j / G, (j + 1) / G), the gap lies in
    /// `guide[j + 1] ..= guide[j]`; most buckets hold one value, so most draws skip the search.
    guide: Vec<u32>,
    /// What a hit on each locus does: `(gene, bit mask to flip)`, a mask of 0 meaning a reset of
    /// the gene to a uniform value.
    hits: Vec<(u32, u32)>,
    /// The genes, for resets.
    genes: Vec<Gene>,
    /// Whether every hit is a bit flip (bit-flip mutation on binary fields only).
    flips_only: bool,
}

/// Buckets of the guide table.
const GUIDE_BUCKETS: usize = 1024;

impl MutationPlan {
    pub(crate) fn new(layout: &GenomeLayout, kind: Mutation, p: f64) -> Self {
        let p = p.clamp(0.0, 1.0);
        let mut hits = Vec::with_capacity(layout.len());
        for (g, &gene) in layout.genes().iter().enumerate() {
            match (kind, gene) {
                (Mutation::BitFlip, Gene::Bits { width }) => {
                    hits.extend((0..width).map(|bit| (g as u32, 1u32 << bit)));
                }
                _ => hits.push((g as u32, 0)),
            }
        }
        let loci = hits.len();
        // The float table the thresholds come from, built as it always was: the thresholds and
        // the guide are exact functions of it, so seeded runs draw the same gaps as before.
        let miss: Vec<f64> = if p == 0.0 {
            Vec::new()
        } else {
            let mut acc = 1.0;
            (0..=loci)
                .map(|_| {
                    let v = acc;
                    acc *= 1.0 - p;
                    v
                })
                .collect()
        };
        // guide[j] = K(j / G) = max{k : miss[k] >= j / G} (u = 0 maps to the largest gap),
        // by one walk down the non-increasing table as u grows: a binary search per bucket
        // cost as much as a few generations of a small run.
        let guide = if miss.is_empty() {
            Vec::new()
        } else {
            let mut k = miss.len() - 1;
            let mut guide = Vec::with_capacity(GUIDE_BUCKETS + 1);
            guide.push(k as u32);
            for j in 1..=GUIDE_BUCKETS {
                let u = j as f64 / GUIDE_BUCKETS as f64;
                while k > 0 && miss[k] < u {
                    k -= 1;
                }
                guide.push(k as u32);
            }
            guide
        };
        let below = miss.iter().map(|&m| (m * 4_294_967_296.0) as u64).collect();
        Self {
            below,
            guide,
            flips_only: hits.iter().all(|&(_, flip)| flip != 0),
            hits,
            genes: layout.genes().to_vec(),
        }
    }

    /// The gap to the next mutated locus for the draw `x`, given that it lies among the next
    /// `remaining` loci (`x ≥ below[remaining]`).
    #[inline]
    fn gap(&self, x: u32, remaining: usize) -> usize {
        let x = u64::from(x);
        // The gap K(u) = max{k : x < below[k]} is non-increasing in u = (x + 1) / 2^32, so
        // bucket j = ⌊u · G⌋ = (x + 1) >> 22 bounds it by guide[j + 1] ..= guide[j].
        let j = (((x + 1) >> 22) as usize).min(GUIDE_BUCKETS - 1);
        let (lo, hi) = (
            self.guide[j + 1] as usize,
            (self.guide[j] as usize).min(remaining - 1),
        );
        if lo >= hi {
            return hi;
        }
        lo + self.below[lo..=hi].partition_point(|&b| x < b) - 1
    }

    /// Mutate `genome` in place; false when no locus was hit (the genome is unchanged).
    #[inline]
    pub(crate) fn apply(&self, genome: &mut [u32], rng: &mut impl Rng) -> bool {
        let Some(&all_miss) = self.below.last() else {
            return false;
        };
        // The common case at usual rates: one draw, no hit.
        let x = rng.next_u32();
        if u64::from(x) < all_miss {
            return false;
        }
        if self.flips_only {
            self.flip_from(genome, x, rng);
        } else {
            self.hit_from(genome, x, rng);
        }
        true
    }

    /// The walk when every hit is a bit flip: no gene is redrawn, so the loop makes no call but
    /// the generator's refill, and stays in registers.
    fn flip_from(&self, genome: &mut [u32], mut x: u32, rng: &mut impl Rng) {
        let total = self.below.len() - 1;
        let mut pos = 0usize;
        loop {
            let locus = pos + self.gap(x, total - pos);
            let (g, flip) = self.hits[locus];
            genome[g as usize] ^= flip;
            pos = locus + 1;
            if pos >= total {
                return;
            }
            x = rng.next_u32();
            if u64::from(x) < self.below[total - pos] {
                return;
            }
        }
    }

    fn hit_from(&self, genome: &mut [u32], mut x: u32, rng: &mut impl Rng) {
        let total = self.below.len() - 1;
        let mut pos = 0usize;
        loop {
            let locus = pos + self.gap(x, total - pos);
            let (g, flip) = self.hits[locus];
            let g = g as usize;
            if flip != 0 {
                genome[g] ^= flip;
            } else {
                genome[g] = self.genes[g].random(rng);
            }
            pos = locus + 1;
            if pos >= total {
                return;
            }
            x = rng.next_u32();
            if u64::from(x) < self.below[total - pos] {
                return;
            }
        }
    }
}

/// Tournament winner among `size` uniform draws.
#[inline(always)]
pub(crate) fn tournament(fitness: &[f64], size: usize, rng: &mut impl Rng) -> usize {
    let n = fitness.len() as u32;
    let mut best = below(rng, n) as usize;
    if size == 2 {
        // The usual size, without the loop.
        let c = below(rng, n) as usize;
        return std::hint::select_unpredictable(fitness[c] > fitness[best], c, best);
    }
    for _ in 1..size {
        let c = below(rng, n) as usize;
        // Which contestant wins is a coin flip to the branch predictor: select without a branch.
        best = std::hint::select_unpredictable(fitness[c] > fitness[best], c, best);
    }
    best
}

/// Cumulative roulette weights (see [`Selection::Roulette`]).
pub(crate) fn roulette_wheel(fitness: &[f64], wheel: &mut Vec<f64>) {
    wheel.clear();
    let min = fitness
        .iter()
        .copied()
        .filter(|f| f.is_finite())
        .fold(f64::INFINITY, f64::min);
    let shift = if min < 0.0 { -min } else { 0.0 };
    let mut total = 0.0;
    for &f in fitness {
        let w = if f.is_finite() { f + shift } else { 0.0 };
        total += w;
        wheel.push(total);
    }
}

#[inline]
pub(crate) fn spin(wheel: &[f64], rng: &mut impl Rng) -> usize {
    let n = wheel.len();
    let total = wheel[n - 1];
    if total <= 0.0 || !total.is_finite() {
        return below(rng, n as u32) as usize;
    }
    let x = rng.random::<f64>() * total;
    // First index whose cumulative weight exceeds x.
    wheel.partition_point(|&c| c <= x).min(n - 1)
}

/// A crossover prepared for one layout: the shape of the layout is decided once per run, not per
/// pair of parents. Every variant draws exactly what the general per-gene loop draws, in the same
/// order, so seeded runs do not depend on which variant runs.
#[derive(Debug, Clone)]
pub(crate) enum CrossoverPlan {
    /// A point crossover of a single locus: nothing to cut, the children are copies.
    Copy,
    /// One- or two-point crossover of at most 64 loci: the swapped loci form one `u64` mask;
    /// `genes[g]` = (first locus, field mask, spread), spread turning an integer gene's one
    /// locus bit into a whole-value mask.
    Points64 {
        two: bool,
        loci: u32,
        genes: Vec<(u32, u32, u32)>,
    },
    /// One- or two-point crossover; `genes[g]` = (first locus, loci) of gene g.
    Points {
        two: bool,
        loci: u32,
        genes: Vec<(u32, u32)>,
    },
    /// Uniform crossover of integer genes only: one coin per gene, 64 to a `next_u64`.
    UniformIntegers,
    /// Uniform crossover of binary fields only: a `next_u32` of coins per field.
    UniformBits { masks: Vec<u32> },
    /// Uniform crossover of a mixed layout.
    UniformMixed { genes: Vec<Gene> },
}

impl CrossoverPlan {
    pub(crate) fn new(layout: &GenomeLayout, kind: Crossover) -> Self {
        let genes = layout.genes();
        match kind {
            Crossover::OnePoint | Crossover::TwoPoint if (2..=64).contains(&layout.loci()) => {
                CrossoverPlan::Points64 {
                    two: kind == Crossover::TwoPoint,
                    loci: layout.loci(),
                    genes: (0..genes.len())
                        .map(|g| match genes[g] {
                            Gene::Bits { .. } => (layout.offset(g), genes[g].mask(), 1),
                            Gene::Integer { .. } => (layout.offset(g), 1, u32::MAX),
                        })
                        .collect(),
                }
            }
            Crossover::OnePoint | Crossover::TwoPoint if layout.loci() >= 2 => {
                CrossoverPlan::Points {
                    two: kind == Crossover::TwoPoint,
                    loci: layout.loci(),
                    genes: (0..genes.len())
                        .map(|g| (layout.offset(g), genes[g].loci()))
                        .collect(),
                }
            }
            Crossover::OnePoint | Crossover::TwoPoint => CrossoverPlan::Copy,
            Crossover::Uniform => {
                if genes.iter().all(|g| matches!(g, Gene::Integer { .. })) {
                    CrossoverPlan::UniformIntegers
                } else if genes.iter().all(|g| matches!(g, Gene::Bits { .. })) {
                    CrossoverPlan::UniformBits {
                        masks: genes.iter().map(|g| g.mask()).collect(),
                    }
                } else {
                    CrossoverPlan::UniformMixed {
                        genes: genes.to_vec(),
                    }
                }
            }
        }
    }

    /// Recombine `a` and `b` into `c1`, `c2` (all of the layout's length).
    #[inline(always)]
    pub(crate) fn apply(
        &self,
        a: &[u32],
        b: &[u32],
        c1: &mut [u32],
        c2: &mut [u32],
        rng: &mut impl Rng,
    ) {
        match self {
            CrossoverPlan::Copy => {
                c1.copy_from_slice(a);
                c2.copy_from_slice(b);
            }
            CrossoverPlan::Points64 { two, loci, genes } => {
                let (lo, hi) = cut_points(*two, *loci, rng);
                // Loci lo .. hi, with 1 <= lo and hi <= loci <= 64.
                let upto = if hi >= 64 { u64::MAX } else { (1u64 << hi) - 1 };
                let swapped = upto & !((1u64 << lo) - 1);
                let children = c1.iter_mut().zip(c2.iter_mut());
                for ((&(start, field, spread), (&x, &y)), (d1, d2)) in
                    genes.iter().zip(a.iter().zip(b)).zip(children)
                {
                    let m = ((swapped >> start) as u32 & field).wrapping_mul(spread);
                    *d1 = (x & !m) | (y & m);
                    *d2 = (y & !m) | (x & m);
                }
            }
            CrossoverPlan::Points { two, loci, genes } => {
                let (lo, hi) = cut_points(*two, *loci, rng);
                let children = c1.iter_mut().zip(c2.iter_mut());
                for ((&(start, width), (&x, &y)), (d1, d2)) in
                    genes.iter().zip(a.iter().zip(b)).zip(children)
                {
                    let end = start + width;
                    if end <= lo || start >= hi {
                        *d1 = x;
                        *d2 = y;
                    } else if start >= lo && end <= hi {
                        *d1 = y;
                        *d2 = x;
                    } else {
                        // A binary field cut by one or both points: bit `k` is locus `start + k`.
                        let from = lo.saturating_sub(start);
                        let to = (hi - start).min(width);
                        let m = bit_range(from, to);
                        *d1 = (x & !m) | (y & m);
                        *d2 = (y & !m) | (x & m);
                    }
                }
            }
            CrossoverPlan::UniformIntegers => {
                // Gene g takes bit g % 64 of the (g / 64)-th `next_u64`, as the mixed loop does.
                let n = a.len().min(b.len()).min(c1.len()).min(c2.len());
                let (a, b, c1, c2) = (&a[..n], &b[..n], &mut c1[..n], &mut c2[..n]);
                for (((a, b), c1), c2) in a
                    .chunks(64)
                    .zip(b.chunks(64))
                    .zip(c1.chunks_mut(64))
                    .zip(c2.chunks_mut(64))
                {
                    let coins = rng.next_u64();
                    if a.len() <= 8 {
                        // The usual few genes: a scalar loop the genome length unrolls.
                        for (k, (((&x, &y), d1), d2)) in a
                            .iter()
                            .zip(b)
                            .zip(c1.iter_mut())
                            .zip(c2.iter_mut())
                            .enumerate()
                        {
                            let m = 0u32.wrapping_sub(((coins >> k) & 1) as u32);
                            *d1 = (x & !m) | (y & m);
                            *d2 = (y & !m) | (x & m);
                        }
                    } else {
                        uniform_by_bytes(coins, a, b, c1, c2);
                    }
                }
            }
            CrossoverPlan::UniformBits { masks } => {
                for (((&mask, (&x, &y)), d1), d2) in masks
                    .iter()
                    .zip(a.iter().zip(b))
                    .zip(c1.iter_mut())
                    .zip(c2.iter_mut())
                {
                    let m = rng.next_u32() & mask;
                    *d1 = (x & !m) | (y & m);
                    *d2 = (y & !m) | (x & m);
                }
            }
            CrossoverPlan::UniformMixed { genes } => uniform_mixed(genes, a, b, c1, c2, rng),
        }
    }
}

/// Uniform crossover gene by gene: a bit field swaps each bit on its own coin (one `u32` draw
/// per field), an integer gene swaps whole on one coin from a 64-bit reservoir. This is the
/// definition the faster plans reproduce draw for draw (and the plan for mixed layouts).
fn uniform_mixed(
    genes: &[Gene],
    a: &[u32],
    b: &[u32],
    c1: &mut [u32],
    c2: &mut [u32],
    rng: &mut impl Rng,
) {
    let (mut coins, mut left) = (0u64, 0u32);
    for (g, gene) in genes.iter().enumerate() {
        let (x, y) = (a[g], b[g]);
        let m = match gene {
            Gene::Bits { .. } => rng.next_u32() & gene.mask(),
            Gene::Integer { .. } => {
                if left == 0 {
                    coins = rng.next_u64();
                    left = 64;
                }
                let coin = coins & 1;
                coins >>= 1;
                left -= 1;
                0u32.wrapping_sub(coin as u32)
            }
        };
        c1[g] = (x & !m) | (y & m);
        c2[g] = (y & !m) | (x & m);
    }
}

/// Uniform crossover of up to 64 integer genes with coin `k` = bit `k` of `coins`, eight genes
/// at a time: a byte of coins becomes eight lane masks by an AND and a compare, which vectorise
/// (a per-lane variable shift would not, without AVX2).
#[inline]
fn uniform_by_bytes(coins: u64, a: &[u32], b: &[u32], c1: &mut [u32], c2: &mut [u32]) {
    const LANE_BITS: [u32; 8] = [1, 2, 4, 8, 16, 32, 64, 128];
    let mut blocks = a
        .chunks_exact(8)
        .zip(b.chunks_exact(8))
        .zip(c1.chunks_exact_mut(8).zip(c2.chunks_exact_mut(8)));
    let mut byte_coins = coins;
    for ((a, b), (c1, c2)) in blocks.by_ref() {
        let byte = (byte_coins & 0xFF) as u32;
        byte_coins >>= 8;
        // XOR-swap form on whole lanes: written as a select, LLVM turns it into scalar cmovs.
        let mut d = [0u32; 8];
        for k in 0..8 {
            let m = 0u32.wrapping_sub(u32::from(byte & LANE_BITS[k] != 0));
            d[k] = (a[k] ^ b[k]) & m;
        }
        for k in 0..8 {
            c1[k] = a[k] ^ d[k];
            c2[k] = b[k] ^ d[k];
        }
    }
    let done = a.len() / 8 * 8;
    for (k, (((&x, &y), d1), d2)) in a[done..]
        .iter()
        .zip(&b[done..])
        .zip(c1[done..].iter_mut())
        .zip(c2[done..].iter_mut())
        .enumerate()
    {
        let m = 0u32.wrapping_sub(((byte_coins >> k) & 1) as u32);
        *d1 = (x & !m) | (y & m);
        *d2 = (y & !m) | (x & m);
    }
}

/// The loci `lo .. hi` a point crossover swaps. `random_range(1..loci)` is `1 + below(loci - 1)`.
#[inline(always)]
fn cut_points(two: bool, loci: u32, rng: &mut impl Rng) -> (u32, u32) {
    if !two {
        (1 + below(rng, loci - 1), loci)
    } else {
        let p = 1 + below(rng, loci - 1);
        let q = 1 + below(rng, loci - 1);
        (p.min(q), p.max(q))
    }
}

/// Recombine `a` and `b` into `c1`, `c2` (all of the layout's length): the reference the plans
/// are tested against.
#[cfg(test)]
pub(crate) fn crossover(
    layout: &GenomeLayout,
    kind: Crossover,
    a: &[u32],
    b: &[u32],
    c1: &mut [u32],
    c2: &mut [u32],
    rng: &mut impl Rng,
) {
    let loci = layout.loci();
    match kind {
        Crossover::OnePoint | Crossover::TwoPoint if loci >= 2 => {
            // Swap the loci in [lo, hi).
            let (lo, hi) = if kind == Crossover::OnePoint {
                (rng.random_range(1..loci), loci)
            } else {
                let p = rng.random_range(1..loci);
                let q = rng.random_range(1..loci);
                (p.min(q), p.max(q))
            };
            for (g, gene) in layout.genes().iter().enumerate() {
                let start = layout.offset(g);
                let end = start + gene.loci();
                let (x, y) = (a[g], b[g]);
                if end <= lo || start >= hi {
                    c1[g] = x;
                    c2[g] = y;
                } else if start >= lo && end <= hi {
                    c1[g] = y;
                    c2[g] = x;
                } else {
                    let from = lo.saturating_sub(start);
                    let to = (hi - start).min(gene.loci());
                    let m = bit_range(from, to);
                    c1[g] = (x & !m) | (y & m);
                    c2[g] = (y & !m) | (x & m);
                }
            }
        }
        Crossover::Uniform => uniform_mixed(layout.genes(), a, b, c1, c2, rng),
        _ => {
            c1.copy_from_slice(a);
            c2.copy_from_slice(b);
        }
    }
}

/// Bits `from .. to` set (`to` ≤ 32).
#[inline]
fn bit_range(from: u32, to: u32) -> u32 {
    let upto = |n: u32| if n >= 32 { u32::MAX } else { (1u32 << n) - 1 };
    upto(to) & !upto(from)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngCore, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn bit_ranges() {
        assert_eq!(bit_range(0, 32), u32::MAX);
        assert_eq!(bit_range(3, 5), 0b11000);
        assert_eq!(bit_range(0, 0), 0);
    }

    #[test]
    fn one_point_crossover_preserves_loci() {
        let layout = GenomeLayout::binary_fields(2, 8).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let (a, b) = ([0x00u32, 0x00], [0xFFu32, 0xFF]);
        for _ in 0..100 {
            let (mut c1, mut c2) = ([0u32; 2], [0u32; 2]);
            crossover(
                &layout,
                Crossover::OnePoint,
                &a,
                &b,
                &mut c1,
                &mut c2,
                &mut rng,
            );
            // Complementary children, each bit from exactly one parent.
            assert_eq!(c1[0] ^ c2[0], 0xFF);
            assert_eq!(c1[1] ^ c2[1], 0xFF);
            // One cut: child 1 is a's low loci followed by b's: bits of c1 form 0..01..1 in locus order.
            let bits = u32::from(c1[0] as u8) | (c1[1] << 8);
            assert_eq!(
                bits.count_ones(),
                32 - bits.leading_zeros() - bits.trailing_zeros()
            );
            assert_eq!(bits.leading_zeros(), 16);
        }
    }

    #[test]
    fn integer_genes_stay_in_range() {
        let layout = GenomeLayout::bounded_integers(5, 7).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let mut g = [0u32; 5];
        for kind in [Mutation::BitFlip, Mutation::RandomReset] {
            let plan = MutationPlan::new(&layout, kind, 0.5);
            for _ in 0..1000 {
                plan.apply(&mut g, &mut rng);
                assert!(layout.is_valid(&g), "{g:?}");
            }
        }
    }

    #[test]
    fn geometric_gaps_match_per_bit_coin_flips() {
        let layout = GenomeLayout::binary_fields(3, 16).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        for p in [0.01, 0.1, 0.5, 1.0] {
            let plan = MutationPlan::new(&layout, Mutation::BitFlip, p);
            let mut per_bit = [0u32; 48];
            let trials = 20_000;
            for _ in 0..trials {
                let mut g = [0u32; 3];
                plan.apply(&mut g, &mut rng);
                for (bit, count) in per_bit.iter_mut().enumerate() {
                    *count += (g[bit / 16] >> (bit % 16)) & 1;
                }
            }
            for (bit, &count) in per_bit.iter().enumerate() {
                let rate = f64::from(count) / f64::from(trials);
                let tolerance = 4.0 * (p * (1.0 - p) / f64::from(trials)).sqrt() + 1e-9;
                assert!(
                    (rate - p).abs() <= tolerance,
                    "p {p} bit {bit}: rate {rate}"
                );
            }
        }
    }

    #[test]
    fn below_matches_random_range() {
        let (mut ours, mut theirs) = (ChaCha8Rng::seed_from_u64(5), ChaCha8Rng::seed_from_u64(5));
        // Ranges whose biased zone is hit often (n near 2^32) as well as the usual small ones.
        for n in [
            1u32,
            2,
            3,
            7,
            100,
            5000,
            1 << 31,
            (1 << 31) + 1,
            u32::MAX - 1,
            u32::MAX,
        ] {
            for _ in 0..2000 {
                assert_eq!(below(&mut ours, n), theirs.random_range(0..n), "n = {n}");
            }
        }
        assert_eq!(ours.next_u64(), theirs.next_u64());
    }

    /// Layouts that reach every crossover plan.
    fn layouts() -> Vec<GenomeLayout> {
        vec![
            GenomeLayout::bounded_integers(3, 5000).unwrap(),
            GenomeLayout::bounded_integers(49, 7).unwrap(),
            GenomeLayout::bounded_integers(130, 3).unwrap(),
            GenomeLayout::binary_fields(3, 16).unwrap(),
            GenomeLayout::binary_fields(2, 32).unwrap(),
            GenomeLayout::binary_fields(5, 32).unwrap(),
            GenomeLayout::binary_fields(1, 1).unwrap(),
            GenomeLayout::new(vec![
                Gene::Integer { count: 3 },
                Gene::Bits { width: 5 },
                Gene::Integer { count: 1000 },
                Gene::Bits { width: 32 },
            ])
            .unwrap(),
            GenomeLayout::new(vec![Gene::Bits { width: 32 }, Gene::Bits { width: 32 }]).unwrap(),
        ]
    }

    #[test]
    fn crossover_plans_draw_and_cut_as_the_reference() {
        for layout in layouts() {
            let len = layout.len();
            let mut rng = ChaCha8Rng::seed_from_u64(9);
            for kind in [Crossover::OnePoint, Crossover::TwoPoint, Crossover::Uniform] {
                let plan = CrossoverPlan::new(&layout, kind);
                for _ in 0..300 {
                    let (mut a, mut b) = (vec![0u32; len], vec![0u32; len]);
                    layout.randomize(&mut rng, &mut a);
                    layout.randomize(&mut rng, &mut b);
                    let mut theirs = rng.clone();
                    let (mut c1, mut c2) = (vec![0u32; len], vec![0u32; len]);
                    plan.apply(&a, &b, &mut c1, &mut c2, &mut rng);
                    let (mut r1, mut r2) = (vec![0u32; len], vec![0u32; len]);
                    crossover(&layout, kind, &a, &b, &mut r1, &mut r2, &mut theirs);
                    assert_eq!((&c1, &c2), (&r1, &r2), "{kind:?} on {layout:?}");
                    assert_eq!(rng.next_u32(), theirs.next_u32(), "{kind:?}: draws differ");
                    assert!(layout.is_valid(&c1) && layout.is_valid(&c2));
                }
            }
        }
    }

    /// The float-table mutation the integer thresholds replaced, as it was.
    fn reference_mutation(
        layout: &GenomeLayout,
        kind: Mutation,
        p: f64,
        genome: &mut [u32],
        rng: &mut ChaCha8Rng,
    ) {
        let p = p.clamp(0.0, 1.0);
        let loci_of = |gene: Gene| match (kind, gene) {
            (Mutation::BitFlip, Gene::Bits { width }) => width as usize,
            _ => 1,
        };
        let total: usize = layout.genes().iter().map(|&g| loci_of(g)).sum();
        if p == 0.0 {
            return;
        }
        let mut acc = 1.0;
        let miss: Vec<f64> = (0..=total)
            .map(|_| {
                let v = acc;
                acc *= 1.0 - p;
                v
            })
            .collect();
        let (mut pos, mut g, mut start) = (0usize, 0usize, 0usize);
        while pos < total {
            let u = (f64::from(rng.next_u32()) + 1.0) * (1.0 / 4_294_967_296.0);
            if miss[total - pos] >= u {
                break;
            }
            let gap = miss.partition_point(|&m| m >= u) - 1;
            let locus = pos + gap.min(total - pos - 1);
            while locus >= start + loci_of(layout.genes()[g]) {
                start += loci_of(layout.genes()[g]);
                g += 1;
            }
            let gene = layout.genes()[g];
            match (kind, gene) {
                (Mutation::BitFlip, Gene::Bits { .. }) => genome[g] ^= 1 << (locus - start),
                _ => genome[g] = gene.random(rng),
            }
            pos = locus + 1;
        }
    }

    #[test]
    fn guide_walk_matches_a_search_per_bucket() {
        for layout in layouts() {
            for p in [1e-6, 1e-3, 0.01, 1.0 / 48.0, 0.3, 0.5, 0.99, 1.0] {
                let plan = MutationPlan::new(&layout, Mutation::BitFlip, p);
                let miss: Vec<f64> = plan
                    .below
                    .iter()
                    .scan(1.0, |acc, _| {
                        let v = *acc;
                        *acc *= 1.0 - p;
                        Some(v)
                    })
                    .collect();
                let gap = |u: f64| miss.partition_point(|&m| m >= u).saturating_sub(1) as u32;
                let searched: Vec<u32> = (0..=GUIDE_BUCKETS)
                    .map(|j| {
                        if j == 0 {
                            (miss.len() - 1) as u32
                        } else {
                            gap(j as f64 / GUIDE_BUCKETS as f64)
                        }
                    })
                    .collect();
                assert_eq!(plan.guide, searched, "p {p} on {layout:?}");
            }
        }
    }

    #[test]
    fn mutation_draws_and_hits_as_the_float_reference() {
        for layout in layouts() {
            let len = layout.len();
            for kind in [Mutation::BitFlip, Mutation::RandomReset] {
                for p in [0.0, 1e-3, 0.01, 1.0 / 48.0, 0.05, 0.3, 0.5, 0.99, 1.0] {
                    let plan = MutationPlan::new(&layout, kind, p);
                    let mut rng = ChaCha8Rng::seed_from_u64(21);
                    for _ in 0..200 {
                        let mut g = vec![0u32; len];
                        layout.randomize(&mut rng, &mut g);
                        let (mut r, mut theirs) = (g.clone(), rng.clone());
                        let hit = plan.apply(&mut g, &mut rng);
                        reference_mutation(&layout, kind, p, &mut r, &mut theirs);
                        assert_eq!(g, r, "{kind:?} p {p} on {layout:?}");
                        assert_eq!(rng.next_u32(), theirs.next_u32(), "{kind:?} p {p}");
                        if !hit {
                            assert_eq!(g, r);
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn roulette_prefers_the_fit() {
        let fitness = [0.0, 1.0, 3.0, f64::NAN];
        let mut wheel = Vec::new();
        roulette_wheel(&fitness, &mut wheel);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut counts = [0usize; 4];
        for _ in 0..4000 {
            counts[spin(&wheel, &mut rng)] += 1;
        }
        assert_eq!(counts[0], 0);
        assert_eq!(counts[3], 0);
        assert!(
            (counts[2] as f64 / 4000.0 - 0.75).abs() < 0.03,
            "{counts:?}"
        );
    }
}
