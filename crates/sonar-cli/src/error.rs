//! What can stop a command, each message naming the file it is about.

use std::path::PathBuf;

/// Why a subcommand failed.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// Detection failed (the message names the file and image).
    #[error(transparent)]
    Detect(#[from] sonar_detect::Error),
    /// Reading, mapping or writing an image or recording failed (the message names the file).
    #[error(transparent)]
    Sonar(#[from] sonar_io::Error),
    /// A synthetic scene could not be made or written.
    #[error(transparent)]
    Scene(#[from] sim_world::scene::SceneError),
    /// An output could not be written.
    #[error("{path}: {source}", path = .path.display())]
    Write {
        /// The output file (`<stdout>` for standard output).
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// Rows could not be written as CSV.
    #[error("{path}: {source}", path = .path.display())]
    Csv {
        /// The output file.
        path: PathBuf,
        /// The underlying error.
        source: csv::Error,
    },
    /// An output that cannot or must not be written.
    #[error("{path}: cannot write the output: it {why}", path = .path.display())]
    Output {
        /// The output.
        path: PathBuf,
        /// Why.
        why: &'static str,
    },
    /// A picture could not be encoded.
    #[error("{path}: cannot encode the picture: {detail}", path = .path.display())]
    Encode {
        /// The output.
        path: PathBuf,
        /// The encoder's message.
        detail: String,
    },
    /// Options that cannot work together.
    #[error("{0}")]
    Options(String),
    /// Nothing at all to process.
    #[error("no input to process: {why}")]
    NoInput {
        /// What was given.
        why: String,
    },
    /// The input holds nothing the command can use.
    #[error("{path}: {why}", path = .path.display())]
    Nothing {
        /// The input.
        path: PathBuf,
        /// What is missing.
        why: &'static str,
    },
}
