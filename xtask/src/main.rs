//! Project automation, run as `cargo run -p xtask -- <subcommand>` (or `cargo xtask`).

use std::process::ExitCode;

/// The subcommands, with one line each; `help` prints this table.
const SUBCOMMANDS: &[(&str, &str)] = &[
    ("help", "list the subcommands (this text)"),
    (
        "reproduce-paper",
        "regenerate the paper's tables on the bundled data, next to the paper's numbers",
    ),
    (
        "bench-peers",
        "time our pipeline against OpenCV and scikit-image on the same images",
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
        Some(name @ ("reproduce-paper" | "bench-peers")) => {
            eprintln!("xtask: `{name}` is not built yet: it needs the segmentation crates");
            ExitCode::FAILURE
        }
        Some(other) => {
            eprintln!("xtask: unknown subcommand `{other}`\n\n{}", usage());
            ExitCode::from(2)
        }
    }
}
