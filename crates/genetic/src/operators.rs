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

/// Per-locus mutation with probability `p`, drawn as geometric gaps between mutated loci.
///
/// Drawing the gap to the next hit gives exactly the distribution of independent per-locus coin
/// flips at a fraction of the draws: at the usual rate of one hit per genome, two draws instead of
/// one per bit. The gap is inverted from a table of `(1 − p)^k` rather than with a logarithm, so a
/// draw is one `next_u32` and a short binary search.
#[derive(Debug, Clone)]
pub(crate) struct MutationPlan {
    kind: Mutation,
    /// `miss[k] = (1 − p)^k` for k = 0 ..= loci; empty when p = 0.
    miss: Vec<f64>,
    /// Guide table: for u in bucket `j` = [j / G, (j + 1) / G), the gap lies in
    /// `guide[j + 1] ..= guide[j]`; most buckets hold one value, so most draws skip the search.
    guide: Vec<u32>,
}

/// Buckets of the guide table.
const GUIDE_BUCKETS: usize = 1024;

impl MutationPlan {
    pub(crate) fn new(layout: &GenomeLayout, kind: Mutation, p: f64) -> Self {
        let p = p.clamp(0.0, 1.0);
        let loci = match kind {
            Mutation::BitFlip => layout.genes().iter().map(|g| g.loci() as usize).sum(),
            Mutation::RandomReset => layout.len(),
        };
        let miss = if p == 0.0 {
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
        let gap = |u: f64| miss.partition_point(|&m| m >= u).saturating_sub(1) as u32;
        let guide = if miss.is_empty() {
            Vec::new()
        } else {
            // guide[j] = K(j / G) (u = 0 maps to the largest gap).
            (0..=GUIDE_BUCKETS)
                .map(|j| {
                    if j == 0 {
                        (miss.len() - 1) as u32
                    } else {
                        gap(j as f64 / GUIDE_BUCKETS as f64)
                    }
                })
                .collect()
        };
        Self { kind, miss, guide }
    }

    /// Offset of the next mutated locus among the next `remaining`, or `None` if there is none.
    #[inline]
    fn next_hit(&self, remaining: usize, rng: &mut impl Rng) -> Option<usize> {
        // u in (0, 1]. The gap K satisfies P(K >= k) = (1 - p)^k, so K = max{k : miss[k] >= u}.
        let u = (f64::from(rng.next_u32()) + 1.0) * (1.0 / 4_294_967_296.0);
        if self.miss[remaining] >= u {
            return None;
        }
        // miss is non-increasing with miss[0] = 1 >= u > miss[remaining]; the gap K(u) is
        // non-increasing in u, so bucket j bounds it by guide[j + 1] ..= guide[j].
        let j = ((u * GUIDE_BUCKETS as f64) as usize).min(GUIDE_BUCKETS - 1);
        let (lo, hi) = (
            self.guide[j + 1] as usize,
            (self.guide[j] as usize).min(remaining - 1),
        );
        if lo >= hi {
            return Some(hi);
        }
        Some(lo + self.miss[lo..=hi].partition_point(|&m| m >= u) - 1)
    }

    /// Mutate `genome` in place.
    pub(crate) fn apply(&self, layout: &GenomeLayout, genome: &mut [u32], rng: &mut impl Rng) {
        if self.miss.is_empty() {
            return;
        }
        let total = self.miss.len() - 1;
        let mut pos = 0usize;
        // Gene g covers loci [start, start + width) under bit-flip, [g, g + 1) under reset.
        let (mut g, mut start) = (0usize, 0usize);
        while pos < total {
            let Some(gap) = self.next_hit(total - pos, rng) else {
                break;
            };
            let locus = pos + gap;
            loop {
                let width = self.loci_of(layout.genes()[g]);
                if locus < start + width {
                    break;
                }
                start += width;
                g += 1;
            }
            let gene = layout.genes()[g];
            match (self.kind, gene) {
                (Mutation::BitFlip, Gene::Bits { .. }) => genome[g] ^= 1 << (locus - start),
                _ => genome[g] = gene.random(rng),
            }
            pos = locus + 1;
        }
    }

    #[inline]
    fn loci_of(&self, gene: Gene) -> usize {
        match (self.kind, gene) {
            (Mutation::BitFlip, Gene::Bits { width }) => width as usize,
            _ => 1,
        }
    }
}

/// Tournament winner among `size` uniform draws.
#[inline]
pub(crate) fn tournament(fitness: &[f64], size: usize, rng: &mut impl Rng) -> usize {
    let n = fitness.len() as u32;
    let mut best = rng.random_range(0..n) as usize;
    for _ in 1..size {
        let c = rng.random_range(0..n) as usize;
        if fitness[c] > fitness[best] {
            best = c;
        }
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
        return rng.random_range(0..n as u32) as usize;
    }
    let x = rng.random::<f64>() * total;
    // First index whose cumulative weight exceeds x.
    wheel.partition_point(|&c| c <= x).min(n - 1)
}

/// Recombine `a` and `b` into `c1`, `c2` (all of the layout's length).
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
                    // A binary field cut by one or both points: bit `k` is locus `start + k`.
                    let from = lo.saturating_sub(start);
                    let to = (hi - start).min(gene.loci());
                    let m = bit_range(from, to);
                    c1[g] = (x & !m) | (y & m);
                    c2[g] = (y & !m) | (x & m);
                }
            }
        }
        Crossover::Uniform => {
            // Integer genes take one coin each from a 64-bit reservoir.
            let (mut coins, mut left) = (0u64, 0u32);
            for (g, gene) in layout.genes().iter().enumerate() {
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
        _ => {
            // A single locus cannot be cut.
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
    use rand::SeedableRng;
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
                plan.apply(&layout, &mut g, &mut rng);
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
                plan.apply(&layout, &mut g, &mut rng);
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
