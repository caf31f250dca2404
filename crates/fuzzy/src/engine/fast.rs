//! The compiled fast path for table-like engines (the paper's BIOFAM controllers and the many
//! Takagi–Sugeno engines of the same shape), chosen automatically by [`Engine::new`].
//!
//! An engine qualifies when it has one enabled rule block with `General` activation and a pivot
//! index ([`SparseIndex`]: every rule a plain conjunction of unhedged `input is term`
//! propositions), conjunction Minimum or AlgebraicProduct, every rule concluding exactly one
//! unhedged term, every output enabled with a WeightedAverage or WeightedSum defuzzifier (not
//! Tsukamoto) over Constant terms, and every input term a Triangle, Trapezoid or Rectangle with
//! finite support.
//!
//! Then each input's support endpoints are sorted into breakpoints; between two breakpoints
//! only a few terms (two for a partition of triangles) can be non-zero, and which ones is known
//! at build time. One evaluation is: a binary search per input, those few memberships, the rules
//! of the pivot buckets of those terms, and a weighted sum — no activation lists.
//!
//! One- and two-input tables with one output and at most one rule per cell (BIOFAMs such as the
//! paper's controller) go further ([`Grid`]): breakpoints also at every kink, so inside a segment
//! each candidate is one linear piece with precomputed coefficients; a bucketed lookup instead of
//! the binary search; fixed-size candidate loops with no branch on whether a rule fired.
//!
//! Two-input grids also get a four-rows-at-a-time form ([`Blocks`]): a branch-free segment
//! count, the rows' segment records transposed into lanes, and the grid kernel's operations per
//! lane — AVX2 (the `simd` module, chosen at run time) or plain code otherwise.
//!
//! [`Engine::evaluate`] keeps every piece of the state (rule degrees, fired flags, activated
//! terms, `lock_previous`): through the grid's location and memberships when every rule weight
//! is positive (a rule outside the candidate cells then has degree `+0` whichever kernel
//! computes it), else through the generic kernel. [`Engine::evaluate_many`], whose rows are
//! independent and expose only outputs, uses the grid kernel when there is one, four rows at a
//! time when it can.
//!
//! Results are bit-for-bit the general path's: memberships use the same formulas, a rule's
//! degree is the same left fold times its weight, fired rules (`fires(degree)`) are summed in
//! rule order, and outputs with no fired rule get the same default (or, through
//! [`Engine::evaluate`], previous) value. Terms outside the candidate set are provably zero
//! there: every term is zero outside its closed support, whose ends are breakpoints.

use std::sync::Arc;

use super::{Activated, CompiledBlock, Engine, InputTerm, SparseIndex, State};
use crate::formula::fires;
use crate::norm::TNorm;
use crate::term::Term;
use crate::variable::{Activation, Defuzzifier, InputVariable, WeightedKind};

// The x86-64 SIMD block kernel: the crate's one module with `unsafe` (loads and stores through
// pointers into arrays, and calling a `#[target_feature]` function after checking the CPU).
#[cfg(target_arch = "x86_64")]
#[allow(unsafe_code)]
mod simd;

/// One input term's membership function, unpacked for the kernel.
#[derive(Debug, Clone)]
enum Piece {
    /// The general path's inline triangle (finite, `left < top < right`).
    Triangle {
        left: f64,
        top: f64,
        right: f64,
        height: f64,
    },
    /// Trapezoid, Rectangle or a degenerate triangle, through [`Term::membership_at`] as the
    /// general path does.
    Other(Term),
}

impl Piece {
    #[inline(always)]
    fn membership(&self, x: f64) -> f64 {
        match *self {
            Piece::Triangle {
                left,
                top,
                right,
                height,
            } => super::triangle(x, left, top, right, height),
            Piece::Other(ref t) => t.membership_at(x),
        }
    }
}

#[derive(Debug, Clone)]
struct FastInput {
    /// Index of this input's first term in the membership array.
    offset: usize,
    lock: Option<(f64, f64)>,
    /// Sorted, distinct support endpoints of all terms.
    breakpoints: Vec<f64>,
    /// Segment `s` (x in `[breakpoints[s-1], breakpoints[s])`) may have non-zero terms
    /// `candidates[starts[s]..starts[s + 1]]`, in term order.
    starts: Vec<u32>,
    terms: Vec<u32>,
    pieces: Vec<Piece>,
}

impl FastInput {
    /// The candidate range (into `terms`/`pieces`) of the segment holding `x`.
    #[inline(always)]
    fn segment(&self, x: f64) -> (usize, usize) {
        let s = self.breakpoints.partition_point(|&b| b <= x);
        (self.starts[s] as usize, self.starts[s + 1] as usize)
    }
}

#[derive(Debug, Clone, Copy)]
struct FastOutput {
    average: bool,
    default_value: f64,
    lock: Option<(f64, f64)>,
    lock_previous: bool,
}

/// The compiled table of a qualifying engine (see the module docs).
///
/// What does not depend on the rules' conclusions is shared (`Arc`), so the variants
/// [`Engine::with_consequents`] makes copy only `term`, `value` and the grid's cell values.
#[derive(Debug, Clone)]
pub(super) struct FastPath {
    inputs: Arc<[FastInput]>,
    n_terms: usize,
    /// Pivot inputs (one or two) and the second pivot's term count.
    pivots: Arc<[usize]>,
    n2: usize,
    product: bool,
    /// Walking buckets in key order visits rules in increasing order.
    ordered: bool,
    /// Per rule: membership indices of its conjunction, weight, output, output-term value.
    members: Arc<[Vec<usize>]>,
    weight: Arc<[f64]>,
    output: Arc<[usize]>,
    term: Vec<usize>,
    value: Vec<f64>,
    /// Per output: the Constant value of each term.
    constants: Arc<[Vec<f64>]>,
    starts: Arc<[u32]>,
    bucket_rules: Arc<[u32]>,
    outputs: Arc<[FastOutput]>,
    implication: Option<TNorm>,
    /// The branch-light kernel for one- and two-input tables, when it applies.
    grid: Option<Grid>,
}

/// Per-thread scratch of the fast kernel (allocated once per chunk of rows).
#[derive(Debug)]
pub(super) struct Scratch {
    memberships: Vec<f64>,
    /// Per input: the candidate range of the current row's segment.
    segments: Vec<(usize, usize)>,
    /// Per output: weighted sum, sum of weights, whether a rule fired.
    sums: Vec<(f64, f64, bool)>,
    fired: Vec<(usize, f64)>,
}

fn piece(t: &InputTerm, term: &Term) -> Option<Piece> {
    match (t, term) {
        (
            &InputTerm::Triangle {
                left,
                top,
                right,
                height,
                ..
            },
            _,
        ) => Some(Piece::Triangle {
            left,
            top,
            right,
            height,
        }),
        (_, Term::Triangle { .. } | Term::Trapezoid { .. } | Term::Rectangle { .. }) => {
            Some(Piece::Other(term.clone()))
        }
        _ => None,
    }
}

fn compile_input(v: &InputVariable, offset: usize, input_terms: &[InputTerm]) -> Option<FastInput> {
    let mut pieces = Vec::with_capacity(v.terms.len());
    let mut breakpoints = Vec::new();
    for (t, named) in v.terms.iter().enumerate() {
        let (lo, hi) = named.term.support()?;
        if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
            return None;
        }
        breakpoints.extend([lo, hi]);
        pieces.push(piece(&input_terms[offset + t], &named.term)?);
    }
    breakpoints.sort_by(f64::total_cmp);
    breakpoints.dedup();
    let mut starts = vec![0u32];
    let (mut terms, mut candidates) = (Vec::new(), Vec::new());
    for s in 0..=breakpoints.len() {
        for (t, named) in v.terms.iter().enumerate() {
            let (lo, hi) = named.term.support()?;
            // non-zero at the segment's left end, or anywhere inside it (the open interval
            // between consecutive breakpoints lies inside or outside every support)
            let at_start = s > 0 && pieces[t].membership(breakpoints[s - 1]) != 0.0;
            let inside = s > 0 && s < breakpoints.len() && {
                let mid = 0.5 * (breakpoints[s - 1] + breakpoints[s]);
                lo < mid && mid < hi
            };
            if at_start || inside {
                terms.push(u32::try_from(t).ok()?);
                candidates.push(pieces[t].clone());
            }
        }
        starts.push(u32::try_from(terms.len()).ok()?);
    }
    Some(FastInput {
        offset,
        lock: v.lock_range.then_some((v.minimum, v.maximum)),
        breakpoints,
        starts,
        terms,
        pieces: candidates,
    })
}

impl FastPath {
    /// The fast path for `engine`, or `None` if it does not qualify.
    pub(super) fn compile(engine: &Engine) -> Option<FastPath> {
        let c = &engine.compiled;
        let [block]: &[CompiledBlock; 1] = c.blocks.as_slice().try_into().ok()?;
        let index: &SparseIndex = block.sparse.as_ref()?;
        if !block.enabled
            || block.activation != Activation::General
            || !matches!(block.conjunction, TNorm::Minimum | TNorm::AlgebraicProduct)
            || engine.inputs.iter().any(|v| !v.enabled)
        {
            return None;
        }
        let mut outputs = Vec::with_capacity(engine.outputs.len());
        for (o, v) in engine.outputs.iter().enumerate() {
            let average = match v.defuzzifier? {
                Defuzzifier::WeightedAverage(k) if k != WeightedKind::Tsukamoto => true,
                Defuzzifier::WeightedSum(k) if k != WeightedKind::Tsukamoto => false,
                _ => return None,
            };
            // all Constant terms (so the automatic kind is Takagi–Sugeno)
            c.constants[o].as_ref()?;
            if !v.enabled {
                return None;
            }
            outputs.push(FastOutput {
                average,
                default_value: v.default_value,
                lock: v.lock_range.then_some((v.minimum, v.maximum)),
                lock_previous: v.lock_previous,
            });
        }
        let mut offset = 0;
        let mut inputs = Vec::with_capacity(engine.inputs.len());
        for v in engine.inputs.iter() {
            inputs.push(compile_input(v, offset, &c.input_terms)?);
            offset += v.terms.len();
        }
        let input_of = |membership_offset: usize| {
            inputs
                .iter()
                .position(|i: &FastInput| i.offset == membership_offset)
        };
        let pivots: Vec<usize> = index
            .pivots
            .iter()
            .map(|&(off, _)| input_of(off))
            .collect::<Option<_>>()?;
        let n2 = index.pivots.get(1).map_or(1, |p| p.1);
        let rules = &c.rules[block.rules.clone()];
        let (mut output, mut term, mut value, mut weight) = (vec![], vec![], vec![], vec![]);
        for r in rules {
            let [conclusion] = r.conclusions.as_slice() else {
                return None;
            };
            if !conclusion.hedges.is_empty() {
                return None;
            }
            output.push(conclusion.output);
            term.push(conclusion.term);
            value.push(
                *c.constants[conclusion.output]
                    .as_ref()?
                    .get(conclusion.term)?,
            );
            weight.push(r.weight);
        }
        let ordered = index.rules.windows(2).all(|w| w[0] < w[1]);
        let mut path = FastPath {
            inputs: inputs.into(),
            n_terms: c.n_input_terms,
            pivots: pivots.into(),
            n2,
            product: block.conjunction == TNorm::AlgebraicProduct,
            ordered,
            members: index.members.clone().into(),
            weight: weight.into(),
            output: output.into(),
            term,
            value,
            constants: c
                .constants
                .iter()
                .map(|v| v.clone().unwrap_or_default())
                .collect(),
            starts: index.starts.clone().into(),
            bucket_rules: index.rules.clone().into(),
            outputs: outputs.into(),
            implication: block.implication,
            grid: None,
        };
        path.grid = compile_grid(engine, &path);
        Some(path)
    }

    /// The same path with rule `r` concluding term `terms[r]` of the output it concludes
    /// (indices already checked by [`Engine::with_consequents`]): only the per-rule values
    /// and the grid's cell values change.
    pub(super) fn with_consequents(&self, terms: &[usize]) -> FastPath {
        let mut path = self.clone();
        for (r, &t) in terms.iter().enumerate() {
            path.term[r] = t;
            path.value[r] = path.constants[path.output[r]][t];
        }
        if let Some(grid) = &mut path.grid {
            for (cell, &r) in grid.rule.iter().enumerate() {
                if r != u32::MAX {
                    grid.value[cell] = path.value[r as usize];
                }
            }
            if let (Some(blocks), [a, b]) = (&mut grid.blocks, &*grid.inputs) {
                blocks.set_values([a, b], grid.columns, &grid.value);
            }
        }
        path
    }

    pub(super) fn scratch(&self) -> Scratch {
        Scratch {
            memberships: vec![0.0; self.n_terms],
            segments: vec![(0, 0); self.inputs.len()],
            sums: vec![(0.0, 0.0, false); self.outputs.len()],
            fired: Vec::with_capacity(self.weight.len()),
        }
    }

    /// Finds each input's segment and writes its candidate terms' memberships into `m` (all
    /// other entries must already be zero; [`FastPath::clear`] restores that).
    #[inline(always)]
    fn fuzzify(&self, x: &[f64], m: &mut [f64], segments: &mut [(usize, usize)]) {
        for ((input, &xv), seg) in self.inputs.iter().zip(x).zip(segments) {
            let xv = clamp(xv, input.lock);
            *seg = input.segment(xv);
            for c in seg.0..seg.1 {
                m[input.offset + input.terms[c] as usize] = input.pieces[c].membership(xv);
            }
        }
    }

    #[inline(always)]
    fn clear(&self, m: &mut [f64], segments: &[(usize, usize)]) {
        for (input, seg) in self.inputs.iter().zip(segments) {
            for &t in &input.terms[seg.0..seg.1] {
                m[input.offset + t as usize] = 0.0;
            }
        }
    }

    /// Calls `visit(rule, degree)` for every rule of the candidate buckets, in rule order.
    #[inline(always)]
    fn rules(
        &self,
        m: &[f64],
        segments: &[(usize, usize)],
        fired: &mut Vec<(usize, f64)>,
        mut visit: impl FnMut(usize, f64),
    ) {
        let p0 = self.pivots[0];
        let (s0, e0) = segments[p0];
        let first = &self.inputs[p0].terms[s0..e0];
        let second: &[u32] = match self.pivots.get(1) {
            Some(&p1) => &self.inputs[p1].terms[segments[p1].0..segments[p1].1],
            None => &[0],
        };
        fired.clear();
        for &a in first {
            for &b in second {
                let key = a as usize * self.n2 + b as usize;
                let bucket =
                    &self.bucket_rules[self.starts[key] as usize..self.starts[key + 1] as usize];
                for &r in bucket {
                    let r = r as usize;
                    let ks = &self.members[r];
                    let mut v = m[ks[0]];
                    for &k in &ks[1..] {
                        v = if self.product {
                            v * m[k]
                        } else {
                            TNorm::Minimum.compute(v, m[k])
                        };
                    }
                    let d = self.weight[r] * v;
                    if self.ordered {
                        visit(r, d);
                    } else {
                        fired.push((r, d));
                    }
                }
            }
        }
        if !self.ordered {
            fired.sort_unstable_by_key(|f| f.0);
            for &(r, d) in fired.iter() {
                visit(r, d);
            }
        }
    }

    /// Rows with fresh states (what [`Engine::evaluate_many`] computes). `xs` holds no NaN.
    pub(super) fn evaluate_rows(&self, xs: &[f64], out: &mut [f64]) {
        let (ni, no) = (self.inputs.len(), self.outputs.len());
        if let (Some(grid), 1) = (&self.grid, no) {
            return grid.evaluate_rows(xs, out, ni, &self.outputs[0]);
        }
        if no == 0 || ni == 0 {
            return;
        }
        let mut scratch = self.scratch();
        for (row, y) in xs.chunks_exact(ni).zip(out.chunks_exact_mut(no)) {
            self.evaluate_fresh(row, &mut scratch, y);
        }
    }

    /// One row with a fresh state (what [`Engine::evaluate_many`] computes). `x` holds no NaN.
    #[inline]
    pub(super) fn evaluate_fresh(&self, x: &[f64], scratch: &mut Scratch, out: &mut [f64]) {
        let Scratch {
            memberships,
            segments,
            sums,
            fired,
        } = scratch;
        self.fuzzify(x, memberships, segments);
        sums.fill((0.0, 0.0, false));
        self.rules(memberships, segments, fired, |r, d| {
            if fires(d) {
                let s = &mut sums[self.output[r]];
                s.0 += d * self.value[r];
                s.1 += d;
                s.2 = true;
            }
        });
        self.clear(memberships, segments);
        for ((o, &(sum, weights, any)), y) in self.outputs.iter().zip(sums.iter()).zip(out) {
            let result = if !any {
                o.default_value
            } else if o.average {
                sum / weights
            } else {
                sum
            };
            *y = clamp(result, o.lock);
        }
    }

    /// One evaluation into `state`, with the same bookkeeping as the general path (values,
    /// memberships, rule degrees, fired flags, activated terms, previous outputs).
    pub(super) fn process(&self, x: &[f64], state: &mut State) {
        let ni = self.inputs.len();
        for (k, (input, &xv)) in self.inputs.iter().zip(x).enumerate() {
            state.values[k] = clamp(xv, input.lock);
        }
        state.memberships.fill(0.0);
        state.degrees.fill(0.0);
        state.triggered.fill(false);
        for a in &mut state.activated {
            a.clear();
        }
        match &self.grid {
            Some(grid) if grid.lean => grid.process(self, x, state),
            _ => self.process_rules(x, state),
        }
        for (k, o) in self.outputs.iter().enumerate() {
            let slot = ni + k;
            if state.values[slot].is_finite() {
                state.previous[k] = state.values[slot];
            }
            let activated = &state.activated[k];
            let result = if activated.is_empty() {
                if o.lock_previous && !state.previous[k].is_nan() {
                    state.previous[k]
                } else {
                    o.default_value
                }
            } else {
                let (mut sum, mut weights) = (0.0, 0.0);
                for a in activated {
                    // the same value table the general path reads
                    sum += a.degree * self.constants[k][a.term];
                    weights += a.degree;
                }
                if o.average {
                    sum / weights
                } else {
                    sum
                }
            };
            state.values[slot] = clamp(result, o.lock);
        }
    }

    /// Memberships, rule degrees, fired flags and activated terms by the generic kernel.
    fn process_rules(&self, x: &[f64], state: &mut State) {
        let mut segments = std::mem::take(&mut state.segments);
        segments.resize(self.inputs.len(), (0, 0));
        self.fuzzify(x, &mut state.memberships, &mut segments);
        let mut fired = std::mem::take(&mut state.fired);
        let State {
            memberships,
            degrees,
            triggered,
            activated,
            ..
        } = state;
        self.rules(memberships, &segments, &mut fired, |r, d| {
            degrees[r] = d;
            if fires(d) {
                triggered[r] = true;
                activated[self.output[r]].push(Activated {
                    term: self.term[r],
                    degree: d,
                    implication: self.implication,
                });
            }
        });
        state.fired = fired;
        state.segments = segments;
    }
}

/// Up to this many breakpoints, [`GridInput::locate`] counts instead of looking up.
const FEW_BREAKPOINTS: usize = 32;

/// Most candidate terms per segment the grid kernel handles (a partition needs two).
const GRID_CANDIDATES: usize = 4;

/// One candidate term of a grid segment: inside the segment its membership is the linear piece
/// `(height × (sign × x + offset)) / denominator` (the general formula, rearranged exactly:
/// `x − l` is `x + (−l)`, `r − x` is `(−x) + r`), and at the segment's first point it is
/// `at_start` (the general path's value there, e.g. `height` at a triangle's peak).
#[derive(Debug, Clone, Copy)]
struct GridCandidate {
    term: u32,
    height: f64,
    sign: f64,
    offset: f64,
    denominator: f64,
    at_start: f64,
}

/// One input of the grid kernel: breakpoints include every kink (triangle peaks, trapezoid
/// shoulders), so each candidate is a single linear piece inside a segment.
#[derive(Debug, Clone)]
struct GridInput {
    lock: Option<(f64, f64)>,
    breakpoints: Vec<f64>,
    /// `candidates[s * W..(s + 1) * W]` (`W = GRID_CANDIDATES`), in term order, padded with
    /// zero candidates of the padding term.
    candidates: Vec<GridCandidate>,
    /// Segments with more than two candidates (near-coincident breakpoints, overlaps of three).
    wide: Vec<bool>,
    first: f64,
    last: f64,
    /// A uniform lookup over `[first, last]`: bucket `j` starts at segment `lookup[j]`, and
    /// `buckets / (last − first)` maps x to its bucket; a short scan makes the result exact.
    lookup: Vec<u32>,
    inverse_width: f64,
}

impl GridInput {
    /// The clamped input and its segment (the number of breakpoints `<= x`).
    #[inline(always)]
    fn locate(&self, x: f64) -> (f64, usize) {
        let x = clamp(x, self.lock);
        let b = &self.breakpoints;
        if b.len() <= FEW_BREAKPOINTS {
            // a count with no early exit vectorises and never mispredicts, where the scans
            // below stop after a data-dependent number of steps
            return (x, b.iter().map(|&v| usize::from(v <= x)).sum());
        }
        // truncation (casts saturate, so ±∞ land in the end buckets); the scans below correct
        // any rounding, so the guess only has to be close
        let j = (((x - self.first) * self.inverse_width) as isize)
            .clamp(0, self.lookup.len() as isize - 1) as usize;
        let mut s = self.lookup[j] as usize;
        while s < b.len() && b[s] <= x {
            s += 1;
        }
        while s > 0 && b[s - 1] > x {
            s -= 1;
        }
        (x, s)
    }

    #[inline(always)]
    fn fuzzify<const W: usize>(&self, x: f64, s: usize, terms: &mut [usize; W], mu: &mut [f64; W]) {
        let start = if s == 0 {
            f64::NAN
        } else {
            self.breakpoints[s - 1]
        };
        let on_start = x == start;
        // only zero candidates live outside [first, last]; keep x finite for them (0 × ∞)
        let xf = x.clamp(self.first, self.last);
        let cands = &self.candidates[s * GRID_CANDIDATES..s * GRID_CANDIDATES + W];
        for ((c, t), m) in cands.iter().zip(terms.iter_mut()).zip(mu.iter_mut()) {
            *t = c.term as usize;
            let inside = (c.height * (c.sign * xf + c.offset)) / c.denominator;
            *m = if on_start { c.at_start } else { inside };
        }
    }
}

fn grid_input(v: &InputVariable, offset: usize, input_terms: &[InputTerm]) -> Option<GridInput> {
    let n = v.terms.len();
    let mut pieces = Vec::with_capacity(n);
    let mut breakpoints = Vec::new();
    for (t, named) in v.terms.iter().enumerate() {
        match named.term {
            Term::Triangle {
                left, top, right, ..
            } => breakpoints.extend([left, top, right]),
            Term::Trapezoid { a, b, c, d, .. } => breakpoints.extend([a, b, c, d]),
            Term::Rectangle { start, end, .. } => breakpoints.extend([start, end]),
            _ => return None,
        }
        pieces.push(piece(&input_terms[offset + t], &named.term)?);
    }
    if breakpoints.iter().any(|b| !b.is_finite()) || breakpoints.is_empty() {
        return None;
    }
    breakpoints.sort_by(f64::total_cmp);
    breakpoints.dedup();
    let mut segments: Vec<Vec<GridCandidate>> = Vec::with_capacity(breakpoints.len() + 1);
    for s in 0..=breakpoints.len() {
        let mut cands = Vec::new();
        for (t, named) in v.terms.iter().enumerate() {
            let start = if s == 0 { f64::NAN } else { breakpoints[s - 1] };
            let at_start = if s == 0 {
                0.0
            } else {
                pieces[t].membership(start)
            };
            let zero = GridCandidate {
                term: u32::try_from(t).ok()?,
                height: 0.0,
                sign: 0.0,
                offset: 0.0,
                denominator: 1.0,
                at_start,
            };
            let interior = s > 0 && s < breakpoints.len();
            let mid = if interior {
                0.5 * (breakpoints[s - 1] + breakpoints[s])
            } else {
                f64::NAN
            };
            // the linear piece the general formula takes strictly inside the segment
            let linear = |height: f64, sign: f64, offset: f64, denominator: f64| GridCandidate {
                height,
                sign,
                offset,
                denominator,
                ..zero
            };
            let c = match named.term {
                Term::Triangle {
                    left,
                    top,
                    right,
                    height,
                } if interior && left < mid && mid < right => {
                    if mid < top {
                        linear(height, 1.0, -left, top - left)
                    } else {
                        linear(height, -1.0, right, right - top)
                    }
                }
                Term::Trapezoid { a, b, c, d, height } if interior && a < mid && mid < d => {
                    if mid < b {
                        linear(height, 1.0, -a, b - a)
                    } else if mid <= c {
                        linear(height, 0.0, 1.0, 1.0)
                    } else {
                        linear(height, -1.0, d, d - c)
                    }
                }
                Term::Rectangle { start, end, height } if interior && start < mid && mid < end => {
                    linear(height, 0.0, 1.0, 1.0)
                }
                _ if at_start != 0.0 => zero,
                _ => continue,
            };
            cands.push(c);
        }
        segments.push(cands);
    }
    let width = GRID_CANDIDATES;
    if segments.iter().any(|c| c.len() > width) {
        return None;
    }
    let wide = segments.iter().map(|c| c.len() > 2).collect();
    let pad = GridCandidate {
        term: u32::try_from(n).ok()?,
        height: 0.0,
        sign: 0.0,
        offset: 0.0,
        denominator: 1.0,
        at_start: 0.0,
    };
    let mut candidates = Vec::with_capacity(segments.len() * width);
    for seg in segments {
        let k = seg.len();
        candidates.extend(seg);
        candidates.extend(std::iter::repeat_n(pad, width - k));
    }
    let (first, last) = (breakpoints[0], breakpoints[breakpoints.len() - 1]);
    let buckets = (4 * breakpoints.len()).max(16);
    let inverse_width = if last > first {
        buckets as f64 / (last - first)
    } else {
        0.0
    };
    let lookup = (0..buckets)
        .map(|j| {
            let lo = first + j as f64 * (last - first) / buckets as f64;
            u32::try_from(breakpoints.partition_point(|&b| b <= lo)).ok()
        })
        .collect::<Option<Vec<u32>>>()?;
    Some(GridInput {
        lock: v.lock_range.then_some((v.minimum, v.maximum)),
        first,
        last,
        breakpoints,
        candidates,
        wide,
        lookup,
        inverse_width,
    })
}

/// The kernel for one- and two-input rule tables with one output (the paper's BIOFAM): every
/// rule names one term of each input, at most one rule per cell, rules in cell order.
#[derive(Debug, Clone)]
struct Grid {
    inputs: Arc<[GridInput]>,
    /// Input `k` of the engine is `inputs[order[k]]`: cells are keyed `(first, second)`.
    columns: usize,
    /// Per cell `(first term) × columns + (second term)`: the rule's weight (0 for no rule)
    /// and its output value; the padding term of each input has an empty row/column.
    weight: Arc<[f64]>,
    value: Vec<f64>,
    product: bool,
    /// Engine input index of the first and second grid input.
    pivot: [usize; 2],
    /// The tables of the four-rows-at-a-time kernel (two-input grids whose tables are small).
    blocks: Option<Blocks>,
    /// Per cell: its rule's index, `u32::MAX` for none.
    rule: Arc<[u32]>,
    /// Per grid input: its first membership index and its number of terms (the padding
    /// candidate's term).
    terms: [(usize, usize); 2],
    /// Every weight is positive, so a rule outside the candidate cells has degree `+0`
    /// whichever kernel computes it: [`Engine::evaluate`] can use this kernel too.
    lean: bool,
}

impl Grid {
    /// Evaluates whole rows (`ni` values each, one output each).
    fn evaluate_rows(&self, xs: &[f64], out: &mut [f64], ni: usize, o: &FastOutput) {
        if let (Some(blocks), 2) = (&self.blocks, ni) {
            return self.evaluate_blocks(blocks, BlockKernel::best(), xs, out, o);
        }
        if self.inputs.len() == 2 {
            for (x, y) in xs.chunks_exact(ni).zip(out.iter_mut()) {
                *y = self.evaluate::<true>(x, o);
            }
        } else {
            for (x, y) in xs.chunks_exact(ni).zip(out.iter_mut()) {
                *y = self.evaluate::<false>(x, o);
            }
        }
    }

    /// One row: two candidates per input in almost every segment (a partition), all
    /// `GRID_CANDIDATES` in the rare wide ones.
    #[inline(always)]
    fn evaluate<const TWO: bool>(&self, x: &[f64], o: &FastOutput) -> f64 {
        let (x0, s0) = self.inputs[0].locate(x[self.pivot[0]]);
        let (x1, s1) = if TWO {
            self.inputs[1].locate(x[self.pivot[1]])
        } else {
            (0.0, 0)
        };
        let wide = self.inputs[0].wide[s0] || (TWO && self.inputs[1].wide[s1]);
        let result = match (wide, TWO) {
            (false, true) => self.cells::<2, 2>(x0, s0, x1, s1),
            (true, true) => self.cells::<GRID_CANDIDATES, GRID_CANDIDATES>(x0, s0, x1, s1),
            (false, false) => self.cells::<2, 0>(x0, s0, x1, s1),
            (true, false) => self.cells::<GRID_CANDIDATES, 0>(x0, s0, x1, s1),
        };
        let result = match result {
            None => o.default_value,
            Some((sum, weights)) if o.average => sum / weights,
            Some((sum, _)) => sum,
        };
        clamp(result, o.lock)
    }

    /// The `W0 × W1` candidate cells (`W1 = 0`: one input): `(Σ d·z, Σ d)` over fired rules,
    /// `None` if none fired.
    #[inline(always)]
    fn cells<const W0: usize, const W1: usize>(
        &self,
        x0: f64,
        s0: usize,
        x1: f64,
        s1: usize,
    ) -> Option<(f64, f64)> {
        let mut t0 = [0usize; W0];
        let mut m0 = [0.0; W0];
        let mut t1 = [0usize; W1];
        let mut m1 = [0.0; W1];
        self.inputs[0].fuzzify(x0, s0, &mut t0, &mut m0);
        if W1 > 0 {
            self.inputs[1].fuzzify(x1, s1, &mut t1, &mut m1);
        }
        let (mut sum, mut weights, mut any) = (0.0, 0.0, false);
        let mut cell = |cell: usize, v: f64| {
            let d = self.weight[cell] * v;
            // adding +0.0 leaves a sum that starts at +0.0 unchanged, so this select is
            // the general path's `if fired { sum += … }` without a branch; `fires(d)` is
            // a compare for every d (NaN included), so it stays branch-free
            let fired = fires(d);
            sum += if fired { d * self.value[cell] } else { 0.0 };
            weights += if fired { d } else { 0.0 };
            any |= fired;
        };
        for i in 0..W0 {
            if W1 == 0 {
                cell(t0[i] * self.columns, m0[i]);
            }
            for j in 0..W1 {
                let v = if self.product {
                    m0[i] * m1[j]
                } else {
                    TNorm::Minimum.compute(m0[i], m1[j])
                };
                cell(t0[i] * self.columns + t1[j], v);
            }
        }
        any.then_some((sum, weights))
    }
}

impl Grid {
    /// [`FastPath::process_rules`] for a grid: the located segments' candidate memberships,
    /// and the rules of their cells in rule order (cells in key order are rules in order).
    fn process(&self, path: &FastPath, x: &[f64], state: &mut State) {
        let (x0, s0) = self.inputs[0].locate(x[self.pivot[0]]);
        if self.inputs.len() == 2 {
            let (x1, s1) = self.inputs[1].locate(x[self.pivot[1]]);
            if self.inputs[0].wide[s0] || self.inputs[1].wide[s1] {
                self.process_cells::<GRID_CANDIDATES, GRID_CANDIDATES>(
                    path,
                    [x0, x1],
                    [s0, s1],
                    state,
                )
            } else {
                self.process_cells::<2, 2>(path, [x0, x1], [s0, s1], state)
            }
        } else if self.inputs[0].wide[s0] {
            self.process_cells::<GRID_CANDIDATES, 0>(path, [x0, 0.0], [s0, 0], state)
        } else {
            self.process_cells::<2, 0>(path, [x0, 0.0], [s0, 0], state)
        }
    }

    /// The `W0 × W1` candidate cells (`W1 = 0`: one input), as [`Grid::cells`] computes them.
    #[inline(always)]
    fn process_cells<const W0: usize, const W1: usize>(
        &self,
        path: &FastPath,
        x: [f64; 2],
        s: [usize; 2],
        state: &mut State,
    ) {
        let (mut t0, mut m0) = ([0; W0], [0.0; W0]);
        let (mut t1, mut m1) = ([0; W1], [0.0; W1]);
        self.inputs[0].fuzzify(x[0], s[0], &mut t0, &mut m0);
        if W1 > 0 {
            self.inputs[1].fuzzify(x[1], s[1], &mut t1, &mut m1);
        }
        let State {
            memberships,
            degrees,
            triggered,
            activated,
            ..
        } = state;
        let ((o0, n0), (o1, n1)) = (self.terms[0], self.terms[1]);
        for (&t, &m) in t0.iter().zip(&m0) {
            if t < n0 {
                memberships[o0 + t] = m;
            }
        }
        for (&t, &m) in t1.iter().zip(&m1) {
            if t < n1 {
                memberships[o1 + t] = m;
            }
        }
        let mut rule = |cell: usize, v: f64| {
            let Some(&r) = self.rule.get(cell).filter(|&&r| r != u32::MAX) else {
                return;
            };
            let r = r as usize;
            let d = path.weight[r] * v;
            degrees[r] = d;
            if fires(d) {
                triggered[r] = true;
                activated[0].push(Activated {
                    term: path.term[r],
                    degree: d,
                    implication: path.implication,
                });
            }
        };
        for i in 0..W0 {
            if W1 == 0 {
                rule(t0[i] * self.columns, m0[i]);
            }
            for j in 0..W1 {
                let v = if self.product {
                    m0[i] * m1[j]
                } else {
                    TNorm::Minimum.compute(m0[i], m1[j])
                };
                rule(t0[i] * self.columns + t1[j], v);
            }
        }
    }
}

/// Rows per step of the block kernels.
const LANES: usize = 4;

/// A segment's record for the block kernels, as pairs (so four records transpose into lanes
/// with 128-bit loads): `[start, wide]` (`wide` is −1 for segments with more than two
/// candidates, 0 otherwise), then `at_start`, `height`, `sign`, `offset`, `denominator` of the
/// segment's first two candidates ([`GridCandidate`]). Denominators are positive, except in a
/// wide segment, where they are −1 (the SIMD kernel tests their sign, not `wide`). Here
/// "wide" also covers a one-double segment whose single point needs `at_start`
/// ([`Blocks::start_check`]): both send a step to the scalar kernel.
type Record = [[f64; 2]; 6];

/// Per pair of segments: the rule weights of cells (0, 0), (0, 1), (1, 0), (1, 1) of their
/// candidates, then the cells' output values (weight 0: no rule).
type Cells = [[f64; 2]; 4];

#[derive(Debug, Clone)]
struct BlockInput {
    lock: Option<(f64, f64)>,
    /// Breakpoints at or below the lock's minimum: every clamped input is at or above them.
    base: usize,
    /// The breakpoints an input must be compared with (those above the lock's maximum are
    /// never reached either); the segment is `base` plus how many of them are `<= x`.
    compare: Vec<f64>,
    first: f64,
    last: f64,
    records: Vec<Record>,
    /// Whether some segment's first point needs its `at_start` (see [`Blocks::start_check`]).
    start_check: bool,
}

/// The four-rows-at-a-time form of a two-input [`Grid`]: the same candidates and cells, laid
/// out so one step needs no data-dependent branch (a branch-free segment count instead of the
/// lookup and scans), and the same IEEE operations in every lane as [`Grid::cells`] does for
/// one row, so results are bit-identical. A step whose rows touch a wide segment (only ever a
/// breakpoint or a few ulps around one) is redone row by row by the scalar kernel.
#[derive(Debug, Clone)]
struct Blocks {
    inputs: Arc<[BlockInput; 2]>,
    /// Segments of the second input (`cells` is keyed `s0 × segments1 + s1`).
    segments1: usize,
    cells: Vec<Cells>,
    product: bool,
    /// Column of a row holding grid input 0 and 1.
    pivot: [usize; 2],
    /// Every candidate that can be non-zero has height 1, so `height × y` is `y` and the
    /// SIMD kernel skips it (pad and zero candidates compute `+0` either way).
    unit_height: bool,
    /// Every cell of two real terms holds a rule of weight 1 (a full table, unit weights), so
    /// `weight × degree` is `degree`; the other cells involve a padding candidate, whose
    /// membership is exactly `+0`, so their degree is `+0` and they do not fire either way.
    unit_weight: bool,
    /// Some segment's first point has a candidate whose linear piece there is not its
    /// `at_start` to the bit (a peak of height below 1, a rectangle's edge…), so the SIMD
    /// kernel must test each lane for that point; when no segment has one, the piece alone
    /// gives the scalar kernel's value everywhere.
    start_check: bool,
}

/// Largest segment count the block kernel compares an input with, and largest segment-pair
/// table (64 bytes a pair), beyond which the scalar kernel's lookup is the better deal.
const MAX_COMPARE: usize = 64;
const MAX_PAIRS: usize = 1 << 14;

impl BlockInput {
    fn new(g: &GridInput) -> Option<BlockInput> {
        let b = &g.breakpoints;
        let (base, compare) = match g.lock {
            Some((lo, hi)) if lo <= hi => (
                b.iter().filter(|&&v| v <= lo).count(),
                b.iter().copied().filter(|&v| lo < v && v <= hi).collect(),
            ),
            _ => (0, b.clone()),
        };
        let compare: Vec<f64> = compare;
        if compare.len() > MAX_COMPARE {
            return None;
        }
        let mut start_check = false;
        let mut records = Vec::with_capacity(b.len() + 1);
        for s in 0..=b.len() {
            let c = &g.candidates[s * GRID_CANDIDATES..s * GRID_CANDIDATES + 2];
            let start = if s == 0 { f64::NAN } else { b[s - 1] };
            // the linear piece at the segment's first point, computed as the kernels do
            // (`x' = start` there); where it is `at_start` to the bit, the kernels need not
            // test for that point
            let check = s > 0
                && c.iter().all(|c| c.denominator > 0.0)
                && c.iter().any(|c| {
                    let inside = (c.height * (c.sign * start + c.offset)) / c.denominator;
                    inside.to_bits() != c.at_start.to_bits()
                });
            // a segment whose only double is its first point (between breakpoints one ulp
            // apart) goes to the scalar kernel rather than costing every step the test
            let point = s > 0 && s < b.len() && start.next_up() >= b[s];
            let (wide, denominators) = if g.wide[s] || (check && point) {
                (-1.0, [-1.0; 2])
            } else {
                // a positive denominator everywhere else is what makes the sign test sound
                if !c.iter().all(|c| c.denominator > 0.0) {
                    return None;
                }
                start_check |= check;
                (0.0, [c[0].denominator, c[1].denominator])
            };
            records.push([
                [start, wide],
                [c[0].at_start, c[1].at_start],
                [c[0].height, c[1].height],
                [c[0].sign, c[1].sign],
                [c[0].offset, c[1].offset],
                denominators,
            ]);
        }
        Some(BlockInput {
            lock: g.lock,
            base,
            compare,
            first: g.first,
            last: g.last,
            records,
            start_check,
        })
    }

    /// The segment of each lane's (clamped) input, as the scalar kernel's `locate` finds it.
    #[inline(always)]
    fn segments(&self, x: [f64; LANES]) -> [usize; LANES] {
        let mut s = [self.base; LANES];
        for &b in &self.compare {
            for (s, &x) in s.iter_mut().zip(&x) {
                *s += usize::from(b <= x);
            }
        }
        s
    }

    /// The first two candidates' memberships in each lane, as [`GridInput::fuzzify`].
    #[inline(always)]
    fn memberships(&self, x: [f64; LANES], r: [&Record; LANES]) -> [[f64; LANES]; 2] {
        let mut m = [[0.0; LANES]; 2];
        for (c, m) in m.iter_mut().enumerate() {
            for l in 0..LANES {
                let xf = x[l].clamp(self.first, self.last);
                let inside = (r[l][2][c] * (r[l][3][c] * xf + r[l][4][c])) / r[l][5][c];
                m[l] = if x[l] == r[l][0][0] {
                    r[l][1][c]
                } else {
                    inside
                };
            }
        }
        m
    }
}

impl Blocks {
    fn new(
        inputs: [&GridInput; 2],
        columns: usize,
        weight: &[f64],
        value: &[f64],
        product: bool,
        pivot: [usize; 2],
    ) -> Option<Blocks> {
        let [a, b] = inputs;
        let (n0, n1) = (a.breakpoints.len() + 1, b.breakpoints.len() + 1);
        if n0.checked_mul(n1)? > MAX_PAIRS || pivot[0] > 1 || pivot[1] > 1 {
            return None;
        }
        let terms = |g: &GridInput, s: usize| {
            let c = &g.candidates[s * GRID_CANDIDATES..];
            [c[0].term as usize, c[1].term as usize]
        };
        let mut cells = Vec::with_capacity(n0 * n1);
        for s0 in 0..n0 {
            for s1 in 0..n1 {
                let (t0, t1) = (terms(a, s0), terms(b, s1));
                let cell = |i: usize, j: usize| t0[i] * columns + t1[j];
                let (w, v) = (|i, j| weight[cell(i, j)], |i, j| value[cell(i, j)]);
                cells.push([
                    [w(0, 0), w(0, 1)],
                    [w(1, 0), w(1, 1)],
                    [v(0, 0), v(0, 1)],
                    [v(1, 0), v(1, 1)],
                ]);
            }
        }
        let unit_height = [a, b].iter().all(|g| {
            g.candidates
                .iter()
                .all(|c| c.height == 1.0 || (c.sign == 0.0 && c.offset == 0.0))
        });
        let rows = weight.len() / columns.max(1);
        let unit_weight = (0..rows.saturating_sub(1))
            .all(|i| (0..columns - 1).all(|j| weight[i * columns + j] == 1.0));
        let inputs = [BlockInput::new(a)?, BlockInput::new(b)?];
        let start_check = inputs.iter().any(|i| i.start_check);
        Some(Blocks {
            inputs: Arc::new(inputs),
            segments1: n1,
            cells,
            product,
            pivot,
            unit_height,
            unit_weight,
            start_check,
        })
    }

    /// Rewrites the cells' output values from the grid's per-cell `value` (new consequents;
    /// the segments, weights and candidates are unchanged), as [`Blocks::new`] lays them out.
    fn set_values(&mut self, inputs: [&GridInput; 2], columns: usize, value: &[f64]) {
        let [a, b] = inputs;
        let terms = |g: &GridInput, s: usize| {
            let c = &g.candidates[s * GRID_CANDIDATES..];
            [c[0].term as usize, c[1].term as usize]
        };
        let n1 = self.segments1;
        for (k, cells) in self.cells.iter_mut().enumerate() {
            let (t0, t1) = (terms(a, k / n1), terms(b, k % n1));
            let v = |i: usize, j: usize| value[t0[i] * columns + t1[j]];
            cells[2] = [v(0, 0), v(0, 1)];
            cells[3] = [v(1, 0), v(1, 1)];
        }
    }

    /// The records of each lane's segments and their cells, `None` if a lane's segment is wide.
    #[inline(always)]
    fn lookup(&self, s: [[usize; LANES]; 2]) -> Option<[[&Record; LANES]; 2]> {
        let records = [0, 1].map(|k| s[k].map(|s| &self.inputs[k].records[s]));
        let wide = records.iter().flatten().any(|r| r[0][1] != 0.0);
        (!wide).then_some(records)
    }

    #[inline(always)]
    fn cells(&self, s: [[usize; LANES]; 2]) -> [&Cells; LANES] {
        std::array::from_fn(|l| &self.cells[s[0][l] * self.segments1 + s[1][l]])
    }

    /// Four rows, plain code; `false` (nothing written) if one of them needs the scalar kernel.
    #[inline(always)]
    fn step_portable(
        &self,
        rows: &[[f64; 2]; LANES],
        o: &FastOutput,
        y: &mut [f64; LANES],
    ) -> bool {
        let x: [[f64; LANES]; 2] =
            [0, 1].map(|k| rows.map(|r| clamp(r[self.pivot[k]], self.inputs[k].lock)));
        let s = [self.inputs[0].segments(x[0]), self.inputs[1].segments(x[1])];
        let Some([r0, r1]) = self.lookup(s) else {
            return false;
        };
        let m0 = self.inputs[0].memberships(x[0], r0);
        let m1 = self.inputs[1].memberships(x[1], r1);
        let cells = self.cells(s);
        for l in 0..LANES {
            let (mut sum, mut weights, mut any) = (0.0, 0.0, false);
            for (i, j) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
                let v = if self.product {
                    m0[i][l] * m1[j][l]
                } else {
                    TNorm::Minimum.compute(m0[i][l], m1[j][l])
                };
                // as in `Grid::cells`
                let d = cells[l][i][j] * v;
                let fired = fires(d);
                sum += if fired { d * cells[l][2 + i][j] } else { 0.0 };
                weights += if fired { d } else { 0.0 };
                any |= fired;
            }
            y[l] = finish(any.then_some((sum, weights)), o);
        }
        true
    }
}

/// The output of one row from its `(Σ d·z, Σ d)` (`None`: no rule fired).
#[inline(always)]
fn finish(result: Option<(f64, f64)>, o: &FastOutput) -> f64 {
    let result = match result {
        None => o.default_value,
        Some((sum, weights)) if o.average => sum / weights,
        Some((sum, _)) => sum,
    };
    clamp(result, o.lock)
}

/// Which implementation of the block kernel runs (all give the same bits).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum BlockKernel {
    Portable,
    #[cfg(target_arch = "x86_64")]
    Avx2,
}

impl BlockKernel {
    fn best() -> BlockKernel {
        #[cfg(target_arch = "x86_64")]
        if simd::avx2_available() {
            return BlockKernel::Avx2;
        }
        BlockKernel::Portable
    }
}

impl Grid {
    /// Two-input rows four at a time; the remainder and any step touching a wide segment row
    /// by row through [`Grid::evaluate`].
    fn evaluate_blocks(
        &self,
        blocks: &Blocks,
        kernel: BlockKernel,
        xs: &[f64],
        out: &mut [f64],
        o: &FastOutput,
    ) {
        let (rows, _) = xs.as_chunks::<2>();
        let whole = rows.len() / LANES * LANES;
        let (steps, _) = rows[..whole].as_chunks::<LANES>();
        let (ys, _) = out[..whole].as_chunks_mut::<LANES>();
        let scalar = |r: &[[f64; 2]; LANES], y: &mut [f64; LANES]| {
            for (r, y) in r.iter().zip(y) {
                *y = self.evaluate::<true>(r, o);
            }
        };
        match kernel {
            BlockKernel::Portable => {
                for (r, y) in steps.iter().zip(ys) {
                    if !blocks.step_portable(r, o, y) {
                        scalar(r, y);
                    }
                }
            }
            #[cfg(target_arch = "x86_64")]
            BlockKernel::Avx2 => simd::steps_avx2(blocks, steps, ys, o, scalar),
        }
        for (r, y) in rows[whole..].iter().zip(&mut out[whole..]) {
            *y = self.evaluate::<true>(r, o);
        }
    }
}

fn compile_grid(engine: &Engine, path: &FastPath) -> Option<Grid> {
    if path.outputs.len() != 1 || !path.ordered || !(1..=2).contains(&engine.inputs.len()) {
        return None;
    }
    if path.pivots.len() != engine.inputs.len() {
        return None;
    }
    let mut offset = 0;
    let mut offsets = Vec::new();
    let mut inputs = Vec::new();
    for v in engine.inputs.iter() {
        offsets.push(offset);
        inputs.push(grid_input(v, offset, &engine.compiled.input_terms)?);
        offset += v.terms.len();
    }
    let pivot = [
        path.pivots[0],
        *path.pivots.get(1).unwrap_or(&path.pivots[0]),
    ];
    let inputs: Vec<GridInput> = path.pivots.iter().map(|&p| inputs[p].clone()).collect();
    let rows = engine.inputs[pivot[0]].terms.len() + 1;
    let columns = if path.pivots.len() == 2 {
        engine.inputs[pivot[1]].terms.len() + 1
    } else {
        1
    };
    let mut weight = vec![0.0; rows * columns];
    let mut value = vec![0.0; rows * columns];
    let mut rule = vec![u32::MAX; rows * columns];
    for (r, ks) in path.members.iter().enumerate() {
        if ks.len() != path.pivots.len() {
            return None;
        }
        let term_of = |p: usize| {
            let input = path.pivots[p];
            let lo = offsets[input];
            let n = engine.inputs[input].terms.len();
            ks.iter().find(|&&k| k >= lo && k < lo + n).map(|&k| k - lo)
        };
        let a = term_of(0)?;
        let b = if path.pivots.len() == 2 {
            term_of(1)?
        } else {
            0
        };
        let cell = a * columns + b;
        if weight[cell] != 0.0 || !path.weight[r].is_finite() || path.weight[r] == 0.0 {
            return None;
        }
        weight[cell] = path.weight[r];
        value[cell] = path.value[r];
        rule[cell] = u32::try_from(r).ok()?;
    }
    let blocks = match inputs.as_slice() {
        [a, b] => Blocks::new([a, b], columns, &weight, &value, path.product, pivot),
        _ => None,
    };
    let terms = [0, 1].map(|k| {
        let p = pivot[k];
        (offsets[p], engine.inputs[p].terms.len())
    });
    Some(Grid {
        inputs: inputs.into(),
        columns,
        lean: path.weight.iter().all(|&w| w > 0.0),
        weight: weight.into(),
        value,
        product: path.product,
        pivot,
        blocks,
        rule: rule.into(),
        terms,
    })
}

#[inline(always)]
fn clamp(x: f64, lock: Option<(f64, f64)>) -> f64 {
    match lock {
        Some((lo, hi)) => super::bound(x, lo, hi),
        None => x,
    }
}

#[cfg(test)]
mod tests {
    use crate::examples::{mamdani_5x5x5, paper_servo_controller};
    use crate::variable::{InputVariable, OutputVariable, RuleBlock};
    use crate::{Defuzzifier, Engine, TNorm, Term, WeightedKind};

    /// splitmix64: a fixed, dependency-free stream of test inputs.
    fn stream(seed: u64) -> impl FnMut() -> f64 {
        let mut s = seed;
        move || {
            s = s.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = s;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// Inputs over each range widened by a quarter on both sides, plus every support endpoint
    /// and peak of every term (exactly-on-breakpoint inputs), in every combination's place.
    fn rows(e: &Engine, n: usize, seed: u64) -> Vec<f64> {
        let mut u = stream(seed);
        let special: Vec<Vec<f64>> = e
            .inputs()
            .iter()
            .map(|v| {
                let mut xs = vec![
                    v.minimum,
                    v.maximum,
                    0.0,
                    -1e300,
                    1e300,
                    f64::INFINITY,
                    -f64::INFINITY,
                ];
                for t in &v.terms {
                    if let Some((lo, hi)) = t.term.support() {
                        xs.extend([lo, hi]);
                    }
                    xs.push(t.term.center());
                }
                xs
            })
            .collect();
        let mut out = Vec::new();
        for _ in 0..n {
            for (k, v) in e.inputs().iter().enumerate() {
                let x = if u() < 0.3 {
                    special[k][(u() * special[k].len() as f64) as usize]
                } else {
                    let w = v.maximum - v.minimum;
                    v.minimum - 0.25 * w + 1.5 * w * u()
                };
                out.push(x);
            }
        }
        out
    }

    fn general_engine(e: &Engine) -> Engine {
        let mut g = e.clone();
        g.fast = None;
        g
    }

    fn same(a: f64, b: f64) -> bool {
        a == b || (a.is_nan() && b.is_nan()) || (a - b).abs() <= 1e-12 * a.abs().max(b.abs())
    }

    /// The fast path, single and batched, against the general path: outputs, rule degrees,
    /// fired flags, memberships and activated terms, with state carried row to row.
    fn check(e: &Engine, n: usize, seed: u64) {
        assert!(e.fast.is_some(), "{} should qualify", e.name());
        let g = general_engine(e);
        let d = e.inputs().len();
        let no = e.outputs().len();
        let xs = rows(e, n, seed);
        let (mut sf, mut sg) = (e.state(), g.state());
        for row in xs.chunks(d) {
            let a = e.evaluate(row, &mut sf).unwrap();
            let (ao, ad, at) = (
                a.outputs.to_vec(),
                a.rule_activations.to_vec(),
                a.triggered.to_vec(),
            );
            let b = g.evaluate(row, &mut sg).unwrap();
            for (x, y) in ao.iter().zip(b.outputs) {
                assert!(same(*x, *y), "{}: {row:?}: {x} vs {y}", e.name());
            }
            assert_eq!(ad, b.rule_activations, "{row:?}");
            assert_eq!(at, b.triggered, "{row:?}");
            assert_eq!(sf.memberships(), sg.memberships(), "{row:?}");
            for o in 0..no {
                assert_eq!(sf.activated(o), sg.activated(o), "{row:?}");
            }
        }
        // batches: small (sequential) and large (chunked in parallel)
        for rows in [7, n] {
            let xs = &xs[..rows * d];
            let mut fast = vec![0.0; rows * no];
            let mut slow = vec![0.0; rows * no];
            e.evaluate_many(xs, &mut fast).unwrap();
            g.evaluate_many(xs, &mut slow).unwrap();
            for (k, (x, y)) in fast.iter().zip(&slow).enumerate() {
                assert!(
                    same(*x, *y),
                    "{}: row {}: {x} vs {y}",
                    e.name(),
                    k / no.max(1)
                );
            }
        }
    }

    #[test]
    fn the_paper_controller_takes_the_fast_path_with_identical_results() {
        let e = paper_servo_controller().unwrap();
        assert!(e.fast.as_ref().unwrap().grid.as_ref().unwrap().lean);
        check(&e, 10_000, 1);
    }

    /// A two-input table with every input shape, heights below 1, weights and empty cells.
    fn table(conjunction: TNorm, lock: bool) -> Engine {
        let a = InputVariable::new("a", -1.0, 1.0)
            .lock_range(lock)
            .term("n", Term::trapezoid(-1.0, -1.0, -0.5, 0.0))
            .term(
                "z",
                Term::Rectangle {
                    start: -0.25,
                    end: 0.25,
                    height: 0.8,
                },
            )
            .term(
                "p",
                Term::Triangle {
                    left: 0.0,
                    top: 0.5,
                    right: 1.0,
                    height: 0.6,
                },
            )
            .term("q", Term::triangle(0.5, 1.0, 1.0));
        let b = InputVariable::new("b", 0.0, 1.0)
            .lock_range(lock)
            .term("s", Term::triangle(0.0, 0.0, 0.7))
            .term(
                "l",
                Term::Trapezoid {
                    a: 0.3,
                    b: 0.6,
                    c: 0.9,
                    d: 1.3,
                    height: 0.9,
                },
            );
        let u = output("u", Defuzzifier::CENTER_OF_AVERAGE, &[-7.0, 0.3, 2.0])
            .lock_range(lock)
            .default_value(-1.5);
        let block = RuleBlock::new("t")
            .conjunction(Some(conjunction))
            .rule("if a is n and b is s then u is o0")
            .rule("if b is l and a is n then u is o1 with 0.4")
            .rule("if a is z and b is l then u is o2")
            .rule("if a is p and b is s then u is o1 with 0.7")
            .rule("if a is q and b is l then u is o2");
        Engine::new("table", vec![a, b], vec![u], vec![block]).unwrap()
    }

    #[test]
    fn two_input_tables_take_the_grid_kernel_with_identical_results() {
        for (k, conjunction) in [TNorm::Minimum, TNorm::AlgebraicProduct]
            .into_iter()
            .enumerate()
        {
            for lock in [false, true] {
                let e = table(conjunction, lock);
                assert!(e.fast.as_ref().unwrap().grid.is_some());
                check(&e, 5000, 20 + k as u64);
            }
        }
    }

    /// Every block kernel this CPU can run, against the scalar grid kernel and the general
    /// path, bit for bit: random rows (in and out of range, ±∞, ±1e300, every support endpoint
    /// and peak) plus each breakpoint and its neighbouring doubles in either input, in a batch
    /// whose length is not a multiple of the step.
    fn check_blocks(e: &Engine, n: usize, seed: u64) {
        use super::BlockKernel;
        let fast = e.fast.as_ref().unwrap();
        let grid = fast.grid.as_ref().unwrap();
        let blocks = grid
            .blocks
            .as_ref()
            .expect("a two-input grid gets block tables");
        let mut xs = rows(e, n, seed);
        let mut u = stream(seed + 1000);
        for (k, input) in grid.inputs.iter().enumerate() {
            for &b in &input.breakpoints {
                for x in [b.next_down(), b, b.next_up()] {
                    let r = (u() * n as f64) as usize;
                    let mut row = [xs[2 * r], xs[2 * r + 1]];
                    row[grid.pivot[k]] = x;
                    xs.extend(row);
                }
            }
        }
        if (xs.len() / 2).is_multiple_of(4) {
            xs.extend([0.5, 0.5]);
        }
        let rows = xs.len() / 2;
        let mut general = vec![0.0; rows];
        general_engine(e).evaluate_many(&xs, &mut general).unwrap();
        let o = &fast.outputs[0];
        let scalar: Vec<f64> = xs.chunks(2).map(|r| grid.evaluate::<true>(r, o)).collect();
        let mut kernels = vec![BlockKernel::Portable];
        #[cfg(target_arch = "x86_64")]
        if super::simd::avx2_available() {
            kernels.push(BlockKernel::Avx2);
        }
        // the shortcuts are valid only where they are on; turning one off is always valid
        let mut variants = vec![];
        for unit_height in [false, blocks.unit_height] {
            for unit_weight in [false, blocks.unit_weight] {
                for start_check in [true, blocks.start_check] {
                    let mut b = blocks.clone();
                    (b.unit_height, b.unit_weight) = (unit_height, unit_weight);
                    b.start_check = start_check;
                    variants.push(b);
                }
            }
        }
        for kernel in kernels {
            for b in &variants {
                let mut out = vec![f64::NAN; rows];
                grid.evaluate_blocks(b, kernel, &xs, &mut out, o);
                let what = (kernel, b.unit_height, b.unit_weight, b.start_check);
                for (k, ((a, b), c)) in out.iter().zip(&scalar).zip(&general).enumerate() {
                    let row = &xs[2 * k..2 * k + 2];
                    assert_eq!(a.to_bits(), b.to_bits(), "{what:?} vs scalar: {row:?}");
                    assert_eq!(a.to_bits(), c.to_bits(), "{what:?} vs general: {row:?}");
                }
            }
        }
    }

    #[test]
    fn block_kernels_are_bit_identical_to_the_scalar_and_general_paths() {
        let paper = paper_servo_controller().unwrap();
        let blocks = paper
            .fast
            .as_ref()
            .unwrap()
            .grid
            .as_ref()
            .unwrap()
            .blocks
            .as_ref();
        assert!(blocks.is_some_and(|b| b.unit_height && b.unit_weight && !b.start_check));
        check_blocks(&paper, 50_001, 7);
        for conjunction in [TNorm::Minimum, TNorm::AlgebraicProduct] {
            for lock in [false, true] {
                check_blocks(&table(conjunction, lock), 20_003, 8);
            }
        }
    }

    #[test]
    fn fast_batches_report_nan_and_width_errors_like_the_general_path() {
        let e = paper_servo_controller().unwrap();
        let mut xs = rows(&e, 20_000, 5);
        let mut out = vec![0.0; 20_000];
        xs[2 * 9_000 + 1] = f64::NAN;
        assert!(matches!(
            e.evaluate_many(&xs, &mut out),
            Err(crate::Error::NanInput { ref variable }) if variable == "Velocity"
        ));
        assert!(matches!(
            e.evaluate_many(&xs[..5], &mut out[..2]),
            Err(crate::Error::WrongWidth { .. })
        ));
    }

    #[test]
    fn mamdani_engines_keep_the_general_path() {
        assert!(!mamdani_5x5x5(100).unwrap().has_fast_path());
        assert!(paper_servo_controller().unwrap().has_fast_path());
    }

    fn output(name: &str, defuzzifier: Defuzzifier, values: &[f64]) -> OutputVariable {
        let mut o = OutputVariable::new(name, -10.0, 10.0)
            .defuzzifier(defuzzifier)
            .aggregation(None)
            .default_value(f64::NAN);
        for (k, v) in values.iter().enumerate() {
            o = o.term(format!("o{k}"), Term::constant(*v));
        }
        o
    }

    /// A pyfuzzylite-style Takagi–Sugeno engine: three inputs with triangles, trapezoids and
    /// rectangles (gaps where nothing fires, overlaps of three terms), rules in shuffled order,
    /// some omitting an input, weights, two outputs.
    fn sugeno(conjunction: TNorm, lock: bool, sum: bool) -> Engine {
        let a = InputVariable::new("a", -1.0, 1.0)
            .lock_range(lock)
            .term("n", Term::trapezoid(-1.5, -1.0, -0.6, -0.1))
            .term("z", Term::triangle(-0.5, 0.0, 0.5))
            .term("p", Term::triangle(0.0, 0.7, 1.0))
            .term("q", Term::triangle(0.7, 0.7, 1.2));
        let b = InputVariable::new("b", 0.0, 4.0)
            .lock_range(lock)
            .term(
                "lo",
                Term::Rectangle {
                    start: 0.0,
                    end: 1.0,
                    height: 0.8,
                },
            )
            .term("mid", Term::trapezoid(0.5, 1.5, 2.5, 3.0))
            .term("hi", Term::triangle(2.0, 4.0, 6.0));
        let c = InputVariable::new("c", 0.0, 1.0)
            .term("s", Term::triangle(0.0, 0.0, 0.6))
            .term("l", Term::triangle(0.4, 1.0, 1.0));
        let d = if sum {
            Defuzzifier::WeightedSum(WeightedKind::Automatic)
        } else {
            Defuzzifier::WeightedAverage(WeightedKind::TakagiSugeno)
        };
        let mut u = output("u", d, &[-4.0, 0.5, 3.0, 9.0])
            .lock_range(lock)
            .lock_previous(lock);
        if !lock {
            u = u.default_value(1.25);
        }
        let v = output("v", d, &[2.0, -2.0]);
        let block = RuleBlock::new("rules")
            .conjunction(Some(conjunction))
            .rule("if b is mid and a is z and c is s then u is o1")
            .rule("if a is n and b is lo then u is o0 with 0.5")
            .rule("if a is p and b is hi and c is l then v is o0")
            .rule("if a is z and b is lo then u is o2")
            .rule("if b is hi and a is q then u is o3 with 0.75")
            .rule("if a is n and b is mid and c is l then v is o1")
            .rule("if a is p and b is mid then u is o2")
            .rule("if a is z and b is hi then v is o1 with 0.3");
        Engine::new("sugeno", vec![a, b, c], vec![u, v], vec![block]).unwrap()
    }

    #[test]
    fn qualifying_sugeno_engines_agree_with_the_general_path() {
        for (k, conjunction) in [TNorm::Minimum, TNorm::AlgebraicProduct]
            .into_iter()
            .enumerate()
        {
            for lock in [false, true] {
                for sum in [false, true] {
                    let e = sugeno(conjunction, lock, sum);
                    assert!(!e.fast.as_ref().unwrap().ordered);
                    check(&e, 4000, 10 + k as u64);
                }
            }
        }
    }

    #[test]
    fn hedges_or_tsukamoto_or_integral_defuzzifiers_do_not_qualify() {
        let base = |rule: &str, d: Defuzzifier| {
            let a = InputVariable::new("a", 0.0, 1.0)
                .term("s", Term::triangle(0.0, 0.0, 1.0))
                .term("l", Term::triangle(0.0, 1.0, 1.0));
            let u = output("u", d, &[0.0, 1.0]);
            let block = RuleBlock::new("")
                .conjunction(Some(TNorm::Minimum))
                .rule(rule)
                .rule("if a is l then u is o1");
            Engine::new("e", vec![a], vec![u], vec![block]).unwrap()
        };
        let coa = Defuzzifier::CENTER_OF_AVERAGE;
        assert!(base("if a is s then u is o0", coa)
            .fast
            .unwrap()
            .grid
            .is_some());
        check(&base("if a is s then u is o0", coa), 500, 3);
        assert!(base("if a is very s then u is o0", coa).fast.is_none());
        assert!(base("if a is s then u is very o0", coa).fast.is_none());
        assert!(base("if a is s or a is l then u is o0", coa).fast.is_none());
        let tsukamoto = Defuzzifier::WeightedAverage(WeightedKind::Tsukamoto);
        assert!(base("if a is s then u is o0", tsukamoto).fast.is_none());
    }
}
