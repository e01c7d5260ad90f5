//! Sonar imagery in and out: the pixel layer every other crate of the workspace builds on.
//!
//! - [`load_raster`] reads PNG, JPEG, TIFF and PGM/PNM at the depth they store: 8-bit grey
//!   ([`Raster::Gray8`], an [`image::GrayImage`]), 16-bit grey or 32-bit float grey
//!   ([`WideImage`]). Colour becomes grey (exactly `R` when `R = G = B`, else BT.601 luma).
//! - [`WideImage::to_gray8`] maps wide data to 8 bits by a documented [`Gray8Mapping`]
//!   (default: linear, clipped at the 99.5th percentile, spec §2), because every threshold in
//!   the workspace is a level on 256 grey values.
//! - [`xtf`] streams XTF side-scan recordings and builds per-channel waterfalls; [`aris`]
//!   streams Sound Metrics ARIS forward-looking sonar frames and draws them as fans; [`oculus`]
//!   streams Blueprint Oculus pings as the sonar sends them.
//! - [`InputKind::of`] tells which of these a path holds.
//! - [`save_gray_png`] and [`draw_overlay`] write what people look at.
//!
//! Every failure is an [`Error`] that names the file and says what is wrong; no file content
//! makes these functions panic.
//!
//! ```no_run
//! use sonar_io::{Gray8Mapping, load_gray8, save_gray_png};
//! let grey = load_gray8("waterfall16.png", &Gray8Mapping::default())?;
//! save_gray_png(&grey, "waterfall8.png")?;
//! # Ok::<(), sonar_io::Error>(())
//! ```

pub mod aris;
mod error;
mod fields;
mod jpeg;
mod kind;
mod load;
pub mod oculus;
mod raster;
mod to_gray8;
mod write;
pub mod xtf;

pub use error::{Damage, Error, Result};
pub use kind::{InputKind, SUPPORTED_EXTENSIONS};
pub use load::{
    LoadOptions, decode_raster, load_gray8, load_raster, load_raster_with, raster_to_gray8,
};
pub use raster::{Raster, WideImage, WideSample};
pub use to_gray8::{Gray8Mapping, Window};
pub use write::{
    Annotation, BOX_COLOUR, CENTROID_COLOUR, draw_overlay, save_gray_png, save_rgb_png,
};

/// Re-exported so callers use the same `image` version as this crate.
pub use image;
