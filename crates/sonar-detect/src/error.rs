//! The one error type of `sonar-detect`.

use crate::Source;
use std::path::PathBuf;

/// Why a detection could not be made.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// Reading or mapping the input failed (the message names the file).
    #[error(transparent)]
    Read(#[from] sonar_io::Error),
    /// A threshold (global or local) failed.
    #[error(transparent)]
    Threshold(#[from] seg_otsu::Error),
    /// Algorithm 2's morphology rejected its parameters.
    #[error(transparent)]
    Morphology(#[from] edge_morph::Error),
    /// A rejection score was given an image, a mask and regions that do not belong together.
    #[error("the contrast scores need Algorithm 2's mask and regions of the same image: {0}")]
    Mismatch(String),
    /// A fan's cells ([`crate::FanCells`]) were asked to redraw an image of another size than
    /// the one they were laid out on.
    #[error(
        "the fan's cells were laid out on a {expected:?} image (width, height), not a {found:?} one"
    )]
    CellsMismatch {
        /// The size the cells were laid out on.
        expected: (u32, u32),
        /// The size given.
        found: (u32, u32),
    },
    /// A detector setting is out of range.
    #[error("invalid {name} = {value}: {why}")]
    InvalidParameter {
        /// The setting.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The allowed range.
        why: &'static str,
    },
    /// A name (of a method, preset or channel selection) that is not one of the known ones.
    #[error("unknown {what} `{given}` (known: {known})")]
    UnknownName {
        /// What was being named.
        what: &'static str,
        /// The name given.
        given: String,
        /// The known names, comma-separated.
        known: String,
    },
    /// An ARIS frame beyond the recording's end was asked for.
    #[error("{file}: frame {requested} requested, the recording has {frames}", file = .file.display())]
    FrameOutOfRange {
        /// The recording.
        file: PathBuf,
        /// The 0-based frame asked for.
        requested: usize,
        /// How many frames it has.
        frames: usize,
    },
    /// A recording is damaged and [`crate::ReadOptions::strict`] refuses partial reads.
    #[error("{detail} (at byte {offset}; strict reading uses nothing of a damaged file)")]
    Damaged {
        /// The recording.
        file: PathBuf,
        /// Byte offset of the damage.
        offset: u64,
        /// What is wrong there (names the file).
        detail: String,
    },
    /// A file holds nothing to segment.
    #[error("{file}: {why}", file = .file.display())]
    NothingToDetect {
        /// The file.
        file: PathBuf,
        /// What is missing.
        why: &'static str,
    },
    /// Mapping or segmenting one image of a file failed.
    #[error("{file} ({image}): {cause}", file = .file.display())]
    InImage {
        /// The input file.
        file: PathBuf,
        /// Which image of it.
        image: Source,
        /// What went wrong.
        #[source]
        cause: Box<Error>,
    },
}

/// `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// The value of `all` whose `name` is `given`, or [`Error::UnknownName`] listing them.
pub(crate) fn parse_name<T: Copy>(
    what: &'static str,
    all: &[T],
    name: fn(T) -> &'static str,
    given: &str,
) -> Result<T> {
    all.iter()
        .copied()
        .find(|&v| name(v) == given)
        .ok_or_else(|| Error::UnknownName {
            what,
            given: given.to_string(),
            known: all.iter().map(|&v| name(v)).collect::<Vec<_>>().join(", "),
        })
}
