//! The embedded event-driven MD engine: inelastic hard disks, random driving, immobile intruders, periodic box
//! (docs/md-engine.md). Knows nothing of the theory.

/// MD run parameters as read from the `[md]` section of a configuration file.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MdSettings {}
