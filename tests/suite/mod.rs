pub mod common;
pub mod dd;

mod accuracy;
mod batch;
mod boundary;
mod boundary_reports;
mod classic;
mod deform;
mod errors;
mod gradients;
mod identities;
mod invariance;
mod pairing;
mod properties;
