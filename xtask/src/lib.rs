//! The project's tasks as a library, so that tests can pin their output with snapshots.

pub mod bootstrap;
pub mod evaluate;
pub mod memory;
pub mod paper;
pub mod peers;
pub mod report;
pub mod reproduce;
pub mod slam;
pub mod table;

/// The workspace's `fixtures/` folder.
pub fn fixtures_dir() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../fixtures")
}
