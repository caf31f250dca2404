//! Frames from a Video4Linux2 camera (cargo feature `v4l2`): the live frame source of the loop
//! on the real robot. Compiled in CI (linuxvideo speaks V4L2 with raw ioctls: no libclang, no
//! system headers), run only on a machine with a camera — no test can open a device here.
//!
//! The camera is asked for the loop's frame size in YUYV (what UVC webcams and capture cards
//! deliver), and RGB3, BGR3 and MJPG are converted too when the driver insists on them.

use crate::error::{Error, Result};
use crate::run::{FrameContext, FrameSource};
use image::RgbImage;
use linuxvideo::format::{PixFormat, PixelFormat};
use linuxvideo::stream::ReadStream;
use linuxvideo::Device;

/// A V4L2 capture stream as a [`FrameSource`]; every call takes the next frame the driver
/// delivers (blocking until there is one).
pub struct V4l2Frames {
    stream: ReadStream,
    format: PixelFormat,
    width: u32,
    height: u32,
    bytes_per_line: usize,
}

fn device_error(path: &str, what: &str, e: impl std::fmt::Display) -> Error {
    Error::FrameSource(format!("{path}: {what}: {e}"))
}

impl std::fmt::Debug for V4l2Frames {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("V4l2Frames")
            .field("format", &self.format)
            .field("width", &self.width)
            .field("height", &self.height)
            .finish_non_exhaustive()
    }
}

impl V4l2Frames {
    /// Opens the capture device at `path` (`/dev/video0`) asking for `width`×`height` YUYV;
    /// the driver may answer with another size or format, which is then used.
    ///
    /// # Errors
    /// [`Error::FrameSource`] when the device cannot be opened or streams a format this source
    /// does not convert.
    pub fn open(path: &str, width: u32, height: u32) -> Result<Self> {
        let device = Device::open(path).map_err(|e| device_error(path, "open", e))?;
        let capture = device
            .video_capture(PixFormat::new(width, height, PixelFormat::YUYV))
            .map_err(|e| device_error(path, "set format", e))?;
        let (format, width, height, bytes_per_line) = {
            let f = capture.format();
            (f.pixel_format(), f.width(), f.height(), f.bytes_per_line())
        };
        if ![
            PixelFormat::YUYV,
            PixelFormat::RGB3,
            PixelFormat::BGR3,
            PixelFormat::MJPG,
        ]
        .contains(&format)
        {
            return Err(device_error(
                path,
                "format",
                format!("streams {format}, not YUYV, RGB3, BGR3 or MJPG"),
            ));
        }
        let stream = capture
            .into_stream()
            .map_err(|e| device_error(path, "start streaming", e))?;
        Ok(Self {
            stream,
            format,
            width,
            height,
            bytes_per_line: bytes_per_line as usize,
        })
    }

    /// The negotiated frame size.
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }
}

/// BT.601 limited-range YUV to RGB.
fn yuv_to_rgb(y: u8, u: u8, v: u8) -> [u8; 3] {
    let (c, d, e) = (
        f32::from(y) - 16.0,
        f32::from(u) - 128.0,
        f32::from(v) - 128.0,
    );
    let clamp = |x: f32| x.round().clamp(0.0, 255.0) as u8;
    [
        clamp(1.164 * c + 1.596 * e),
        clamp(1.164 * c - 0.392 * d - 0.813 * e),
        clamp(1.164 * c + 2.017 * d),
    ]
}

/// One frame's bytes as RGB; `None` when the buffer is short (a torn frame).
fn convert(
    format: PixelFormat,
    width: u32,
    height: u32,
    bytes_per_line: usize,
    data: &[u8],
) -> Option<RgbImage> {
    let (w, h) = (width as usize, height as usize);
    if format == PixelFormat::MJPG {
        return image::load_from_memory_with_format(data, image::ImageFormat::Jpeg)
            .ok()
            .map(|i| i.to_rgb8());
    }
    let per_pixel = if format == PixelFormat::YUYV { 2 } else { 3 };
    let line = bytes_per_line.max(w * per_pixel);
    if data.len() < line * (h.saturating_sub(1)) + w * per_pixel {
        return None;
    }
    let mut out = Vec::with_capacity(w * h * 3);
    for row in data.chunks(line).take(h) {
        let row = &row[..w * per_pixel];
        if format == PixelFormat::YUYV {
            // Y0 U Y1 V: two pixels sharing their chroma.
            for q in row.chunks_exact(4) {
                out.extend_from_slice(&yuv_to_rgb(q[0], q[1], q[3]));
                out.extend_from_slice(&yuv_to_rgb(q[2], q[1], q[3]));
            }
            if w % 2 == 1 {
                let q = &row[row.len() - 2..];
                out.extend_from_slice(&yuv_to_rgb(q[0], q[1], 128));
            }
        } else if format == PixelFormat::BGR3 {
            for p in row.chunks_exact(3) {
                out.extend_from_slice(&[p[2], p[1], p[0]]);
            }
        } else {
            out.extend_from_slice(row);
        }
    }
    RgbImage::from_raw(width, height, out)
}

impl FrameSource for V4l2Frames {
    fn next_frame(&mut self, _context: &FrameContext) -> Result<Option<RgbImage>> {
        let (format, w, h, line) = (self.format, self.width, self.height, self.bytes_per_line);
        loop {
            let frame = self
                .stream
                .dequeue(|view| {
                    Ok((!view.is_error())
                        .then(|| convert(format, w, h, line, &view))
                        .flatten())
                })
                .map_err(|e| Error::FrameSource(format!("V4L2 dequeue: {e}")))?;
            // A frame the driver flagged as damaged is skipped, not handed to the tracker.
            if let Some(frame) = frame {
                return Ok(Some(frame));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn yuyv_greys_and_colours_convert() {
        // Y = 16 is black, 235 white; U = V = 128 grey.
        let data = [16, 128, 235, 128, 81, 90, 145, 240];
        let img = convert(PixelFormat::YUYV, 4, 1, 8, &data).unwrap();
        assert_eq!(img.get_pixel(0, 0).0, [0, 0, 0]);
        assert_eq!(img.get_pixel(1, 0).0, [255, 255, 255]);
        // BT.601 red (Y 81, U 90, V 240).
        let red = img.get_pixel(2, 0).0;
        assert!(red[0] > 240 && red[1] < 10 && red[2] < 10, "{red:?}");
        assert!(
            convert(PixelFormat::YUYV, 4, 2, 8, &data).is_none(),
            "short buffer"
        );
        let bgr = convert(PixelFormat::BGR3, 1, 1, 3, &[1, 2, 3]).unwrap();
        assert_eq!(bgr.get_pixel(0, 0).0, [3, 2, 1]);
    }
}
