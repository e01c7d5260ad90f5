//! The bad-input matrix: every format, damaged or crafted, through the command line. Each case
//! is a row (name, arguments, expected exit code, a fragment of what it must say); none may
//! panic, and every message names the file it is about.

use std::path::{Path, PathBuf};
use std::process::Command;
use test_fixtures::bytes;

/// Where this test's crafted files live.
fn dir() -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli-bad-inputs");
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write(name: &str, contents: &[u8]) -> String {
    let p = dir().join(name);
    std::fs::write(&p, contents).unwrap();
    p.display().to_string()
}

const SCOTSMAN: &str = "xtf/scotsman-iver2.xtf";
/// The Scotsman file: a 1024-byte header, then pings of 4480 bytes (a 256-byte ping header and
/// two channels of a 64-byte header and 1024 u16 samples).
const HEADER: usize = 1024;
const PING: usize = 4480;

/// A side-scan ping packet with the Scotsman's first ping header and one channel header per
/// entry of `samples` (channel k, that many u16 samples of value 900).
fn ping(samples: &[u32]) -> Vec<u8> {
    let file = bytes(SCOTSMAN);
    let mut packet = file[HEADER..HEADER + 256].to_vec();
    packet[4..6].copy_from_slice(&(samples.len() as u16).to_le_bytes());
    for (k, &n) in samples.iter().enumerate() {
        let mut channel = file[HEADER + 256..HEADER + 256 + 64].to_vec();
        channel[0..2].copy_from_slice(&(k as u16).to_le_bytes());
        channel[42..46].copy_from_slice(&n.to_le_bytes());
        packet.extend(channel);
        packet.extend((0..n).flat_map(|_| 900u16.to_le_bytes()));
    }
    let len = packet.len() as u32;
    packet[10..14].copy_from_slice(&len.to_le_bytes());
    packet
}

fn xtf_with(pings: impl IntoIterator<Item = Vec<u8>>) -> Vec<u8> {
    let mut out = bytes(SCOTSMAN)[..HEADER].to_vec();
    for p in pings {
        out.extend(p);
    }
    out
}

/// A 4 × 4 32-bit float TIFF with one NaN.
fn float_tiff_with_nan() -> Vec<u8> {
    let mut data = vec![1.0f32; 16];
    data[5] = f32::NAN;
    let mut out = std::io::Cursor::new(Vec::new());
    tiff::encoder::TiffEncoder::new(&mut out)
        .unwrap()
        .write_image::<tiff::encoder::colortype::Gray32Float>(4, 4, &data)
        .unwrap();
    out.into_inner()
}

fn png(image: &image::GrayImage) -> Vec<u8> {
    let mut out = std::io::Cursor::new(Vec::new());
    image.write_to(&mut out, image::ImageFormat::Png).unwrap();
    out.into_inner()
}

/// A 16-bit image of zeros: its 99.5th percentile is 0, so no 8-bit window exists.
fn png16_zeros() -> Vec<u8> {
    let img = image::ImageBuffer::<image::Luma<u16>, Vec<u16>>::from_pixel(8, 8, image::Luma([0]));
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png).unwrap();
    out.into_inner()
}

/// One row of the matrix.
struct Case {
    name: &'static str,
    args: Vec<String>,
    code: i32,
    says: Vec<String>,
}

fn case(name: &'static str, args: &[&str], code: i32, says: &[&str]) -> Case {
    Case {
        name,
        args: args.iter().map(|s| s.to_string()).collect(),
        code,
        says: says.iter().map(|s| s.to_string()).collect(),
    }
}

fn fixture(relative: &str) -> String {
    test_fixtures::path(relative).display().to_string()
}

fn cases() -> Vec<Case> {
    let scotsman = bytes(SCOTSMAN);
    let zero_samples = write("zero-samples.xtf", &xtf_with([ping(&[0, 0])]));
    let mut huge_altitude = scotsman.clone();
    huge_altitude[HEADER + 196..HEADER + 200].copy_from_slice(&1.8e20f32.to_le_bytes());
    let huge_altitude = write("huge-altitude.xtf", &huge_altitude);
    let ragged = write(
        "ragged.xtf",
        &xtf_with(std::iter::once(ping(&[20_000, 0])).chain((0..2_000).map(|_| ping(&[0, 0])))),
    );
    let truncated_xtf = write("truncated.xtf", &scotsman[..HEADER + 3 * PING + 1000]);
    let aris = bytes("aris/sample.aris");
    let truncated_aris = write("truncated.aris", &aris[..aris.len() - 5000]);
    let mut nan_sound_speed = aris.clone();
    nan_sound_speed[1024 + 464..1024 + 468].copy_from_slice(&f32::NAN.to_le_bytes());
    let nan_sound_speed = write("nan-sound-speed.aris", &nan_sound_speed);
    let oculus = bytes("oculus/one_ping_8bit.raw");
    let two_pings = [oculus.clone(), oculus.clone()].concat();
    let truncated_oculus = write("truncated.raw", &two_pings[..two_pings.len() - 5000]);
    let cut_first_ping = write("cut-first-ping.raw", &oculus[..50_000]);
    let not_oculus = write("echosounder.raw", b"CON0 an EK60 configuration datagram");
    let jpeg = bytes("nksid/cylinder_183.jpg");
    let truncated_jpeg = write("truncated.jpg", &jpeg[..1000]);
    let tile = bytes("sdvds/tile.png");
    let truncated_png = write("truncated.png", &tile[..tile.len() / 2]);
    let nan_tiff = write("nan.tif", &float_tiff_with_nan());
    let constant16 = write("zeros16.png", &png16_zeros());
    let constant8 = write(
        "constant8.png",
        &png(&image::GrayImage::from_pixel(16, 16, image::Luma([77]))),
    );
    let one_pixel = write(
        "one-pixel.png",
        &png(&image::GrayImage::from_pixel(1, 1, image::Luma([200]))),
    );
    let absurd_pgm = write("absurd.pgm", b"P5\n100000 100000\n255\n\x01\x02");
    let truncated_pgm = write("truncated.pgm", b"P5\n64 64\n255\n\x01\x02\x03");
    let empty = write("empty.png", b"");
    let empty_dir = dir().join("no-sonar-here");
    std::fs::create_dir_all(&empty_dir).unwrap();
    std::fs::write(empty_dir.join("readme.txt"), "notes").unwrap();
    let empty_dir = empty_dir.display().to_string();
    // Images one level down, as a dataset sorted into class folders holds them.
    let nested_dir = dir().join("classes");
    std::fs::create_dir_all(nested_dir.join("cylinder")).unwrap();
    std::fs::copy(
        fixture("sdvds/tile.png"),
        nested_dir.join("cylinder/tile.png"),
    )
    .unwrap();
    let nested_dir = nested_dir.display().to_string();
    let missing_out = dir().join("missing").join("rows.csv").display().to_string();
    let input_copy = write("input-copy.png", &tile);
    let waterfall_bmp = dir().join("w.bmp").display().to_string();
    let bathymetry = fixture("xtf/0009_150708_R2Testing_0001.xtf");
    vec![
        case(
            "XTF: pings of zero samples",
            &["detect", &zero_samples],
            1,
            &[
                &zero_samples,
                "no selected side-scan channel has samples",
                "nothing was processed",
            ],
        ),
        case(
            "XTF: zero-sample waterfall",
            &[
                "waterfall",
                &zero_samples,
                "-o",
                &dir().join("z.png").display().to_string(),
            ],
            1,
            &[&zero_samples, "no samples"],
        ),
        case(
            "XTF: absurd altitude, slant-corrected",
            &["detect", &huge_altitude, "--slant-correct"],
            0,
            &[&huge_altitude, "altitude beyond their slant range"],
        ),
        case(
            "XTF: one long ping among thousands of empty ones",
            &["detect", &ragged],
            1,
            &[&ragged, "padding it to an image would take"],
        ),
        case(
            "XTF: truncated, used up to the damage",
            &["detect", &truncated_xtf],
            0,
            &[&truncated_xtf, "used the 3 complete pings before byte"],
        ),
        case(
            "XTF: truncated, strict",
            &["detect", "--strict", &truncated_xtf],
            1,
            &[&truncated_xtf, "strict reading uses nothing"],
        ),
        case(
            "XTF: bathymetry only",
            &["detect", &bathymetry],
            1,
            &[&bathymetry, "bathymetry-only", "nothing was processed"],
        ),
        case(
            "ARIS: truncated, used up to the damage",
            &["detect", &truncated_aris, "--preset", "fls"],
            0,
            &[&truncated_aris, "complete frames before byte"],
        ),
        case(
            "Oculus: truncated, used up to the damage",
            &["detect", &truncated_oculus],
            0,
            &[
                &truncated_oculus,
                "used the 1 complete pings before byte 182016",
            ],
        ),
        case(
            "Oculus: the first ping cut short",
            &["detect", &cut_first_ping],
            1,
            &[&cut_first_ping, "payload needs 182000 bytes, 49984 remain"],
        ),
        case(
            "Oculus: a .raw file of another kind",
            &["detect", &not_oculus],
            1,
            &[&not_oculus, "not an Oculus message stream"],
        ),
        case(
            "ARIS: NaN sound speed",
            &["detect", &nan_sound_speed],
            1,
            &[&nan_sound_speed, "sound speed NaN"],
        ),
        case(
            "ARIS: NaN sound speed, waterfall",
            &[
                "waterfall",
                &nan_sound_speed,
                "-o",
                &dir().join("fan.png").display().to_string(),
            ],
            1,
            &[&nan_sound_speed, "sound speed NaN"],
        ),
        case(
            "JPEG: truncated",
            &["detect", &truncated_jpeg],
            1,
            &[&truncated_jpeg, "end-of-image marker"],
        ),
        case(
            "PNG: truncated",
            &["detect", &truncated_png],
            1,
            &[&truncated_png],
        ),
        case(
            "PNG: empty file",
            &["detect", &empty],
            1,
            &[&empty, "empty"],
        ),
        case(
            "PNG: 16-bit, all zero",
            &["detect", &constant16],
            1,
            &[&constant16, "empty window"],
        ),
        case(
            "PNG: 8-bit constant, no regions, CSV header",
            &["detect", &constant8],
            0,
            &["file,source,area"],
        ),
        case(
            "PNG: one pixel",
            &["detect", &one_pixel],
            0,
            &["file,source,area"],
        ),
        case(
            "PNG: larger than --max-pixels",
            &["detect", &fixture("sdvds/tile.png"), "--max-pixels", "1000"],
            1,
            &["tile.png", "--max-pixels"],
        ),
        case(
            "TIFF: NaN sample",
            &["detect", &nan_tiff],
            1,
            &[&nan_tiff, "NaN"],
        ),
        case(
            "PGM: absurd size",
            &["detect", &absurd_pgm],
            1,
            &[&absurd_pgm, "exceeds the limit"],
        ),
        case(
            "PGM: truncated",
            &["detect", &truncated_pgm],
            1,
            &[&truncated_pgm],
        ),
        case(
            "directory without sonar files",
            &["detect", &empty_dir],
            1,
            &[&empty_dir, "no supported files", "no input to process"],
        ),
        case(
            "directory of class folders",
            &["detect", &nested_dir],
            1,
            &[&nested_dir, "its subdirectory is not searched", "/*/*"],
        ),
        case(
            "windows that overlap more than their length",
            &[
                "detect",
                &fixture(SCOTSMAN),
                "--window-pings",
                "100",
                "--window-overlap",
                "100",
            ],
            1,
            &["--window-overlap 100 must be less than --window-pings 100"],
        ),
        case(
            "-o into a missing directory",
            &["detect", &fixture("sdvds/tile.png"), "-o", &missing_out],
            1,
            &[&missing_out, "directory does not exist"],
        ),
        case(
            "-o equal to an input",
            &["detect", &input_copy, "-o", &input_copy],
            1,
            &[&input_copy, "is also an input"],
        ),
        case(
            "-o /dev/full",
            &["detect", &fixture("sdvds/tile.png"), "-o", "/dev/full"],
            1,
            &["/dev/full"],
        ),
        case(
            "waterfall into an unknown picture format",
            &["waterfall", &fixture(SCOTSMAN), "-o", &waterfall_bmp],
            1,
            &[&waterfall_bmp, ".png, .jpg"],
        ),
    ]
}

#[test]
fn every_bad_input_gets_its_exit_code_and_a_message_naming_it() {
    let mut failures = Vec::new();
    for c in cases() {
        let o = Command::new(env!("CARGO_BIN_EXE_sonar-landmarks"))
            .args(&c.args)
            .output()
            .expect("the binary runs");
        let (out, err) = (
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr),
        );
        let said = format!("{out}{err}");
        let missing: Vec<&String> = c
            .says
            .iter()
            .filter(|s| !said.contains(s.as_str()))
            .collect();
        if o.status.code() != Some(c.code) || !missing.is_empty() || said.contains("panicked") {
            failures.push(format!(
                "{}: exit {:?} (want {}), missing {missing:?}\n{said}",
                c.name,
                o.status.code(),
                c.code
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n---\n"));
}

#[test]
fn outputs_are_written_whole_in_the_format_asked_for() {
    let csv = dir().join("rows.csv");
    std::fs::write(&csv, "old contents").unwrap();
    let tile = test_fixtures::path("sdvds/tile.png");
    let o = Command::new(env!("CARGO_BIN_EXE_sonar-landmarks"))
        .args([
            "detect",
            tile.to_str().unwrap(),
            "-o",
            csv.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.starts_with("file,source,area") && text.lines().count() > 1);
    let leftovers: Vec<_> = std::fs::read_dir(dir())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".partial"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
    let jpeg = dir().join("waterfall.jpg");
    let o = Command::new(env!("CARGO_BIN_EXE_sonar-landmarks"))
        .args([
            "waterfall",
            &fixture(SCOTSMAN),
            "-o",
            jpeg.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        &std::fs::read(&jpeg).unwrap()[..3],
        &[0xFF, 0xD8, 0xFF],
        "JPEG bytes"
    );
}

#[test]
fn overlays_of_inputs_with_the_same_name_do_not_overwrite_each_other() {
    let (a, b) = (dir().join("a"), dir().join("b"));
    for d in [&a, &b] {
        std::fs::create_dir_all(d).unwrap();
        std::fs::copy(test_fixtures::path("sdvds/tile.png"), d.join("tile.png")).unwrap();
    }
    let overlays = dir().join("overlays");
    let _ = std::fs::remove_dir_all(&overlays);
    let o = Command::new(env!("CARGO_BIN_EXE_sonar-landmarks"))
        .args([
            "detect",
            a.join("tile.png").to_str().unwrap(),
            b.join("tile.png").to_str().unwrap(),
            "--overlay",
            overlays.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for name in ["tile_image.png", "tile-2_image.png"] {
        assert!(Path::new(&overlays.join(name)).exists(), "{name}");
    }
}
