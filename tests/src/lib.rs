//! Workspace-level integration tests of the rrs crates; the tests live in `tests/`.
