//! Finds files under the workspace's `fixtures/` folder, for tests and benchmarks.
//!
//! Tests must pass on a fresh clone with nothing beside it, so they read only what is committed
//! under `fixtures/` (see `fixtures/README.md` for origins and licenses), never the shared data folder beside the checkout.

use std::path::PathBuf;

/// The workspace's `fixtures/` folder.
pub fn root() -> PathBuf {
    // This crate lives at <workspace>/crates/test-fixtures.
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures")
}

/// The path of `relative` under `fixtures/`; panics with a clear message when it is missing,
/// which in a test is the right outcome.
pub fn path(relative: &str) -> PathBuf {
    let p = root().join(relative);
    assert!(
        p.exists(),
        "fixture {relative} is missing: expected at {} (see fixtures/README.md)",
        p.display()
    );
    p
}

/// The bytes of `relative` under `fixtures/`.
pub fn bytes(relative: &str) -> Vec<u8> {
    let p = path(relative);
    std::fs::read(&p).unwrap_or_else(|e| panic!("cannot read fixture {}: {e}", p.display()))
}

/// FNV-1a 64 of `bytes`: the digest `fixtures/reference/make_fixtures.py` records for golden
/// masks (over the row-major 0/1 bytes of `mask > 0`).
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xCBF2_9CE4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01B3)
    })
}

/// One golden mask as recorded in `fixtures/reference/<kind>_masks.csv`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MaskDigest {
    /// Rows of the mask.
    pub rows: usize,
    /// Columns of the mask.
    pub cols: usize,
    /// Foreground pixels.
    pub count: usize,
    /// [`fnv1a64`] of its 0/1 bytes.
    pub fnv1a64: u64,
}

/// The golden-mask digests of `fixtures/reference/<kind>_masks.csv`, keyed by
/// `(input name, mask name)`.
pub fn mask_digests(kind: &str) -> std::collections::BTreeMap<(String, String), MaskDigest> {
    let relative = format!("reference/{kind}_masks.csv");
    let mut reader =
        csv::Reader::from_path(path(&relative)).unwrap_or_else(|e| panic!("{relative}: {e}"));
    reader
        .records()
        .map(|record| {
            let f = record.unwrap_or_else(|e| panic!("{relative}: {e}"));
            assert_eq!(f.len(), 6, "{relative}: bad digest line {f:?}");
            let num = |s: &str| s.parse::<usize>().expect("a count");
            let digest = MaskDigest {
                rows: num(&f[2]),
                cols: num(&f[3]),
                count: num(&f[4]),
                fnv1a64: u64::from_str_radix(&f[5], 16).expect("hex digest"),
            };
            ((f[0].to_string(), f[1].to_string()), digest)
        })
        .collect()
}

/// Names of the reference inputs (`fixtures/reference/inputs/<name>.png`), sorted.
pub fn reference_inputs() -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(path("reference/inputs"))
        .expect("reference inputs")
        .filter_map(|e| {
            let name = e.ok()?.file_name().into_string().ok()?;
            name.strip_suffix(".png").map(str::to_string)
        })
        .collect();
    names.sort();
    names
}

/// A deterministic sonar-like 8-bit image for benchmarks: Rayleigh speckle (σ = 30) over the
/// seabed, brighter discs (σ = 120) with darker shadows (σ = 4) to their right, like the
/// reference's `syn_rayleigh` but of any size. Same `seed`, same pixels, on every machine.
pub fn sonar_like_image(width: u32, height: u32, seed: u64) -> image::GrayImage {
    let mut state = seed ^ 0x9E37_79B9_7F4A_7C15;
    let mut uniform = move || {
        // splitmix64 → (0, 1]
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64 + f64::EPSILON
    };
    let blobs: Vec<(f64, f64, f64)> = (0..(width as u64 * height as u64 / 40_000).max(1))
        .map(|_| {
            (
                uniform() * f64::from(width),
                uniform() * f64::from(height),
                4.0 + 20.0 * uniform(),
            )
        })
        .collect();
    let mut sigma = vec![30.0f64; (width * height) as usize];
    for &(cx, cy, r) in &blobs {
        let (x0, x1) = ((cx - r).max(0.0) as u32, ((cx + 4.0 * r) as u32).min(width));
        let (y0, y1) = ((cy - r).max(0.0) as u32, ((cy + r) as u32 + 1).min(height));
        for y in y0..y1 {
            for x in x0..x1 {
                let (dx, dy) = (f64::from(x) - cx, f64::from(y) - cy);
                let i = (y * width + x) as usize;
                if dx * dx + dy * dy <= r * r {
                    sigma[i] = 120.0;
                } else if dx > 0.0 && dy.abs() <= r && sigma[i] == 30.0 {
                    sigma[i] = 4.0;
                }
            }
        }
    }
    let pixels = sigma
        .iter()
        .map(|&s| {
            (s * (-2.0 * uniform().ln()).sqrt() + 0.5)
                .floor()
                .min(255.0) as u8
        })
        .collect();
    image::GrayImage::from_raw(width, height, pixels).expect("one byte per pixel")
}

/// `image` cut to a forward-looking fan as sonars draw one: every pixel outside a 30° sector
/// zeroed, the sector's apex `apex_row` rows below the image's top on its centre column, its
/// far arc `radius` pixels from the apex, and every pixel inside at least 1 (a fan's pixels are
/// its non-zero ones).
pub fn cut_to_fan(image: &mut image::GrayImage, apex_row: f64, radius: f64) {
    let centre = (f64::from(image.width()) - 1.0) / 2.0;
    for (x, y, p) in image.enumerate_pixels_mut() {
        let (across, along) = (f64::from(x) - centre, apex_row - f64::from(y));
        let inside = across.atan2(along).abs() < 15f64.to_radians() && across.hypot(along) < radius;
        p.0[0] = if inside { p.0[0].max(1) } else { 0 };
    }
}

/// The reference input `fixtures/reference/inputs/<name>.png` (8-bit grey).
pub fn reference_input(name: &str) -> image::GrayImage {
    let p = path(&format!("reference/inputs/{name}.png"));
    match image::open(&p) {
        Ok(image::DynamicImage::ImageLuma8(g)) => g,
        Ok(other) => panic!("{name}: 8-bit grey expected, got {:?}", other.color()),
        Err(e) => panic!("{}: {e}", p.display()),
    }
}

/// The field in `column` of the row whose first field is `key`, in the CSV file at `relative`
/// under `fixtures/` (the reference tables: thresholds, details, N_x, …).
pub fn csv_value(relative: &str, key: &str, column: &str) -> String {
    let mut reader =
        csv::Reader::from_path(path(relative)).unwrap_or_else(|e| panic!("{relative}: {e}"));
    let headers = reader.headers().expect("a header row").clone();
    let col = headers
        .iter()
        .position(|h| h == column)
        .unwrap_or_else(|| panic!("{relative}: no column {column}"));
    let row = reader
        .records()
        .map(|r| r.expect("a CSV record"))
        .find(|r| &r[0] == key);
    row.unwrap_or_else(|| panic!("{relative}: no row {key}"))[col].to_string()
}

/// A long XTF line made of the Scotsman line `repeats` times, as a survey line of
/// `repeats × 461` pings: each copy's ping numbers continue the last, its times are an hour
/// later, and its positions 0.001° (about 111 m) further north.
pub fn long_scotsman_line(repeats: usize) -> Vec<u8> {
    const HEADER: usize = 1024;
    let file = bytes("xtf/scotsman-iver2.xtf");
    let (header, pings) = file.split_at(HEADER);
    let packet_len = |p: &[u8]| u32::from_le_bytes([p[10], p[11], p[12], p[13]]) as usize;
    let mut out = Vec::with_capacity(HEADER + repeats * pings.len());
    out.extend_from_slice(header);
    let mut number = 0u32;
    for copy in 0..repeats {
        let mut rest = pings;
        while rest.len() >= 14 {
            let (packet, tail) = rest.split_at(packet_len(rest).min(rest.len()));
            rest = tail;
            let mut packet = packet.to_vec();
            let (hour, day) = (usize::from(packet[18]) + copy, usize::from(packet[17]));
            packet[18] = (hour % 24) as u8;
            packet[17] = (day + hour / 24) as u8;
            packet[28..32].copy_from_slice(&number.to_le_bytes());
            let lat = f64::from_le_bytes(packet[160..168].try_into().expect("8 bytes"));
            if lat != 0.0 {
                let moved = lat + 0.001 * copy as f64;
                packet[160..168].copy_from_slice(&moved.to_le_bytes());
            }
            number += 1;
            out.extend(packet);
        }
    }
    out
}
