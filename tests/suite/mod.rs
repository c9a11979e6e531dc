pub mod common;
pub mod dd;

mod accuracy;
mod batch;
mod boundary;
mod classic;
mod deform;
mod errors;
mod identities;
mod invariance;
mod limits;
mod pairing;
mod pairing_rules;
mod properties;
