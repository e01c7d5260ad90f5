//! Whole input files: every image an XTF, ARIS or image file holds, segmented in turn.

use crate::detector::{Detector, Segmentation};
use crate::error::{Error, Result};
use crate::georef::{Geometry, Georef};
use edge_morph::Region;
use image::GrayImage;
use sonar_io::xtf::{ChannelKind, ChannelWaterfall, SampleOrder, Waterfalls, read_waterfalls};
use sonar_io::{Gray8Mapping, InputKind};
use std::path::Path;

/// Which image of a file a detection comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Source {
    /// A still image.
    Image,
    /// An XTF port side-scan waterfall.
    Port,
    /// An XTF starboard side-scan waterfall.
    Starboard,
    /// An ARIS frame (0-based).
    Frame(usize),
}

impl std::fmt::Display for Source {
    /// `image`, `port`, `starboard` or `frame N`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Source::Image => f.write_str("image"),
            Source::Port => f.write_str("port"),
            Source::Starboard => f.write_str("starboard"),
            Source::Frame(n) => write!(f, "frame {n}"),
        }
    }
}

/// Which side-scan channels of an XTF file to segment.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Channels {
    /// Port only.
    Port,
    /// Starboard only.
    Starboard,
    /// Both.
    #[default]
    Both,
}

impl Channels {
    /// Every selection.
    pub const ALL: [Channels; 3] = [Channels::Port, Channels::Starboard, Channels::Both];

    /// The selection's one name: `port`, `starboard` or `both`.
    pub fn name(self) -> &'static str {
        match self {
            Channels::Port => "port",
            Channels::Starboard => "starboard",
            Channels::Both => "both",
        }
    }

    /// One line saying what the selection is.
    pub fn description(self) -> &'static str {
        match self {
            Channels::Port => "port only",
            Channels::Starboard => "starboard only",
            Channels::Both => "both sides",
        }
    }

    /// Whether a channel of `kind` is selected (only side-scan channels ever are).
    pub fn selects(self, kind: ChannelKind) -> bool {
        matches!(
            (self, kind),
            (Channels::Both, ChannelKind::Port | ChannelKind::Starboard)
                | (Channels::Port, ChannelKind::Port)
                | (Channels::Starboard, ChannelKind::Starboard)
        )
    }
}

impl std::str::FromStr for Channels {
    type Err = Error;

    /// Parses a [`Channels::name`].
    fn from_str(s: &str) -> Result<Self> {
        crate::error::parse_name("channel selection", &Channels::ALL, Channels::name, s)
    }
}

/// What to read of each kind of file.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ReadOptions {
    /// XTF: which side-scan channels.
    pub channels: Channels,
    /// XTF: resample to flat-seafloor ground range before segmenting.
    pub slant_correct: bool,
    /// ARIS: one frame (0-based) instead of all.
    pub frame: Option<usize>,
}

/// One region of one image, with what the detector decided about it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Detection {
    /// The region (area, box, centroid sums).
    pub region: Region,
    /// Whether it passes the landmark rule.
    pub landmark: bool,
    /// The threshold level of its image, in [0, 1].
    pub level: f64,
    /// XTF: its ping and position.
    pub georef: Option<Georef>,
}

/// Everything detected in one image of a file, with the 8-bit image it was found in.
#[derive(Clone, Debug, PartialEq)]
pub struct ImageDetections {
    /// Which image of the file.
    pub source: Source,
    /// The 8-bit image that was segmented.
    pub image: GrayImage,
    /// Its segmentation.
    pub segmentation: Segmentation,
    /// One detection per region, in Algorithm 2's order.
    pub detections: Vec<Detection>,
}

impl Detector {
    /// Segments every selected image of `path` in file order, handing each to `each` as soon as
    /// it is done (so that only one image is held at a time). The kind of file is
    /// [`InputKind::of`]; XTF waterfalls and wide images are mapped to 8 bits by
    /// [`Gray8Mapping::default`].
    ///
    /// ```
    /// use sonar_detect::{Detector, Method, Preset, ReadOptions};
    /// let tile = test_fixtures::path("reference/inputs/sdvds_left_20240429094643L_sample_1_tile_17.png");
    /// let detector = Detector::new(Method::ImprovedOtsu, Preset::LowResSss);
    /// let mut landmarks = 0;
    /// detector.detect_file(&tile, &ReadOptions::default(), |found| {
    ///     landmarks += found.detections.iter().filter(|d| d.landmark).count();
    ///     Ok::<(), sonar_detect::Error>(())
    /// })?;
    /// assert!(landmarks >= 1);
    /// # Ok::<(), sonar_detect::Error>(())
    /// ```
    pub fn detect_file<E: From<Error>>(
        &self,
        path: &Path,
        options: &ReadOptions,
        mut each: impl FnMut(ImageDetections) -> Result<(), E>,
    ) -> Result<(), E> {
        match InputKind::of(path) {
            InputKind::Xtf => {
                let waterfalls = read_waterfalls(path, SampleOrder::Stored).map_err(Error::from)?;
                for channel in &waterfalls.channels {
                    if options.channels.selects(channel.kind) && channel.image.height() > 0 {
                        each(self.detect_channel(path, &waterfalls, channel, options)?)?;
                    }
                }
                Ok(())
            }
            InputKind::Aris => {
                let mut reader = sonar_io::aris::ArisReader::open(path).map_err(Error::from)?;
                let mut frames = 0usize;
                while let Some(frame) = reader.next_frame() {
                    let frame = frame.map_err(Error::from)?;
                    if options.frame.is_none_or(|f| f == frames) {
                        each(self.detect_image(path, Source::Frame(frames), frame.samples)?)?;
                    }
                    frames += 1;
                }
                match options.frame.filter(|&f| f >= frames) {
                    Some(requested) => Err(Error::FrameOutOfRange {
                        file: path.to_path_buf(),
                        requested,
                        frames,
                    }
                    .into()),
                    None => Ok(()),
                }
            }
            InputKind::Image => {
                let grey =
                    sonar_io::load_gray8(path, &Gray8Mapping::default()).map_err(Error::from)?;
                each(self.detect_image(path, Source::Image, grey)?)
            }
        }
    }

    /// Segments `image`, the `source` image of `file` (named in errors), into detections
    /// without positions.
    pub fn detect_image(
        &self,
        file: &Path,
        source: Source,
        image: GrayImage,
    ) -> Result<ImageDetections> {
        let segmentation = self.segment(&image).map_err(|cause| Error::InImage {
            file: file.to_path_buf(),
            image: source,
            cause: Box::new(cause),
        })?;
        let detections = segmentation
            .regions
            .regions
            .iter()
            .map(|region| Detection {
                region: *region,
                landmark: segmentation.is_landmark(region),
                level: segmentation.level,
                georef: None,
            })
            .collect();
        Ok(ImageDetections {
            source,
            image,
            segmentation,
            detections,
        })
    }

    /// One XTF side-scan channel: its 8-bit waterfall (slant or ground range), segmented, each
    /// detection georeferenced from its ping.
    fn detect_channel(
        &self,
        file: &Path,
        waterfalls: &Waterfalls,
        channel: &ChannelWaterfall,
        options: &ReadOptions,
    ) -> Result<ImageDetections> {
        let port = channel.kind == ChannelKind::Port;
        let mapping = Gray8Mapping::default();
        let (grey, geometry) = if options.slant_correct {
            let altitudes: Vec<f32> = waterfalls.pings.iter().map(|p| p.altitude).collect();
            let ground = channel.to_ground_range(&altitudes)?;
            let geometry = Geometry::Ground {
                port,
                spacing: ground.spacing,
            };
            (ground.image.to_gray8(&mapping)?, geometry)
        } else {
            let geometry = Geometry::Slant {
                port,
                ranges: channel.slant_range.clone(),
            };
            (channel.image.to_gray8(&mapping)?, geometry)
        };
        let source = if port {
            Source::Port
        } else {
            Source::Starboard
        };
        let width = grey.width();
        let mut found = self.detect_image(file, source, grey)?;
        let geographic = waterfalls.header.geographic_navigation();
        for d in &mut found.detections {
            d.georef = geometry.locate(d.region.centroid(), width, &waterfalls.pings, geographic);
        }
        Ok(found)
    }
}
