//! The one error type of `sonar-io`.

use std::path::PathBuf;

/// What went wrong reading, mapping or writing sonar imagery.
///
/// Every variant about a file names it (`path`); in-memory decoding names the data by the
/// `origin` the caller passes (a path, or a label such as `<stdin>`).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The file does not exist.
    #[error("{path}: file not found", path = .path.display())]
    NotFound {
        /// The file asked for.
        path: PathBuf,
    },
    /// The operating system refused to read or write the file.
    #[error("{path}: {source}", path = .path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying I/O error.
        source: std::io::Error,
    },
    /// The file has no bytes at all.
    #[error("{path}: the file is empty (0 bytes)", path = .path.display())]
    EmptyFile {
        /// The file.
        path: PathBuf,
    },
    /// The bytes are not an image format this crate reads.
    #[error("{path}: unsupported format: {detail}", path = .path.display())]
    UnsupportedFormat {
        /// The file.
        path: PathBuf,
        /// What was found instead.
        detail: String,
    },
    /// The format is known but its pixel layout or bit depth is not supported.
    #[error("{path}: unsupported pixel type: {detail}", path = .path.display())]
    UnsupportedPixelType {
        /// The file.
        path: PathBuf,
        /// The pixel layout found.
        detail: String,
    },
    /// The data is truncated or inconsistent.
    #[error("{path}: truncated or corrupt data: {detail}", path = .path.display())]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What the decoder found wrong.
        detail: String,
    },
    /// The data ends before a structure it declares (a final XTF packet cut short, …).
    #[error("{path}: truncated at byte {offset}: {detail}", path = .path.display())]
    Truncated {
        /// The file.
        path: PathBuf,
        /// Byte offset of the structure that is cut short.
        offset: u64,
        /// What was expected.
        detail: String,
    },
    /// The image declares a zero width or height.
    #[error("{path}: zero-sized image ({width} x {height} pixels)", path = .path.display())]
    ZeroSized {
        /// The file.
        path: PathBuf,
        /// Declared width.
        width: u64,
        /// Declared height.
        height: u64,
    },
    /// The image declares more pixels than the caller allows.
    #[error(
        "{path}: image of {width} x {height} pixels exceeds the limit of {max_pixels} pixels \
         (raise the limit if this is intended: --max-pixels on the command line, LoadOptions::max_pixels in code)",
        path = .path.display()
    )]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// Declared width.
        width: u64,
        /// Declared height.
        height: u64,
        /// The caller's limit.
        max_pixels: u64,
    },
    /// A sample buffer does not hold `width * height` samples.
    #[error("a {width} x {height} image needs {expected} samples, the buffer holds {len}")]
    BufferSize {
        /// Width asked for.
        width: u32,
        /// Height asked for.
        height: u32,
        /// `width * height`.
        expected: u64,
        /// Samples given.
        len: usize,
    },
    /// Per-row inputs (e.g. one altitude per ping) do not match the rows of a waterfall.
    #[error("expected one {what} per row: {expected} rows, {got} given")]
    RowCountMismatch {
        /// What each row needs.
        what: &'static str,
        /// Rows of the waterfall.
        expected: usize,
        /// Values given.
        got: usize,
    },
    /// A waterfall would exceed the 2^32 − 1 columns or rows an image can have.
    #[error("waterfall of {width} x {height} samples exceeds 2^32 - 1 per side")]
    WaterfallTooLarge {
        /// Samples per ping (columns).
        width: u64,
        /// Pings (rows).
        height: u64,
    },
    /// An image has no samples at all (zero width or height), so no 8-bit mapping exists.
    #[error("the image has no samples ({width} x {height}): nothing to map to 8 bits")]
    NoSamples {
        /// Its width.
        width: u32,
        /// Its height.
        height: u32,
    },
    /// Rows of a waterfall differ so much in length that padding them to the widest would
    /// take far more memory than the samples the file holds.
    #[error(
        "{path}: channel {channel} has {pings} pings of up to {widest} samples but only {present} samples in all; padding it to an image would take {padded} samples",
        path = .path.display(),
        padded = *.pings as u128 * *.widest as u128
    )]
    RaggedWaterfall {
        /// The file.
        path: PathBuf,
        /// The channel number.
        channel: u16,
        /// Its pings (rows).
        pings: usize,
        /// Samples in its longest ping.
        widest: usize,
        /// Samples in all its pings.
        present: usize,
    },
    /// Along-track windows must be longer than their overlap.
    #[error(
        "a window of {size} pings cannot overlap the next by {overlap}: the size must exceed the overlap"
    )]
    InvalidWindowSpec {
        /// Pings per window.
        size: usize,
        /// Pings shared by consecutive windows.
        overlap: usize,
    },
    /// A floating-point sample is NaN or infinite: no 8-bit value means that.
    #[error(
        "sample {index} (row {row}, column {column}) is {value}: only finite samples can be mapped to 8 bits"
    )]
    NonFiniteSample {
        /// Index in row-major order.
        index: usize,
        /// Row of the sample.
        row: u32,
        /// Column of the sample.
        column: u32,
        /// The offending value.
        value: f32,
    },
    /// An explicit mapping window is not finite with `lo < hi`.
    #[error("invalid 8-bit window [{lo}, {hi}]: need finite lo < hi")]
    InvalidWindow {
        /// Lower end.
        lo: f64,
        /// Upper end.
        hi: f64,
    },
    /// A window computed from the data is empty, so the mapping would divide by zero.
    #[error(
        "{mapping} mapping found the empty window [{lo}, {hi}] in the data \
         (constant or nearly all-zero image); choose an explicit window"
    )]
    DegenerateWindow {
        /// Which mapping computed it.
        mapping: &'static str,
        /// Lower end.
        lo: f64,
        /// Upper end.
        hi: f64,
    },
    /// A percentile outside (0, 100] was asked for.
    #[error("percentile {0} is outside (0, 100]")]
    InvalidPercentile(f64),
    /// Mapping a file's samples to 8 bits failed (NaN samples, a constant image, …).
    #[error("{path}: {source}", path = .path.display())]
    InFile {
        /// The file.
        path: PathBuf,
        /// What failed.
        source: Box<Error>,
    },
    /// Encoding an output image failed.
    #[error("{path}: cannot write image: {detail}", path = .path.display())]
    Encode {
        /// The file.
        path: PathBuf,
        /// The encoder's message.
        detail: String,
    },
}

/// Where a recording stopped being readable (a truncated or corrupt packet or frame), kept
/// beside what was read before it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Damage {
    /// Byte offset of the packet or frame that could not be read.
    pub offset: u64,
    /// What was wrong there (the error's message, naming the file).
    pub detail: String,
}

/// `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// This error (from in-memory work on data read from `path`) named by that file.
    pub fn in_file(self, path: &std::path::Path) -> Self {
        Error::InFile {
            path: path.into(),
            source: Box::new(self),
        }
    }

    /// An I/O failure on `path`, with "not found" as its own variant.
    pub(crate) fn io(path: &std::path::Path, source: std::io::Error) -> Self {
        match source.kind() {
            std::io::ErrorKind::NotFound => Error::NotFound { path: path.into() },
            _ => Error::Io {
                path: path.into(),
                source,
            },
        }
    }
}
