//! The one integration-test binary: public API and the real binary.

mod common;
mod forces;
mod geometry;
mod maps;
mod md;
mod reproduce;
mod theory;
mod validate;
