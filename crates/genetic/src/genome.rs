//! What a genome is: a fixed list of genes, each a fixed-width binary field or a bounded integer.
//!
//! A genome is stored as one `u32` per gene (a flat `&[u32]`), so the engine never allocates per
//! individual and a problem decodes a gene with one index. The layout says how each gene is read:
//!
//! * [`Gene::Bits`] — a `width`-bit binary field (value in `[0, 2^width)`), the paper's encodings:
//!   an edge-point index or a quantised real such as a 16-bit gain on `[0, 2]`
//!   ([`decode_quantised`]). Crossover may cut inside such a field and bit-flip mutation flips its
//!   bits one by one.
//! * [`Gene::Integer`] — an integer in `[0, count)`, e.g. a rule consequent among `n` output
//!   labels in a Pittsburgh rule base or an index into a list. Crossover treats it as one locus and
//!   mutation resets it to a uniformly drawn value.

use crate::Error;
use rand::Rng;

/// One gene of a [`GenomeLayout`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Gene {
    /// A binary field of `width` bits (1 ..= 32); its value lies in `[0, 2^width)`.
    Bits {
        /// Number of bits, 1 ..= 32.
        width: u32,
    },
    /// An integer in `[0, count)`; `count` ≥ 1.
    Integer {
        /// Number of values the gene can take, ≥ 1.
        count: u32,
    },
}

impl Gene {
    /// How many crossover points (loci) the gene holds: its bits, or 1 for an integer.
    pub fn loci(self) -> u32 {
        match self {
            Gene::Bits { width } => width,
            Gene::Integer { .. } => 1,
        }
    }

    /// The number of distinct values: `2^width` or `count`.
    pub fn cardinality(self) -> u64 {
        match self {
            Gene::Bits { width } => 1u64 << width,
            Gene::Integer { count } => u64::from(count),
        }
    }

    /// A uniformly drawn value of this gene.
    pub fn random(self, rng: &mut impl Rng) -> u32 {
        match self {
            Gene::Bits { width: 32 } => rng.next_u32(),
            Gene::Bits { width } => rng.next_u32() & ((1u32 << width) - 1),
            // `random_range(0..count)`'s exact draws, without its range checks.
            Gene::Integer { count } => crate::operators::below(rng, count),
        }
    }

    /// Whether `value` is a valid value of this gene.
    pub fn contains(self, value: u32) -> bool {
        u64::from(value) < self.cardinality()
    }

    /// The mask of the field's bits (all ones for a 32-bit field).
    pub(crate) fn mask(self) -> u32 {
        match self {
            Gene::Bits { width: 32 } => u32::MAX,
            Gene::Bits { width } => (1u32 << width) - 1,
            Gene::Integer { .. } => u32::MAX,
        }
    }
}

/// The genes of every genome in a population, in order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GenomeLayout {
    genes: Vec<Gene>,
    /// `offsets[g]` is the first locus of gene `g`; `offsets[len]` the total number of loci.
    offsets: Vec<u32>,
}

impl GenomeLayout {
    /// A layout of the given genes.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for no genes, a `Bits` width outside 1 ..= 32 or an
    /// `Integer` count of 0.
    pub fn new(genes: Vec<Gene>) -> Result<Self, Error> {
        if genes.is_empty() {
            return Err(Error::invalid("genes", "a genome needs at least one gene"));
        }
        let mut offsets = Vec::with_capacity(genes.len() + 1);
        let mut total = 0u32;
        for (i, gene) in genes.iter().enumerate() {
            match *gene {
                Gene::Bits { width } if !(1..=32).contains(&width) => {
                    return Err(Error::invalid(
                        "genes",
                        format!("gene {i}: a binary field is 1 to 32 bits wide, got {width}"),
                    ));
                }
                Gene::Integer { count: 0 } => {
                    return Err(Error::invalid(
                        "genes",
                        format!("gene {i}: an integer gene needs count >= 1"),
                    ));
                }
                _ => {}
            }
            offsets.push(total);
            total = total.saturating_add(gene.loci());
        }
        offsets.push(total);
        Ok(Self { genes, offsets })
    }

    /// `n` binary fields of `width` bits each (e.g. three 16-bit quantised gains).
    ///
    /// # Errors
    /// As [`GenomeLayout::new`].
    pub fn binary_fields(n: usize, width: u32) -> Result<Self, Error> {
        Self::new(vec![Gene::Bits { width }; n])
    }

    /// `n` integers in `[0, count)` each (e.g. three indices into an edge list, or a rule base
    /// whose consequents are labels `0 ..= count - 1`).
    ///
    /// # Errors
    /// As [`GenomeLayout::new`].
    pub fn bounded_integers(n: usize, count: u32) -> Result<Self, Error> {
        Self::new(vec![Gene::Integer { count }; n])
    }

    /// The genes.
    pub fn genes(&self) -> &[Gene] {
        &self.genes
    }

    /// Number of genes (the length of a genome slice).
    pub fn len(&self) -> usize {
        self.genes.len()
    }

    /// Always false: a layout has at least one gene. (Present for `clippy::len_without_is_empty`.)
    pub fn is_empty(&self) -> bool {
        self.genes.is_empty()
    }

    /// Total number of loci (crossover positions): bits of binary fields plus one per integer.
    pub fn loci(&self) -> u32 {
        self.offsets[self.genes.len()]
    }

    pub(crate) fn offset(&self, gene: usize) -> u32 {
        self.offsets[gene]
    }

    /// Fill `genome` with uniformly drawn values.
    pub fn randomize(&self, rng: &mut impl Rng, genome: &mut [u32]) {
        for (g, value) in self.genes.iter().zip(genome.iter_mut()) {
            *value = g.random(rng);
        }
    }

    /// Whether `genome` has the right length and every gene holds a valid value.
    pub fn is_valid(&self, genome: &[u32]) -> bool {
        genome.len() == self.genes.len()
            && self.genes.iter().zip(genome).all(|(g, &v)| g.contains(v))
    }
}

/// The real number a `width`-bit field encodes on `[lo, hi]`: `lo + value / (2^width - 1) · (hi − lo)`.
///
/// This is the usual quantised-real encoding (e.g. a 16-bit gain on `[0, 2]`): value 0 decodes to
/// `lo` and the all-ones value to `hi`, with `2^width` evenly spaced levels in between.
///
/// ```
/// use genetic::decode_quantised;
/// assert_eq!(decode_quantised(0, 16, 0.0, 2.0), 0.0);
/// assert_eq!(decode_quantised(65535, 16, 0.0, 2.0), 2.0);
/// assert!((decode_quantised(32768, 16, 0.0, 2.0) - 1.0).abs() < 1e-4);
/// ```
pub fn decode_quantised(value: u32, width: u32, lo: f64, hi: f64) -> f64 {
    let levels = ((1u64 << width.clamp(1, 32)) - 1) as f64;
    lo + f64::from(value) / levels * (hi - lo)
}

/// The `width`-bit field value closest to `x` on `[lo, hi]` (clamped): the inverse of
/// [`decode_quantised`] up to rounding.
///
/// ```
/// use genetic::{decode_quantised, encode_quantised};
/// let v = encode_quantised(0.75, 16, 0.0, 2.0);
/// assert!((decode_quantised(v, 16, 0.0, 2.0) - 0.75).abs() < 2.0 / 65535.0);
/// ```
pub fn encode_quantised(x: f64, width: u32, lo: f64, hi: f64) -> u32 {
    let levels = ((1u64 << width.clamp(1, 32)) - 1) as f64;
    if hi <= lo || x.is_nan() {
        return 0;
    }
    let t = ((x - lo) / (hi - lo)).clamp(0.0, 1.0);
    (t * levels).round() as u32
}
