//! Byte transports behind one small trait: TCP, real serial ports and pseudo-terminal pairs.
//!
//! Every read takes a deadline, so no caller can hang on a silent device. Addresses are strings
//! a user types: `tcp://host:port` (or `host:port`) for TCP, anything else is a serial device
//! path such as `/dev/ttyUSB0` or a pty's `/dev/pts/5`.

use crate::error::{Error, Result};
use std::io::{ErrorKind, Read, Write};
use std::net::{TcpStream, ToSocketAddrs};
use std::time::{Duration, Instant};

/// A bidirectional byte stream with deadlines.
pub trait Transport: Send + std::fmt::Debug {
    /// Reads whatever is available into `buf`, waiting at most until `deadline`.
    ///
    /// Returns `Ok(0)` when the deadline passed with nothing read, and
    /// [`Error::Disconnected`] when the other end closed.
    fn read_before(&mut self, buf: &mut [u8], deadline: Instant) -> Result<usize>;
    /// Writes all of `bytes`.
    fn write_all(&mut self, bytes: &[u8]) -> Result<()>;
    /// Discards unread input.
    fn clear_input(&mut self) -> Result<()>;
    /// A second handle on the same stream (for a reader thread beside writers).
    fn try_clone(&self) -> Result<Box<dyn Transport>>;
    /// Changes the line speed; a no-op success where there is none (TCP).
    fn set_baud_rate(&mut self, baud: u32) -> Result<()>;
    /// Whether this is a serial line (where ARIA's baud switch applies).
    fn is_serial(&self) -> bool;
    /// The address, for messages.
    fn describe(&self) -> String;
}

fn remaining(deadline: Instant) -> Option<Duration> {
    let now = Instant::now();
    (deadline > now).then(|| deadline - now)
}

/// A TCP connection.
#[derive(Debug)]
pub struct TcpTransport {
    stream: TcpStream,
    peer: String,
}

impl TcpTransport {
    /// Connects to `host:port`, giving up after `timeout`.
    pub fn connect(addr: &str, timeout: Duration) -> Result<Self> {
        let ctx = format!("tcp://{addr}");
        let addrs: Vec<_> = addr
            .to_socket_addrs()
            .map_err(|e| Error::io(format!("resolving {ctx}"), e))?
            .collect();
        let mut last = None;
        for a in addrs {
            match TcpStream::connect_timeout(&a, timeout) {
                Ok(stream) => return Self::from_stream(stream, ctx),
                Err(e) => last = Some(e),
            }
        }
        Err(Error::io(
            format!("connecting to {ctx}"),
            last.unwrap_or_else(|| std::io::Error::new(ErrorKind::NotFound, "no address")),
        ))
    }

    /// Wraps an accepted or connected stream.
    pub fn from_stream(stream: TcpStream, peer: String) -> Result<Self> {
        // Small command packets must not wait for Nagle's algorithm.
        stream
            .set_nodelay(true)
            .map_err(|e| Error::io(peer.clone(), e))?;
        Ok(Self { stream, peer })
    }
}

impl Transport for TcpTransport {
    fn read_before(&mut self, buf: &mut [u8], deadline: Instant) -> Result<usize> {
        let Some(wait) = remaining(deadline) else {
            return Ok(0);
        };
        self.stream
            .set_read_timeout(Some(wait.max(Duration::from_millis(1))))
            .map_err(|e| Error::io(self.peer.clone(), e))?;
        match self.stream.read(buf) {
            Ok(0) if !buf.is_empty() => Err(Error::Disconnected(format!("{} closed", self.peer))),
            Ok(n) => Ok(n),
            Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => Ok(0),
            Err(e) if e.kind() == ErrorKind::Interrupted => Ok(0),
            Err(e)
                if matches!(
                    e.kind(),
                    ErrorKind::ConnectionReset | ErrorKind::ConnectionAborted
                ) =>
            {
                Err(Error::Disconnected(format!("{}: {e}", self.peer)))
            }
            Err(e) => Err(Error::io(self.peer.clone(), e)),
        }
    }

    fn write_all(&mut self, bytes: &[u8]) -> Result<()> {
        self.stream.write_all(bytes).map_err(|e| match e.kind() {
            ErrorKind::BrokenPipe | ErrorKind::ConnectionReset | ErrorKind::ConnectionAborted => {
                Error::Disconnected(format!("{}: {e}", self.peer))
            }
            _ => Error::io(self.peer.clone(), e),
        })
    }

    fn clear_input(&mut self) -> Result<()> {
        let mut buf = [0u8; 512];
        let deadline = Instant::now() + Duration::from_millis(5);
        while self.read_before(&mut buf, deadline)? > 0 {}
        Ok(())
    }

    fn try_clone(&self) -> Result<Box<dyn Transport>> {
        let stream = self
            .stream
            .try_clone()
            .map_err(|e| Error::io(self.peer.clone(), e))?;
        Ok(Box::new(Self {
            stream,
            peer: self.peer.clone(),
        }))
    }

    fn set_baud_rate(&mut self, _baud: u32) -> Result<()> {
        Ok(())
    }

    fn is_serial(&self) -> bool {
        false
    }

    fn describe(&self) -> String {
        self.peer.clone()
    }
}

#[cfg(feature = "serial")]
pub use serial::{PtyPair, SerialTransport};

#[cfg(feature = "serial")]
mod serial {
    use super::*;
    use serialport::{ClearBuffer, SerialPort, TTYPort};

    /// A serial line: a real port (`/dev/ttyUSB0`) or one end of a pseudo-terminal.
    #[derive(Debug)]
    pub struct SerialTransport {
        port: TTYPort,
        name: String,
        serial: bool,
    }

    impl SerialTransport {
        /// Opens `path` raw at `baud`, 8N1, no flow control (what both the P3-AT and the EVI-D30
        /// speak).
        pub fn open(path: &str, baud: u32) -> Result<Self> {
            let port = serialport::new(path, baud)
                .data_bits(serialport::DataBits::Eight)
                .parity(serialport::Parity::None)
                .stop_bits(serialport::StopBits::One)
                .flow_control(serialport::FlowControl::None)
                .timeout(Duration::from_millis(100))
                .open_native()
                .map_err(|e| {
                    Error::io(
                        format!("opening serial port {path}"),
                        std::io::Error::other(e.to_string()),
                    )
                })?;
            Ok(Self {
                port,
                name: path.to_string(),
                serial: true,
            })
        }

        fn wrap(port: TTYPort, name: String) -> Self {
            Self {
                port,
                name,
                serial: true,
            }
        }
    }

    fn ser_err(ctx: &str, e: serialport::Error) -> Error {
        Error::io(ctx.to_string(), std::io::Error::other(e.to_string()))
    }

    impl Transport for SerialTransport {
        fn read_before(&mut self, buf: &mut [u8], deadline: Instant) -> Result<usize> {
            let Some(wait) = remaining(deadline) else {
                return Ok(0);
            };
            self.port
                .set_timeout(wait.max(Duration::from_millis(1)))
                .map_err(|e| ser_err(&self.name, e))?;
            match self.port.read(buf) {
                // A pty master reads 0 / EIO once no slave is open: the peer went away.
                Ok(0) if !buf.is_empty() => {
                    Err(Error::Disconnected(format!("{} closed", self.name)))
                }
                Ok(n) => Ok(n),
                Err(e) if matches!(e.kind(), ErrorKind::TimedOut | ErrorKind::WouldBlock) => Ok(0),
                Err(e) if e.kind() == ErrorKind::Interrupted => Ok(0),
                Err(e) if e.kind() == ErrorKind::BrokenPipe || e.raw_os_error() == Some(5) => {
                    Err(Error::Disconnected(format!("{}: {e}", self.name)))
                }
                Err(e) if e.to_string().contains("Input/output error") => {
                    Err(Error::Disconnected(format!("{}: {e}", self.name)))
                }
                Err(e) => Err(Error::io(self.name.clone(), e)),
            }
        }

        fn write_all(&mut self, bytes: &[u8]) -> Result<()> {
            // A full pty / UART buffer blocks for at most one port timeout per chunk.
            self.port
                .set_timeout(Duration::from_millis(200))
                .map_err(|e| ser_err(&self.name, e))?;
            self.port.write_all(bytes).map_err(|e| match e.kind() {
                ErrorKind::TimedOut => Error::Timeout {
                    what: format!("writing to {}", self.name),
                    waited: Duration::from_millis(200),
                },
                ErrorKind::BrokenPipe => Error::Disconnected(format!("{}: {e}", self.name)),
                _ => Error::io(self.name.clone(), e),
            })
        }

        fn clear_input(&mut self) -> Result<()> {
            self.port
                .clear(ClearBuffer::Input)
                .map_err(|e| ser_err(&self.name, e))
        }

        fn try_clone(&self) -> Result<Box<dyn Transport>> {
            let port = self
                .port
                .try_clone_native()
                .map_err(|e| ser_err(&self.name, e))?;
            Ok(Box::new(Self {
                port,
                name: self.name.clone(),
                serial: self.serial,
            }))
        }

        fn set_baud_rate(&mut self, baud: u32) -> Result<()> {
            self.port
                .set_baud_rate(baud)
                .map_err(|e| ser_err(&self.name, e))
        }

        fn is_serial(&self) -> bool {
            self.serial
        }

        fn describe(&self) -> String {
            self.name.clone()
        }
    }

    /// A pseudo-terminal pair: the device (emulator) side and the path a client opens.
    ///
    /// The pair keeps its own handle on the client side open, so the device side never sees
    /// end-of-file (EIO) while no client is attached and a client can come and go.
    #[derive(Debug)]
    pub struct PtyPair {
        /// The device side.
        pub device: SerialTransport,
        /// The path of the client side (e.g. `/dev/pts/7`).
        pub path: String,
        keep_open: TTYPort,
    }

    impl PtyPair {
        /// Opens a new pair.
        pub fn open() -> Result<Self> {
            let (master, slave) = TTYPort::pair().map_err(|e| ser_err("opening a pty pair", e))?;
            let path = slave.name().ok_or_else(|| {
                Error::io(
                    "opening a pty pair",
                    std::io::Error::other("the pty has no path"),
                )
            })?;
            let mut device = SerialTransport::wrap(master, format!("pty master of {path}"));
            device.serial = true;
            Ok(Self {
                device,
                path,
                keep_open: slave,
            })
        }

        /// Discards bytes the device wrote that no client read (called while no client is
        /// attached, so a late client does not see stale replies).
        pub fn drain_client_side(&mut self) {
            let _ = self.keep_open.clear(ClearBuffer::Input);
        }
    }
}

/// Opens an address: `tcp://host:port` or `host:port` → TCP; otherwise a serial path at `baud`.
pub fn open(address: &str, baud: u32, timeout: Duration) -> Result<Box<dyn Transport>> {
    if let Some(rest) = address.strip_prefix("tcp://") {
        return Ok(Box::new(TcpTransport::connect(rest, timeout)?));
    }
    if !address.starts_with('/') && address.contains(':') && !address.contains('\\') {
        return Ok(Box::new(TcpTransport::connect(address, timeout)?));
    }
    open_serial(address, baud)
}

#[cfg(feature = "serial")]
fn open_serial(address: &str, baud: u32) -> Result<Box<dyn Transport>> {
    Ok(Box::new(SerialTransport::open(address, baud)?))
}

#[cfg(not(feature = "serial"))]
fn open_serial(address: &str, _baud: u32) -> Result<Box<dyn Transport>> {
    Err(Error::Unsupported {
        address: address.to_string(),
        reason: "this build has no serial support; rebuild robot-io with the `serial` feature \
                 or use tcp://host:port"
            .into(),
    })
}
