pub mod common;
pub mod dd;

mod accuracy;
mod batch;
mod blend;
mod boundary;
mod claims;
mod classic;
mod classic_independent;
mod deform;
mod errors;
mod identities;
mod invariance;
mod limits;
mod pairing;
mod pairing_rules;
mod properties;
mod verify;
