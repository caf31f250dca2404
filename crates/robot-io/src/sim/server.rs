//! Serving a device state machine on TCP, a pty or (VISCA over IP) UDP from one background
//! thread, on an emulator clock that can run faster or slower than real time, or be stepped.

use crate::error::{Error, Result};
use crate::transport::{TcpTransport, Transport};
use std::net::TcpListener;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// A device driven by received bytes and a clock in seconds.
pub(crate) trait Device: Send + 'static {
    /// Bytes received at `now`; returns the bytes to send.
    fn receive(&mut self, bytes: &[u8], now: f64) -> Vec<u8>;
    /// Time passes to `now`; returns any bytes that came due.
    fn advance(&mut self, now: f64) -> Vec<u8>;
    /// The link dropped.
    fn disconnect(&mut self);
    /// When the device next wants to send on its own (emulator clock, s).
    fn next_event_at(&self) -> Option<f64>;
    /// Real seconds a connected TCP client may stay silent before a newly arriving client
    /// takes its place; `None`: a new client always takes over at once.
    fn stale_after_s(&self) -> Option<f64>;
}

pub(crate) fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    // Plain simulation state: usable even if a panicking thread held the lock.
    m.lock().unwrap_or_else(|p| p.into_inner())
}

/// The emulator clock: `base_emu + (real − base_real) × scale`, s.
///
/// Invariant: the clock never runs backwards (rescaling rebases it at the current reading;
/// stepping only adds).
#[derive(Debug)]
pub(crate) struct Clock {
    base_real: Instant,
    base_emu: f64,
    scale: f64,
}

impl Clock {
    fn new() -> Self {
        Self {
            base_real: Instant::now(),
            base_emu: 0.0,
            scale: 1.0,
        }
    }

    pub(crate) fn now(&self) -> f64 {
        self.base_emu + self.base_real.elapsed().as_secs_f64() * self.scale
    }

    fn rebase(&mut self) {
        self.base_emu = self.now();
        self.base_real = Instant::now();
    }

    /// Real seconds until the emulator clock advances by `emu_s` (capped at `cap`).
    pub(crate) fn real_wait(&self, emu_s: f64, cap: f64) -> f64 {
        if self.scale > 0.0 {
            (emu_s / self.scale).clamp(0.0, cap)
        } else {
            cap
        }
    }
}

/// Checks a time scale: finite, 0 (paused) up to 1000× real time.
pub(crate) fn check_time_scale(scale: f64) -> Result<()> {
    if scale.is_finite() && (0.0..=1000.0).contains(&scale) {
        Ok(())
    } else {
        Err(Error::invalid(
            "time_scale",
            format!("the emulator clock runs 0 (paused) to 1000 times real time, got {scale}"),
        ))
    }
}

pub(crate) enum Endpoint {
    Tcp(TcpListener),
    #[cfg(feature = "serial")]
    Pty(crate::transport::PtyPair),
}

/// What a serving thread gets: the device, the stop and silence flags, the clock.
pub(crate) struct Shared<D> {
    pub(crate) device: Arc<Mutex<D>>,
    pub(crate) stop: Arc<AtomicBool>,
    pub(crate) silent: Arc<AtomicBool>,
    pub(crate) clock: Arc<Mutex<Clock>>,
}

impl<D> Shared<D> {
    pub(crate) fn now(&self) -> f64 {
        lock(&self.clock).now()
    }
}

/// A device served from a thread; stops on drop.
pub(crate) struct Server<D: Device> {
    device: Arc<Mutex<D>>,
    stop: Arc<AtomicBool>,
    silent: Arc<AtomicBool>,
    clock: Arc<Mutex<Clock>>,
    thread: Option<JoinHandle<()>>,
    address: String,
}

impl<D: Device> std::fmt::Debug for Server<D> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Server")
            .field("address", &self.address)
            .finish_non_exhaustive()
    }
}

impl<D: Device> Server<D> {
    pub(crate) fn tcp(addr: &str, device: D, name: &str) -> Result<Self> {
        let ctx = || format!("binding {addr}");
        let listener = TcpListener::bind(addr).map_err(|e| Error::io(ctx(), e))?;
        let local = listener.local_addr().map_err(|e| Error::io(ctx(), e))?;
        listener
            .set_nonblocking(true)
            .map_err(|e| Error::io(ctx(), e))?;
        Self::spawn(format!("tcp://{local}"), device, name, move |s| {
            serve(Endpoint::Tcp(listener), s)
        })
    }

    #[cfg(feature = "serial")]
    pub(crate) fn pty(device: D, name: &str) -> Result<Self> {
        let pair = crate::transport::PtyPair::open()?;
        let path = pair.path.clone();
        Self::spawn(path, device, name, move |s| serve(Endpoint::Pty(pair), s))
    }

    /// Runs `body` on a new thread named `name` with the device and its clock.
    pub(crate) fn spawn(
        address: String,
        device: D,
        name: &str,
        body: impl FnOnce(Shared<D>) + Send + 'static,
    ) -> Result<Self> {
        let device = Arc::new(Mutex::new(device));
        let stop = Arc::new(AtomicBool::new(false));
        let silent = Arc::new(AtomicBool::new(false));
        let clock = Arc::new(Mutex::new(Clock::new()));
        let shared = Shared {
            device: device.clone(),
            stop: stop.clone(),
            silent: silent.clone(),
            clock: clock.clone(),
        };
        let thread = std::thread::Builder::new()
            .name(name.into())
            .spawn(move || body(shared))
            .map_err(|e| Error::io("spawning the emulator thread", e))?;
        Ok(Self {
            device,
            stop,
            silent,
            clock,
            thread: Some(thread),
            address,
        })
    }

    pub(crate) fn address(&self) -> String {
        self.address.clone()
    }

    pub(crate) fn with<R>(&self, f: impl FnOnce(&mut D) -> R) -> R {
        f(&mut lock(&self.device))
    }

    pub(crate) fn set_silent(&self, silent: bool) {
        self.silent.store(silent, Ordering::SeqCst);
    }

    pub(crate) fn set_time_scale(&self, scale: f64) -> Result<()> {
        check_time_scale(scale)?;
        let mut c = lock(&self.clock);
        c.rebase();
        c.scale = scale;
        Ok(())
    }

    pub(crate) fn time_scale(&self) -> f64 {
        lock(&self.clock).scale
    }

    pub(crate) fn clock_s(&self) -> f64 {
        lock(&self.clock).now()
    }

    /// Advances the emulator clock by `seconds` at once and lets the device catch up (the
    /// serving thread sends whatever came due, e.g. the SIPs of that interval).
    pub(crate) fn step_clock(&self, seconds: f64) -> Result<()> {
        if !(seconds.is_finite() && (0.0..=3600.0).contains(&seconds)) {
            return Err(Error::invalid(
                "seconds",
                format!("a clock step is 0 to 3600 s, got {seconds}"),
            ));
        }
        lock(&self.clock).base_emu += seconds;
        Ok(())
    }

    pub(crate) fn shutdown(mut self) {
        self.stop_thread();
    }

    fn stop_thread(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

impl<D: Device> Drop for Server<D> {
    fn drop(&mut self) {
        self.stop_thread();
    }
}

// Without `serial` the endpoint can only be TCP.
#[cfg_attr(not(feature = "serial"), allow(irrefutable_let_patterns, unused_mut))]
fn serve<D: Device>(mut endpoint: Endpoint, s: Shared<D>) {
    let mut conn: Option<Box<dyn Transport>> = None;
    // When the connected client last sent a byte (real time): a live one keeps its robot.
    let mut last_rx = Instant::now();
    let mut buf = [0u8; 1024];
    let mut write_failures = 0u32;
    #[cfg(feature = "serial")]
    if let Endpoint::Pty(pair) = &mut endpoint {
        conn = pair.device.try_clone().ok();
    }
    while !s.stop.load(Ordering::SeqCst) {
        if let Endpoint::Tcp(listener) = &endpoint {
            // One client at a time, like MobileSim. A newcomer waits in the listen backlog,
            // unanswered, while the current client is live; it takes over once that client
            // closed or stayed silent past the device's staleness limit.
            let stale = lock(&s.device)
                .stale_after_s()
                .is_none_or(|limit| last_rx.elapsed().as_secs_f64() > limit);
            if conn.is_none() || stale {
                if let Ok((stream, peer)) = listener.accept() {
                    let _ = stream.set_nonblocking(false);
                    if let Ok(t) = TcpTransport::from_stream(stream, format!("tcp://{peer}")) {
                        lock(&s.device).disconnect();
                        conn = Some(Box::new(t));
                        last_rx = Instant::now();
                    }
                }
            }
        }
        let now = s.now();
        let Some(t) = conn.as_mut() else {
            lock(&s.device).advance(now);
            std::thread::sleep(Duration::from_millis(10));
            continue;
        };
        let wait = {
            let next = lock(&s.device).next_event_at();
            let clock = lock(&s.clock);
            next.map_or(0.01, |at| clock.real_wait(at - now, 0.01))
        };
        let read = t.read_before(&mut buf, Instant::now() + Duration::from_secs_f64(wait));
        let now = s.now();
        let out = match read {
            Ok(n) => {
                let mut d = lock(&s.device);
                let mut out = if n > 0 {
                    last_rx = Instant::now();
                    d.receive(&buf[..n], now)
                } else {
                    Vec::new()
                };
                out.extend(d.advance(now));
                out
            }
            Err(_) => {
                lock(&s.device).disconnect();
                conn = None;
                continue;
            }
        };
        if out.is_empty() || s.silent.load(Ordering::SeqCst) {
            continue;
        }
        match t.write_all(&out) {
            Ok(()) => write_failures = 0,
            Err(Error::Timeout { .. }) => {
                // Nobody reads the pty: after about a second of that, the client is gone.
                write_failures += 1;
                if write_failures >= 5 {
                    lock(&s.device).disconnect();
                    #[cfg(feature = "serial")]
                    if let Endpoint::Pty(pair) = &mut endpoint {
                        pair.drain_client_side();
                    }
                    write_failures = 0;
                }
            }
            Err(_) => {
                lock(&s.device).disconnect();
                if matches!(endpoint, Endpoint::Tcp(_)) {
                    conn = None;
                }
            }
        }
    }
}
