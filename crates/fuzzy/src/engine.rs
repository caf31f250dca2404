//! The inference engine: an immutable, `Sync` compiled rule base, evaluated into a reusable
//! [`State`] with no allocation per evaluation.
//!
//! One evaluation follows fuzzylite's `Engine.process` step for step, so numbers agree with it:
//!
//! 1. inputs are stored (clamped if the variable has `lock_range`) and every input term's
//!    membership is computed once (the singleton fuzzifier);
//! 2. each enabled rule block computes, rule by rule, `weight × antecedent` (conjunction and
//!    disjunction from the block, hedges right to left) and its activation method decides which
//!    rules fire; a fired rule adds its (hedged) degree to each concluded output term;
//! 3. each output is defuzzified: the integral defuzzifiers sample the aggregation of the
//!    implied terms at `resolution` midpoints; the weighted ones combine degrees and term values.
//!    With no fired rule the output is its `default_value`, or with `lock_previous` the last
//!    valid value.
//!
//! Speed comes from doing the work fuzzylite repeats once, when the engine is built: rules are
//! compiled to index trees (a left-nested `and` of plain propositions becomes one flat fold),
//! and for every output term that depends only on `x` its membership at every sample point is
//! tabulated, together with the sample range where it is non-zero, so the integral
//! defuzzifiers aggregate a few short table rows instead of calling membership functions.

use std::ops::Range;
use std::sync::{Arc, OnceLock};

use rayon::prelude::*;

use crate::formula::fires;
use crate::norm::{Hedge, SNorm, TNorm};
use crate::rule::{Expression, Rule, VariableRef};
use crate::term::{Env, Term};
use crate::variable::{
    Activation, Defuzzifier, InputVariable, OutputVariable, RuleBlock, WeightedKind,
};
use crate::Error;

mod fast;

/// Tabulate output terms only while the table stays below this many values per output.
const MAX_TABLE: usize = 1 << 20;

/// Rows per parallel task on the fast path.
const FAST_CHUNK: usize = 4096;

/// Largest integral-defuzzifier resolution accepted (a sample buffer of 128 MiB).
pub(crate) const MAX_RESOLUTION: usize = 1 << 24;

/// A fuzzy inference engine (Mamdani, Takagi–Sugeno, Tsukamoto or hybrid).
///
/// Immutable once built, `Send + Sync`: share one across threads and give each thread its own
/// [`State`].
///
/// Cloning is cheap: what the variants of one engine share ([`Engine::with_consequents`]) is
/// reference-counted.
#[derive(Debug, Clone)]
pub struct Engine {
    name: String,
    description: String,
    inputs: Arc<[InputVariable]>,
    outputs: Arc<[OutputVariable]>,
    /// The rule base as built; with `consequents`, the rules' concluded terms are replaced.
    base: Arc<RuleBase>,
    /// One concluded term per rule (all blocks in order), overriding `base` and the conclusions
    /// in `compiled`: set by [`Engine::with_consequents`], so trying a genome copies no rules.
    consequents: Option<Arc<[usize]>>,
    /// `base` with `consequents` applied, made on first read (rule text is only for people).
    current: OnceLock<Arc<RuleBase>>,
    compiled: Arc<Compiled>,
    /// The flat-table kernel, when the engine qualifies (see [`fast`]).
    fast: Option<fast::FastPath>,
}

/// Rule blocks with their rules as canonical text, and the same rules parsed.
#[derive(Debug, Clone)]
struct RuleBase {
    blocks: Vec<RuleBlock>,
    rules: Vec<Vec<Rule>>,
}

#[derive(Debug, Clone)]
struct Compiled {
    n_input_terms: usize,
    input_terms: Vec<InputTerm>,
    rules: Vec<CompiledRule>,
    blocks: Vec<CompiledBlock>,
    outputs: Vec<CompiledOutput>,
    max_resolution: usize,
    max_output_terms: usize,
    max_input_terms: usize,
    /// Per output: every term is a Constant (its value), for the weighted defuzzifiers.
    constants: Vec<Option<Vec<f64>>>,
}

/// An input term in evaluation order: finite, non-degenerate triangles unpacked, others by index.
#[derive(Debug, Clone, Copy)]
enum InputTerm {
    Triangle {
        input: usize,
        left: f64,
        top: f64,
        right: f64,
        height: f64,
    },
    General {
        input: usize,
        term: usize,
    },
}

#[derive(Debug, Clone)]
struct CompiledBlock {
    enabled: bool,
    conjunction: TNorm,
    disjunction: SNorm,
    implication: Option<TNorm>,
    activation: Activation,
    rules: Range<usize>,
    sparse: Option<SparseIndex>,
}

/// Rules of a block bucketed by the terms of one or two "pivot" inputs that every rule tests.
///
/// Every rule of the block is a plain conjunction (no `or`, hedges or outputs) under a t-norm
/// with `T(0, x) = 0`, so a rule whose pivot term has membership 0 has activation 0 and cannot
/// fire. Evaluation then visits only the buckets of the pivots' non-zero terms — for the
/// paper's 7×4 BIOFAM with triangle partitions, 4 of 28 rules — and triggers the fired rules in
/// rule order, exactly as the full scan would.
#[derive(Debug, Clone)]
struct SparseIndex {
    /// `(membership offset, term count)` of each pivot input (one or two).
    pivots: Vec<(usize, usize)>,
    /// Per rule of the block: `(first, rest)` membership indices of its conjunction.
    members: Vec<Vec<usize>>,
    /// Bucket `k` holds `rules[starts[k]..starts[k + 1]]`.
    starts: Vec<u32>,
    rules: Vec<u32>,
}

#[derive(Debug, Clone)]
enum Source {
    Membership(usize),
    Output { output: usize, term: usize },
    Any,
}

#[derive(Debug, Clone)]
enum Node {
    Membership(usize),
    Conjunction(Vec<usize>),
    Hedged { source: Source, hedges: Vec<Hedge> },
    Zero,
    And(Box<Node>, Box<Node>),
    Or(Box<Node>, Box<Node>),
}

#[derive(Debug, Clone)]
struct CompiledConclusion {
    output: usize,
    term: usize,
    hedges: Vec<Hedge>,
}

#[derive(Debug, Clone)]
struct CompiledRule {
    node: Node,
    weight: f64,
    conclusions: Vec<CompiledConclusion>,
}

#[derive(Debug, Clone)]
struct CompiledOutput {
    resolution: usize,
    samples: Vec<f64>,
    /// `terms × resolution` memberships at the samples, for terms with `tabulated[t]`.
    table: Vec<f64>,
    tabulated: Vec<bool>,
    /// Non-zero sample range of each tabulated term.
    support: Vec<Range<usize>>,
    /// Aggregation is Maximum and one implication: entries of one term merge by max degree.
    merge_max: bool,
    /// `S(a, 0) = a` holds exactly for the aggregation, so zero samples can be skipped.
    skip_zeros: bool,
    capacity: usize,
}

/// One fired rule's contribution to an output: which term, how much, shaped by which t-norm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Activated {
    /// Index of the output term.
    pub term: usize,
    /// Activation degree (after the consequent's hedges).
    pub degree: f64,
    /// The block's implication.
    pub implication: Option<TNorm>,
}

/// Everything an evaluation writes: variable values, memberships, rule activations, and the
/// previous outputs `lock_previous` needs. Make one per thread with [`Engine::state`].
#[derive(Debug, Clone)]
pub struct State {
    values: Vec<f64>,
    previous: Vec<f64>,
    memberships: Vec<f64>,
    degrees: Vec<f64>,
    triggered: Vec<bool>,
    activated: Vec<Vec<Activated>>,
    order: Vec<(f64, usize)>,
    buffer: Vec<f64>,
    term_degree: Vec<f64>,
    fired: Vec<(usize, f64)>,
    nonzero: [Vec<usize>; 2],
    segments: Vec<(usize, usize)>,
    n_inputs: usize,
}

impl State {
    /// Forgets previous outputs (fuzzylite's `restart`): every value becomes NaN.
    pub fn reset(&mut self) {
        self.values.fill(f64::NAN);
        self.previous.fill(f64::NAN);
        self.degrees.fill(0.0);
        self.triggered.fill(false);
        for a in &mut self.activated {
            a.clear();
        }
    }
    /// The crisp outputs of the last evaluation.
    pub fn outputs(&self) -> &[f64] {
        &self.values[self.n_inputs..]
    }
    /// The (clamped) inputs of the last evaluation.
    pub fn inputs(&self) -> &[f64] {
        &self.values[..self.n_inputs]
    }
    /// Each rule's activation degree (`weight × antecedent`), all blocks in order.
    pub fn rule_activations(&self) -> &[f64] {
        &self.degrees
    }
    /// Whether each rule fired.
    pub fn triggered(&self) -> &[bool] {
        &self.triggered
    }
    /// The activated terms of output `output` (empty if no rule concluding it fired).
    pub fn activated(&self, output: usize) -> &[Activated] {
        self.activated.get(output).map_or(&[], Vec::as_slice)
    }
    /// Membership of every input term, inputs in order, terms in order.
    pub fn memberships(&self) -> &[f64] {
        &self.memberships
    }
}

/// What [`Engine::evaluate`] returns: views into the [`State`].
#[derive(Debug, Clone, Copy)]
pub struct Evaluation<'s> {
    /// One crisp value per output, in order.
    pub outputs: &'s [f64],
    /// Each rule's activation degree, all blocks in order.
    pub rule_activations: &'s [f64],
    /// Whether each rule fired.
    pub triggered: &'s [bool],
}

fn check_name(kind: &str, name: &str) -> Result<(), Error> {
    const RESERVED: [&str; 7] = ["if", "is", "then", "and", "or", "with", "any"];
    if name.is_empty()
        || name
            .chars()
            .any(|c| c.is_whitespace() || c == '(' || c == ')' || c == '#')
        || RESERVED.contains(&name)
        || Hedge::from_name(name).is_some()
    {
        return Err(Error::invalid_engine(format!(
            "{kind} name '{name}' must be a non-empty word without spaces, parentheses or '#', and not a keyword or hedge"
        )));
    }
    Ok(())
}

fn check_terms(
    variable: &str,
    minimum: f64,
    maximum: f64,
    terms: &[crate::variable::NamedTerm],
) -> Result<(), Error> {
    if minimum.is_nan() || maximum.is_nan() || minimum > maximum {
        return Err(Error::invalid_engine(format!(
            "variable '{variable}' needs a range with minimum <= maximum, got [{minimum}, {maximum}]"
        )));
    }
    for (k, t) in terms.iter().enumerate() {
        check_name("term", &t.name)?;
        if terms[..k].iter().any(|o| o.name == t.name) {
            return Err(Error::Duplicate {
                kind: "term",
                name: format!("{variable}.{}", t.name),
            });
        }
        t.term.validate().map_err(|reason| {
            Error::invalid_engine(format!("term '{variable}.{}': {reason}", t.name))
        })?;
        if let Some((lo, hi)) = t.term.support() {
            if hi < minimum || lo > maximum {
                return Err(Error::TermOutsideRange {
                    variable: variable.to_string(),
                    term: t.name.clone(),
                    minimum,
                    maximum,
                    support_low: lo,
                    support_high: hi,
                });
            }
        }
    }
    Ok(())
}

impl Engine {
    /// Builds and validates an engine: names unique and well formed, terms valid and not outside
    /// their variable's range, rules parsed, formulas resolved, and every output that a rule
    /// concludes has what its defuzzifier needs.
    pub fn new(
        name: impl Into<String>,
        inputs: Vec<InputVariable>,
        outputs: Vec<OutputVariable>,
        blocks: Vec<RuleBlock>,
    ) -> Result<Self, Error> {
        let name = name.into();
        let mut names: Vec<String> = Vec::new();
        for v in inputs
            .iter()
            .map(|v| (&v.name, v.minimum, v.maximum, &v.terms))
            .chain(
                outputs
                    .iter()
                    .map(|v| (&v.name, v.minimum, v.maximum, &v.terms)),
            )
        {
            check_name("variable", v.0)?;
            if names.contains(v.0) {
                return Err(Error::Duplicate {
                    kind: "variable",
                    name: v.0.clone(),
                });
            }
            names.push(v.0.clone());
            check_terms(v.0, v.1, v.2, v.3)?;
        }
        for (k, b) in blocks.iter().enumerate() {
            if !b.name.is_empty() && blocks[..k].iter().any(|o| o.name == b.name) {
                return Err(Error::Duplicate {
                    kind: "rule block",
                    name: b.name.clone(),
                });
            }
        }
        // resolve formulas against inputs then outputs
        let mut inputs = inputs;
        let mut outputs = outputs;
        let refs: Vec<&str> = names.iter().map(String::as_str).collect();
        for t in inputs
            .iter_mut()
            .flat_map(|v| v.terms.iter_mut())
            .chain(outputs.iter_mut().flat_map(|v| v.terms.iter_mut()))
        {
            if let Term::Function(f) = &mut t.term {
                f.resolve(&refs)?;
            }
        }
        // parse rules
        let mut rules = Vec::with_capacity(blocks.len());
        let mut blocks = blocks;
        for b in &mut blocks {
            let mut parsed = Vec::with_capacity(b.rules.len());
            for text in &b.rules {
                let r = Rule::parse(text, &inputs, &outputs)?;
                let (and, or) = r.uses_and_or();
                if and && b.conjunction.is_none() {
                    return Err(Error::invalid_engine(format!(
                        "rule '{text}' uses 'and' but rule block '{}' has no conjunction",
                        b.name
                    )));
                }
                if or && b.disjunction.is_none() {
                    return Err(Error::invalid_engine(format!(
                        "rule '{text}' uses 'or' but rule block '{}' has no disjunction",
                        b.name
                    )));
                }
                parsed.push(r);
            }
            b.rules = parsed
                .iter()
                .map(|r| r.to_text(&inputs, &outputs))
                .collect();
            rules.push(parsed);
        }
        let compiled = compile(&inputs, &outputs, &blocks, &rules)?;
        let mut engine = Self {
            name,
            description: String::new(),
            inputs: inputs.into(),
            outputs: outputs.into(),
            base: Arc::new(RuleBase { blocks, rules }),
            consequents: None,
            current: OnceLock::new(),
            compiled: Arc::new(compiled),
            fast: None,
        };
        engine.fast = fast::FastPath::compile(&engine);
        Ok(engine)
    }

    /// Rebuilds the compiled forms after `inputs`, `outputs` or the conclusions of `rules`
    /// changed, without parsing rule text: the variables are validated again, the rules (which
    /// refer to variables and terms by index) are kept.
    fn recompiled(mut self) -> Result<Self, Error> {
        for v in self.inputs.iter() {
            check_terms(&v.name, v.minimum, v.maximum, &v.terms)?;
        }
        for v in self.outputs.iter() {
            check_terms(&v.name, v.minimum, v.maximum, &v.terms)?;
        }
        let base = self.rule_base().clone();
        self.compiled = Arc::new(compile(
            &self.inputs,
            &self.outputs,
            &base.blocks,
            &base.rules,
        )?);
        self.base = base;
        self.consequents = None;
        self.current = OnceLock::new();
        self.fast = fast::FastPath::compile(&self);
        Ok(self)
    }

    /// A copy sharing everything but the fast path (which the caller replaces).
    fn without_fast_path(&self) -> Self {
        Self {
            name: self.name.clone(),
            description: self.description.clone(),
            inputs: Arc::clone(&self.inputs),
            outputs: Arc::clone(&self.outputs),
            base: Arc::clone(&self.base),
            consequents: self.consequents.clone(),
            current: OnceLock::new(),
            compiled: Arc::clone(&self.compiled),
            fast: None,
        }
    }

    /// The rule base with the consequents applied.
    fn rule_base(&self) -> &Arc<RuleBase> {
        let Some(terms) = &self.consequents else {
            return &self.base;
        };
        self.current.get_or_init(|| {
            let mut base = RuleBase::clone(&self.base);
            let mut k = 0;
            for (block, rules) in base.blocks.iter_mut().zip(&mut base.rules) {
                for (text, rule) in block.rules.iter_mut().zip(rules) {
                    // with_consequents checked: one unhedged conclusion per rule
                    if let [c] = rule.consequent.as_mut_slice() {
                        if c.term != terms[k] {
                            c.term = terms[k];
                            *text = rule.to_text(&self.inputs, &self.outputs);
                        }
                    }
                    k += 1;
                }
            }
            Arc::new(base)
        })
    }

    /// The concluded term of rule `r` (all blocks in order) from its compiled conclusion.
    #[inline]
    fn term_of(&self, r: usize, c: &CompiledConclusion) -> usize {
        match &self.consequents {
            Some(terms) => terms[r],
            None => c.term,
        }
    }

    /// The concluded term of every rule, all blocks in order (for a [`biofam`](crate::biofam)
    /// table: the cells, row-major); `None` for a rule that does not conclude exactly one
    /// unhedged term.
    pub fn consequents(&self) -> Vec<Option<usize>> {
        self.base
            .rules
            .iter()
            .flatten()
            .enumerate()
            .map(|(k, r)| match r.consequent.as_slice() {
                [c] if c.hedges.is_empty() => {
                    Some(self.consequents.as_ref().map_or(c.term, |t| t[k]))
                }
                _ => None,
            })
            .collect()
    }

    /// The same engine with rule `k` (all blocks in order) concluding term `terms[k]` of the
    /// output it concludes: a Pittsburgh GA's chromosome applied without formatting or parsing
    /// rules. Antecedents, weights, variables and blocks are unchanged; the rule text is
    /// rewritten only for the rules whose term changed.
    ///
    /// # Errors
    /// [`Error::WrongWidth`] if `terms` does not have one entry per rule;
    /// [`Error::InvalidEngine`] for a rule that does not conclude exactly one unhedged term, or
    /// a term index outside its output's terms.
    ///
    /// ```
    /// let e = fuzzy::examples::paper_servo_controller()?;
    /// let mut genes: Vec<usize> = e.consequents().into_iter().map(Option::unwrap).collect();
    /// genes[3] = 0; // cell (NL, LA) keeps NL; cell (NM, ZE) becomes NL
    /// genes[4] = 0;
    /// let mutant = e.with_consequents(&genes)?;
    /// assert_eq!(mutant.rule_blocks()[0].rules[4], "if Error is NM and Velocity is ZE then Correction is NL");
    /// let u = mutant.evaluate_once(&[-320.0 / 3.0, 0.0])?[0];
    /// assert!((u + 40.0).abs() < 1e-9, "{u}"); // NM at its centre now concludes NL
    /// assert!(e.with_consequents(&[7; 28]).is_err()); // there is no 8th output term
    /// # Ok::<(), fuzzy::Error>(())
    /// ```
    pub fn with_consequents(&self, terms: &[usize]) -> Result<Self, Error> {
        let n = self.compiled.rules.len();
        if terms.len() != n {
            return Err(Error::WrongWidth {
                what: "consequents (one term index per rule)",
                expected: n,
                got: terms.len(),
            });
        }
        for (k, (rule, &t)) in self.base.rules.iter().flatten().zip(terms).enumerate() {
            let [c] = rule.consequent.as_slice() else {
                return Err(Error::invalid_engine(format!(
                    "rule {k} concludes {} terms, not one",
                    rule.consequent.len()
                )));
            };
            let output = &self.outputs[c.output];
            if !c.hedges.is_empty() || t >= output.terms.len() {
                return Err(Error::invalid_engine(format!(
                    "rule {k}: cannot conclude term {t} of output '{}' ({} terms{})",
                    output.name,
                    output.terms.len(),
                    if c.hedges.is_empty() {
                        ""
                    } else {
                        "; the conclusion has hedges"
                    }
                )));
            }
        }
        let mut engine = Self {
            consequents: Some(terms.into()),
            ..self.without_fast_path()
        };
        // the fast path's tables hold the conclusions too (its one block is all the rules);
        // the general path reads them through `term_of`
        engine.fast = self.fast.as_ref().map(|f| f.with_consequents(terms));
        Ok(engine)
    }

    /// The same engine with each input's and output's universe scaled by its gain about 0: the
    /// range and every term are stretched (see [`Term::scaled`]), so input `i` read at
    /// `input_gains[i] · x` fuzzifies as the original did at `x`, and an output of Constant or
    /// Linear terms answers `output_gains[o]` times the original (the paper's §4.4 database
    /// adaptation; its GA draws gains in [0, 2]).
    ///
    /// This compiles the engine again (its terms move). A tuner that tries many gains on one
    /// controller need not: for positive gains, evaluating the original at `x / gᵢ` and
    /// multiplying the outputs by `gₒ` is the same function up to rounding (tested), with no
    /// rebuild; this method makes the engine to save once the gains are chosen.
    ///
    /// # Errors
    /// [`Error::WrongWidth`] for a gain list of the wrong length; [`Error::InvalidEngine`] for
    /// a negative or non-finite gain, or a term that cannot be scaled (see [`Term::scaled`]).
    ///
    /// ```
    /// let e = fuzzy::examples::paper_servo_controller()?;
    /// let g = e.with_gains(&[0.5, 1.0], &[2.0])?;
    /// assert_eq!(g.inputs()[0].maximum, 80.0);
    /// let (a, b) = (e.evaluate_once(&[-60.0, 5.0])?[0], g.evaluate_once(&[-30.0, 5.0])?[0]);
    /// assert!((b - 2.0 * a).abs() < 1e-12);
    /// # Ok::<(), fuzzy::Error>(())
    /// ```
    pub fn with_gains(&self, input_gains: &[f64], output_gains: &[f64]) -> Result<Self, Error> {
        for (what, gains, n) in [
            (
                "input gains (one per input)",
                input_gains,
                self.inputs.len(),
            ),
            (
                "output gains (one per output)",
                output_gains,
                self.outputs.len(),
            ),
        ] {
            if gains.len() != n {
                return Err(Error::WrongWidth {
                    what,
                    expected: n,
                    got: gains.len(),
                });
            }
        }
        let mut inputs = self.inputs.to_vec();
        let mut outputs = self.outputs.to_vec();
        let scale = |name: &str,
                     g: f64,
                     minimum: &mut f64,
                     maximum: &mut f64,
                     terms: &mut [crate::variable::NamedTerm]|
         -> Result<(), Error> {
            for t in terms.iter_mut() {
                t.term = t.term.scaled(g).map_err(|reason| {
                    Error::invalid_engine(format!("term '{name}.{}': {reason}", t.name))
                })?;
            }
            // a range may be infinite; ∞ × 0 stays at the collapsed point
            let s = |x: f64| if g == 0.0 { 0.0 } else { x * g };
            (*minimum, *maximum) = (s(*minimum), s(*maximum));
            Ok(())
        };
        for (v, &g) in inputs.iter_mut().zip(input_gains) {
            scale(&v.name, g, &mut v.minimum, &mut v.maximum, &mut v.terms)?;
        }
        for (v, &g) in outputs.iter_mut().zip(output_gains) {
            scale(&v.name, g, &mut v.minimum, &mut v.maximum, &mut v.terms)?;
            v.default_value *= g;
        }
        Self {
            inputs: inputs.into(),
            outputs: outputs.into(),
            ..self.without_fast_path()
        }
        .recompiled()
    }

    /// Sets the description (FLL's `description:`).
    pub fn with_description(mut self, description: impl Into<String>) -> Self {
        self.description = description.into();
        self
    }

    /// The engine's name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// The engine's description.
    pub fn description(&self) -> &str {
        &self.description
    }
    /// The input variables.
    pub fn inputs(&self) -> &[InputVariable] {
        &self.inputs
    }
    /// The output variables.
    pub fn outputs(&self) -> &[OutputVariable] {
        &self.outputs
    }
    /// The rule blocks (rules as canonical text).
    pub fn rule_blocks(&self) -> &[RuleBlock] {
        &self.rule_base().blocks
    }
    /// The parsed rules of block `block`.
    pub fn rules(&self, block: usize) -> &[Rule] {
        self.rule_base().rules.get(block).map_or(&[], Vec::as_slice)
    }
    /// Whether this engine was compiled to the flat-table fast path (one block of plain
    /// conjunctions under Minimum or AlgebraicProduct, Constant output terms under a weighted
    /// defuzzifier, Triangle/Trapezoid/Rectangle inputs). [`Engine::evaluate`] and
    /// [`Engine::evaluate_many`] use it automatically; results are identical either way.
    pub fn has_fast_path(&self) -> bool {
        self.fast.is_some()
    }
    /// Total number of rules over all blocks.
    pub fn rule_count(&self) -> usize {
        self.compiled.rules.len()
    }
    /// Input names, in order.
    pub fn input_names(&self) -> Vec<&str> {
        self.inputs.iter().map(|v| v.name.as_str()).collect()
    }
    /// Output names, in order.
    pub fn output_names(&self) -> Vec<&str> {
        self.outputs.iter().map(|v| v.name.as_str()).collect()
    }
    /// Index of the input called `name`.
    pub fn input_index(&self, name: &str) -> Option<usize> {
        self.inputs.iter().position(|v| v.name == name)
    }
    /// Index of the output called `name`.
    pub fn output_index(&self, name: &str) -> Option<usize> {
        self.outputs.iter().position(|v| v.name == name)
    }

    /// A fresh evaluation state for this engine (all values NaN). Allocates; reuse it.
    pub fn state(&self) -> State {
        let c = &self.compiled;
        let ni = self.inputs.len();
        let no = self.outputs.len();
        State {
            values: vec![f64::NAN; ni + no],
            previous: vec![f64::NAN; no],
            memberships: vec![0.0; c.n_input_terms],
            degrees: vec![0.0; c.rules.len()],
            triggered: vec![false; c.rules.len()],
            activated: c
                .outputs
                .iter()
                .map(|o| Vec::with_capacity(o.capacity))
                .collect(),
            order: Vec::with_capacity(c.rules.len()),
            buffer: vec![0.0; c.max_resolution],
            term_degree: vec![0.0; c.max_output_terms],
            fired: Vec::with_capacity(c.rules.len()),
            nonzero: [
                Vec::with_capacity(c.max_input_terms),
                Vec::with_capacity(c.max_input_terms),
            ],
            segments: vec![(0, 0); ni],
            n_inputs: ni,
        }
    }

    fn check_state(&self, state: &State) -> Result<(), Error> {
        // every buffer an evaluation indexes by this engine's sizes (an engine of the same
        // shape at another resolution differs only in `buffer`)
        let c = &self.compiled;
        if state.values.len() != self.inputs.len() + self.outputs.len()
            || state.previous.len() != self.outputs.len()
            || state.degrees.len() != c.rules.len()
            || state.triggered.len() != c.rules.len()
            || state.memberships.len() != c.n_input_terms
            || state.activated.len() != self.outputs.len()
            || state.buffer.len() < c.max_resolution
            || state.term_degree.len() < c.max_output_terms
            || state.segments.len() != self.inputs.len()
            || state.n_inputs != self.inputs.len()
        {
            return Err(Error::invalid_engine(
                "the state was made by a different engine; use Engine::state()",
            ));
        }
        Ok(())
    }

    /// Evaluates one input vector (one value per input, in order) into `state`, returning the
    /// outputs and the rule activations. Does not allocate.
    ///
    /// The state carries the previous outputs, so `lock_previous` and formulas reading outputs
    /// behave as in fuzzylite when one state is used for a sequence of evaluations.
    ///
    /// # Errors
    /// [`Error::WrongWidth`] if `inputs` has the wrong length, [`Error::NanInput`] for a NaN.
    pub fn evaluate<'s>(
        &self,
        inputs: &[f64],
        state: &'s mut State,
    ) -> Result<Evaluation<'s>, Error> {
        self.check_state(state)?;
        if inputs.len() != self.inputs.len() {
            return Err(Error::WrongWidth {
                what: "input values",
                expected: self.inputs.len(),
                got: inputs.len(),
            });
        }
        if let Some(i) = inputs.iter().position(|v| v.is_nan()) {
            return Err(Error::NanInput {
                variable: self.inputs[i].name.clone(),
            });
        }
        match &self.fast {
            Some(f) => f.process(inputs, state),
            None => self.process(inputs, state),
        }
        Ok(Evaluation {
            outputs: &state.values[self.inputs.len()..],
            rule_activations: &state.degrees,
            triggered: &state.triggered,
        })
    }

    /// Evaluates the rows of a row-major `(N × inputs)` slice into `(N × outputs)` in parallel
    /// (rayon). Rows are independent: each starts from a fresh state, so `lock_previous` has no
    /// previous value and results do not depend on scheduling. Use [`Engine::evaluate_sequence`]
    /// for a time series that should carry state.
    ///
    /// Engines that qualify for the compiled fast path (see [`Engine::has_fast_path`]) run it
    /// here, with the same results: sequentially below 8192 rows (rayon's task overhead would
    /// dominate), in parallel chunks of 4096 rows above.
    ///
    /// # Errors
    /// [`Error::WrongWidth`] if the slices do not hold whole rows of matching count,
    /// [`Error::NanInput`] for a NaN (on the fast path: the first NaN in the slice; otherwise
    /// the first offending row of whichever chunk reports first).
    pub fn evaluate_many(&self, inputs: &[f64], outputs: &mut [f64]) -> Result<(), Error> {
        let (ni, no) = self.check_rows(inputs, outputs)?;
        if ni == 0 {
            return self.evaluate_rows_fresh(inputs, outputs, ni, no, &mut self.state());
        }
        if let Some(f) = &self.fast {
            // NaN check up front (cheap, vectorised), so the kernel has no error path
            if let Some(k) = first_nan(inputs) {
                return Err(Error::NanInput {
                    variable: self.inputs[k % ni].name.clone(),
                });
            }
            let run = |i: &[f64], o: &mut [f64]| f.evaluate_rows(i, o);
            // one row takes tens of nanoseconds: below a few thousand rows rayon's task
            // overhead would dominate, so small batches run on the calling thread
            if inputs.len() / ni < 2 * FAST_CHUNK || no == 0 {
                run(inputs, outputs);
            } else {
                inputs
                    .par_chunks(ni * FAST_CHUNK)
                    .zip(outputs.par_chunks_mut(no * FAST_CHUNK))
                    .for_each(|(i, o)| run(i, o));
            }
            return Ok(());
        }
        const CHUNK: usize = 512;
        inputs
            .par_chunks(ni * CHUNK)
            .zip(outputs.par_chunks_mut(no.max(1) * CHUNK))
            .try_for_each_init(
                || self.state(),
                |state, (i, o)| self.evaluate_rows_fresh(i, o, ni, no, state),
            )
    }

    fn evaluate_rows_fresh(
        &self,
        inputs: &[f64],
        outputs: &mut [f64],
        ni: usize,
        no: usize,
        state: &mut State,
    ) -> Result<(), Error> {
        let rows = inputs
            .len()
            .checked_div(ni)
            .unwrap_or(outputs.len() / no.max(1));
        for r in 0..rows {
            let row = &inputs[r * ni..(r + 1) * ni];
            state.values[ni..].fill(f64::NAN);
            state.previous.fill(f64::NAN);
            let e = self.evaluate(row, state)?;
            outputs[r * no..(r + 1) * no].copy_from_slice(e.outputs);
        }
        Ok(())
    }

    /// Evaluates the rows in order with one state carried from row to row (a time series;
    /// `lock_previous` sees the previous row). Single-threaded.
    pub fn evaluate_sequence(
        &self,
        inputs: &[f64],
        outputs: &mut [f64],
        state: &mut State,
    ) -> Result<(), Error> {
        let (ni, no) = self.check_rows(inputs, outputs)?;
        let rows = inputs.len().checked_div(ni).unwrap_or(0);
        for r in 0..rows {
            let e = self.evaluate(&inputs[r * ni..(r + 1) * ni], state)?;
            outputs[r * no..(r + 1) * no].copy_from_slice(e.outputs);
        }
        Ok(())
    }

    fn check_rows(&self, inputs: &[f64], outputs: &[f64]) -> Result<(usize, usize), Error> {
        let ni = self.inputs.len();
        let no = self.outputs.len();
        if ni > 0 && !inputs.len().is_multiple_of(ni) {
            return Err(Error::WrongWidth {
                what: "input values (a multiple of the input count)",
                expected: ni,
                got: inputs.len(),
            });
        }
        let rows = inputs.len().checked_div(ni).unwrap_or(0);
        if outputs.len() != rows * no {
            return Err(Error::WrongWidth {
                what: "output values (rows × outputs)",
                expected: rows * no,
                got: outputs.len(),
            });
        }
        Ok((ni, no))
    }

    fn process(&self, inputs: &[f64], state: &mut State) {
        let c = &self.compiled;
        let ni = self.inputs.len();
        for (k, (v, &x)) in self.inputs.iter().zip(inputs).enumerate() {
            state.values[k] = if v.lock_range {
                bound(x, v.minimum, v.maximum)
            } else {
                x
            };
        }
        {
            let State {
                values,
                memberships,
                ..
            } = state;
            let env = Env {
                inputs: &values[..ni],
                values,
            };
            // the triangle (by far the most common input term) inline from a compact table;
            // every other shape dispatches through Term::membership
            for (m, fast) in memberships.iter_mut().zip(&c.input_terms) {
                *m = match *fast {
                    InputTerm::Triangle {
                        input,
                        left,
                        top,
                        right,
                        height,
                    } => triangle(values[input], left, top, right, height),
                    InputTerm::General { input, term } => self.inputs[input].terms[term]
                        .term
                        .membership(values[input], &env),
                };
            }
        }
        for a in &mut state.activated {
            a.clear();
        }
        for block in &c.blocks {
            if block.enabled {
                self.activate(block, state);
            }
        }
        for o in 0..self.outputs.len() {
            self.defuzzify(o, state);
        }
    }

    fn node_value(&self, node: &Node, block: &CompiledBlock, state: &State) -> f64 {
        match node {
            Node::Membership(k) => state.memberships[*k],
            Node::Conjunction(ks) => {
                // built only from two or more memberships (`compile_node`): never empty
                let mut r = state.memberships[ks[0]];
                for &k in &ks[1..] {
                    r = block.conjunction.compute(r, state.memberships[k]);
                }
                r
            }
            Node::Hedged { source, hedges } => {
                let mut r = match *source {
                    Source::Membership(k) => state.memberships[k],
                    Source::Output { output, term } => {
                        let agg = self.outputs[output].aggregation;
                        let mut r = 0.0;
                        for a in &state.activated[output] {
                            if a.term == term {
                                r = match agg {
                                    Some(s) => s.compute(r, a.degree),
                                    None => r + a.degree,
                                };
                            }
                        }
                        r
                    }
                    Source::Any => f64::NAN,
                };
                for h in hedges.iter().rev() {
                    r = h.apply(r);
                }
                r
            }
            Node::Zero => 0.0,
            Node::And(a, b) => block.conjunction.compute(
                self.node_value(a, block, state),
                self.node_value(b, block, state),
            ),
            Node::Or(a, b) => block.disjunction.compute(
                self.node_value(a, block, state),
                self.node_value(b, block, state),
            ),
        }
    }

    fn rule_degree(&self, r: usize, block: &CompiledBlock, state: &mut State) -> f64 {
        let rule = &self.compiled.rules[r];
        let d = rule.weight * self.node_value(&rule.node, block, state);
        state.degrees[r] = d;
        state.triggered[r] = false;
        d
    }

    fn trigger(&self, r: usize, block: &CompiledBlock, state: &mut State) {
        let degree = state.degrees[r];
        if !fires(degree) {
            return;
        }
        state.triggered[r] = true;
        let rule = &self.compiled.rules[r];
        if let [c] = rule.conclusions.as_slice() {
            if c.hedges.is_empty() {
                if self.outputs[c.output].enabled {
                    state.activated[c.output].push(Activated {
                        term: self.term_of(r, c),
                        degree,
                        implication: block.implication,
                    });
                }
                return;
            }
        }
        // fuzzylite carries the hedged degree on to the next conclusion; so do we
        let mut d = degree;
        for c in &self.compiled.rules[r].conclusions {
            if !self.outputs[c.output].enabled {
                continue;
            }
            for h in c.hedges.iter().rev() {
                d = h.apply(d);
            }
            state.activated[c.output].push(Activated {
                term: c.term,
                degree: d,
                implication: block.implication,
            });
        }
    }

    fn activate_sparse(&self, block: &CompiledBlock, index: &SparseIndex, state: &mut State) {
        state.degrees[block.rules.clone()].fill(0.0);
        state.triggered[block.rules.clone()].fill(false);
        let mut fired = std::mem::take(&mut state.fired);
        fired.clear();
        for (p, &(offset, n)) in index.pivots.iter().enumerate() {
            let nz = &mut state.nonzero[p];
            nz.clear();
            nz.extend((0..n).filter(|&t| state.memberships[offset + t] != 0.0));
        }
        let one = [0usize];
        // a sparse index has one or two pivots (`sparse_index`), one `nonzero` list each
        let (first, second): (&[usize], &[usize]) = match index.pivots.len() {
            1 => (&state.nonzero[0], &one),
            _ => (&state.nonzero[0], &state.nonzero[1]),
        };
        let n2 = index.pivots.get(1).map_or(1, |p| p.1);
        for &a in first {
            for &b in second {
                let key = a * n2 + b;
                let bucket =
                    &index.rules[index.starts[key] as usize..index.starts[key + 1] as usize];
                for &r in bucket {
                    let r = r as usize;
                    // every indexed rule is a conjunction of memberships (`conjunction_members`),
                    // so `ks` is never empty
                    let ks = &index.members[r - block.rules.start];
                    let m = &state.memberships;
                    let mut v = m[ks[0]];
                    for &k in &ks[1..] {
                        v = block.conjunction.compute(v, m[k]);
                    }
                    fired.push((r, self.compiled.rules[r].weight * v));
                }
            }
        }
        // trigger in rule order, as the full scan does
        fired.sort_unstable_by_key(|f| f.0);
        for &(r, d) in &fired {
            state.degrees[r] = d;
            self.trigger(r, block, state);
        }
        state.fired = fired;
    }

    fn activate(&self, block: &CompiledBlock, state: &mut State) {
        if let Some(index) = &block.sparse {
            return self.activate_sparse(block, index, state);
        }
        let rules = block.rules.clone();
        match block.activation {
            Activation::General => {
                for r in rules {
                    self.rule_degree(r, block, state);
                    self.trigger(r, block, state);
                }
            }
            Activation::First {
                rules: n,
                threshold,
            }
            | Activation::Last {
                rules: n,
                threshold,
            } => {
                let mut fired = 0;
                let order: Box<dyn Iterator<Item = usize>> =
                    if matches!(block.activation, Activation::First { .. }) {
                        Box::new(rules)
                    } else {
                        Box::new(rules.rev())
                    };
                for r in order {
                    let d = self.rule_degree(r, block, state);
                    if fired < n && fires(d) && d >= threshold {
                        self.trigger(r, block, state);
                        fired += 1;
                    }
                }
            }
            Activation::Highest { rules: n } | Activation::Lowest { rules: n } => {
                let highest = matches!(block.activation, Activation::Highest { .. });
                let mut order = std::mem::take(&mut state.order);
                order.clear();
                for r in rules {
                    let d = self.rule_degree(r, block, state);
                    if fires(d) {
                        order.push((if highest { -d } else { d }, r));
                    }
                }
                order.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                for &(_, r) in order.iter().take(n) {
                    self.trigger(r, block, state);
                }
                state.order = order;
            }
            Activation::Proportional => {
                let mut sum = 0.0;
                for r in rules.clone() {
                    let d = self.rule_degree(r, block, state);
                    if fires(d) {
                        sum += d;
                    }
                }
                for r in rules {
                    if fires(state.degrees[r]) {
                        state.degrees[r] /= sum;
                        self.trigger(r, block, state);
                    }
                }
            }
            Activation::Threshold {
                comparator,
                threshold,
            } => {
                for r in rules {
                    let d = self.rule_degree(r, block, state);
                    if comparator.compare(d, threshold) {
                        self.trigger(r, block, state);
                    }
                }
            }
        }
    }

    fn defuzzify(&self, o: usize, state: &mut State) {
        let var = &self.outputs[o];
        if !var.enabled {
            return;
        }
        let ni = self.inputs.len();
        let slot = ni + o;
        if state.values[slot].is_finite() {
            state.previous[o] = state.values[slot];
        }
        let result = if state.activated[o].is_empty() {
            if var.lock_previous && !state.previous[o].is_nan() {
                state.previous[o]
            } else {
                var.default_value
            }
        } else {
            match var.defuzzifier {
                Some(d @ Defuzzifier::WeightedAverage(kind))
                | Some(d @ Defuzzifier::WeightedSum(kind)) => {
                    self.weighted(o, kind, matches!(d, Defuzzifier::WeightedAverage(_)), state)
                }
                Some(d) => self.integral(o, d, state),
                None => var.default_value, // unreachable: build() requires a defuzzifier
            }
        };
        state.values[slot] = if var.lock_range {
            bound(result, var.minimum, var.maximum)
        } else {
            result
        };
    }

    fn weighted(&self, o: usize, kind: WeightedKind, average: bool, state: &State) -> f64 {
        let var = &self.outputs[o];
        let activated = &state.activated[o];
        let ni = self.inputs.len();
        let env = Env {
            inputs: &state.values[..ni],
            values: &state.values,
        };
        let ts = match kind {
            WeightedKind::TakagiSugeno => true,
            WeightedKind::Tsukamoto => false,
            // `defuzzify` calls this only with at least one activated term
            WeightedKind::Automatic => var.terms[activated[0].term].term.is_takagi_sugeno(),
        };
        let mut sum = 0.0;
        let mut weights = 0.0;
        if let (true, Some(values)) = (ts, &self.compiled.constants[o]) {
            for a in activated {
                sum += a.degree * values[a.term];
                weights += a.degree;
            }
            return if average { sum / weights } else { sum };
        }
        for a in activated {
            let term = &var.terms[a.term].term;
            let w = a.degree;
            let z = if ts {
                term.membership(w, &env)
            } else {
                term.tsukamoto(w, &env)
            };
            sum += w * z;
            weights += w;
        }
        if average {
            sum / weights
        } else {
            sum
        }
    }

    fn integral(&self, o: usize, defuzzifier: Defuzzifier, state: &mut State) -> f64 {
        let var = &self.outputs[o];
        let out = &self.compiled.outputs[o];
        let res = out.resolution;
        let ni = self.inputs.len();
        let agg = var.aggregation.unwrap_or(SNorm::Maximum);
        let State {
            values,
            activated,
            buffer,
            term_degree,
            ..
        } = state;
        let env = Env {
            inputs: &values[..ni],
            values,
        };
        let buf = &mut buffer[..res];
        buf.fill(0.0);
        let activated = &activated[o];
        let mut accumulate = |a: &Activated| {
            let imp = a.implication.unwrap_or(TNorm::Minimum);
            let term = &var.terms[a.term].term;
            if out.tabulated[a.term] {
                let range = if out.skip_zeros {
                    out.support[a.term].clone()
                } else {
                    0..res
                };
                let row = &out.table[a.term * res..(a.term + 1) * res];
                accumulate_row(&mut buf[range.clone()], &row[range], a.degree, imp, agg);
            } else {
                for (b, &x) in buf.iter_mut().zip(&out.samples) {
                    *b = agg.compute(*b, imp.compute(term.membership(x, &env), a.degree));
                }
            }
        };
        if out.merge_max {
            let degrees = &mut term_degree[..var.terms.len()];
            degrees.fill(f64::NEG_INFINITY);
            for a in activated {
                if a.degree > degrees[a.term] || degrees[a.term] == f64::NEG_INFINITY {
                    degrees[a.term] = if degrees[a.term] == f64::NEG_INFINITY {
                        a.degree
                    } else {
                        a.degree.max(degrees[a.term])
                    };
                }
            }
            // non-empty: `defuzzify` handles "nothing activated" before integrating
            let implication = activated[0].implication;
            for (t, &d) in degrees.iter().enumerate() {
                if d != f64::NEG_INFINITY {
                    accumulate(&Activated {
                        term: t,
                        degree: d,
                        implication,
                    });
                }
            }
        } else {
            for a in activated {
                accumulate(a);
            }
        }
        defuzzify_samples(defuzzifier, buf, &out.samples, var.minimum, var.maximum)
    }

    /// fuzzylite's `restart` is [`State::reset`]; this is a shortcut for a fresh state's
    /// single evaluation, allocating a state (for scripts and tests, not hot loops).
    pub fn evaluate_once(&self, inputs: &[f64]) -> Result<Vec<f64>, Error> {
        let mut s = self.state();
        Ok(self.evaluate(inputs, &mut s)?.outputs.to_vec())
    }
}

/// The index of the first NaN. `position` alone stops at each value to test it; checking
/// blocks without an early exit first vectorises (the batch kernels are fast enough for a
/// scalar scan of the inputs to cost several percent).
fn first_nan(xs: &[f64]) -> Option<usize> {
    const BLOCK: usize = 256;
    let (k, block) = xs
        .chunks(BLOCK)
        .enumerate()
        .find(|(_, c)| c.iter().fold(false, |any, v| any | v.is_nan()))?;
    Some(k * BLOCK + block.iter().position(|v| v.is_nan())?)
}

/// A finite triangle with `left < top < right` (the general path's inline form; the fast path
/// calls the same function so both agree bit for bit).
#[inline(always)]
fn triangle(x: f64, left: f64, top: f64, right: f64, height: f64) -> f64 {
    if x <= left || x >= right {
        0.0
    } else if x < top {
        height * (x - left) / (top - left)
    } else if x == top {
        height
    } else {
        height * (right - x) / (right - top)
    }
}

#[inline]
fn bound(x: f64, minimum: f64, maximum: f64) -> f64 {
    if x > maximum {
        maximum
    } else if x < minimum {
        minimum
    } else {
        x
    }
}

#[inline]
fn accumulate_row(buf: &mut [f64], row: &[f64], degree: f64, imp: TNorm, agg: SNorm) {
    match (agg, imp) {
        // the common Mamdani case, written so it vectorises
        (SNorm::Maximum, TNorm::Minimum) => {
            for (b, &m) in buf.iter_mut().zip(row) {
                let v = if degree < m { degree } else { m };
                *b = if v > *b { v } else { *b };
            }
        }
        (SNorm::Maximum, TNorm::AlgebraicProduct) => {
            for (b, &m) in buf.iter_mut().zip(row) {
                let v = m * degree;
                *b = if v > *b { v } else { *b };
            }
        }
        _ => {
            for (b, &m) in buf.iter_mut().zip(row) {
                *b = agg.compute(*b, imp.compute(m, degree));
            }
        }
    }
}

fn defuzzify_samples(d: Defuzzifier, y: &[f64], x: &[f64], minimum: f64, maximum: f64) -> f64 {
    let n = y.len();
    match d {
        Defuzzifier::Centroid { .. } => {
            let mut area = 0.0;
            let mut xc = 0.0;
            for (&yi, &xi) in y.iter().zip(x) {
                xc += yi * xi;
                area += yi;
            }
            xc / area
        }
        Defuzzifier::Bisector { .. } => {
            let dx = (maximum - minimum) / n as f64;
            let (mut left, mut right) = (0usize, 0usize);
            let (mut x_left, mut x_right) = (minimum, maximum);
            let (mut left_area, mut right_area) = (0.0, 0.0);
            for _ in 0..n {
                if left_area <= right_area {
                    x_left = minimum + (left as f64 + 0.5) * dx;
                    left_area += y[left];
                    left += 1;
                } else {
                    x_right = maximum - (right as f64 + 0.5) * dx;
                    right_area += y[n - 1 - right];
                    right += 1;
                }
            }
            (left_area * x_right + right_area * x_left) / (left_area + right_area)
        }
        // fuzzylite 7's maxima: every sample equal to the (positive) maximum counts, across
        // plateaus (the mean of the first plateau alone misses laundry.fld by 16); no positive
        // maximum, or a NaN sample, is NaN
        Defuzzifier::SmallestOfMaximum { .. }
        | Defuzzifier::LargestOfMaximum { .. }
        | Defuzzifier::MeanOfMaximum { .. } => {
            let mut y_max = f64::NEG_INFINITY;
            for &yi in y {
                if yi.is_nan() {
                    return f64::NAN;
                }
                if yi > y_max {
                    y_max = yi;
                }
            }
            if y_max <= 0.0 {
                return f64::NAN;
            }
            let at_max = || {
                y.iter()
                    .zip(x)
                    .filter(|(&yi, _)| yi == y_max)
                    .map(|(_, &xi)| xi)
            };
            match d {
                Defuzzifier::SmallestOfMaximum { .. } => at_max().next().unwrap_or(f64::NAN),
                Defuzzifier::LargestOfMaximum { .. } => at_max().next_back().unwrap_or(f64::NAN),
                _ => {
                    let (sum, count) = at_max().fold((0.0, 0usize), |(s, n), xi| (s + xi, n + 1));
                    sum / count as f64
                }
            }
        }
        Defuzzifier::WeightedAverage(_) | Defuzzifier::WeightedSum(_) => f64::NAN,
    }
}

fn compile(
    inputs: &[InputVariable],
    outputs: &[OutputVariable],
    blocks: &[RuleBlock],
    rules: &[Vec<Rule>],
) -> Result<Compiled, Error> {
    let mut term_offsets = Vec::with_capacity(inputs.len());
    let mut n_input_terms = 0;
    for v in inputs {
        term_offsets.push(n_input_terms);
        n_input_terms += v.terms.len();
    }
    let mut capacity = vec![0usize; outputs.len()];
    let mut implications: Vec<Vec<Option<TNorm>>> = vec![Vec::new(); outputs.len()];
    let mut compiled_rules = Vec::new();
    let mut compiled_blocks = Vec::new();
    for (b, parsed) in blocks.iter().zip(rules) {
        let start = compiled_rules.len();
        for r in parsed {
            let node = compile_node(&r.antecedent, inputs, outputs, &term_offsets);
            let conclusions = r
                .consequent
                .iter()
                .map(|c| {
                    capacity[c.output] += 1;
                    if !implications[c.output].contains(&b.implication) {
                        implications[c.output].push(b.implication);
                    }
                    CompiledConclusion {
                        output: c.output,
                        term: c.term,
                        hedges: c.hedges.clone(),
                    }
                })
                .collect();
            compiled_rules.push(CompiledRule {
                node,
                weight: r.weight,
                conclusions,
            });
        }
        let conjunction = b.conjunction.unwrap_or(TNorm::Minimum);
        let sparse = sparse_index(
            &compiled_rules[start..],
            start,
            b.activation,
            conjunction,
            inputs,
            &term_offsets,
        );
        compiled_blocks.push(CompiledBlock {
            enabled: b.enabled,
            conjunction,
            disjunction: b.disjunction.unwrap_or(SNorm::Maximum),
            implication: b.implication,
            activation: b.activation,
            rules: start..compiled_rules.len(),
            sparse,
        });
    }
    let mut compiled_outputs = Vec::with_capacity(outputs.len());
    let mut max_resolution = 0;
    for (o, v) in outputs.iter().enumerate() {
        let concluded = capacity[o] > 0;
        if concluded && v.defuzzifier.is_none() {
            return Err(Error::invalid_engine(format!(
                "output '{}' is concluded by rules but has no defuzzifier",
                v.name
            )));
        }
        let resolution = v.defuzzifier.and_then(|d| d.resolution()).unwrap_or(0);
        if v.defuzzifier.is_some_and(|d| d.resolution().is_some())
            && !(1..=MAX_RESOLUTION).contains(&resolution)
        {
            return Err(Error::invalid_engine(format!(
                "output '{}': the resolution must be between 1 and {MAX_RESOLUTION}, got {resolution}",
                v.name
            )));
        }
        if concluded && resolution > 0 {
            if v.aggregation.is_none() {
                return Err(Error::invalid_engine(format!(
                    "output '{}' uses the {} defuzzifier, which needs an aggregation (e.g. Maximum)",
                    v.name,
                    v.defuzzifier.map_or("", |d| d.name())
                )));
            }
            if implications[o].contains(&None) {
                return Err(Error::invalid_engine(format!(
                    "output '{}' uses an integral defuzzifier, so the rule blocks concluding it need an implication",
                    v.name
                )));
            }
            if !(v.minimum.is_finite() && v.maximum.is_finite()) {
                return Err(Error::invalid_engine(format!(
                    "output '{}' uses an integral defuzzifier, which needs a finite range",
                    v.name
                )));
            }
        }
        let mut out = CompiledOutput {
            resolution,
            samples: Vec::new(),
            table: Vec::new(),
            tabulated: vec![false; v.terms.len()],
            support: vec![0..0; v.terms.len()],
            merge_max: v.aggregation == Some(SNorm::Maximum) && implications[o].len() == 1,
            skip_zeros: matches!(
                v.aggregation,
                Some(
                    SNorm::Maximum | SNorm::AlgebraicSum | SNorm::UnboundedSum | SNorm::EinsteinSum
                )
            ),
            capacity: capacity[o],
        };
        if resolution > 0 {
            let dx = (v.maximum - v.minimum) / resolution as f64;
            out.samples = (0..resolution)
                .map(|i| v.minimum + (i as f64 + 0.5) * dx)
                .collect();
            if v.terms.len() * resolution <= MAX_TABLE {
                out.table = vec![0.0; v.terms.len() * resolution];
                for (t, term) in v.terms.iter().enumerate() {
                    if !term.term.is_static() {
                        continue;
                    }
                    out.tabulated[t] = true;
                    let row = &mut out.table[t * resolution..(t + 1) * resolution];
                    for (r, &x) in row.iter_mut().zip(&out.samples) {
                        *r = term.term.membership_at(x);
                    }
                    let lo = row.iter().position(|&m| m != 0.0).unwrap_or(0);
                    let hi = row.iter().rposition(|&m| m != 0.0).map_or(0, |i| i + 1);
                    out.support[t] = lo..hi.max(lo);
                }
            }
            max_resolution = max_resolution.max(resolution);
        }
        compiled_outputs.push(out);
    }
    let mut input_terms = Vec::with_capacity(n_input_terms);
    for (input, v) in inputs.iter().enumerate() {
        for (term, t) in v.terms.iter().enumerate() {
            input_terms.push(match t.term {
                Term::Triangle {
                    left,
                    top,
                    right,
                    height,
                } if left.is_finite() && right.is_finite() && left < top && top < right => {
                    InputTerm::Triangle {
                        input,
                        left,
                        top,
                        right,
                        height,
                    }
                }
                _ => InputTerm::General { input, term },
            });
        }
    }
    Ok(Compiled {
        n_input_terms,
        input_terms,
        rules: compiled_rules,
        blocks: compiled_blocks,
        outputs: compiled_outputs,
        max_resolution,
        max_output_terms: outputs.iter().map(|v| v.terms.len()).max().unwrap_or(0),
        max_input_terms: inputs.iter().map(|v| v.terms.len()).max().unwrap_or(0),
        constants: outputs
            .iter()
            .map(|v| {
                v.terms
                    .iter()
                    .map(|t| match t.term {
                        Term::Constant { value } => Some(value),
                        _ => None,
                    })
                    .collect()
            })
            .collect(),
    })
}

/// The membership indices a rule's antecedent folds, if it is a plain conjunction.
fn conjunction_members(node: &Node) -> Option<&[usize]> {
    match node {
        Node::Membership(k) => Some(std::slice::from_ref(k)),
        Node::Conjunction(ks) => Some(ks),
        _ => None,
    }
}

fn sparse_index(
    rules: &[CompiledRule],
    first: usize,
    activation: Activation,
    conjunction: TNorm,
    inputs: &[InputVariable],
    offsets: &[usize],
) -> Option<SparseIndex> {
    // BoundedDifference has T(0, x) = x - 1 > 0 for heights above 1: no skipping there
    if activation != Activation::General
        || conjunction == TNorm::BoundedDifference
        || rules.is_empty()
    {
        return None;
    }
    let members: Vec<&[usize]> = rules
        .iter()
        .map(|r| conjunction_members(&r.node))
        .collect::<Option<_>>()?;
    let var_of = |k: usize| offsets.iter().rposition(|&o| o <= k).unwrap_or(0);
    // inputs every rule tests, most terms first (the most selective pivots)
    let mut common: Vec<usize> = (0..inputs.len())
        .filter(|&v| {
            !inputs[v].terms.is_empty() && members.iter().all(|m| m.iter().any(|&k| var_of(k) == v))
        })
        .collect();
    if common.is_empty() {
        return None;
    }
    common.sort_by_key(|&v| std::cmp::Reverse(inputs[v].terms.len()));
    common.truncate(2);
    let pivots: Vec<(usize, usize)> = common
        .iter()
        .map(|&v| (offsets[v], inputs[v].terms.len()))
        .collect();
    let buckets = pivots.iter().map(|p| p.1).product::<usize>();
    let mut lists: Vec<Vec<u32>> = vec![Vec::new(); buckets];
    for (r, m) in members.iter().enumerate() {
        let mut key = 0;
        for &(offset, n) in &pivots {
            let k = *m.iter().find(|&&k| k >= offset && k < offset + n)?;
            key = key * n + (k - offset);
        }
        lists[key].push(u32::try_from(first + r).ok()?);
    }
    let mut starts = Vec::with_capacity(buckets + 1);
    let mut flat = Vec::with_capacity(rules.len());
    for l in lists {
        starts.push(u32::try_from(flat.len()).ok()?);
        flat.extend(l);
    }
    starts.push(u32::try_from(flat.len()).ok()?);
    let members = members.iter().map(|m| m.to_vec()).collect();
    Some(SparseIndex {
        pivots,
        members,
        starts,
        rules: flat,
    })
}

fn compile_node(
    e: &Expression,
    inputs: &[InputVariable],
    outputs: &[OutputVariable],
    offsets: &[usize],
) -> Node {
    match e {
        Expression::Proposition(p) => {
            let (enabled, source) = match (p.variable, p.term) {
                (VariableRef::Input(i), Some(t)) => {
                    (inputs[i].enabled, Source::Membership(offsets[i] + t))
                }
                (VariableRef::Output(o), Some(t)) => {
                    (outputs[o].enabled, Source::Output { output: o, term: t })
                }
                (VariableRef::Input(i), None) => (inputs[i].enabled, Source::Any),
                (VariableRef::Output(o), None) => (outputs[o].enabled, Source::Any),
            };
            if !enabled {
                return Node::Zero;
            }
            match source {
                Source::Membership(k) if p.hedges.is_empty() => Node::Membership(k),
                source => Node::Hedged {
                    source,
                    hedges: p.hedges.clone(),
                },
            }
        }
        Expression::And(a, b) => {
            let left = compile_node(a, inputs, outputs, offsets);
            let right = compile_node(b, inputs, outputs, offsets);
            match (left, right) {
                (Node::Membership(x), Node::Membership(y)) => Node::Conjunction(vec![x, y]),
                (Node::Conjunction(mut xs), Node::Membership(y)) => {
                    xs.push(y);
                    Node::Conjunction(xs)
                }
                (l, r) => Node::And(Box::new(l), Box::new(r)),
            }
        }
        Expression::Or(a, b) => Node::Or(
            Box::new(compile_node(a, inputs, outputs, offsets)),
            Box::new(compile_node(b, inputs, outputs, offsets)),
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::examples::{mamdani_5x5x5, paper_servo_controller};

    fn without_index(e: &Engine) -> Engine {
        let mut plain = e.clone();
        for b in &mut Arc::make_mut(&mut plain.compiled).blocks {
            b.sparse = None;
        }
        plain.fast = None;
        plain
    }

    #[test]
    fn first_nan_finds_the_first_of_several_in_any_block() {
        let mut xs = vec![0.0; 1000];
        assert_eq!(first_nan(&xs), None);
        assert_eq!(first_nan(&[]), None);
        for (at, also) in [(0, 999), (255, 256), (256, 300), (999, 999), (600, 601)] {
            let mut ys = xs.clone();
            ys[at] = f64::NAN;
            ys[also] = f64::NAN;
            assert_eq!(first_nan(&ys), Some(at));
        }
        xs[999] = f64::NAN;
        assert_eq!(first_nan(&xs[..999]), None);
    }

    #[test]
    fn sparse_rule_index_matches_the_full_scan() {
        for e in [
            paper_servo_controller().unwrap(),
            mamdani_5x5x5(100).unwrap(),
        ] {
            assert!(e.compiled.blocks[0].sparse.is_some());
            let plain = without_index(&e);
            let (mut s1, mut s2) = (e.state(), plain.state());
            let d = e.inputs().len();
            for i in 0..500 {
                let x: Vec<f64> = (0..d)
                    .map(|k| {
                        let v = &e.inputs()[k];
                        let u = ((i as f64 + 0.5) * [0.618_034, 0.414_214, 0.732_051][k]).fract();
                        v.minimum + u * (v.maximum - v.minimum)
                    })
                    .collect();
                let a = e.evaluate(&x, &mut s1).unwrap();
                let b = plain.evaluate(&x, &mut s2).unwrap();
                assert_eq!(a.outputs, b.outputs, "{x:?}");
                assert_eq!(a.rule_activations, b.rule_activations);
                assert_eq!(a.triggered, b.triggered);
            }
        }
    }

    #[test]
    fn a_state_from_an_engine_of_another_resolution_is_an_error_not_a_panic() {
        let (coarse, fine) = (mamdani_5x5x5(10).unwrap(), mamdani_5x5x5(1000).unwrap());
        let mut small = coarse.state();
        let e = fine.evaluate(&[0.1, 0.2, 0.3], &mut small).unwrap_err();
        assert!(matches!(e, Error::InvalidEngine { .. }), "{e}");
        // a larger sample buffer is fine: the engine uses only its own resolution
        let mut large = fine.state();
        let y = coarse
            .evaluate(&[0.1, 0.2, 0.3], &mut large)
            .unwrap()
            .outputs[0];
        assert_eq!(y, coarse.evaluate_once(&[0.1, 0.2, 0.3]).unwrap()[0]);
        // every other engine's state, either way round, on every path
        let engines = [
            paper_servo_controller().unwrap(),
            without_index(&paper_servo_controller().unwrap()),
            coarse,
            fine,
            crate::examples::paper_servo_controller_for(&crate::examples::ServoRanges::for_frame(
                640.0, 50.0,
            ))
            .unwrap(),
        ];
        for a in &engines {
            for b in &engines {
                let mut s = b.state();
                let x = vec![0.25; a.inputs().len()];
                if let Ok(e) = a.evaluate(&x, &mut s) {
                    assert_eq!(e.outputs, a.evaluate_once(&x).unwrap().as_slice());
                }
            }
        }
    }

    /// The paper's controller over a fixed set of inputs, through every path.
    fn responses(e: &Engine) -> Vec<f64> {
        let xs: Vec<f64> = (0..400)
            .flat_map(|i| {
                let u = ((i as f64 + 0.5) * 0.618_034).fract();
                let v = ((i as f64 + 0.5) * 0.414_214).fract();
                [-200.0 + 400.0 * u, -5.0 + 40.0 * v]
            })
            .collect();
        let mut batch = vec![0.0; 400];
        e.evaluate_many(&xs, &mut batch).unwrap();
        let mut state = e.state();
        for (row, b) in xs.chunks(2).zip(&batch) {
            assert_eq!(e.evaluate(row, &mut state).unwrap().outputs[0], *b);
            assert_eq!(without_index(e).evaluate_once(row).unwrap()[0], *b);
        }
        batch
    }

    #[test]
    fn with_consequents_is_the_engine_built_from_the_changed_table() {
        use crate::biofam::{biofam, PAPER_TABLE_2};
        let base = paper_servo_controller().unwrap();
        let labels = ["NL", "NM", "NS", "ZE", "PS", "PM", "PL"];
        let genome: Vec<usize> = (0..28).map(|k| (k * 5 + 3) % 7).collect();
        let mutant = base.with_consequents(&genome).unwrap();
        let table: Vec<Vec<&str>> = genome
            .chunks(4)
            .map(|r| r.iter().map(|&t| labels[t]).collect())
            .collect();
        let v = base.inputs().to_vec();
        let rebuilt = biofam(
            "paper_servo",
            v[0].clone(),
            v[1].clone(),
            base.outputs()[0].clone(),
            &table,
            TNorm::Minimum,
        )
        .unwrap();
        assert_eq!(mutant.rule_blocks(), rebuilt.rule_blocks());
        assert!(mutant.has_fast_path());
        // the patched kernel tables are the ones a fresh compile makes
        assert_eq!(format!("{:?}", mutant.fast), format!("{:?}", rebuilt.fast));
        assert_eq!(mutant.rules(0), rebuilt.rules(0));
        assert_eq!(responses(&mutant), responses(&rebuilt));
        assert_ne!(responses(&mutant), responses(&base));
        // and back: the original genome restores the original engine's behaviour
        let table2: Vec<usize> = PAPER_TABLE_2
            .iter()
            .flatten()
            .map(|l| labels.iter().position(|x| x == l).unwrap())
            .collect();
        assert_eq!(
            base.consequents(),
            table2.iter().map(|&t| Some(t)).collect::<Vec<_>>()
        );
        let back = mutant.with_consequents(&table2).unwrap();
        assert_eq!(back.rule_blocks(), base.rule_blocks());
        assert_eq!(responses(&back), responses(&base));
        // bad genomes
        assert!(matches!(
            base.with_consequents(&genome[..27]),
            Err(Error::WrongWidth { .. })
        ));
        let mut bad = genome.clone();
        bad[9] = 7;
        assert!(matches!(
            base.with_consequents(&bad),
            Err(Error::InvalidEngine { .. })
        ));
    }

    #[test]
    fn with_gains_scales_universes_and_outputs() {
        let base = paper_servo_controller().unwrap();
        let g = base.with_gains(&[2.0, 0.5], &[1.5]).unwrap();
        assert_eq!(
            (g.inputs()[0].minimum, g.inputs()[0].maximum),
            (-320.0, 320.0)
        );
        assert_eq!(g.inputs()[1].maximum, 15.0);
        assert_eq!(g.outputs()[0].maximum, 60.0);
        assert!(g.has_fast_path());
        for i in 0..300 {
            let e = -200.0 + 400.0 * ((i as f64 + 0.5) * 0.618_034).fract();
            let v = -5.0 + 40.0 * ((i as f64 + 0.5) * 0.414_214).fract();
            let a = base.evaluate_once(&[e, v]).unwrap()[0];
            let b = g.evaluate_once(&[2.0 * e, 0.5 * v]).unwrap()[0];
            assert!((b - 1.5 * a).abs() < 1e-9, "{e} {v}: {a} {b}");
        }
        // the rebuild-free equivalent a tuner can use: scale the signals instead
        for i in 0..300 {
            let e = -400.0 + 800.0 * ((i as f64 + 0.5) * 0.618_034).fract();
            let v = -5.0 + 40.0 * ((i as f64 + 0.5) * 0.414_214).fract();
            let a = g.evaluate_once(&[e, v]).unwrap()[0];
            let b = 1.5 * base.evaluate_once(&[e / 2.0, v / 0.5]).unwrap()[0];
            assert!((a - b).abs() < 1e-9, "{e} {v}: {a} {b}");
        }
        // unit gains change nothing
        assert_eq!(
            responses(&base.with_gains(&[1.0, 1.0], &[1.0]).unwrap()),
            responses(&base)
        );
        // a zero gain collapses a universe without panicking; the GA's range [0, 2] is usable
        for gains in [[0.0, 1.0], [1.0, 0.0], [0.0, 0.0]] {
            let z = base.with_gains(&gains, &[0.0]).unwrap();
            assert_eq!(z.evaluate_once(&[50.0, 3.0]).unwrap(), vec![0.0]);
            responses(&z);
        }
        assert!(matches!(
            base.with_gains(&[1.0], &[1.0]),
            Err(Error::WrongWidth { .. })
        ));
        for bad in [-1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                base.with_gains(&[bad, 1.0], &[1.0]),
                Err(Error::InvalidEngine { .. })
            ));
        }
    }

    #[test]
    fn engine_is_sync_and_batches_agree_with_single_calls() {
        fn assert_sync<T: Send + Sync>() {}
        assert_sync::<Engine>();
        let e = mamdani_5x5x5(100).unwrap();
        let xs: Vec<f64> = (0..3000)
            .map(|i| ((i as f64) * 0.618_034).fract() * 2.0 - 1.0)
            .collect();
        let mut out = vec![0.0; 1000];
        e.evaluate_many(&xs, &mut out).unwrap();
        for (row, o) in xs.chunks(3).zip(&out) {
            assert_eq!(e.evaluate_once(row).unwrap()[0], *o);
        }
        assert!(matches!(
            e.evaluate_many(&xs[..4], &mut out),
            Err(Error::WrongWidth { .. })
        ));
        let mut bad = xs.clone();
        bad[7] = f64::NAN;
        assert!(
            matches!(e.evaluate_many(&bad, &mut out), Err(Error::NanInput { ref variable }) if variable == "b")
        );
    }
}
