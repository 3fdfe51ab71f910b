//! The bottom floor: file formats (CSV, JSON checkpoints, XYZ), atomic writes, output folders and the file
//! system ([`fs`]). It knows formats, not the domain: the types it stores serialise themselves.

pub mod atomic;
pub mod checkpoint;
pub mod csv_out;
pub mod folder;
pub mod fs;
pub mod xyz;
