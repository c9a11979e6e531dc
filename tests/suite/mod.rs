pub mod common;
pub mod dd;

mod accuracy;
mod adversarial;
mod batch;
mod boundary;
mod classic;
mod deform;
mod errors;
mod fuzz_constructors;
mod identities;
mod invariance;
mod pairing;
mod properties;
pub mod sweep;
