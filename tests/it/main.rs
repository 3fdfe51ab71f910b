//! The one integration-test binary: public API and the real binary.

mod common;
mod csv_files;
mod docs;
mod elastic;
mod figures;
mod forces;
mod geometry;
mod maps;
mod md;
mod reproduce;
mod safety;
mod safety_cases;
mod shards;
mod theory;
mod validate;
