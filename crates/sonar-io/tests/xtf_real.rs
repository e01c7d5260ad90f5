//! The XTF reader on real files, against the values SOURCES.md verified with pyxtf 1.5.0 and a
//! struct-level reader: the Scotsman wreck side-scan (OpenSidescan) and an R2Sonic multibeam
//! recording with no side-scan at all (MBES-lib).

use sonar_io::xtf::{ChannelKind, Packet, SampleOrder, XtfReader, read_waterfalls};
use sonar_io::{Gray8Mapping, Raster, load_raster};
use test_fixtures::path;

const SCOTSMAN: &str = "xtf/scotsman-iver2.xtf";
const R2SONIC: &str = "xtf/0009_150708_R2Testing_0001.xtf";

#[test]
fn scotsman_header_and_channels() {
    let reader = XtfReader::open(path(SCOTSMAN)).unwrap();
    let h = reader.header();
    assert_eq!((h.file_format, h.system_type, h.nav_units), (123, 1, 3));
    assert_eq!((h.sonar_channels, h.bathymetry_channels), (2, 0));
    assert_eq!(h.recording_program, "SEASCAN");
    assert_eq!(h.sonar_name, "HDS");
    assert_eq!(h.channels.len(), 2);
    let (port, stbd) = (&h.channels[0], &h.channels[1]);
    assert_eq!((port.kind, port.name.as_str()), (ChannelKind::Port, "PORT"));
    assert_eq!(
        (stbd.kind, stbd.name.as_str()),
        (ChannelKind::Starboard, "STARBOARD")
    );
    for c in &h.channels {
        assert_eq!((c.bytes_per_sample, c.sample_format), (2, 3));
    }
}

#[test]
fn scotsman_pings_match_sources() {
    let w = read_waterfalls(path(SCOTSMAN), SampleOrder::Stored).unwrap();
    assert_eq!(w.pings.len(), 461);
    let numbers: Vec<u32> = w.pings.iter().map(|p| p.ping_number).collect();
    assert_eq!(numbers, (0..=460).collect::<Vec<_>>());
    assert_eq!(w.pings[0].time.to_string(), "2013-09-10 21:13:08.000");
    assert_eq!(w.pings[460].time.to_string(), "2013-09-10 21:14:00.230");
    assert_eq!(w.counts.by_type.get(&0), Some(&461));
    assert_eq!(w.channels.len(), 2);
    // Waterfall checksums: ch0 = 3 898 453 472, ch1 = 3 570 551 906 (461 × 1024 samples).
    // Value ranges from pyxtf 1.5.0 (SOURCES.md says 91…32767; pyxtf reads minima 11 and 14
    // with the same sums as ours).
    let expected = [(3_898_453_472u64, 11u16), (3_570_551_906, 14)];
    for (channel, (expected, expected_min)) in w.channels.iter().zip(expected) {
        assert_eq!((channel.image.width(), channel.image.height()), (1024, 461));
        let samples = channel.image.samples();
        let sum: u64 = samples.iter().map(|&v| u64::from(v)).sum();
        assert_eq!(sum, expected, "{}", channel.name);
        let (min, max) = (samples.iter().min().unwrap(), samples.iter().max().unwrap());
        assert_eq!((*min, *max), (expected_min, 32767), "{}", channel.name);
        assert_eq!(channel.padded_rows, 0);
        // SOURCES.md rounds to 29.98 m; pyxtf and we read 29.983501 (f32).
        assert!(channel.slant_range.iter().all(|&r| r == 29.983_501));
    }
    let mean = |i: usize| {
        w.channels[i]
            .image
            .samples()
            .iter()
            .map(|&v| f64::from(v))
            .sum::<f64>()
            / (461.0 * 1024.0)
    };
    assert!((mean(0) - 8258.316).abs() < 1e-3 && (mean(1) - 7563.703).abs() < 1e-3);
    // Navigation: valid on 460 of 461 pings (ping 0 has zero coordinates), near 48.4457 N 68.8281 W.
    let valid: Vec<_> = w
        .pings
        .iter()
        .filter(|p| p.sensor_x != 0.0 && p.sensor_y != 0.0)
        .collect();
    assert_eq!(valid.len(), 460);
    assert_eq!((w.pings[0].sensor_x, w.pings[0].sensor_y), (0.0, 0.0));
    assert!(
        valid
            .iter()
            .all(|p| (p.sensor_y - 48.4457).abs() < 0.01 && (p.sensor_x + 68.8281).abs() < 0.01)
    );
    // Ping 0 has no navigation, altitude or depth at all (zeros). Over pings 1..=460, pyxtf
    // reads altitude 2.63–11.45 m (median 4.71), depth 14.03–23.38 m, heading 336.26–359.42°,
    // sensor speed median 2.0002 kn.
    assert_eq!((w.pings[0].altitude, w.pings[0].sensor_depth), (0.0, 0.0));
    let rest = &w.pings[1..];
    let range = |f: fn(&sonar_io::xtf::PingHeader) -> f32| {
        rest.iter()
            .map(f)
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            })
    };
    assert_eq!(range(|p| p.altitude), (2.63, 11.45));
    assert_eq!(range(|p| p.sensor_depth), (14.03, 23.38));
    assert_eq!(range(|p| p.heading), (336.26, 359.42));
    let mut speeds: Vec<f32> = w.pings.iter().map(|p| p.sensor_speed).collect();
    speeds.sort_by(f32::total_cmp);
    assert!(
        (speeds[230] - 2.0).abs() < 0.01,
        "median speed {}",
        speeds[230]
    );
}

#[test]
fn scotsman_time_duration_and_record_size() {
    let mut reader = XtfReader::open(path(SCOTSMAN)).unwrap();
    let mut offsets = Vec::new();
    loop {
        let start = reader.offset();
        let Some(packet) = reader.next_packet() else {
            break;
        };
        if let Packet::Sonar(ping) = packet.unwrap() {
            offsets.push(start);
            for c in &ping.channels {
                assert!((c.time_duration - 0.039978).abs() < 1e-6);
                assert_eq!(c.samples.len(), 1024);
            }
        }
    }
    // Every ping record is 4480 bytes (NumBytesThisRecord), back to back after the header.
    assert!(offsets.windows(2).all(|w| w[1] - w[0] == 4480));
    assert_eq!(reader.offset(), 2_066_304, "the whole file is consumed");
}

#[test]
fn scotsman_8_bit_waterfalls_equal_the_reference_pngs() {
    let w = read_waterfalls(path(SCOTSMAN), SampleOrder::Stored).unwrap();
    for (channel, png) in w.channels.iter().zip(["scotsman_port", "scotsman_stbd"]) {
        let window = channel.image.window(&Gray8Mapping::default()).unwrap();
        assert_eq!(
            window.hi(),
            32767.0,
            "the 99.5th percentile sits at the ceiling"
        );
        let grey = channel.image.to_gray8_in(&window);
        let Raster::Gray8(reference) =
            load_raster(path(&format!("reference/inputs/{png}.png"))).unwrap()
        else {
            panic!("8-bit reference")
        };
        assert_eq!(grey, reference, "{png}");
    }
}

#[test]
fn nadir_outward_reverses_only_the_port_channel() {
    let stored = read_waterfalls(path(SCOTSMAN), SampleOrder::Stored).unwrap();
    let outward = read_waterfalls(path(SCOTSMAN), SampleOrder::NadirOutward).unwrap();
    let row =
        |w: &sonar_io::xtf::Waterfalls, c: usize| w.channels[c].image.row(100).unwrap().to_vec();
    let mut reversed = row(&stored, 0);
    reversed.reverse();
    assert_eq!(row(&outward, 0), reversed);
    assert_eq!(row(&outward, 1), row(&stored, 1));
}

#[test]
fn ground_range_correction_drops_the_water_column() {
    let w = read_waterfalls(path(SCOTSMAN), SampleOrder::Stored).unwrap();
    let altitudes: Vec<f32> = w.pings.iter().map(|p| p.altitude).collect();
    let stbd = &w.channels[1];
    let ground = stbd.to_ground_range(&altitudes).unwrap();
    assert_eq!((ground.image.width(), ground.image.height()), (1024, 461));
    for (y, &alt) in altitudes.iter().enumerate().skip(1) {
        let dr = f64::from(stbd.slant_range[y]) / 1024.0;
        // About alt / Δr water-column samples are dropped…
        assert_eq!(
            ground.water_column[y],
            (f64::from(alt) / dr).ceil() as usize
        );
        // …and the valid cells are those with ground range within the recorded slant range.
        let valid = ground.valid[y * 1024..(y + 1) * 1024]
            .iter()
            .filter(|&&v| v)
            .count();
        let max_ground =
            (f64::from(stbd.slant_range[y]).powi(2) - f64::from(alt).powi(2)).sqrt() - dr;
        assert!(
            ((valid as f64) * dr - max_ground).abs() <= 2.0 * dr,
            "row {y}: {valid}"
        );
        // Column 0 is the seabed directly below: the first sample past the water column.
        let first = stbd.image.row(y as u32).unwrap();
        let i = f64::from(alt) / dr;
        let (i0, t) = (i.floor() as usize, i - i.floor());
        let expected =
            (f64::from(first[i0]) * (1.0 - t) + f64::from(first[i0 + 1]) * t + 0.5).floor() as u16;
        assert_eq!(ground.image.get(0, y as u32), Some(expected));
    }
    assert!(
        matches!(
            stbd.to_ground_range(&altitudes[1..]),
            Err(sonar_io::Error::RowCountMismatch {
                expected: 461,
                got: 460,
                ..
            })
        ),
        "one altitude per row"
    );
}

#[test]
fn r2sonic_multibeam_file_skips_unknown_packets() {
    let mut reader = XtfReader::open(path(R2SONIC)).unwrap();
    let h = reader.header().clone();
    assert_eq!((h.file_format, h.system_type, h.sonar_type), (123, 202, 53));
    assert_eq!(h.recording_program, "QINSy");
    assert_eq!((h.sonar_channels, h.bathymetry_channels), (0, 1));
    assert_eq!(
        (h.channels[0].kind, h.channels[0].name.as_str()),
        (ChannelKind::Bathymetry, "BATHY")
    );
    let (mut first_attitude, mut first_fix) = (None, None);
    let mut sonar = 0;
    while let Some(packet) = reader.next_packet() {
        match packet.unwrap() {
            Packet::Attitude(a) if first_attitude.is_none() => first_attitude = Some(a),
            Packet::Navigation(n) if first_fix.is_none() => first_fix = Some(n),
            Packet::Sonar(_) => sonar += 1,
            _ => {}
        }
    }
    assert_eq!(sonar, 0);
    let counts = reader.counts();
    assert_eq!(counts.by_type.get(&107), Some(&1204));
    assert_eq!(counts.by_type.get(&3), Some(&1203));
    assert_eq!(counts.by_type.get(&65), Some(&923));
    assert_eq!(counts.by_type.len(), 3);
    assert_eq!(
        counts.skipped, 923,
        "only type 65 (R2Sonic bathymetry) is not decoded"
    );
    assert_eq!(reader.offset(), 2_163_520);
    let a = first_attitude.unwrap();
    assert!((a.pitch - -0.70488).abs() < 1e-5 && (a.roll - 0.21709).abs() < 1e-5);
    assert!((a.heave - -0.02779).abs() < 1e-5 && (a.heading - 250.880).abs() < 1e-3);
    assert_eq!(a.time.to_string(), "2015-07-08 23:52:15.908");
    assert_eq!(a.time_tag, 85_935_908);
    // The first raw navigation fix, as pyxtf 1.5.0 reads it.
    let n = first_fix.unwrap();
    assert_eq!(n.time.to_string(), "2015-07-08 23:52:15.908");
    assert_eq!((n.y, n.x), (37.75684982829624, -122.377451444202));
    assert!((n.altitude - 2.0500199794769287).abs() < 1e-12);
    let w = read_waterfalls(path(R2SONIC), SampleOrder::Stored).unwrap();
    assert!(w.pings.is_empty() && w.channels.is_empty());
}

#[test]
fn an_absurd_altitude_leaves_its_row_without_data_never_a_panic() {
    let w = read_waterfalls(path(SCOTSMAN), SampleOrder::Stored).unwrap();
    let mut altitudes: Vec<f32> = w.pings.iter().map(|p| p.altitude).collect();
    let sound = w.channels[1].to_ground_range(&altitudes).unwrap();
    // One flipped exponent bit: 1.8e20 m. And NaN and −∞ (which count as 0).
    altitudes[0] = 1.8e20;
    altitudes[5] = f32::NAN;
    altitudes[6] = f32::NEG_INFINITY;
    for channel in &w.channels {
        let ground = channel.to_ground_range(&altitudes).unwrap();
        assert_eq!(ground.unusable_rows, 1);
        assert!(
            !ground.valid[..1024].iter().any(|&v| v),
            "row 0 has no data"
        );
        assert!(ground.valid[5 * 1024..6 * 1024].iter().any(|&v| v));
    }
    assert_eq!(sound.unusable_rows, 0);
}

#[test]
fn a_damaged_file_keeps_every_complete_ping_before_the_damage() {
    let bytes = test_fixtures::bytes(SCOTSMAN);
    let cut = &bytes[..1024 + 10 * 4480 + 123];
    let reader =
        sonar_io::xtf::XtfReader::new(std::io::Cursor::new(cut), std::path::Path::new("cut.xtf"))
            .unwrap();
    let w = sonar_io::xtf::Waterfalls::from_reader(reader, SampleOrder::Stored).unwrap();
    assert_eq!(w.pings.len(), 10);
    let damage = w.damage.expect("the cut is reported");
    assert_eq!(damage.offset, 1024 + 10 * 4480);
    assert!(damage.detail.contains("cut.xtf"), "{}", damage.detail);
    // Damage before the first ping leaves nothing: the error itself.
    let reader = sonar_io::xtf::XtfReader::new(
        std::io::Cursor::new(&bytes[..1024 + 100]),
        std::path::Path::new("c"),
    )
    .unwrap();
    assert!(sonar_io::xtf::Waterfalls::from_reader(reader, SampleOrder::Stored).is_err());
    // A whole file has no damage.
    assert_eq!(
        read_waterfalls(path(SCOTSMAN), SampleOrder::Stored)
            .unwrap()
            .damage,
        None
    );
}

/// The Scotsman line in windows of `size` pings sharing `overlap`.
fn scotsman_windows(size: usize, overlap: usize) -> Vec<sonar_io::xtf::PingWindow> {
    let spec = sonar_io::xtf::WindowSpec { size, overlap };
    let reader = XtfReader::open(path(SCOTSMAN)).unwrap();
    sonar_io::xtf::PingWindows::new(reader, SampleOrder::Stored, spec)
        .unwrap()
        .collect::<Result<_, _>>()
        .unwrap()
}

#[test]
fn windows_stream_the_line_with_their_overlap_and_the_same_samples() {
    use sonar_io::xtf::{PingWindows, WindowSpec};
    let whole = read_waterfalls(path(SCOTSMAN), SampleOrder::Stored).unwrap();
    let windows = scotsman_windows(200, 50);
    let starts: Vec<(usize, usize, bool)> = windows
        .iter()
        .map(|w| (w.first_ping, w.pings.len(), w.last))
        .collect();
    assert_eq!(
        starts,
        [(0, 200, false), (150, 200, false), (300, 161, true)]
    );
    for w in &windows {
        for (c, channel) in w.channels.iter().enumerate() {
            for (row, y) in (w.first_ping..w.first_ping + w.pings.len()).enumerate() {
                assert_eq!(
                    channel.image.row(row as u32),
                    whole.channels[c].image.row(y as u32),
                    "window at {}, channel {c}, ping {y}",
                    w.first_ping
                );
            }
        }
        assert_eq!(w.pings[0], whole.pings[w.first_ping]);
    }
    // A window longer than the line is the whole line.
    let one = scotsman_windows(1000, 100);
    assert_eq!(one.len(), 1);
    assert_eq!(
        (one[0].channels.clone(), one[0].last),
        (whole.channels.clone(), true)
    );
    let bad = WindowSpec {
        size: 10,
        overlap: 10,
    };
    assert!(
        PingWindows::new(
            XtfReader::open(path(SCOTSMAN)).unwrap(),
            SampleOrder::Stored,
            bad
        )
        .is_err()
    );
}
