//! What kind of data a path holds, decided once for every caller.

use std::path::Path;

/// The kinds of input the workspace reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum InputKind {
    /// An XTF side-scan recording ([`crate::xtf`]).
    Xtf,
    /// A Sound Metrics ARIS forward-looking sonar recording ([`crate::aris`]).
    Aris,
    /// Blueprint Oculus pings as the sonar sends them (`.raw`, [`crate::oculus`]).
    Oculus,
    /// A still image ([`crate::load_raster`]); its format is sniffed from its bytes.
    Image,
}

/// Extensions of the files a directory listing picks up, lower case, without the dot.
pub const SUPPORTED_EXTENSIONS: &[&str] = &[
    "xtf", "aris", "raw", "png", "jpg", "jpeg", "tif", "tiff", "pgm", "pnm", "ppm",
];

impl InputKind {
    /// Every kind.
    pub const ALL: [InputKind; 4] = [Self::Xtf, Self::Aris, Self::Oculus, Self::Image];

    /// The kind of `path` by its extension (case-insensitive). Anything that is not `.xtf`,
    /// `.aris` or `.raw` is taken as an image: the image loader recognises formats by their signature,
    /// so a misnamed image still loads and a non-image is a clear
    /// [`crate::Error::UnsupportedFormat`].
    ///
    /// ```
    /// use sonar_io::InputKind;
    /// assert_eq!(InputKind::of("line7.XTF"), InputKind::Xtf);
    /// assert_eq!(InputKind::of("tank/frame.aris"), InputKind::Aris);
    /// assert_eq!(InputKind::of("rov/pings.raw"), InputKind::Oculus);
    /// assert_eq!(InputKind::of("tile.png"), InputKind::Image);
    /// ```
    pub fn of(path: impl AsRef<Path>) -> Self {
        match extension(path.as_ref()).as_deref() {
            Some("xtf") => Self::Xtf,
            Some("aris") => Self::Aris,
            Some("raw") => Self::Oculus,
            _ => Self::Image,
        }
    }

    /// Whether a directory listing should pick up `path` (its extension is one of
    /// [`SUPPORTED_EXTENSIONS`]).
    pub fn is_supported(path: impl AsRef<Path>) -> bool {
        extension(path.as_ref()).is_some_and(|e| SUPPORTED_EXTENSIONS.contains(&e.as_str()))
    }
}

fn extension(path: &Path) -> Option<String> {
    path.extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn directory_listings_skip_unknown_extensions() {
        assert!(InputKind::is_supported("a/b.TIFF"));
        assert!(InputKind::is_supported("survey.xtf"));
        assert!(!InputKind::is_supported("notes.txt"));
        assert!(!InputKind::is_supported("no_extension"));
    }
}
