//! Project automation, run as `cargo run -p xtask -- <subcommand>` (or `cargo xtask`).

use std::fmt::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use xtask::paper::{METHODS, PAPER};
use xtask::reproduce::{pictures, real_inputs, reproduce, slam_tables, tables, timings};

/// The subcommands, with one line each; `help` prints this table.
const SUBCOMMANDS: &[(&str, &str)] = &[
    ("help", "list the subcommands (this text)"),
    (
        "reproduce-paper",
        "regenerate the paper's tables on the bundled data, next to the paper's numbers \
         [--out DIR (default target/reproduce-paper)] [--repeats N (default 15)]",
    ),
    (
        "bench-peers",
        "time our pipeline against OpenCV and scikit-image (not built yet)",
    ),
];

fn usage() -> String {
    let mut text = String::from("usage: cargo run -p xtask -- <subcommand>\n\nsubcommands:\n");
    for (name, about) in SUBCOMMANDS {
        text.push_str(&format!("  {name:<16} {about}\n"));
    }
    text
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        None | Some("help" | "-h" | "--help") => {
            print!("{}", usage());
            ExitCode::SUCCESS
        }
        Some("reproduce-paper") => match reproduce_paper(&args[1..]) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("xtask reproduce-paper: {e}");
                ExitCode::FAILURE
            }
        },
        Some("bench-peers") => {
            eprintln!("xtask: `bench-peers` is not built yet");
            ExitCode::FAILURE
        }
        Some(other) => {
            eprintln!("xtask: unknown subcommand `{other}`\n\n{}", usage());
            ExitCode::from(2)
        }
    }
}

fn reproduce_paper(args: &[String]) -> Result<(), Box<dyn std::error::Error>> {
    let mut out = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/reproduce-paper");
    let mut repeats = 15usize;
    let mut it = args.iter();
    while let Some(arg) = it.next() {
        match arg.as_str() {
            "--out" => out = it.next().ok_or("--out needs a directory")?.into(),
            "--repeats" => repeats = it.next().ok_or("--repeats needs a number")?.parse()?,
            other => return Err(format!("unknown option `{other}`").into()),
        }
    }
    std::fs::create_dir_all(&out)?;
    let inputs = real_inputs(&xtask::fixtures_dir())?;
    let reports = inputs
        .iter()
        .map(reproduce)
        .collect::<Result<Vec<_>, _>>()?;
    let mut text = tables(&reports);
    text.push('\n');
    text.push_str(&slam_tables()?);
    // Timings are measured here, printed and written, never snapshotted.
    writeln!(
        text,
        "\n## Computational time (paper: Tables 3, 6, 9; median of {repeats} in-process runs, this machine, single thread)\n"
    )?;
    writeln!(
        text,
        "| input | size | {} | max entropy / improved |",
        METHODS.join(" | ")
    )?;
    writeln!(text, "|---|---|{}---|", "---|".repeat(5))?;
    for p in &PAPER {
        let s: Vec<String> = p.seconds.iter().map(|v| format!("{v:.6} s")).collect();
        writeln!(
            text,
            "| paper (MATLAB, 2016): {} | | {} | {:.2} |",
            p.name,
            s.join(" | "),
            p.seconds[3] / p.seconds[4]
        )?;
    }
    for (input, report) in inputs.iter().zip(&reports) {
        let t = timings(input, repeats)?;
        let s: Vec<String> = t.iter().map(|v| format!("{:.6} s", v)).collect();
        writeln!(
            text,
            "| {} | {}×{} | {} | {:.2} |",
            report.name,
            report.size.0,
            report.size.1,
            s.join(" | "),
            t[3] / t[4]
        )?;
        pictures(report, input, &out)?;
    }
    print!("{text}");
    std::fs::write(out.join("tables.md"), &text)?;
    eprintln!("\nwrote {} (tables.md and PNGs)", out.display());
    Ok(())
}
