//! The test suite: one binary, a module per topic.
#![allow(clippy::needless_range_loop)]
mod suite;
