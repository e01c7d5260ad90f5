//! The paper's Algorithm 2: from a binary segmentation to region centroids.

use crate::components::Connectivity;
use crate::error::Result;
use crate::label::{Region, regions_in};
use crate::mask::{Mask, MaskView};
use crate::morph::{area_open_in, bridge_in, dilate_square_in, fill_holes_in};

/// Parameters of [`landmark_centroids`]. The defaults are the paper's, with `min_area` the
/// preset's `x` (30 for high-resolution side-scan, 15 for low-resolution, 40 for FLS).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Algorithm2Params {
    /// `bwareaopen(BW, min_area)`: components with fewer pixels are removed.
    pub min_area: u64,
    /// Connectivity of foreground components (area opening and regions); MATLAB: 8.
    pub connectivity: Connectivity,
    /// Side of the square dilation, `imdilate(BW, ones(side))`; odd. The paper: 3.
    pub dilate_side: usize,
    /// Background connectivity of `imfill(BW, 'holes')`; MATLAB's default: 4.
    pub fill_background: Connectivity,
    /// Threads for row bands of the labelling (area opening, hole filling, regions) and of the
    /// bridge (1, the default: this thread only). The output is the same for every count.
    pub threads: usize,
}

impl Algorithm2Params {
    /// The paper's chain with the given area-opening size.
    pub fn with_min_area(min_area: u64) -> Self {
        Self {
            min_area,
            connectivity: Connectivity::Eight,
            dilate_side: 3,
            fill_background: Connectivity::Four,
            threads: 1,
        }
    }
}

impl Default for Algorithm2Params {
    /// The high-resolution side-scan preset (`x = 30`).
    fn default() -> Self {
        Self::with_min_area(30)
    }
}

/// Every intermediate of Algorithm 2, and the regions of the final mask.
#[derive(Clone, Debug, PartialEq)]
pub struct Algorithm2Output {
    /// After `bwareaopen`.
    pub opened: Mask,
    /// After `bwmorph(…, 'bridge')`.
    pub bridged: Mask,
    /// After `imdilate(…, ones(3))`.
    pub dilated: Mask,
    /// After `imfill(…, 'holes')`: the final mask.
    pub filled: Mask,
    /// `regionprops` of the final mask, in raster order of first pixel.
    pub regions: Vec<Region>,
}

impl Algorithm2Output {
    /// All centroids `(x, y)`, 0-based, one per region (the paper's N×2 matrix).
    pub fn centroids(&self) -> Vec<(f64, f64)> {
        self.regions.iter().map(Region::centroid).collect()
    }
}

/// Algorithm 2: area opening, bridge, 3×3 dilation, hole filling, region centroids
/// (spec §7, MATLAB semantics). Errors only for an even `dilate_side`.
///
/// ```
/// use edge_morph::{Algorithm2Params, Mask, landmark_centroids};
/// // A 6×6 block and a 2-pixel speck: the speck is removed, the block survives (dilated).
/// let bw = Mask::from_fn(20, 20, |x, y| (4..10).contains(&x) && (4..10).contains(&y) || (x, y) == (15, 15) || (x, y) == (16, 15));
/// let out = landmark_centroids(bw.view(), &Algorithm2Params::with_min_area(5))?;
/// assert_eq!(out.centroids(), vec![(6.5, 6.5)]);
/// # Ok::<(), edge_morph::Error>(())
/// ```
pub fn landmark_centroids(
    mask: MaskView<'_>,
    params: &Algorithm2Params,
) -> Result<Algorithm2Output> {
    let bands = params.threads;
    let opened = area_open_in(mask, params.min_area, params.connectivity, bands);
    let bridged = bridge_in(opened.view(), bands);
    let dilated = dilate_square_in(bridged.view(), params.dilate_side, bands)?;
    let filled = fill_holes_in(dilated.view(), params.fill_background, bands);
    let regions = regions_in(filled.view(), params.connectivity, bands);
    Ok(Algorithm2Output {
        opened,
        bridged,
        dilated,
        filled,
        regions,
    })
}
