//! Thread CPU time as a criterion measurement, shared by the Lab and tracking benches.
//!
//! On a shared machine wall-clock time inflates with other jobs' load; the calling thread's CPU
//! time does not, so both benches report it beside wall clock. Included with `#[path]` by
//! `benches/lab.rs` (root package) and `crates/fuzzy-color/benches/tracking.rs`.

use criterion::measurement::{Measurement, ValueFormatter, WallTime};
use std::time::Duration;

/// CPU time of the calling thread, from `/proc/thread-self/schedstat` (nanoseconds on CPU).
///
/// The kernel brings that counter up to date when the thread passes through the scheduler, so
/// each reading yields first; without that it lags by up to a scheduler tick.
pub(crate) struct ThreadCpuTime;

pub(crate) fn thread_cpu_ns() -> Option<u64> {
    std::thread::yield_now();
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    text.split_whitespace().next()?.parse().ok()
}

impl Measurement for ThreadCpuTime {
    type Intermediate = u64;
    type Value = Duration;
    fn start(&self) -> u64 {
        thread_cpu_ns().unwrap_or(0)
    }
    fn end(&self, start: u64) -> Duration {
        Duration::from_nanos(thread_cpu_ns().unwrap_or(0).saturating_sub(start))
    }
    fn add(&self, a: &Duration, b: &Duration) -> Duration {
        *a + *b
    }
    fn zero(&self) -> Duration {
        Duration::ZERO
    }
    fn to_f64(&self, value: &Duration) -> f64 {
        value.as_nanos() as f64
    }
    fn formatter(&self) -> &dyn ValueFormatter {
        // Values are nanoseconds, exactly as wall-clock durations are.
        static WALL: WallTime = WallTime;
        WALL.formatter()
    }
}
