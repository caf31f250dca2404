//! Serving a device state machine on TCP or a pty from one background thread.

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
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    // Plain simulation state: usable even if a panicking thread held the lock.
    m.lock().unwrap_or_else(|p| p.into_inner())
}

enum Endpoint {
    Tcp(TcpListener),
    #[cfg(feature = "serial")]
    Pty(crate::transport::PtyPair),
}

/// A device served from a thread; stops on drop.
pub(crate) struct Server<D: Device> {
    device: Arc<Mutex<D>>,
    stop: Arc<AtomicBool>,
    silent: Arc<AtomicBool>,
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
        Self::spawn(
            Endpoint::Tcp(listener),
            format!("tcp://{local}"),
            device,
            name,
        )
    }

    #[cfg(feature = "serial")]
    pub(crate) fn pty(device: D, name: &str) -> Result<Self> {
        let pair = crate::transport::PtyPair::open()?;
        let path = pair.path.clone();
        Self::spawn(Endpoint::Pty(pair), path, device, name)
    }

    fn spawn(endpoint: Endpoint, address: String, device: D, name: &str) -> Result<Self> {
        let device = Arc::new(Mutex::new(device));
        let stop = Arc::new(AtomicBool::new(false));
        let silent = Arc::new(AtomicBool::new(false));
        let thread = {
            let (device, stop, silent) = (device.clone(), stop.clone(), silent.clone());
            std::thread::Builder::new()
                .name(name.into())
                .spawn(move || serve(endpoint, device, stop, silent))
                .map_err(|e| Error::io("spawning the emulator thread", e))?
        };
        Ok(Self {
            device,
            stop,
            silent,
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
fn serve<D: Device>(
    mut endpoint: Endpoint,
    device: Arc<Mutex<D>>,
    stop: Arc<AtomicBool>,
    silent: Arc<AtomicBool>,
) {
    let start = Instant::now();
    let mut conn: Option<Box<dyn Transport>> = None;
    let mut buf = [0u8; 1024];
    let mut write_failures = 0u32;
    #[cfg(feature = "serial")]
    if let Endpoint::Pty(pair) = &mut endpoint {
        conn = pair.device.try_clone().ok();
    }
    while !stop.load(Ordering::SeqCst) {
        if let Endpoint::Tcp(listener) = &endpoint {
            // One client at a time, like MobileSim; a new one replaces a stale one.
            if let Ok((stream, peer)) = listener.accept() {
                let _ = stream.set_nonblocking(false);
                if let Ok(t) = TcpTransport::from_stream(stream, format!("tcp://{peer}")) {
                    lock(&device).disconnect();
                    conn = Some(Box::new(t));
                }
            }
        }
        let now = start.elapsed().as_secs_f64();
        let Some(t) = conn.as_mut() else {
            lock(&device).advance(now);
            std::thread::sleep(Duration::from_millis(10));
            continue;
        };
        let wait = lock(&device)
            .next_event_at()
            .map_or(0.01, |at| (at - now).clamp(0.0, 0.01));
        let read = t.read_before(&mut buf, Instant::now() + Duration::from_secs_f64(wait));
        let now = start.elapsed().as_secs_f64();
        let out = match read {
            Ok(n) => {
                let mut d = lock(&device);
                let mut out = if n > 0 {
                    d.receive(&buf[..n], now)
                } else {
                    Vec::new()
                };
                out.extend(d.advance(now));
                out
            }
            Err(_) => {
                lock(&device).disconnect();
                conn = None;
                continue;
            }
        };
        if out.is_empty() || silent.load(Ordering::SeqCst) {
            continue;
        }
        match t.write_all(&out) {
            Ok(()) => write_failures = 0,
            Err(Error::Timeout { .. }) => {
                // Nobody reads the pty: after about a second of that, the client is gone.
                write_failures += 1;
                if write_failures >= 5 {
                    lock(&device).disconnect();
                    #[cfg(feature = "serial")]
                    if let Endpoint::Pty(pair) = &mut endpoint {
                        pair.drain_client_side();
                    }
                    write_failures = 0;
                }
            }
            Err(_) => {
                lock(&device).disconnect();
                if matches!(endpoint, Endpoint::Tcp(_)) {
                    conn = None;
                }
            }
        }
    }
}
