//! The validation plan: which state points and configurations, how long, how many replicas. Readable from TOML
//! (`grancasimir validate --plan FILE.toml`); every key has a default.

use super::run::{PointOutcome, RunFolder};
use crate::error::{Error, Result};
use crate::geometry::{Configuration, Intruder};
use crate::md::{KickSchedule, MdSettings};
use crate::theory::{GeometryRule, ModelOptions};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// How much statistics to gather.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    /// A time budget (default 13 minutes of simulation on all cores) spread over the points; each point stops
    /// early once the sign of its force is resolved at 3 sigma.
    Quick,
    /// SSW12's statistics: `full_intervals` intervals per point (more than 1e4), with no time limit.
    Full,
}

/// The plan. Defaults: the reference pair (L = 200, R = 10, D_AB = 30) at phi = 0.24, 0.40, 0.54, 0.60, 0.66
/// and alpha = 0.8, structure factors at 0.24 and 0.66, and the two triples of SSW12 Fig. 3 at phi = 0.24.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ValidationPlan {
    /// Restitution of every point.
    pub alpha: f64,
    /// Packing fractions of the reference-pair points.
    pub pair_phis: Vec<f64>,
    /// Packing fractions of intruder-free runs that sample the structure factors (the intruders' excluded area
    /// and the cold layers around them would otherwise add to S_nn and S_TT at every k).
    pub structure_phis: Vec<f64>,
    /// Packing fraction of the triple configurations (none if empty).
    pub triple_phis: Vec<f64>,
    /// Box side L (r).
    pub box_side: f64,
    /// Intruder radius R (r).
    pub radius: f64,
    /// Centre distance D_AB of the pair (r).
    pub distance: f64,
    /// Distance of the third intruder of the triples (D on the y axis, C on the x axis), centre to centre from A.
    #[serde(deserialize_with = "exactly_two")]
    pub triple_distances: [f64; 2],
    /// Quick mode: minutes of simulation in all (split over the points by `weights`).
    pub quick_minutes: f64,
    /// Quick mode: target standard error of the force (T_0/r) at which a point stops early (0: none).
    pub target_error: f64,
    /// Quick mode: intervals per replica before a point may stop early (limits the bias of stopping on a
    /// fluctuation that looks significant).
    pub min_intervals: usize,
    /// Full mode: intervals per point, summed over replicas.
    pub full_intervals: usize,
    /// Independent replicas per point (run in parallel).
    pub replicas: usize,
    /// Base seed; replica i of point j uses `seed + 1000 j + i`.
    pub seed: u64,
    /// Largest wavevector index of the structure factors (`k = 2 pi m / L`).
    pub max_mode: usize,
    /// Interval length tau in collisions per disk.
    pub tau: f64,
    /// Minutes between checkpoints of a running point (its replicas' states and its outcome so far), so that an
    /// interrupted run can be continued with `--resume`; 0 checkpoints after every chunk of 5 intervals.
    pub checkpoint_minutes: f64,
    /// Kicks per disk per Enskog collision time (`md` key `kick_rate`).
    pub kick_rate: f64,
    /// Kick schedule, `per-disk` or `global` (`md` key `schedule`).
    pub schedule: KickSchedule,
    /// Earlier validation folders (paths from the folder the command runs in) whose finished pair points give
    /// the MD pair forces the triples are compared with, where this plan has no pair point of that packing
    /// fraction and distance: one long pair run serves later triple runs, and a pair run at the distance of C
    /// or D (`triple_distances`, its plan's `distance`) completes the triple's additive sum. Their plans must
    /// have the same `alpha`, `box_side`, `radius`, `tau`, `kick_rate` and `schedule`.
    pub pair_references: Vec<String>,
    /// Geometry rule of the theory's forces on every intruder (docs/theory.md section 6.5): `normal` (default),
    /// `frames` or `axis`. Only the theory side of the report depends on it; the MD runs are the same. Left out
    /// of a saved plan when `normal`, so that plans saved before the key existed keep their digest.
    #[serde(skip_serializing_if = "is_normal")]
    pub geometry: GeometryRule,
}

impl Default for ValidationPlan {
    fn default() -> Self {
        ValidationPlan {
            alpha: 0.8,
            pair_phis: vec![0.24, 0.40, 0.54, 0.60, 0.66],
            structure_phis: vec![0.24, 0.66],
            triple_phis: vec![0.24],
            box_side: 200.0,
            radius: 10.0,
            distance: 30.0,
            triple_distances: [30.0, 70.0],
            quick_minutes: 13.0,
            target_error: 0.0,
            min_intervals: 100,
            full_intervals: 12_000,
            replicas: 2,
            seed: 1,
            max_mode: 24,
            tau: 250.0,
            checkpoint_minutes: 2.0,
            kick_rate: 1.0,
            schedule: KickSchedule::PerDisk,
            pair_references: Vec::new(),
            geometry: GeometryRule::Normal,
        }
    }
}

fn is_normal(rule: &GeometryRule) -> bool {
    *rule == GeometryRule::Normal
}

/// The seeds of successive points are this far apart ([`ValidationPlan::replica_seed`]): at most this many
/// replicas per point.
const SEED_STRIDE: u64 = 1000;

/// A pair of numbers from an array of exactly two (serde's fixed-size arrays take the first two of a longer
/// array and drop the rest without a word).
fn exactly_two<'de, D: serde::Deserializer<'de>>(
    deserializer: D,
) -> std::result::Result<[f64; 2], D::Error> {
    let values = Vec::<f64>::deserialize(deserializer)?;
    <[f64; 2]>::try_from(values.as_slice())
        .map_err(|_| serde::de::Error::invalid_length(values.len(), &"an array of length 2"))
}

/// A finished pair point of an earlier validation (plan key `pair_references`).
#[derive(Debug, Clone)]
pub struct ReferencePair {
    /// Centre distance of the pair (its plan's `distance`, r).
    pub distance: f64,
    /// The folder, as named in the plan.
    pub folder: String,
    /// The point.
    pub outcome: PointOutcome,
}

/// What kind of configuration a point runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PointKind {
    /// The reference pair A-B.
    Pair,
    /// A, B and D on the y axis through A (SSW12 Fig. 3a).
    TripleY,
    /// A, B and C on the x axis on the far side of A (SSW12 Fig. 3b).
    TripleX,
    /// No intruders: the homogeneous driven fluid, for the structure factors.
    Bulk,
}

/// One point of the plan.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanPoint {
    /// Label used in files and tables, e.g. `pair-0.24`.
    pub label: String,
    /// The configuration kind.
    pub kind: PointKind,
    /// Packing fraction.
    pub phi: f64,
    /// Whether structure factors are sampled.
    pub structure: bool,
    /// Share of the quick-mode time budget.
    pub weight: f64,
    /// The geometry.
    pub configuration: Configuration,
}

impl ValidationPlan {
    /// Read a plan from TOML.
    ///
    /// # Errors
    /// Unreadable file, malformed TOML, or an unknown key (named in the message).
    pub fn load(path: &Path) -> Result<Self> {
        let text = crate::io::fs::read_to_string(path)?;
        toml::from_str(&text).map_err(|e| Error::Config {
            path: path.to_path_buf(),
            message: e.to_string().trim_end().to_string(),
        })
    }

    /// The plan as saved in a run folder's `plan.toml`.
    pub fn to_toml(&self) -> String {
        // Serialising plain numbers, strings and lists cannot fail.
        toml::to_string_pretty(self).unwrap_or_default()
    }

    /// The digest of the plan: FNV-1a 64 of its saved text ([`ValidationPlan::to_toml`]), so that an edited
    /// `plan.toml` is told from the one a run began with, and shards of different plans are told apart.
    pub fn digest(&self) -> u64 {
        crate::io::atomic::fnv1a64(self.to_toml().as_bytes())
    }

    /// The seed of replica `replica` of the point at position `point_index` of [`ValidationPlan::points`]:
    /// `seed + 1000 point_index + replica`.
    pub fn replica_seed(&self, point_index: usize, replica: usize) -> u64 {
        self.seed + SEED_STRIDE * point_index as u64 + replica as u64
    }

    /// Full mode: the intervals each replica runs, `full_intervals / replicas` rounded up.
    pub fn intervals_per_replica(&self) -> usize {
        self.full_intervals.div_ceil(self.replicas.max(1))
    }

    /// The model switches of the theory side of the report: the defaults with the plan's geometry rule.
    pub fn model_options(&self) -> ModelOptions {
        ModelOptions {
            geometry: self.geometry,
            ..ModelOptions::default()
        }
    }

    /// Check the plan's values.
    ///
    /// # Errors
    /// Out-of-range values, naming the key.
    pub fn validate(&self) -> Result<()> {
        if !(self.alpha > 0.0 && self.alpha <= 1.0) {
            return Err(Error::out_of_range("alpha", self.alpha, "0 < alpha <= 1"));
        }
        if self.replicas == 0 {
            return Err(Error::out_of_range("replicas", 0.0, "replicas >= 1"));
        }
        let year = crate::md::MINUTES_PER_YEAR;
        if !(self.quick_minutes.is_finite()
            && self.quick_minutes > 0.0
            && self.quick_minutes <= year)
        {
            return Err(Error::out_of_range(
                "quick_minutes",
                self.quick_minutes,
                "0 < quick_minutes <= 525600 (a year)",
            ));
        }
        if !(self.checkpoint_minutes.is_finite()
            && self.checkpoint_minutes >= 0.0
            && self.checkpoint_minutes <= year)
        {
            return Err(Error::out_of_range(
                "checkpoint_minutes",
                self.checkpoint_minutes,
                "0 <= checkpoint_minutes <= 525600 (0: after every chunk of intervals)",
            ));
        }
        if !(self.target_error.is_finite() && self.target_error >= 0.0) {
            return Err(Error::out_of_range(
                "target_error",
                self.target_error,
                "target_error >= 0 (finite, T_0/r; 0: no target)",
            ));
        }
        // Replica i of point j runs with seed + 1000 j + i: more than 1000 replicas would share seeds (and so
        // trajectories) with the next point.
        if self.replicas as u64 > SEED_STRIDE {
            return Err(Error::out_of_range(
                "replicas",
                self.replicas as f64,
                "1 <= replicas <= 1000 (replica i of point j runs with seed + 1000 j + i, so more would repeat the \
                 next point's seeds)",
            ));
        }
        // The MD settings of every point, checked once here (`tau`, `max_mode`, `kick_rate`; errors name the key).
        self.md_settings(false).validate()?;
        if self.full_intervals < 10 {
            return Err(Error::out_of_range(
                "full_intervals",
                self.full_intervals as f64,
                "full_intervals >= 10",
            ));
        }
        if self.pair_phis.is_empty()
            && self.triple_phis.is_empty()
            && self.structure_phis.is_empty()
        {
            return Err(Error::invalid("pair_phis", "the plan has no points"));
        }
        let most = crate::md::initial::MAX_PLACEMENT_PACKING;
        for (key, phis) in [
            ("pair_phis", &self.pair_phis),
            ("structure_phis", &self.structure_phis),
            ("triple_phis", &self.triple_phis),
        ] {
            if let Some(&phi) = phis.iter().find(|&&phi| !(phi > 0.0 && phi <= most)) {
                return Err(Error::out_of_range(
                    key,
                    phi,
                    format!("each 0 < phi <= {most} (free-area packing fraction the MD can place)"),
                ));
            }
        }
        self.validate_geometry()?;
        self.validate_seed()
    }

    /// The replica seeds `seed + 1000 j + i` ([`ValidationPlan::replica_seed`]) must all fit a `u64`: a seed so
    /// large that the last of them would pass 2^64 - 1 (and wrap to a small seed) is refused, naming the key.
    fn validate_seed(&self) -> Result<()> {
        let points = self.points()?.len();
        let offset =
            SEED_STRIDE as u128 * (points.max(1) as u128 - 1) + (self.replicas.max(1) as u128 - 1);
        if self.seed as u128 + offset > u64::MAX as u128 {
            let most = u64::MAX as u128 - offset.min(u64::MAX as u128);
            return Err(Error::invalid(
                "seed",
                format!(
                    "seed = {}: replica i of point j runs with seed + 1000 j + i, up to seed + {offset} for {points} \
                     points of {} replicas, which must not pass 2^64 - 1 = {}: expected seed <= {most}",
                    self.seed,
                    self.replicas,
                    u64::MAX
                ),
            ));
        }
        Ok(())
    }

    /// The geometry keys one at a time, so that an error names the key that breaks the configuration: `box_side`
    /// (every point), `radius` (one intruder that fits the box with its images), `distance` (the pair), and
    /// `triple_distances` (the triples), each only if a point uses it.
    fn validate_geometry(&self) -> Result<()> {
        let blame = |key: &'static str| {
            move |e: Error| match e {
                Error::OutOfRange { ref name, .. } if name == "box_side" => e,
                other => Error::invalid(key, other.to_string()),
            }
        };
        Configuration::new(self.box_side, Vec::new(), 1.0)?;
        // The engine holds fewer than 2^31 disks (of radius 1): a larger box is refused here, before positions
        // of its intruders lose their precision.
        let densest = self
            .pair_phis
            .iter()
            .chain(&self.structure_phis)
            .chain(&self.triple_phis)
            .fold(0.0f64, |a, &b| a.max(b));
        let disks = densest * self.box_side * self.box_side / std::f64::consts::PI;
        if disks >= (u32::MAX / 2) as f64 {
            return Err(Error::out_of_range(
                "box_side",
                self.box_side,
                format!(
                    "a box of fewer than 2^31 disks: at phi = {densest} it would hold {} disks, so box_side < {:.0}",
                    if disks.is_finite() {
                        crate::error::show_value(disks.round())
                    } else {
                        "more than 1e308".into()
                    },
                    ((u32::MAX / 2) as f64 * std::f64::consts::PI / densest).sqrt()
                ),
            ));
        }
        if self.pair_phis.is_empty() && self.triple_phis.is_empty() {
            return Ok(());
        }
        let c = self.box_side / 2.0;
        Configuration::new(
            self.box_side,
            vec![Intruder::new("A", c, c, self.radius)],
            1.0,
        )
        .map_err(blame("radius"))?;
        self.pair().map_err(blame("distance"))?;
        if !self.triple_phis.is_empty() {
            for kind in [PointKind::TripleY, PointKind::TripleX] {
                self.triple(kind).map_err(blame("triple_distances"))?;
            }
        }
        Ok(())
    }

    /// The finished pair points of the [`pair_references`](Self::pair_references) folders, each with the
    /// centre distance of its plan (none if the list is empty).
    ///
    /// # Errors
    /// A folder without a readable `plan.toml`, a plan that differs in a key that changes the pair force (named,
    /// with both values), a folder without finished pair points, or an unreadable point file.
    pub fn reference_pairs(&self) -> Result<Vec<ReferencePair>> {
        let mut pairs = Vec::new();
        for folder_name in &self.pair_references {
            let dir = Path::new(folder_name);
            let plan_path = dir.join("plan.toml");
            if !plan_path.is_file() {
                return Err(Error::invalid(
                    "pair_references",
                    format!(
                        "{}: not a validation folder (it has no plan.toml)",
                        dir.display()
                    ),
                ));
            }
            let other = ValidationPlan::load(&plan_path)?;
            let keys = [
                ("alpha", self.alpha.to_string(), other.alpha.to_string()),
                (
                    "box_side",
                    self.box_side.to_string(),
                    other.box_side.to_string(),
                ),
                ("radius", self.radius.to_string(), other.radius.to_string()),
                ("tau", self.tau.to_string(), other.tau.to_string()),
                (
                    "kick_rate",
                    self.kick_rate.to_string(),
                    other.kick_rate.to_string(),
                ),
                (
                    "schedule",
                    format!("{:?}", self.schedule),
                    format!("{:?}", other.schedule),
                ),
            ];
            if let Some((key, a, b)) = keys.iter().find(|(_, a, b)| a != b) {
                return Err(Error::invalid(
                    "pair_references",
                    format!(
                        "{}: its plan has {key} = {b}, this plan {key} = {a}; pair forces are only comparable for \
                         the same value",
                        dir.display()
                    ),
                ));
            }
            let folder = RunFolder::new(dir, 0.0);
            let before = pairs.len();
            for p in other.points()? {
                if p.kind == PointKind::Pair {
                    if let Some(outcome) = folder.load_finished(&p.label)? {
                        pairs.push(ReferencePair {
                            distance: other.distance,
                            folder: folder_name.clone(),
                            outcome,
                        });
                    }
                }
            }
            if pairs.len() == before {
                return Err(Error::invalid(
                    "pair_references",
                    format!("{}: the folder has no finished pair point", dir.display()),
                ));
            }
        }
        Ok(pairs)
    }

    /// The MD settings of a point (`structure`: whether it samples the structure factors).
    pub fn md_settings(&self, structure: bool) -> MdSettings {
        MdSettings {
            tau: self.tau,
            samples: if structure { 4 } else { 0 },
            max_mode: self.max_mode,
            kick_rate: self.kick_rate,
            schedule: self.schedule,
            ..MdSettings::default()
        }
    }

    /// The reference pair at centre distance `distance`: A left of B on `y = L/2`.
    pub fn pair(&self) -> Result<Configuration> {
        Configuration::reference_pair(self.box_side, self.radius, self.distance)
    }

    fn triple(&self, kind: PointKind) -> Result<Configuration> {
        let c = self.box_side / 2.0;
        let a = c - self.distance / 2.0;
        let mut intruders = vec![
            Intruder::new("A", a, c, self.radius),
            Intruder::new("B", c + self.distance / 2.0, c, self.radius),
        ];
        match kind {
            PointKind::TripleY => intruders.push(Intruder::new(
                "D",
                a,
                c + self.triple_distances[0],
                self.radius,
            )),
            PointKind::TripleX => {
                let x = (a - self.triple_distances[1]).rem_euclid(self.box_side);
                intruders.push(Intruder::new("C", x, c, self.radius));
            }
            PointKind::Pair | PointKind::Bulk => {}
        }
        Configuration::new(self.box_side, intruders, 1.0)
    }

    /// The points, in run order. Quick-mode weights favour the two points whose sign the issue asks to resolve
    /// (phi = 0.24 and 0.66 get 3 shares, other pairs 1, intruder-free structure runs 1, triples 1.5).
    ///
    /// # Errors
    /// An invalid geometry.
    pub fn points(&self) -> Result<Vec<PlanPoint>> {
        let mut points = Vec::new();
        let near = |a: f64, b: f64| (a - b).abs() < 1e-9;
        for &phi in &self.pair_phis {
            let weight = if near(phi, 0.24) || near(phi, 0.66) {
                3.0
            } else {
                1.0
            };
            points.push(PlanPoint {
                label: format!("pair-{phi}"),
                kind: PointKind::Pair,
                phi,
                structure: false,
                weight,
                configuration: self.pair()?,
            });
        }
        for &phi in &self.structure_phis {
            points.push(PlanPoint {
                label: format!("bulk-{phi}"),
                kind: PointKind::Bulk,
                phi,
                structure: true,
                weight: 1.0,
                configuration: Configuration::new(self.box_side, Vec::new(), 1.0)?,
            });
        }
        for &phi in &self.triple_phis {
            for (kind, name) in [
                (PointKind::TripleY, "triple-y"),
                (PointKind::TripleX, "triple-x"),
            ] {
                points.push(PlanPoint {
                    label: format!("{name}-{phi}"),
                    kind,
                    phi,
                    structure: false,
                    weight: 1.5,
                    configuration: self.triple(kind)?,
                });
            }
        }
        Ok(points)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_plan_has_the_issue_points() {
        let plan = ValidationPlan::default();
        plan.validate().unwrap();
        let points = plan.points().unwrap();
        let labels: Vec<&str> = points.iter().map(|p| p.label.as_str()).collect();
        assert_eq!(
            labels,
            [
                "pair-0.24",
                "pair-0.4",
                "pair-0.54",
                "pair-0.6",
                "pair-0.66",
                "bulk-0.24",
                "bulk-0.66",
                "triple-y-0.24",
                "triple-x-0.24"
            ]
        );
        assert!(points[5].configuration.intruders().is_empty() && points[5].structure);
        let tx = &points[8].configuration;
        assert_eq!(tx.intruders()[2].center, [15.0, 100.0]);
        let ty = &points[7].configuration;
        assert_eq!(ty.intruders()[2].center, [85.0, 130.0]);
    }

    #[test]
    fn driving_and_checkpoint_keys_are_read_and_checked() {
        let plan: ValidationPlan =
            toml::from_str("kick_rate = 0.5\nschedule = \"global\"\ncheckpoint_minutes = 0.0\n")
                .unwrap();
        assert_eq!(plan.kick_rate, 0.5);
        assert_eq!(plan.schedule, KickSchedule::Global);
        plan.validate().unwrap();
        for (key, text) in [
            ("kick_rate", "kick_rate = 0.0"),
            ("checkpoint_minutes", "checkpoint_minutes = -1.0"),
            ("tau", "tau = -5.0"),
        ] {
            let plan: ValidationPlan = toml::from_str(text).unwrap();
            let e = plan.validate().unwrap_err().to_string();
            assert!(e.contains(key), "{e}");
        }
        // Plans saved before these keys existed still load, with the defaults.
        let old: ValidationPlan = toml::from_str("pair_phis = [0.24]\n").unwrap();
        assert_eq!((old.kick_rate, old.schedule), (1.0, KickSchedule::PerDisk));
        assert_eq!(old.checkpoint_minutes, 2.0);
    }

    #[test]
    fn point_and_geometry_keys_are_checked_naming_the_key() {
        for (key, text) in [
            ("pair_phis", "pair_phis = [0.95]"),
            ("structure_phis", "structure_phis = [nan]"),
            ("triple_phis", "triple_phis = [-0.1]"),
            ("box_side", "box_side = 0.0"),
            ("box_side", "box_side = 1e300"),
            ("radius", "radius = 100.0"),
            ("distance", "distance = 5.0"),
            ("triple_distances", "triple_distances = [5.0, 70.0]"),
        ] {
            let plan: ValidationPlan = toml::from_str(text).unwrap();
            let e = plan.validate().unwrap_err().to_string();
            assert!(e.contains(&format!("`{key}`")), "{text}: {e}");
        }
        // Keys no point uses are not checked: intruder-free runs have no radius or distance.
        let bulk: ValidationPlan = toml::from_str(
            "pair_phis = []
triple_phis = []
radius = 100.0
distance = 5.0
",
        )
        .unwrap();
        bulk.validate().unwrap();
    }

    #[test]
    fn more_replicas_than_the_seed_stride_are_refused() {
        // Replica i of point j runs with seed + 1000 j + i: replica 1000 of point 0 was replica 0 of point 1.
        let plan: ValidationPlan = toml::from_str("replicas = 1001").unwrap();
        let e = plan.validate().unwrap_err().to_string();
        assert!(
            e.contains("`replicas` = 1001") && e.contains("<= 1000"),
            "{e}"
        );
        let plan: ValidationPlan = toml::from_str("replicas = 1000").unwrap();
        plan.validate().unwrap();
        assert_ne!(plan.replica_seed(0, 999), plan.replica_seed(1, 0));
    }

    #[test]
    fn target_error_and_triple_distances_are_checked_like_the_flags() {
        // target_error = -1 was accepted (the flag --target-error -1 is refused).
        for text in [
            "target_error = -1.0",
            "target_error = nan",
            "target_error = inf",
        ] {
            let plan: ValidationPlan = toml::from_str(text).unwrap();
            let e = plan.validate().unwrap_err().to_string();
            assert!(
                e.contains("`target_error`") && e.contains(">= 0"),
                "{text}: {e}"
            );
        }
        let plan: ValidationPlan = toml::from_str("target_error = 0.05").unwrap();
        plan.validate().unwrap();
        // Three distances were cut to the first two without a word; one was already refused.
        for text in [
            "triple_distances = [30.0, 70.0, 80.0]",
            "triple_distances = [30.0]",
        ] {
            let e = toml::from_str::<ValidationPlan>(text)
                .unwrap_err()
                .to_string();
            assert!(
                e.contains("triple_distances") && e.contains("expected an array of length 2"),
                "{text}: {e}"
            );
        }
        let plan: ValidationPlan = toml::from_str("triple_distances = [30.0, 80.0]").unwrap();
        assert_eq!(plan.triple_distances, [30.0, 80.0]);
    }

    #[test]
    fn a_seed_whose_replica_seeds_overflow_is_refused_naming_the_key() {
        // The largest replica seed, seed + 1000 (points - 1) + replicas - 1, must fit a u64 (it wrapped).
        let default = ValidationPlan::default();
        let offset =
            1000 * (default.points().unwrap().len() as u64 - 1) + default.replicas as u64 - 1;
        let at = |seed: u64| ValidationPlan {
            seed,
            ..ValidationPlan::default()
        };
        at(u64::MAX - offset).validate().unwrap();
        assert_eq!(
            at(u64::MAX - offset).replica_seed(default.points().unwrap().len() - 1, 1),
            u64::MAX
        );
        let e = at(u64::MAX - offset + 1)
            .validate()
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("`seed`")
                && e.contains(&(u64::MAX - offset + 1).to_string())
                && e.contains(&format!("seed <= {}", u64::MAX - offset)),
            "{e}"
        );
        // The derived seeds of valid plans are unchanged.
        assert_eq!(default.replica_seed(3, 1), 3002);
    }

    #[test]
    fn unknown_plan_key_is_named() {
        let e = toml::from_str::<ValidationPlan>("alpah = 0.8")
            .unwrap_err()
            .to_string();
        assert!(e.contains("alpah"), "{e}");
    }
}
