//! Decoding grey images from PNG, JPEG, TIFF and PGM/PNM.
//!
//! The format is recognised by the file's signature, never by its name, so a text file called
//! `x.png` is [`Error::UnsupportedFormat`], not a decoder crash. Colour is reduced to one channel:
//! when `R = G = B` for every pixel the result is exactly `R`; otherwise it is ITU-R BT.601 luma
//! `Y = (299·R + 587·G + 114·B) / 1000`, rounded half up in integer arithmetic (so `R = G = B`
//! gives `R` by construction). Alpha is ignored. The first image of a multi-page TIFF is read.
//! TIFF goes through the `tiff` crate directly, because `image` cannot decode single-channel
//! 32-bit float TIFF.

use crate::error::{Error, Result};
use crate::raster::{Raster, WideImage};
use crate::to_gray8::Gray8Mapping;
use image::{DynamicImage, GrayImage, ImageFormat, ImageReader};
use std::io::Cursor;
use std::path::Path;

/// Limits and choices for decoding.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LoadOptions {
    /// The largest `width * height` accepted; larger images fail with [`Error::TooLarge`]
    /// before any pixel memory is allocated. Default 2^28 (268 M pixels, 2 GiB as RGBA16).
    pub max_pixels: u64,
}

impl Default for LoadOptions {
    fn default() -> Self {
        Self {
            max_pixels: 1 << 28,
        }
    }
}

/// The image formats this crate recognises by signature.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Format {
    Png,
    Jpeg,
    Tiff,
    Pnm,
}

fn sniff(bytes: &[u8]) -> Option<Format> {
    match bytes {
        [0x89, b'P', b'N', b'G', 0x0D, 0x0A, 0x1A, 0x0A, ..] => Some(Format::Png),
        [0xFF, 0xD8, 0xFF, ..] => Some(Format::Jpeg),
        [b'I', b'I', 42 | 43, 0, ..] | [b'M', b'M', 0, 42 | 43, ..] => Some(Format::Tiff),
        [b'P', b'1'..=b'7', c, ..] if c.is_ascii_whitespace() => Some(Format::Pnm),
        _ => None,
    }
}

/// Reads an image file at its stored depth ([`Raster::Gray8`], [`Raster::Gray16`] or
/// [`Raster::Float32`]), with default [`LoadOptions`].
///
/// ```no_run
/// let raster = sonar_io::load_raster("survey.tif")?;
/// println!("{:?} pixels of {}", raster.dimensions(), raster.sample_type());
/// # Ok::<(), sonar_io::Error>(())
/// ```
pub fn load_raster(path: impl AsRef<Path>) -> Result<Raster> {
    load_raster_with(path, &LoadOptions::default())
}

/// [`load_raster`] with explicit options.
pub fn load_raster_with(path: impl AsRef<Path>, options: &LoadOptions) -> Result<Raster> {
    let path = path.as_ref();
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    decode_raster(&bytes, path, options)
}

/// Reads an image file as 8-bit grey: 8-bit data as stored, wider data through `mapping`.
pub fn load_gray8(path: impl AsRef<Path>, mapping: &Gray8Mapping) -> Result<GrayImage> {
    let path = path.as_ref();
    raster_to_gray8(load_raster(path)?, mapping).map_err(|e| e.in_file(path))
}

/// 8-bit grey from any raster: 8-bit data as it is, wider data through `mapping`.
pub fn raster_to_gray8(raster: Raster, mapping: &Gray8Mapping) -> Result<GrayImage> {
    match raster {
        Raster::Gray8(img) => Ok(img),
        Raster::Gray16(img) => img.to_gray8(mapping),
        Raster::Float32(img) => img.to_gray8(mapping),
    }
}

/// Decodes an image held in memory. `origin` names the data in errors (a path, or a label
/// such as `<stdin>`). Never panics and never reads past `bytes`, whatever they hold.
pub fn decode_raster(bytes: &[u8], origin: &Path, options: &LoadOptions) -> Result<Raster> {
    if bytes.is_empty() {
        return Err(Error::EmptyFile {
            path: origin.into(),
        });
    }
    let Some(format) = sniff(bytes) else {
        return Err(Error::UnsupportedFormat {
            path: origin.into(),
            detail: format!(
                "no PNG, JPEG, TIFF or PNM signature (file starts with {:02X?})",
                &bytes[..bytes.len().min(8)]
            ),
        });
    };
    let cx = Context { origin, options };
    match format {
        Format::Tiff => cx.decode_tiff(bytes),
        Format::Png => cx.decode_with_image(bytes, ImageFormat::Png),
        Format::Jpeg => {
            if let Some(offset) = crate::jpeg::missing_end(bytes) {
                return Err(Error::Truncated {
                    path: origin.into(),
                    offset: offset as u64,
                    detail: "the JPEG stream ends before its end-of-image marker".into(),
                });
            }
            cx.decode_with_image(bytes, ImageFormat::Jpeg)
        }
        Format::Pnm => cx.decode_with_image(bytes, ImageFormat::Pnm),
    }
}

struct Context<'a> {
    origin: &'a Path,
    options: &'a LoadOptions,
}

impl Context<'_> {
    fn check_size(&self, width: u64, height: u64) -> Result<()> {
        let path = self.origin.into();
        if width == 0 || height == 0 {
            return Err(Error::ZeroSized {
                path,
                width,
                height,
            });
        }
        if width.saturating_mul(height) > self.options.max_pixels {
            return Err(Error::TooLarge {
                path,
                width,
                height,
                max_pixels: self.options.max_pixels,
            });
        }
        Ok(())
    }

    /// Bytes a decoder may allocate: the pixel limit at the widest layout we accept (RGBA16).
    fn max_alloc(&self) -> u64 {
        self.options.max_pixels.saturating_mul(8)
    }

    fn corrupt(&self, detail: impl ToString) -> Error {
        Error::Corrupt {
            path: self.origin.into(),
            detail: detail.to_string(),
        }
    }

    fn unsupported_pixels(&self, detail: impl ToString) -> Error {
        Error::UnsupportedPixelType {
            path: self.origin.into(),
            detail: detail.to_string(),
        }
    }

    fn decode_with_image(&self, bytes: &[u8], format: ImageFormat) -> Result<Raster> {
        let (width, height) = ImageReader::with_format(Cursor::new(bytes), format)
            .into_dimensions()
            .map_err(|e| self.image_error(e))?;
        self.check_size(width.into(), height.into())?;
        let mut reader = ImageReader::with_format(Cursor::new(bytes), format);
        let mut limits = image::Limits::default();
        limits.max_alloc = Some(self.max_alloc());
        reader.limits(limits);
        let decoded = reader.decode().map_err(|e| self.image_error(e))?;
        self.raster_from_dynamic(decoded)
    }

    fn image_error(&self, e: image::ImageError) -> Error {
        use image::ImageError as E;
        match e {
            E::Unsupported(u) => self.unsupported_pixels(u),
            E::Limits(l) => self.corrupt(format!("decoder limit reached: {l}")),
            other => self.corrupt(other),
        }
    }

    fn raster_from_dynamic(&self, img: DynamicImage) -> Result<Raster> {
        let (w, h) = (img.width(), img.height());
        let wide16 = |samples| WideImage::from_vec(w, h, samples).map(Raster::Gray16);
        match img {
            DynamicImage::ImageLuma8(g) => Ok(Raster::Gray8(g)),
            DynamicImage::ImageLumaA8(g) => {
                Ok(Raster::Gray8(gray8(w, h, first_channel::<2, u8>(&g))))
            }
            DynamicImage::ImageRgb8(c) => Ok(Raster::Gray8(gray8(w, h, luma_of::<3, u8>(&c)))),
            DynamicImage::ImageRgba8(c) => Ok(Raster::Gray8(gray8(w, h, luma_of::<4, u8>(&c)))),
            DynamicImage::ImageLuma16(g) => wide16(g.into_raw()),
            DynamicImage::ImageLumaA16(g) => wide16(first_channel::<2, u16>(&g)),
            DynamicImage::ImageRgb16(c) => wide16(luma_of::<3, u16>(&c)),
            DynamicImage::ImageRgba16(c) => wide16(luma_of::<4, u16>(&c)),
            other => Err(self.unsupported_pixels(format!("{:?}", other.color()))),
        }
    }

    fn decode_tiff(&self, bytes: &[u8]) -> Result<Raster> {
        use tiff::ColorType as C;
        use tiff::decoder::{Decoder, DecodingResult as D, Limits};
        let tiff_err = |e| self.tiff_error(e);
        let mut decoder = Decoder::new(Cursor::new(bytes)).map_err(tiff_err)?;
        let (w, h) = decoder.dimensions().map_err(tiff_err)?;
        self.check_size(w.into(), h.into())?;
        let mut limits = Limits::default();
        limits.decoding_buffer_size = usize::try_from(self.max_alloc()).unwrap_or(usize::MAX);
        let mut decoder = decoder.with_limits(limits);
        let color = decoder.colortype().map_err(tiff_err)?;
        let data = decoder.read_image().map_err(tiff_err)?;
        let expected = u64::from(w) * u64::from(h);
        let check = |len: usize, channels: u64| {
            if len as u64 == expected * channels {
                Ok(())
            } else {
                Err(self.corrupt(format!(
                    "decoded {len} samples, expected {expected} x {channels}"
                )))
            }
        };
        let wide16 = |s| WideImage::from_vec(w, h, s).map(Raster::Gray16);
        match (color, data) {
            (C::Gray(8), D::U8(s)) => check(s.len(), 1).map(|()| Raster::Gray8(gray8(w, h, s))),
            (C::GrayA(8), D::U8(s)) => {
                check(s.len(), 2).map(|()| Raster::Gray8(gray8(w, h, first_channel::<2, u8>(&s))))
            }
            (C::RGB(8), D::U8(s)) => {
                check(s.len(), 3).map(|()| Raster::Gray8(gray8(w, h, luma_of::<3, u8>(&s))))
            }
            (C::RGBA(8), D::U8(s)) => {
                check(s.len(), 4).map(|()| Raster::Gray8(gray8(w, h, luma_of::<4, u8>(&s))))
            }
            (C::Gray(16), D::U16(s)) => check(s.len(), 1).and_then(|()| wide16(s)),
            (C::GrayA(16), D::U16(s)) => {
                check(s.len(), 2).and_then(|()| wide16(first_channel::<2, u16>(&s)))
            }
            (C::RGB(16), D::U16(s)) => {
                check(s.len(), 3).and_then(|()| wide16(luma_of::<3, u16>(&s)))
            }
            (C::RGBA(16), D::U16(s)) => {
                check(s.len(), 4).and_then(|()| wide16(luma_of::<4, u16>(&s)))
            }
            (C::Gray(32), D::F32(s)) => {
                check(s.len(), 1).and_then(|()| WideImage::from_vec(w, h, s).map(Raster::Float32))
            }
            (color, data) => Err(self.unsupported_pixels(format!(
                "TIFF {color:?} decoded as {}; supported: 8/16-bit grey, grey+alpha, RGB, RGBA \
                 and 32-bit float grey",
                result_kind(&data)
            ))),
        }
    }

    fn tiff_error(&self, e: tiff::TiffError) -> Error {
        use tiff::TiffError as T;
        match e {
            T::UnsupportedError(u) => self.unsupported_pixels(u),
            T::FormatError(tiff::TiffFormatError::InvalidDimensions(w, h)) if w == 0 || h == 0 => {
                Error::ZeroSized {
                    path: self.origin.into(),
                    width: w.into(),
                    height: h.into(),
                }
            }
            T::LimitsExceeded => self.corrupt("TIFF decoder limits exceeded"),
            T::IoError(io) if io.kind() == std::io::ErrorKind::UnexpectedEof => {
                self.corrupt("file ends before the data it declares")
            }
            other => self.corrupt(other),
        }
    }
}

fn result_kind(data: &tiff::decoder::DecodingResult) -> &'static str {
    use tiff::decoder::DecodingResult as D;
    match data {
        D::U8(_) => "u8",
        D::U16(_) => "u16",
        D::U32(_) => "u32",
        D::U64(_) => "u64",
        D::F16(_) => "f16",
        D::F32(_) => "f32",
        D::F64(_) => "f64",
        D::I8(_) => "i8",
        D::I16(_) => "i16",
        D::I32(_) => "i32",
        D::I64(_) => "i64",
    }
}

fn gray8(w: u32, h: u32, samples: Vec<u8>) -> GrayImage {
    GrayImage::from_raw(w, h, samples).expect("caller checked the sample count")
}

/// The first channel of each `N`-channel pixel (drops alpha).
fn first_channel<const N: usize, T: Copy>(interleaved: &[T]) -> Vec<T> {
    interleaved.chunks_exact(N).map(|px| px[0]).collect()
}

/// Integer types whose RGB triples reduce to grey by [`luma`].
trait Channel: Copy + Into<u64> {
    fn from_u64(v: u64) -> Self;
}

impl Channel for u8 {
    fn from_u64(v: u64) -> Self {
        v as u8
    }
}

impl Channel for u16 {
    fn from_u64(v: u64) -> Self {
        v as u16
    }
}

/// BT.601 luma of `N`-channel pixels (RGB first, further channels ignored), rounded half up.
fn luma_of<const N: usize, T: Channel>(interleaved: &[T]) -> Vec<T> {
    interleaved
        .chunks_exact(N)
        .map(|px| luma(px[0], px[1], px[2]))
        .collect()
}

/// `(299 R + 587 G + 114 B + 500) / 1000`: exact integer rounding; `R = G = B` gives `R`.
#[inline]
fn luma<T: Channel>(r: T, g: T, b: T) -> T {
    let y = (299 * r.into() + 587 * g.into() + 114 * b.into() + 500) / 1000;
    T::from_u64(y)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn luma_of_grey_is_exact_and_weights_round() {
        for v in 0..=255u8 {
            assert_eq!(luma(v, v, v), v);
        }
        assert_eq!(luma(255u8, 0, 0), 76); // 76.245
        assert_eq!(luma(0u8, 255, 0), 150); // 149.685
        assert_eq!(luma(0u8, 0, 255), 29); // 29.07
        assert_eq!(luma(u16::MAX, u16::MAX, u16::MAX), u16::MAX);
    }

    #[test]
    fn sniff_recognises_signatures_only() {
        assert_eq!(sniff(b"\x89PNG\r\n\x1a\nrest"), Some(Format::Png));
        assert_eq!(sniff(b"II*\0...."), Some(Format::Tiff));
        assert_eq!(sniff(b"MM\0*...."), Some(Format::Tiff));
        assert_eq!(sniff(b"P5\n3 3\n255\n"), Some(Format::Pnm));
        assert_eq!(sniff(b"Probably text"), None);
        assert_eq!(sniff(b"\xFF\xD8"), None);
    }
}
