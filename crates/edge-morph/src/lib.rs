//! Canny edges and the binary morphology of the paper's Algorithm 2, with MATLAB semantics.
//!
//! | MATLAB | here |
//! |---|---|
//! | `bwlabel(BW, conn)` | [`label`] |
//! | `regionprops(BW, 'Area', 'Centroid', 'BoundingBox')` | [`regions`], [`Region`] |
//! | `bwareaopen(BW, P, conn)` | [`area_open`] |
//! | `bwmorph(BW, 'bridge')` | [`bridge`] |
//! | `imdilate(BW, ones(n))` | [`dilate_square`] |
//! | `imfill(BW, 'holes')`, `imfill(BW, 8, 'holes')` | [`fill_holes`] |
//! | `bwmorph(BW, 'thin', 1)` | [`thin_once`] |
//! | `fspecial('gaussian', n, σ)`, `imfilter(…, 'replicate')` | [`gaussian_kernel_2d`], [`filter_replicate`] |
//! | `edge(I, 'canny', thresh, σ)` | [`canny`] |
//! | Algorithm 2 (the paper) | [`landmark_centroids`] |
//!
//! Written by hand because no Rust crate provides these with MATLAB's semantics: `imageproc`
//! has no `bwareaopen`, bridge, hole filling or `regionprops`, and its Canny blurs with a
//! fixed σ = 1.4 in u8, thresholds absolute Sobel values and follows 6 of 8 neighbours.
//! Component operations share one run-based union-find labeller (O(pixels)); coordinates are
//! 0-based (`x` = column, `y` = row), with `matlab_*` helpers for 1-based comparisons.
//!
//! ```
//! use edge_morph::{Algorithm2Params, Mask, landmark_centroids};
//! let grey = image::GrayImage::from_fn(32, 32, |x, y| image::Luma([if (8..16).contains(&x) && (8..20).contains(&y) { 200 } else { 10 }]));
//! let bw = Mask::above(&grey, 100);
//! let out = landmark_centroids(bw.view(), &Algorithm2Params::with_min_area(30))?;
//! assert_eq!(out.regions.len(), 1);
//! assert_eq!(out.regions[0].centroid(), (11.5, 13.5));
//! # Ok::<(), edge_morph::Error>(())
//! ```

mod algorithm2;
mod bands;
mod canny;
mod components;
mod error;
mod float_image;
mod gaussian;
mod label;
mod mask;
mod morph;
mod simd;
mod thin;

pub use algorithm2::{Algorithm2Output, Algorithm2Params, landmark_centroids};
pub use bands::in_row_bands;
pub use canny::{
    CannyOutput, CannyParams, CannyPrecision, CannyThresholds, Workspace, canny,
    canny_smoothed_mask, canny_smoothed_mask_with,
};
pub use components::Connectivity;
pub use error::{Error, Result};
pub use float_image::FloatImage;
pub use gaussian::{filter_replicate, gaussian_kernel_2d};
pub use label::{Labels, Region, label, region_sums, regions};
pub use mask::{Mask, MaskView, neighbours_8};
pub use morph::{
    area_open, bridge, count_small_components, count_small_components_on, dilate_square, fill_holes,
};
pub use thin::thin_once;
