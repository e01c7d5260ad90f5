//! The numbers the paper reports (spec §4, §5, §8, §9), for side-by-side tables.

/// One of the paper's three images.
pub struct PaperImage {
    /// Short name.
    pub name: &'static str,
    /// Thresholds of traditional Otsu, local, iterative, maximum entropy, improved Otsu (T*).
    pub thresholds: [f64; 5],
    /// Canny high threshold, x, N_x, limit.
    pub canny_high: f64,
    /// Small-contour size x.
    pub small_contour_size: u64,
    /// N_x reported.
    pub small_contours: usize,
    /// Limit.
    pub limit: usize,
    /// TP, FN, FP, TN for improved Otsu, then for maximum entropy.
    pub counts: [[u32; 4]; 2],
    /// MATLAB seconds: Otsu, local, iterative, max entropy, improved.
    pub seconds: [f64; 5],
}

/// The paper's high-resolution SSS (ship), low-resolution SSS (branch) and FLS (body).
pub const PAPER: [PaperImage; 3] = [
    PaperImage {
        name: "ship",
        thresholds: [0.3216, 0.1628, 0.4238, 0.6627, 0.6784],
        canny_high: 0.33,
        small_contour_size: 30,
        small_contours: 752,
        limit: 300,
        counts: [[2, 0, 4, 21], [2, 0, 8, 20]],
        seconds: [0.178226, 0.913942, 0.289513, 1.562499, 0.868372],
    },
    PaperImage {
        name: "branch",
        thresholds: [0.1137, 0.0941, 0.2609, 0.3176, 0.3529],
        canny_high: 0.1255,
        small_contour_size: 15,
        small_contours: 419,
        limit: 100,
        counts: [[1, 0, 1, 13], [1, 0, 7, 11]],
        seconds: [0.120458, 0.261021, 0.227290, 0.378283, 0.241164],
    },
    PaperImage {
        name: "body",
        thresholds: [0.1176, 0.0941, 0.2990, 0.4118, 0.5412],
        canny_high: 0.13,
        small_contour_size: 40,
        small_contours: 1341,
        limit: 600,
        counts: [[5, 0, 11, 26], [2, 3, 44, 40]],
        seconds: [0.244472, 0.941853, 0.428126, 3.903889, 1.452562],
    },
];

/// The five methods in the paper's order.
pub const METHODS: [&str; 5] = [
    "traditional Otsu",
    "local TSM",
    "iterative TSM",
    "maximum entropy",
    "improved Otsu (T*)",
];
