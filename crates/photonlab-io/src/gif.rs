//! Animated GIF previews of frame streams, for people: every frame stretched with one fixed
//! display range (so the preview does not flicker on its own), encoded as it arrives, so the
//! memory used does not grow with the stream.

use image::codecs::gif::{GifEncoder, Repeat};
use photonlab_core::display::grey_rgba;
use photonlab_core::error::{CoreError, Result};
use photonlab_core::image::Image;
use std::io::Write;
use std::path::{Path, PathBuf};

/// A looping animated GIF written frame by frame to `W`.
pub struct GifWriter<W: Write> {
    encoder: GifEncoder<W>,
    range: (f32, f32),
    path: PathBuf,
    frames: usize,
}

impl<W: Write> std::fmt::Debug for GifWriter<W> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GifWriter")
            .field("path", &self.path)
            .field("frames", &self.frames)
            .finish()
    }
}

impl<W: Write> GifWriter<W> {
    /// Starts a GIF on `writer` whose frames map `range` (e.g. the first frame's min–max)
    /// onto black..white; `path` only names errors.
    ///
    /// ```
    /// use photonlab_io::gif::GifWriter;
    /// use photonlab_core::Image;
    /// let mut bytes = Vec::new();
    /// let mut gif = GifWriter::new(&mut bytes, (0.0, 10.0), "preview.gif".as_ref())?;
    /// gif.push(&Image::grey(4, 2, vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0, 10.0, 0.0])?)?;
    /// gif.finish()?;
    /// assert_eq!(&bytes[..6], b"GIF89a");
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn new(writer: W, range: (f32, f32), path: &Path) -> Result<Self> {
        let mut encoder = GifEncoder::new(writer);
        encoder
            .set_repeat(Repeat::Infinite)
            .map_err(|e| CoreError::io(path, std::io::Error::other(e.to_string())))?;
        Ok(GifWriter {
            encoder,
            range,
            path: path.to_path_buf(),
            frames: 0,
        })
    }

    /// Appends a frame (grey; colour frames are shown as their luminance).
    ///
    /// ```
    /// use photonlab_core::Image;
    /// use photonlab_io::gif::GifWriter;
    /// let mut bytes = Vec::new();
    /// let mut gif = GifWriter::new(&mut bytes, (0.0, 1.0), "p.gif".as_ref())?;
    /// gif.push(&Image::grey(2, 2, vec![0.0, 1.0, 1.0, 0.0])?)?;
    /// gif.push(&Image::grey(2, 2, vec![1.0, 0.0, 0.0, 1.0])?)?;
    /// assert_eq!(gif.frames(), 2);
    /// assert_eq!(gif.finish()?, 2);
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn push(&mut self, frame: &Image) -> Result<()> {
        let (w, h) = (frame.width(), frame.height());
        let too_big = || {
            CoreError::Unsupported(format!(
                "{}: a GIF frame is at most 65535 pixels on a side, not {w}x{h}",
                self.path.display()
            ))
        };
        let (gw, gh) = (
            u32::try_from(w).map_err(|_| too_big())?,
            u32::try_from(h).map_err(|_| too_big())?,
        );
        if gw > 65535 || gh > 65535 {
            return Err(too_big());
        }
        let rgba = grey_rgba(frame, self.range.0, self.range.1);
        let buf = image::RgbaImage::from_raw(gw, gh, rgba).ok_or_else(too_big)?;
        self.encoder
            .encode_frame(image::Frame::new(buf))
            .map_err(|e| CoreError::io(&self.path, std::io::Error::other(e.to_string())))?;
        self.frames += 1;
        Ok(())
    }

    /// Frames written so far.
    ///
    /// ```
    /// use photonlab_core::Image;
    /// use photonlab_io::gif::GifWriter;
    /// let mut bytes = Vec::new();
    /// let mut gif = GifWriter::new(&mut bytes, (0.0, 1.0), "p.gif".as_ref())?;
    /// assert_eq!(gif.frames(), 0);
    /// gif.push(&Image::constant(3, 3, 0.5)?)?;
    /// assert_eq!(gif.frames(), 1);
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Ends the GIF (the trailer is written when the encoder is dropped) and returns the
    /// number of frames.
    ///
    /// ```
    /// use photonlab_core::Image;
    /// use photonlab_io::gif::GifWriter;
    /// let mut bytes = Vec::new();
    /// let mut gif = GifWriter::new(&mut bytes, (0.0, 1.0), "p.gif".as_ref())?;
    /// gif.push(&Image::constant(2, 2, 1.0)?)?;
    /// assert_eq!(gif.finish()?, 1);
    /// assert_eq!(bytes.last(), Some(&0x3b)); // the GIF trailer
    /// # Ok::<(), photonlab_core::CoreError>(())
    /// ```
    pub fn finish(self) -> Result<usize> {
        let n = self.frames;
        drop(self.encoder);
        Ok(n)
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn frames_decode_back_with_the_fixed_stretch() {
        let mut bytes = Vec::new();
        {
            let mut g = GifWriter::new(&mut bytes, (0.0, 100.0), Path::new("t.gif")).unwrap();
            for k in 0..3 {
                let img = Image::constant(5, 4, 50.0 * k as f32).unwrap();
                g.push(&img).unwrap();
            }
            assert_eq!(g.finish().unwrap(), 3);
        }
        use image::AnimationDecoder;
        let dec = image::codecs::gif::GifDecoder::new(std::io::Cursor::new(bytes)).unwrap();
        let frames: Vec<_> = dec
            .into_frames()
            .collect::<std::result::Result<_, _>>()
            .unwrap();
        assert_eq!(frames.len(), 3);
        let levels: Vec<u8> = frames
            .iter()
            .map(|f| f.buffer().get_pixel(2, 2).0[0])
            .collect();
        assert_eq!(levels, vec![0, 128, 255]);
    }
}
