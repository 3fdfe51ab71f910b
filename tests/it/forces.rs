//! Integration tests: forces.
