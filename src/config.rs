//! TOML configuration files. One file can describe a state point, a geometry (box and intruders), the theory's
//! model switches and the MD parameters, so that the same file drives `force`, `md` and `validate`.
//!
//! ```toml
//! phi = 0.66            # packing fraction (state keys are the CLI flag names)
//! alpha = 0.8
//! box_side = 200.0      # L, in r
//!
//! [[intruder]]
//! name = "A"            # optional: A, B, ... by default
//! x = 85.0
//! y = 100.0
//! radius = 10.0
//!
//! [model]               # theory switches, docs/theory.md section 9
//! model = "full"
//!
//! [md]                  # MD parameters
//! ```
//!
//! Unknown keys are errors (a misspelt key must not be silently ignored).

use crate::error::{Error, Result};
use crate::geometry::{default_name, Configuration, Intruder};
use crate::md::MdSettings;
use crate::state_point::StatePoint;
use crate::theory::ModelOptions;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// One intruder as written in a configuration file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IntruderSpec {
    /// Optional label; A, B, ... by position in the file otherwise.
    pub name: Option<String>,
    /// Centre x (length, r).
    pub x: f64,
    /// Centre y (length, r).
    pub y: f64,
    /// Radius R (length, r).
    pub radius: f64,
}

/// The contents of a configuration file. Every key is optional here; commands check what they need.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConfigFile {
    /// Packing fraction of the small disks.
    pub phi: Option<f64>,
    /// Restitution coefficient.
    pub alpha: Option<f64>,
    /// Small-disk radius (default 1).
    pub radius: Option<f64>,
    /// Driving strength xi (alternative to `temperature`).
    pub xi: Option<f64>,
    /// Target mean-field temperature T_0 (default 1).
    pub temperature: Option<f64>,
    /// Wavenumbers at which to evaluate structure factors (1/r).
    pub k: Option<Vec<f64>>,
    /// Smallest wavenumber of a log grid (1/r).
    pub k_min: Option<f64>,
    /// Largest wavenumber of a log grid (1/r).
    pub k_max: Option<f64>,
    /// Number of points of a log grid.
    pub points: Option<usize>,
    /// Box side L (length, r).
    pub box_side: Option<f64>,
    /// The intruders.
    #[serde(default, rename = "intruder")]
    pub intruders: Vec<IntruderSpec>,
    /// Theory model switches.
    #[serde(default)]
    pub model: ModelOptions,
    /// MD parameters.
    #[serde(default)]
    pub md: MdSettings,
    /// Where the file was read from (not a key).
    #[serde(skip)]
    pub source: Option<PathBuf>,
}

/// State-point values from flags; each `Some` overrides the file.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StateOverrides {
    /// `--phi`
    pub phi: Option<f64>,
    /// `--alpha`
    pub alpha: Option<f64>,
    /// `--radius`
    pub radius: Option<f64>,
    /// `--xi`
    pub xi: Option<f64>,
    /// `--temperature`
    pub temperature: Option<f64>,
}

/// The configuration files of `data/configs/`, built into the binary: (path relative to the repository, text).
pub const SHIPPED_CONFIGS: [(&str, &str); 11] = [
    (
        "data/configs/reference.toml",
        include_str!("../data/configs/reference.toml"),
    ),
    (
        "data/configs/square.toml",
        include_str!("../data/configs/square.toml"),
    ),
    (
        "data/configs/triple-x.toml",
        include_str!("../data/configs/triple-x.toml"),
    ),
    (
        "data/configs/triple-y.toml",
        include_str!("../data/configs/triple-y.toml"),
    ),
    (
        "data/configs/chain-2.toml",
        include_str!("../data/configs/chain-2.toml"),
    ),
    (
        "data/configs/chain-3.toml",
        include_str!("../data/configs/chain-3.toml"),
    ),
    (
        "data/configs/chain-4.toml",
        include_str!("../data/configs/chain-4.toml"),
    ),
    (
        "data/configs/chain-5.toml",
        include_str!("../data/configs/chain-5.toml"),
    ),
    (
        "data/configs/chain-6.toml",
        include_str!("../data/configs/chain-6.toml"),
    ),
    (
        "data/configs/chain-7.toml",
        include_str!("../data/configs/chain-7.toml"),
    ),
    (
        "data/configs/chain-8.toml",
        include_str!("../data/configs/chain-8.toml"),
    ),
];

/// The built-in text of a shipped configuration named by `path` (as `data/configs/NAME.toml`, optionally
/// prefixed by `./`).
fn shipped_config(path: &Path) -> Option<&'static str> {
    let path = path.strip_prefix(".").unwrap_or(path);
    SHIPPED_CONFIGS
        .iter()
        .find(|(name, _)| Path::new(name) == path)
        .map(|(_, text)| *text)
}

/// A range or geometry error of a value read from the file `path`, as an [`Error::Config`] naming the file
/// (other errors unchanged).
pub fn in_file(e: Error, path: &Path) -> Error {
    match e {
        Error::OutOfRange { .. } | Error::InvalidParameter { .. } | Error::Geometry(_) => {
            Error::Config {
                path: path.to_path_buf(),
                message: e.to_string(),
            }
        }
        other => other,
    }
}

impl ConfigFile {
    /// Read and parse a TOML configuration file.
    ///
    /// # Errors
    /// [`Error::Io`] if the file cannot be read, [`Error::Config`] if it is not valid TOML or has an unknown or
    /// mistyped key (the message names it, with line and column).
    ///
    /// A path `data/configs/NAME.toml` of a configuration shipped with the crate (see [`SHIPPED_CONFIGS`])
    /// that does not exist relative to the working directory is read from the copy built into the binary,
    /// so the defaults and the README's commands work from any folder.
    pub fn load(path: &Path) -> Result<Self> {
        let text = match crate::io::fs::read_if_exists(path)? {
            Some(text) => text,
            None => match shipped_config(path) {
                Some(text) => text.to_string(),
                None => crate::io::fs::read_to_string(path)?,
            },
        };
        let mut config = Self::parse(&text).map_err(|e| match e {
            Error::Config { message, .. } => Error::Config {
                path: path.to_path_buf(),
                message,
            },
            other => other,
        })?;
        config.source = Some(path.to_path_buf());
        Ok(config)
    }

    /// Parse TOML text (errors carry an empty path).
    pub fn parse(text: &str) -> Result<Self> {
        toml::from_str::<ConfigFile>(text).map_err(|e| Error::Config {
            path: PathBuf::new(),
            message: e.to_string().trim_end().to_string(),
        })
    }

    /// Load `path` if given, else the empty configuration.
    pub fn load_optional(path: Option<&Path>) -> Result<Self> {
        match path {
            Some(p) => Self::load(p),
            None => Ok(Self::default()),
        }
    }

    /// The state point, with flags overriding the file and `defaults` filling what neither gives.
    ///
    /// # Errors
    /// Missing `phi`/`alpha` (with no default), both `xi` and `temperature` given, or out-of-range values.
    pub fn state_point(
        &self,
        flags: StateOverrides,
        defaults: (Option<f64>, Option<f64>),
    ) -> Result<StatePoint> {
        let given_as_flag = |name: &str| match name {
            "phi" => flags.phi.is_some(),
            "alpha" => flags.alpha.is_some(),
            "radius" => flags.radius.is_some(),
            "xi" => flags.xi.is_some(),
            "temperature" => flags.temperature.is_some(),
            _ => false,
        };
        let in_file_key = |name: &str| {
            !given_as_flag(name)
                && match name {
                    "phi" => self.phi.is_some(),
                    "alpha" => self.alpha.is_some(),
                    "radius" => self.radius.is_some(),
                    "xi" => self.xi.is_some(),
                    "temperature" => self.temperature.is_some(),
                    _ => false,
                }
        };
        self.state_point_inner(flags, defaults).map_err(|e| {
            let name = match &e {
                Error::OutOfRange { name, .. } | Error::InvalidParameter { name, .. } => {
                    name.clone()
                }
                _ => return e,
            };
            match (&self.source, e) {
                (Some(path), e) if in_file_key(&name) => in_file(e, path),
                // A value given as a flag is named as the flag (`xi` -> `--xi`).
                (_, Error::OutOfRange { value, range, .. }) if given_as_flag(&name) => {
                    Error::OutOfRange {
                        name: format!("--{name}"),
                        value,
                        range,
                    }
                }
                (_, Error::InvalidParameter { reason, .. }) if given_as_flag(&name) => {
                    Error::InvalidParameter {
                        name: format!("--{name}"),
                        reason,
                    }
                }
                (_, e) => e,
            }
        })
    }

    fn state_point_inner(
        &self,
        flags: StateOverrides,
        defaults: (Option<f64>, Option<f64>),
    ) -> Result<StatePoint> {
        let phi = flags.phi.or(self.phi).or(defaults.0).ok_or_else(|| {
            Error::invalid(
                "phi",
                "no packing fraction given (use --phi or the `phi` key)",
            )
        })?;
        let alpha = flags.alpha.or(self.alpha).or(defaults.1).ok_or_else(|| {
            Error::invalid(
                "alpha",
                "no restitution given (use --alpha or the `alpha` key)",
            )
        })?;
        let mut point = StatePoint::new(phi, alpha)?;
        if let Some(r) = flags.radius.or(self.radius) {
            point = point.with_disk_radius(r)?;
        }
        // A flag for one driving spec overrides a file key for the other.
        let (xi, temperature) = match (flags.xi, flags.temperature) {
            (Some(_), Some(_)) => {
                return Err(Error::invalid(
                    "xi",
                    "give either --xi or --temperature, not both",
                ))
            }
            (Some(x), None) => (Some(x), None),
            (None, Some(t)) => (None, Some(t)),
            (None, None) => (self.xi, self.temperature),
        };
        match (xi, temperature) {
            (Some(_), Some(_)) => {
                return Err(Error::invalid(
                    "xi",
                    "give either `xi` or `temperature`, not both",
                ))
            }
            (Some(x), None) => point = point.with_driving_strength(x)?,
            (None, Some(t)) => point = point.with_temperature(t)?,
            (None, None) => {}
        }
        Ok(point)
    }

    /// The geometry described by the file, if it has intruders or a box side.
    ///
    /// # Errors
    /// Intruders without `box_side`, a small-disk radius other than 1 (the geometry is in units of r), or an
    /// invalid configuration (see [`Configuration::new`]).
    pub fn configuration(&self, small_disk_radius: f64) -> Result<Option<Configuration>> {
        self.configuration_inner(small_disk_radius)
            .map_err(|e| match &self.source {
                Some(path) => in_file(e, path),
                None => e,
            })
    }

    fn configuration_inner(&self, small_disk_radius: f64) -> Result<Option<Configuration>> {
        if self.intruders.is_empty() && self.box_side.is_none() {
            return Ok(None);
        }
        let box_side = self.box_side.ok_or_else(|| {
            Error::invalid(
                "box_side",
                "the configuration has intruders but no `box_side`",
            )
        })?;
        // A geometry's lengths, and every force and length printed for it, are in units of r.
        if small_disk_radius != 1.0 {
            return Err(Error::out_of_range(
                "radius",
                small_disk_radius,
                "radius = 1 with a geometry: `box_side`, the intruders and every force are in units of the \
                 small-disk radius r, so give them in r and leave `radius` out (another radius serves `state` \
                 and `structure` only)",
            ));
        }
        let intruders = self
            .intruders
            .iter()
            .enumerate()
            .map(|(i, s)| {
                Intruder::new(
                    s.name.clone().unwrap_or_else(|| default_name(i)),
                    s.x,
                    s.y,
                    s.radius,
                )
            })
            .collect::<Vec<_>>();
        // An automatic name (the intruder's letter by position) that a `name` key of another intruder already
        // takes: say so, since the geometry's own message only sees two equal names.
        for (i, s) in self.intruders.iter().enumerate() {
            let automatic = default_name(i);
            if s.name.is_none() {
                if let Some(j) = self
                    .intruders
                    .iter()
                    .position(|o| o.name.as_deref() == Some(automatic.as_str()))
                {
                    return Err(Error::invalid(
                        "name",
                        format!(
                            "intruder {} has no `name`, so it is named {automatic} by its position, but intruder \
                             {} has `name = \"{automatic}\"`: give it a `name` of its own",
                            i + 1,
                            j + 1
                        ),
                    ));
                }
            }
        }
        Configuration::new(box_side, intruders, small_disk_radius).map(Some)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_shipped_configuration_is_built_in_and_parses() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/configs");
        let mut on_disk: Vec<String> = crate::io::fs::read_dir(&dir)
            .unwrap()
            .iter()
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
            .filter(|name| name.ends_with(".toml"))
            .map(|name| format!("data/configs/{name}"))
            .collect();
        on_disk.sort();
        let mut built_in: Vec<String> =
            SHIPPED_CONFIGS.iter().map(|(n, _)| n.to_string()).collect();
        built_in.sort();
        assert_eq!(on_disk, built_in, "data/configs and SHIPPED_CONFIGS differ");
        for (name, text) in SHIPPED_CONFIGS {
            ConfigFile::parse(text).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(shipped_config(Path::new(name)), Some(text));
            assert_eq!(
                shipped_config(&Path::new(".").join(name)),
                Some(text),
                "./{name}"
            );
        }
        assert_eq!(shipped_config(Path::new("configs/square.toml")), None);
    }

    #[test]
    fn unknown_key_is_an_error_that_names_it() {
        let e = ConfigFile::parse("phi = 0.5\nalpah = 0.8\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("alpah"), "{e}");
    }

    #[test]
    fn a_geometry_with_a_small_disk_radius_other_than_one_is_refused() {
        let c = ConfigFile::parse("box_side = 200\n[[intruder]]\nx = 50\ny = 100\nradius = 10\n")
            .unwrap();
        let e = c.configuration(5.0).unwrap_err().to_string();
        assert!(
            e.contains("`radius` = 5") && e.contains("units of the small-disk radius"),
            "{e}"
        );
        assert!(c.configuration(1.0).unwrap().is_some());
    }

    #[test]
    fn an_automatic_name_taken_by_a_named_intruder_says_so() {
        let c = ConfigFile::parse(
            "box_side = 200\n[[intruder]]\nname = \"B\"\nx = 50\ny = 100\nradius = 10\n\
             [[intruder]]\nx = 150\ny = 100\nradius = 10\n",
        )
        .unwrap();
        let e = c.configuration(1.0).unwrap_err().to_string();
        assert!(
            e.contains("intruder 2 has no `name`, so it is named B by its position")
                && e.contains("intruder 1 has `name = \"B\"`"),
            "{e}"
        );
    }

    #[test]
    fn malformed_toml_is_an_error() {
        assert!(ConfigFile::parse("phi = = 0.5").is_err());
    }

    #[test]
    fn flags_override_file() {
        let c = ConfigFile::parse("phi = 0.5\nalpha = 0.9\n").unwrap();
        let p = c
            .state_point(
                StateOverrides {
                    phi: Some(0.3),
                    ..Default::default()
                },
                (None, None),
            )
            .unwrap();
        assert_eq!(p.packing_fraction(), 0.3);
        assert_eq!(p.restitution(), 0.9);
    }

    #[test]
    fn geometry_from_file() {
        let c = ConfigFile::parse(
            "box_side = 200.0\n[[intruder]]\nx = 85.0\ny = 100.0\nradius = 10.0\n[[intruder]]\nx = 115.0\ny = 100.0\nradius = 10.0\n",
        )
        .unwrap();
        let g = c.configuration(1.0).unwrap().unwrap();
        assert_eq!(g.intruders()[1].name, "B");
        let c = ConfigFile::parse("[[intruder]]\nx = 85.0\ny = 100.0\nradius = 10.0\n").unwrap();
        assert!(c
            .configuration(1.0)
            .unwrap_err()
            .to_string()
            .contains("box_side"));
    }
}
