//! What a tuner pays per genome, counted in heap allocations (a figure that does not depend on
//! the machine): a consequent swap shares everything but the conclusions.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards every call to the system allocator unchanged; only counts.
#[allow(unsafe_code)]
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: the caller upholds `alloc`'s contract, which we pass on.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `System.alloc` with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations<T>(f: impl FnOnce() -> T) -> (T, usize) {
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    let out = f();
    (out, ALLOCATIONS.load(Ordering::Relaxed) - before)
}

#[test]
fn a_consequent_swap_copies_no_rules() {
    let base = fuzzy::examples::paper_servo_controller().unwrap();
    let genome: Vec<usize> = (0..28).map(|k| (k * 5 + 3) % 7).collect();
    let (mutant, swap) = allocations(|| base.with_consequents(&genome).unwrap());
    let (_, fresh) = allocations(|| {
        let labels = ["NL", "NM", "NS", "ZE", "PS", "PM", "PL"];
        let table: Vec<Vec<&str>> = genome
            .chunks(4)
            .map(|r| r.iter().map(|&t| labels[t]).collect())
            .collect();
        let v = base.inputs();
        fuzzy::biofam::biofam(
            "paper_servo",
            v[0].clone(),
            v[1].clone(),
            base.outputs()[0].clone(),
            &table,
            fuzzy::TNorm::Minimum,
        )
        .unwrap()
    });
    // name, description, the genome, and the fast path's per-rule and per-cell values
    assert!(swap <= 10, "with_consequents allocated {swap} times");
    assert!(
        fresh > 20 * swap,
        "a rebuild from text allocates {fresh} times"
    );
    // evaluating the variant allocates nothing either
    let mut state = mutant.state();
    let (_, eval) = allocations(|| {
        mutant
            .evaluate(&[-40.0, 12.0], &mut state)
            .map(|e| e.outputs[0])
    });
    assert_eq!(eval, 0);
}
