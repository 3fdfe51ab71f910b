//! Integration tests: md.
