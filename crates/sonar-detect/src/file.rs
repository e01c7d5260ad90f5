//! Whole input files: every image an XTF, ARIS, Oculus or image file holds, segmented in turn.

use crate::detector::{Detector, Segmentation};
use crate::error::{Error, Result};
use crate::extent::Extent;
use crate::flatten::FanLayout;
use crate::georef::{Geometry, Georef};
use edge_morph::Region;
use image::GrayImage;
use seg_otsu::ImprovedOtsuParams;
use sonar_io::aris::FanGeometry;
use sonar_io::xtf::{
    ChannelKind, ChannelWaterfall, FileHeader, PingHeader, PingWindows, SampleOrder, WindowSpec,
};
use sonar_io::{Damage, Gray8Mapping, InputKind, LoadOptions};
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
    /// A frame of a forward-looking recording (0-based): an ARIS frame or an Oculus ping.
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
    /// ARIS, Oculus: one frame or ping (0-based) instead of all.
    pub frame: Option<usize>,
    /// A truncated or corrupt recording is an error ([`Error::Damaged`]) instead of being used
    /// up to its damage.
    pub strict: bool,
    /// XTF: keep regions in or touching the water column as landmarks (off: they are never
    /// landmarks, see [`Detection::in_water_column`]).
    pub keep_water_column: bool,
    /// XTF: segment in along-track windows of this many pings with this overlap, holding one
    /// window in memory at a time (`None`: the whole line as one image). Strict reading of a
    /// damaged line fails at the damage, after the windows before it were handed out.
    pub window: Option<WindowSpec>,
    /// Images: the largest `width × height` decoded (`None`: [`LoadOptions::default`]'s);
    /// larger ones fail before any pixel memory is allocated.
    pub max_pixels: Option<u64>,
}

/// What was read of one file.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct FileReport {
    /// Images segmented (waterfalls, frames or 1).
    pub images: usize,
    /// XTF pings, ARIS frames or Oculus pings read (0 for a still image).
    pub records: usize,
    /// Where the recording stopped being readable; `records` counts what came before.
    pub damage: Option<Damage>,
    /// XTF with slant-range correction: pings left without ground-range data because their
    /// altitude lies beyond their slant range (absurd or corrupt), in the worst channel.
    pub pings_without_ground_range: usize,
}

/// A forward-looking frame (an ARIS frame, an Oculus ping): its samples, rows along range and
/// columns across the beams, and the spacing that sizes its regions on the seabed.
struct FanFrame {
    samples: GrayImage,
    /// Range of row 0, m.
    first_range_m: f64,
    /// Range between rows, m.
    range_step_m: f64,
    /// Angle between beams, radians.
    beam_step_rad: f64,
}

/// One region of one image, with what the detector decided about it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Detection {
    /// The region (area, box, centroid sums).
    pub region: Region,
    /// Whether it is reported as a detection: it passes the landmark rule and any rejection
    /// step (local contrast, shadow, size in metres), is not a fragment merged into a stronger
    /// one of its echo ([`Segmentation::merged_into`]), and (XTF) lies clear of the water
    /// column.
    ///
    /// [`Segmentation::merged_into`]: crate::Segmentation::merged_into
    pub landmark: bool,
    /// XTF: whether it touches nadir or lies wholly in the water column (nearer than the first
    /// bottom return), where the paper's rule would report the ring-down or the bottom line.
    pub in_water_column: bool,
    /// XTF: its ping and position.
    pub georef: Option<Georef>,
    /// XTF, ARIS and Oculus: its size on the seabed, where the pixel size is known.
    pub extent: Option<Extent>,
    /// Its local contrast ([`Segmentation::contrast`]), when the detector measures it.
    ///
    /// [`Segmentation::contrast`]: crate::Segmentation::contrast
    pub contrast: Option<f64>,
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
    /// One detection per region, in Algorithm 2's order, in file coordinates (XTF: rows are
    /// pings of the file). With along-track windows, only the window's own detections.
    pub detections: Vec<Detection>,
    /// The file row (XTF ping) of the image's row 0: 0 unless read in windows.
    pub first_row: usize,
}

impl Detector {
    /// Segments every selected image of `path` in file order, handing each to `each` as soon as
    /// it is done (so that only one image is held at a time), and says what was read. A
    /// truncated or corrupt recording is used up to its damage (reported in
    /// [`FileReport::damage`]) unless [`ReadOptions::strict`]; damage before the first ping or
    /// frame is an error either way. The kind of file is
    /// [`InputKind::of`]; XTF waterfalls and wide images are mapped to 8 bits by
    /// [`Gray8Mapping::default`].
    ///
    /// ```
    /// use sonar_detect::{Detector, Method, Preset, ReadOptions};
    /// let tile = test_fixtures::path("reference/inputs/sdvds_left_20240429094643L_sample_1_tile_17.png");
    /// let detector = Detector::new(Method::ImprovedOtsu, Preset::LowResSss);
    /// let mut landmarks = 0;
    /// let report = detector.detect_file(&tile, &ReadOptions::default(), |found| {
    ///     landmarks += found.detections.iter().filter(|d| d.landmark).count();
    ///     Ok::<(), sonar_detect::Error>(())
    /// })?;
    /// assert!(landmarks >= 1);
    /// assert_eq!((report.images, report.damage), (1, None));
    /// # Ok::<(), sonar_detect::Error>(())
    /// ```
    pub fn detect_file<E: From<Error>>(
        &self,
        path: &Path,
        options: &ReadOptions,
        mut each: impl FnMut(ImageDetections) -> Result<(), E>,
    ) -> Result<FileReport, E> {
        let report = match InputKind::of(path) {
            InputKind::Xtf => self.detect_xtf(
                path,
                options,
                options.window.unwrap_or(WHOLE_LINE),
                &mut each,
            )?,
            InputKind::Aris => self.detect_aris(path, options, &mut each)?,
            InputKind::Oculus => self.detect_oculus(path, options, &mut each)?,
            InputKind::Image => {
                let load = LoadOptions {
                    max_pixels: options
                        .max_pixels
                        .unwrap_or(LoadOptions::default().max_pixels),
                };
                let raster = sonar_io::load_raster_with(path, &load).map_err(Error::from)?;
                let grey = sonar_io::raster_to_gray8(raster, &Gray8Mapping::default())
                    .map_err(|e| Error::from(e.in_file(path)))?;
                each(self.detect_image(path, Source::Image, grey)?)?;
                FileReport {
                    images: 1,
                    ..FileReport::default()
                }
            }
        };
        Ok(report)
    }

    /// An XTF line in along-track windows ([`WHOLE_LINE`]: one window): each window segmented
    /// on its own, a detection kept by the window whose core (the window less half the overlap
    /// at each inner end) holds its centroid, so that an object in an overlap is reported
    /// once. Strict reading refuses damage as soon as it is met, before the window that
    /// reached it is segmented.
    fn detect_xtf<E: From<Error>>(
        &self,
        path: &Path,
        options: &ReadOptions,
        spec: WindowSpec,
        each: &mut impl FnMut(ImageDetections) -> Result<(), E>,
    ) -> Result<FileReport, E> {
        let reader = sonar_io::xtf::XtfReader::open(path).map_err(Error::from)?;
        let mut windows =
            PingWindows::new(reader, SampleOrder::Stored, spec).map_err(Error::from)?;
        let header = windows.header().clone();
        let mut report = FileReport::default();
        let half = spec.overlap / 2;
        while let Some(window) = windows.next() {
            let w = window.map_err(Error::from)?;
            check_damage(path, windows.damage(), options)?;
            let end = w.first_ping + w.pings.len();
            let start = if w.first_ping == 0 {
                0
            } else {
                w.first_ping + half
            };
            let core = start..if w.last {
                usize::MAX
            } else {
                end - (spec.overlap - half)
            };
            let view = Window {
                header: &header,
                pings: &w.pings,
                first_ping: w.first_ping,
                core,
            };
            self.detect_channels(path, &view, &w.channels, options, &mut report, each)?;
            report.records = end;
        }
        report.damage = windows.damage().cloned();
        no_side_scan(path, &report)?;
        Ok(report)
    }

    /// Every selected channel with samples of one window (or a whole line).
    fn detect_channels<E: From<Error>>(
        &self,
        path: &Path,
        window: &Window<'_>,
        channels: &[ChannelWaterfall],
        options: &ReadOptions,
        report: &mut FileReport,
        each: &mut impl FnMut(ImageDetections) -> Result<(), E>,
    ) -> Result<(), E> {
        let selected: Vec<&ChannelWaterfall> = channels
            .iter()
            .filter(|c| options.channels.selects(c.kind) && !c.image.samples().is_empty())
            .collect();
        let mut hand_out = |result: Result<(ImageDetections, usize)>| -> Result<(), E> {
            let (found, unusable) = result?;
            each(found)?;
            report.images += 1;
            report.pings_without_ground_range =
                usize::max(report.pings_without_ground_range, unusable);
            Ok(())
        };
        if self.params().threads > 1 && selected.len() > 1 {
            // Threads to spare (`ImprovedOtsuParams::threads`): the channels of a window are
            // segmented side by side, sharing the threads, then handed out in channel order.
            let shared = self.with_params(ImprovedOtsuParams {
                threads: (self.params().threads / selected.len()).max(1),
                ..*self.params()
            });
            let shared = &shared;
            let results: Vec<_> = std::thread::scope(|scope| {
                let running: Vec<_> = selected
                    .iter()
                    .map(|&channel| {
                        scope.spawn(move || shared.detect_channel(path, window, channel, options))
                    })
                    .collect();
                running
                    .into_iter()
                    .map(|r| r.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
                    .collect()
            });
            results.into_iter().try_for_each(hand_out)
        } else {
            // One at a time, each handed out before the next is segmented.
            selected.iter().try_for_each(|&channel| {
                hand_out(self.detect_channel(path, window, channel, options))
            })
        }
    }

    /// Every frame of an ARIS recording (or the one asked for), up to any damage.
    fn detect_aris<E: From<Error>>(
        &self,
        path: &Path,
        options: &ReadOptions,
        each: &mut impl FnMut(ImageDetections) -> Result<(), E>,
    ) -> Result<FileReport, E> {
        let mut reader = sonar_io::aris::ArisReader::open(path).map_err(Error::from)?;
        let frames = std::iter::from_fn(|| {
            let at = reader.offset();
            let frame = reader.next_frame()?.map(|frame| {
                let (header, beams) = (frame.header, frame.beams);
                let field = FanGeometry::for_beams(beams).field_of_view_deg.to_radians();
                FanFrame {
                    samples: frame.samples,
                    first_range_m: header.sample_range(0.0),
                    range_step_m: header.sample_range(1.0) - header.sample_range(0.0),
                    beam_step_rad: field / f64::from(beams),
                }
            });
            Some((at, frame))
        });
        self.detect_fan_frames(path, options, frames, each)
    }

    /// Every ping of an Oculus recording (or the one asked for), up to any damage.
    fn detect_oculus<E: From<Error>>(
        &self,
        path: &Path,
        options: &ReadOptions,
        each: &mut impl FnMut(ImageDetections) -> Result<(), E>,
    ) -> Result<FileReport, E> {
        let mut reader = sonar_io::oculus::OculusReader::open(path).map_err(Error::from)?;
        let pings = std::iter::from_fn(|| {
            let at = reader.offset();
            let ping = reader.next_ping()?.map(|ping| FanFrame {
                first_range_m: ping.row_range(0.0),
                range_step_m: ping.row_range(1.0) - ping.row_range(0.0),
                beam_step_rad: ping.beam_spacing_rad(),
                samples: ping.samples,
            });
            Some((at, ping))
        });
        self.detect_fan_frames(path, options, pings, each)
    }

    /// The frames of a forward-looking recording, each with the byte offset it starts at, up to
    /// the first that cannot be read: segmented (all, or the one of [`ReadOptions::frame`]),
    /// each detection sized on the seabed.
    fn detect_fan_frames<E: From<Error>>(
        &self,
        path: &Path,
        options: &ReadOptions,
        frames: impl Iterator<Item = (u64, sonar_io::Result<FanFrame>)>,
        each: &mut impl FnMut(ImageDetections) -> Result<(), E>,
    ) -> Result<FileReport, E> {
        let mut report = FileReport::default();
        for (at, frame) in frames {
            let frame = match frame {
                Ok(frame) => frame,
                Err(e) if report.records == 0 => return Err(Error::from(e).into()),
                Err(e) => {
                    report.damage = Some(Damage {
                        offset: at,
                        detail: e.to_string(),
                    });
                    check_damage(path, report.damage.as_ref(), options)?;
                    break;
                }
            };
            if options.frame.is_none_or(|f| f == report.records) {
                let mut found =
                    self.detect_image(path, Source::Frame(report.records), frame.samples)?;
                for d in &mut found.detections {
                    d.extent = crate::extent::of_fan_frame(
                        &d.region,
                        frame.first_range_m,
                        frame.range_step_m,
                        frame.beam_step_rad,
                    );
                    d.landmark &= self.fits_size(d.extent);
                }
                each(found)?;
                report.images += 1;
            }
            report.records += 1;
        }
        match options.frame.filter(|&f| f >= report.records) {
            Some(requested) => Err(Error::FrameOutOfRange {
                file: path.to_path_buf(),
                requested,
                frames: report.records,
            }
            .into()),
            None => Ok(report),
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
        // A recording's own images (ARIS samples × beams, XTF pings × samples) are flattened by
        // rows and columns; only a still image may be a drawn fan.
        let layout = (source != Source::Image).then_some(FanLayout::Polar);
        let segmentation =
            self.segment_laid_out(&image, layout)
                .map_err(|cause| Error::InImage {
                    file: file.to_path_buf(),
                    image: source,
                    cause: Box::new(cause),
                })?;
        let detections = segmentation
            .regions
            .regions
            .iter()
            .enumerate()
            .map(|(k, region)| Detection {
                region: *region,
                landmark: segmentation.is_detection(k),
                in_water_column: false,
                georef: None,
                extent: None,
                contrast: segmentation.contrast.get(k).copied(),
            })
            .collect();
        Ok(ImageDetections {
            source,
            image,
            segmentation,
            detections,
            first_row: 0,
        })
    }

    /// One XTF side-scan channel: its 8-bit waterfall (slant or ground range), segmented, each
    /// detection georeferenced from its ping; with the pings that had no ground range.
    fn detect_channel(
        &self,
        file: &Path,
        window: &Window<'_>,
        channel: &ChannelWaterfall,
        options: &ReadOptions,
    ) -> Result<(ImageDetections, usize)> {
        let pings = window.pings;
        let port = channel.kind == ChannelKind::Port;
        let source = if port {
            Source::Port
        } else {
            Source::Starboard
        };
        let mapping = Gray8Mapping::default();
        let in_image = |cause: sonar_io::Error| Error::InImage {
            file: file.to_path_buf(),
            image: source,
            cause: Box::new(cause.into()),
        };
        let altitudes: Vec<f32> = pings.iter().map(|p| p.altitude).collect();
        let (grey, geometry, water, unusable) = if options.slant_correct {
            let ground = channel.to_ground_range(&altitudes).map_err(in_image)?;
            let grey = ground.image.to_gray8(&mapping).map_err(in_image)?;
            // Ground range starts at the first bottom return (column 0 on both sides): the
            // water column was dropped.
            let water = WaterColumn {
                nadir_last: false,
                columns: vec![0; pings.len()],
            };
            let geometry = Geometry::Ground {
                port,
                spacing: ground.spacing,
            };
            (grey, geometry, water, ground.unusable_rows)
        } else {
            let grey = channel.image.to_gray8(&mapping).map_err(in_image)?;
            // Stored order: port runs from far range to nadir, starboard from nadir out.
            let water = WaterColumn {
                nadir_last: port,
                columns: channel.water_column(&altitudes).map_err(in_image)?,
            };
            let geometry = Geometry::Slant {
                port,
                ranges: channel.slant_range.clone(),
            };
            (grey, geometry, water, 0)
        };
        let width = grey.width();
        let mut found = self.detect_image(file, source, grey)?;
        found.first_row = window.first_ping;
        let geographic = window.header.geographic_navigation();
        for d in &mut found.detections {
            d.georef = geometry.locate(d.region.centroid(), width, pings, geographic);
            d.extent = geometry.extent(&d.region, width, pings, geographic);
            d.landmark &= self.fits_size(d.extent);
            d.in_water_column = water.touches(&d.region, width as usize);
            d.landmark &= options.keep_water_column || !d.in_water_column;
            // Window rows to file pings.
            d.region.translate(0, window.first_ping);
        }
        found.detections.retain(|d| {
            window
                .core
                .contains(&(d.region.centroid().1.round() as usize))
        });
        Ok((found, unusable))
    }
}

/// A whole XTF line as one window.
const WHOLE_LINE: WindowSpec = WindowSpec {
    size: usize::MAX,
    overlap: 0,
};

/// The pings an XTF image covers: a whole line, or one along-track window of it.
struct Window<'a> {
    header: &'a FileHeader,
    /// One per image row.
    pings: &'a [PingHeader],
    /// The file's index of `pings[0]`.
    first_ping: usize,
    /// File pings whose detections this window reports.
    core: std::ops::Range<usize>,
}

/// [`Error::NothingToDetect`] when no side-scan channel had samples.
fn no_side_scan(path: &Path, report: &FileReport) -> Result<()> {
    if report.images == 0 {
        return Err(Error::NothingToDetect {
            file: path.to_path_buf(),
            why: "no selected side-scan channel has samples (a bathymetry-only file, or pings of zero samples)",
        });
    }
    Ok(())
}

/// In strict mode, damage is [`Error::Damaged`].
fn check_damage(path: &Path, damage: Option<&Damage>, options: &ReadOptions) -> Result<()> {
    match damage {
        Some(damage) if options.strict => Err(Error::Damaged {
            file: path.to_path_buf(),
            offset: damage.offset,
            detail: damage.detail.clone(),
        }),
        _ => Ok(()),
    }
}

/// Per ping, how many columns from nadir the water column spans in a waterfall: in slant range
/// the samples nearer than the altitude ([`ChannelWaterfall::water_column`]); in ground range
/// none (they were dropped), so only column 0, the first bottom return itself, counts. An
/// unknown altitude gives no water column, and only the nadir test applies.
struct WaterColumn {
    /// Whether nadir is the last column (a port slant-range waterfall) rather than the first.
    nadir_last: bool,
    /// Columns from nadir that are water, per ping.
    columns: Vec<usize>,
}

impl WaterColumn {
    /// Whether `region` touches nadir (the first column: the ring-down and surface line in
    /// slant range, the first bottom return in ground range), or lies wholly in the water
    /// column, every column of it nearer than the first bottom return of every ping it spans.
    /// A region that reaches past the bottom return (a wreck standing proud of the seabed,
    /// whose top returns before the seabed below the sonar) is kept.
    fn touches(&self, region: &Region, width: usize) -> bool {
        let (near, far) = if self.nadir_last {
            (
                width.saturating_sub(1 + region.max_x),
                width.saturating_sub(1 + region.min_x),
            )
        } else {
            (region.min_x, region.max_x)
        };
        if near == 0 {
            return true;
        }
        let rows = region.min_y..=region.max_y.min(self.columns.len().saturating_sub(1));
        let shallowest = self.columns.get(rows).and_then(|c| c.iter().min().copied());
        shallowest.is_some_and(|water| far < water)
    }
}
