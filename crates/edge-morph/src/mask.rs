//! Binary images: an owned [`Mask`] of 0/1 bytes and a zero-copy [`MaskView`].

use crate::error::{Error, Result};
use image::GrayImage;

/// An owned binary image, row-major, one byte per pixel holding 0 or 1.
#[derive(Clone, PartialEq, Eq, Hash)]
pub struct Mask {
    width: usize,
    height: usize,
    bits: Vec<u8>,
}

/// A borrowed binary image: any non-zero byte is foreground. Lets a 0/255 [`GrayImage`] or a
/// caller's buffer be used without copying.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MaskView<'a> {
    width: usize,
    height: usize,
    bytes: &'a [u8],
}

impl std::fmt::Debug for Mask {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "Mask {}x{} ({} set)",
            self.width,
            self.height,
            self.count()
        )?;
        if self.width <= 64 && self.height <= 64 {
            for row in self.bits.chunks(self.width.max(1)) {
                let line: String = row
                    .iter()
                    .map(|&b| if b != 0 { '#' } else { '.' })
                    .collect();
                writeln!(f, "{line}")?;
            }
        }
        Ok(())
    }
}

impl Mask {
    /// An all-background mask.
    pub fn new(width: usize, height: usize) -> Self {
        Self {
            width,
            height,
            bits: vec![0; width * height],
        }
    }

    /// A mask whose pixel `(x, y)` is `f(x, y)`.
    pub fn from_fn(width: usize, height: usize, mut f: impl FnMut(usize, usize) -> bool) -> Self {
        let mut bits = Vec::with_capacity(width * height);
        for y in 0..height {
            bits.extend((0..width).map(|x| u8::from(f(x, y))));
        }
        Self {
            width,
            height,
            bits,
        }
    }

    /// A mask from row-major bytes; any non-zero byte is foreground.
    pub fn from_bytes(width: usize, height: usize, mut bytes: Vec<u8>) -> Result<Self> {
        check_len(width, height, bytes.len())?;
        for b in &mut bytes {
            *b = u8::from(*b != 0);
        }
        Ok(Self {
            width,
            height,
            bits: bytes,
        })
    }

    /// `pixel > level` for an 8-bit image: MATLAB's `im2bw`/`imbinarize` with a grey level.
    pub fn above(image: &GrayImage, level: u8) -> Self {
        let (w, h) = image.dimensions();
        Self {
            width: w as usize,
            height: h as usize,
            bits: image
                .as_raw()
                .iter()
                .map(|&v| u8::from(v > level))
                .collect(),
        }
    }

    /// Width in pixels.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> usize {
        self.height
    }

    /// The 0/1 bytes, row-major.
    pub fn as_bytes(&self) -> &[u8] {
        &self.bits
    }

    /// Mutable access to the bytes. Callers must store only 0 or 1.
    pub(crate) fn bytes_mut(&mut self) -> &mut [u8] {
        &mut self.bits
    }

    /// Whether `(x, y)` is foreground; `false` outside the image.
    pub fn get(&self, x: usize, y: usize) -> bool {
        x < self.width && y < self.height && self.bits[y * self.width + x] != 0
    }

    /// Sets `(x, y)`; panics outside the image, like slice indexing.
    pub fn set(&mut self, x: usize, y: usize, value: bool) {
        assert!(
            x < self.width && y < self.height,
            "({x}, {y}) outside the mask"
        );
        self.bits[y * self.width + x] = u8::from(value);
    }

    /// Number of foreground pixels.
    pub fn count(&self) -> usize {
        self.bits.iter().map(|&b| usize::from(b)).sum()
    }

    /// A borrowed view of this mask.
    pub fn view(&self) -> MaskView<'_> {
        MaskView {
            width: self.width,
            height: self.height,
            bytes: &self.bits,
        }
    }

    /// The mask as a 0/255 grey image (for saving or comparing with MATLAB outputs).
    pub fn to_gray(&self) -> GrayImage {
        GrayImage::from_raw(
            self.width as u32,
            self.height as u32,
            self.bits.iter().map(|&b| b * 255).collect(),
        )
        .expect("one byte per pixel")
    }
}

impl<'a> MaskView<'a> {
    /// Views row-major bytes (non-zero = foreground) as a mask.
    pub fn new(width: usize, height: usize, bytes: &'a [u8]) -> Result<Self> {
        check_len(width, height, bytes.len())?;
        Ok(Self {
            width,
            height,
            bytes,
        })
    }

    /// Views a grey image as a mask (non-zero = foreground), without copying.
    pub fn from_gray(image: &'a GrayImage) -> Self {
        let (w, h) = image.dimensions();
        Self {
            width: w as usize,
            height: h as usize,
            bytes: image.as_raw(),
        }
    }

    /// Width in pixels.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> usize {
        self.height
    }

    /// The bytes, row-major (non-zero = foreground).
    pub fn bytes(&self) -> &'a [u8] {
        self.bytes
    }

    /// One row of bytes.
    pub(crate) fn row(&self, y: usize) -> &'a [u8] {
        &self.bytes[y * self.width..(y + 1) * self.width]
    }

    /// The rows `rows` as a mask of their own.
    pub(crate) fn rows(&self, rows: std::ops::Range<usize>) -> MaskView<'a> {
        MaskView {
            width: self.width,
            height: rows.len(),
            bytes: &self.bytes[rows.start * self.width..rows.end * self.width],
        }
    }

    /// An owned 0/1 copy.
    pub fn to_mask(&self) -> Mask {
        Mask {
            width: self.width,
            height: self.height,
            bits: self.bytes.iter().map(|&b| u8::from(b != 0)).collect(),
        }
    }
}

impl<'a> From<&'a Mask> for MaskView<'a> {
    fn from(mask: &'a Mask) -> Self {
        mask.view()
    }
}

impl<'a> From<&'a GrayImage> for MaskView<'a> {
    fn from(image: &'a GrayImage) -> Self {
        MaskView::from_gray(image)
    }
}

pub(crate) fn check_len(width: usize, height: usize, len: usize) -> Result<()> {
    let expected = width.saturating_mul(height);
    if expected == len {
        Ok(())
    } else {
        Err(Error::BufferSize {
            width,
            height,
            expected,
            len,
        })
    }
}

/// The row-major indices of the eight neighbours of pixel `i` in an image `width` pixels wide
/// (the row above, the two beside, the row below), for an interior pixel: the caller keeps `i`
/// off the border.
///
/// ```
/// // Pixel (1, 1) of a 3-wide image is index 4; its neighbours are all the others.
/// assert_eq!(edge_morph::neighbours_8(4, 3), [0, 1, 2, 3, 5, 6, 7, 8]);
/// ```
#[inline]
pub fn neighbours_8(i: usize, width: usize) -> [usize; 8] {
    let w = width;
    [
        i - w - 1,
        i - w,
        i - w + 1,
        i - 1,
        i + 1,
        i + w - 1,
        i + w,
        i + w + 1,
    ]
}

/// `out[x] = entry(codes[x])` for a row of 3 × 3 neighbourhood codes (one bit per pixel of the
/// window), writing `empty`, which must be `entry(0)`, for each run of `chunk` codes of 0
/// without looking them up: a binary segmentation is mostly background, and its empty windows
/// come in runs. The bridge's table and the pre-smoothing's sums are read so.
#[inline(always)]
pub(crate) fn look_up_codes<T: Copy>(
    codes: &[u16],
    out: &mut [T],
    chunk: usize,
    empty: T,
    entry: impl Fn(u16) -> T,
) {
    for (out, codes) in out.chunks_mut(chunk).zip(codes.chunks(chunk)) {
        if codes.iter().fold(0, |any, &c| any | c) == 0 {
            out.fill(empty);
        } else {
            for (o, &code) in out.iter_mut().zip(codes) {
                *o = entry(code);
            }
        }
    }
}
