//! Integration tests: maps.
