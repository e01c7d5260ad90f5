//! Finds files under the workspace's `fixtures/` folder, for tests and benchmarks.
//!
//! Tests must pass on a fresh clone with nothing beside it, so they read only what is committed
//! under `fixtures/` (see `fixtures/README.md` for origins and licenses), never `../shared`.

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
