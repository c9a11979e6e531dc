pub mod common;
pub mod dd;

mod accuracy;
mod boundary;
mod errors;
mod identities;
mod invariance;
mod pairing;
mod properties;
