//! The test suite: one binary, a module per topic.
mod suite;
