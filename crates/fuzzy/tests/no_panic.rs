//! No input makes the engine panic: garbage FLL and `.fis` text (valid files mutated at random,
//! seeded), and whatever engines survive evaluated on random inputs (NaN, infinities, huge
//! values), in batches, in sequences, with a state from another engine, and written back.
//! Every call must return, `Ok` or `Err`.

use std::panic::{catch_unwind, AssertUnwindSafe};

use fuzzy::Engine;

/// xorshift64*: a seeded generator, so a failure reproduces.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
    fn pick<'a>(&mut self, items: &[&'a str]) -> &'a str {
        items[self.below(items.len())]
    }
}

/// Tokens both formats are made of, and values that break arithmetic.
const TOKENS: &[&str] = &[
    "\n",
    " ",
    "  ",
    ":",
    "=",
    ",",
    "'",
    "[",
    "]",
    "(",
    ")",
    "%",
    "#",
    "//",
    "0",
    "1",
    "-1",
    "2",
    "0.5",
    "1.000",
    "0.990",
    "-2.300",
    "nan",
    "inf",
    "-inf",
    "1e308",
    "-1e308",
    "1e-320",
    "999999",
    "if",
    "then",
    "and",
    "or",
    "is",
    "with",
    "not",
    "very",
    "any",
    "Engine:",
    "InputVariable:",
    "OutputVariable:",
    "RuleBlock:",
    "rule:",
    "term:",
    "range:",
    "defuzzifier:",
    "Centroid",
    "Bisector",
    "WeightedAverage",
    "Tsukamoto",
    "activation:",
    "Highest",
    "Threshold",
    ">",
    "lock-previous:",
    "true",
    "aggregation:",
    "Maximum",
    "none",
    "Triangle",
    "Discrete",
    "Function",
    "Linear",
    "Constant",
    "x",
    "sin(",
    "[System]",
    "[Input1]",
    "[Output1]",
    "[Rules]",
    "MF1=",
    "'trimf'",
    "'discretemf'",
    "'function'",
    "'linear'",
    "Range=",
    "NumMFs=",
    "DefuzzMethod=",
    "'bisector'",
    "'wtaver'",
    "% softvision: Resolution=",
    "Resolution=",
    "0",
    "LockPrevious=1",
    "é",
    "\u{0}",
];

fn mutate(rng: &mut Rng, text: &str) -> String {
    let mut chars: Vec<char> = text.chars().collect();
    for _ in 0..1 + rng.below(4) {
        let at = rng.below(chars.len() + 1);
        match rng.below(5) {
            0 if !chars.is_empty() => {
                let end = (at + 1 + rng.below(12)).min(chars.len());
                chars.drain(at.min(end)..end);
            }
            1 | 2 => {
                let token: Vec<char> = rng.pick(TOKENS).chars().collect();
                chars.splice(at..at, token);
            }
            3 => {
                // a line repeated or moved
                let s: String = chars.iter().collect();
                let lines: Vec<&str> = s.lines().collect();
                if lines.is_empty() {
                    continue;
                }
                let mut lines: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
                let from = rng.below(lines.len());
                let line = lines[from].clone();
                let to = rng.below(lines.len());
                lines.insert(to, line);
                chars = lines.join("\n").chars().collect();
            }
            _ => chars.truncate(at),
        }
    }
    chars.into_iter().collect()
}

fn input_value(rng: &mut Rng, lo: f64, hi: f64) -> f64 {
    match rng.below(8) {
        0 => f64::NAN,
        1 => f64::INFINITY,
        2 => f64::NEG_INFINITY,
        3 => 1e300,
        4 => -1e300,
        _ => lo + (hi - lo) * (rng.below(1001) as f64 / 1000.0),
    }
}

/// Everything an engine offers, on random input; errors are fine, panics are not.
fn exercise(rng: &mut Rng, e: &Engine, other: &Engine) {
    let ni = e.inputs().len();
    let no = e.outputs().len();
    let row = |rng: &mut Rng| -> Vec<f64> {
        e.inputs()
            .iter()
            .map(|v| input_value(rng, v.minimum, v.maximum))
            .collect()
    };
    let mut state = e.state();
    for _ in 0..4 {
        let x = row(rng);
        let _ = e.evaluate(&x, &mut state);
        let _ = e.evaluate_once(&x);
    }
    // wrong lengths and a state from another engine
    let _ = e.evaluate(&[], &mut state);
    let _ = e.evaluate(&vec![0.5; ni + 1], &mut state);
    let _ = e.evaluate(&vec![0.5; ni], &mut other.state());
    let rows = 1 + rng.below(9);
    let xs: Vec<f64> = (0..rows).flat_map(|_| row(rng)).collect();
    let mut ys = vec![0.0; rows * no];
    let _ = e.evaluate_many(&xs, &mut ys);
    let _ = e.evaluate_sequence(&xs, &mut ys, &mut state);
    let _ = e.evaluate_many(&xs, &mut [0.0; 1]);
    let _ = e.evaluate_sequence(&xs[..xs.len() / 2], &mut ys, &mut other.state());
    let fll = e.to_fll();
    let _ = Engine::from_fll(&fll);
    if let Ok(fis) = e.to_fis() {
        let _ = Engine::from_fis(&fis);
    }
    let _ = e.coverage(1 + rng.below(5));
}

/// Mutated files per run (a few seconds at the test profile).
const CASES: usize = 8000;

#[test]
fn garbage_engine_text_and_inputs_never_panic() {
    let seeds = [
        fuzzy::examples::paper_servo_controller().expect("the paper's controller"),
        fuzzy::examples::mamdani_5x5x5(50).expect("the Mamdani example"),
    ];
    let mut texts: Vec<String> = Vec::new();
    for e in &seeds {
        texts.push(e.to_fll());
        texts.push(e.to_fis().expect("the examples are .fis-writable"));
    }
    let mut rng = Rng(0x5eed_f00d_u64);
    let (mut loaded, mut failures) = (0usize, Vec::new());
    // quiet: a panic is caught and reported with its input below
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    for case in 0..CASES {
        let base = &texts[case % texts.len()];
        let text = mutate(&mut rng, base);
        let seed = rng.next();
        let result = catch_unwind(AssertUnwindSafe(|| {
            let mut rng = Rng(seed | 1);
            let mut any = false;
            for e in [
                Engine::from_fll(&text),
                Engine::from_fll_fuzzylite(&text),
                Engine::from_fis(&text),
            ]
            .into_iter()
            .flatten()
            {
                any = true;
                exercise(&mut rng, &e, &seeds[0]);
            }
            any
        }));
        match result {
            Ok(true) => loaded += 1,
            Ok(false) => {}
            Err(panic) => {
                let message = panic
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_default();
                failures.push(format!("case {case}: {message}\n{text:?}"));
            }
        }
    }
    std::panic::set_hook(hook);
    eprintln!("{CASES} mutated files, {loaded} loaded as an engine and were exercised");
    assert!(
        loaded > 100,
        "the mutations should leave many engines loadable"
    );
    failures.truncate(3);
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}
