//! The study file and its expansion into cases.
//!
//! ```toml
//! name = "grid-vs-none"           # names the study folder and its outputs
//! base = "ag"                      # a specimen preset, or: base_file = "specimen.toml"
//!
//! [set]                            # overrides of the base, by key path (optional)
//! "vessel.size" = [0.06, 0.06, 0.12]
//! "packing.grain_count" = 60
//!
//! [axes]                           # every combination is one case
//! grid = ["none", "ss20"]          # aliases below, or any key path of the specimen file
//! mu_ca = [0.0, 0.3]
//! seed = [1, 2]
//!
//! [gain]                           # how gain factors are formed (optional; these are the defaults)
//! grid_axis = "grid"
//! porosity_axis = "mu_ca"
//! replicate_axis = "seed"
//! bootstrap = 2000
//! ```
//!
//! Axis keys are key paths of the specimen file ([`crate::SpecimenSpec`]) or one of these
//! aliases: `grid` (`"none"`, a geogrid preset name, or a `[grid]` table), `seed`
//! (`packing.seed`), `mu_ca` (`packing.packing_friction`), `pressure`
//! (`packing.material_pressure`), `friction` (`material.friction`), `gradation` (a preset name
//! or a `material.gradation` table), `suction` (`moisture.suction`, Pa), `gap`
//! (`moisture.gap`, m), `moisture` (`"dry"` or `{ suction, gap }`), `confinement`
//! (`test.confinement`, Pa), `strain` (one axial strain, or a list: one strain-controlled cycle
//! each, to that strain from the test's start), `strain_increment` (the same, each cycle loading
//! by that strain from its own start), `cycles` (`test.cycles`), `strain_rate`
//! (`test.strain_rate`). Axes expand as a
//! Cartesian product, in the order of their keys (sorted). A value replaces the whole value at
//! its path. Every case is validated as a specimen file is, and an error names the axis (or
//! `set` key) and the value that made it.
//!
//! **Keys.** A case's key is a hash (FNV-1a, 128 bits, shown as 16 hex digits) of the JSON of
//! its complete specimen spec (the name left out) and [`FORMAT`]: the same inputs give the same
//! key in any study, a changed input a new key. The genesis key hashes the spec without its
//! `moisture` and `test` (what genesis does not read), so cases that differ only in the test
//! share one genesis, as the report applies suction after genesis.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::error::{Error, Result};
use crate::spec::{SpecimenSpec, TestSpec};

/// The version of the case-key scheme and of the study folder's layout.
pub const FORMAT: &str = "pavegrid-study-1";

/// The aliases of axis keys and the key path each sets (`grid`, `gradation`, `moisture`,
/// `strain`, `strain_increment` also convert their values; see the module docs).
pub const AXIS_ALIASES: [(&str, &str); 14] = [
    ("grid", "grid"),
    ("seed", "packing.seed"),
    ("mu_ca", "packing.packing_friction"),
    ("pressure", "packing.material_pressure"),
    ("friction", "material.friction"),
    ("gradation", "material.gradation"),
    ("suction", "moisture.suction"),
    ("gap", "moisture.gap"),
    ("moisture", "moisture"),
    ("confinement", "test.confinement"),
    ("strain", "test.cycles"),
    ("strain_increment", "test.cycles"),
    ("cycles", "test.cycles"),
    ("strain_rate", "test.strain_rate"),
];

/// How the study's gain factors are formed ([`crate::study::gain`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GainSpec {
    /// The axis that puts the grid in or out (default `grid`).
    pub grid_axis: String,
    /// The axis swept to vary porosity (default `mu_ca`); the Mr–porosity curves run over it.
    pub porosity_axis: String,
    /// The axis of the random replicates (default `seed`); the bootstrap resamples them.
    pub replicate_axis: String,
    /// Bootstrap resamples for the confidence interval, ≥ 100 (default 2000).
    pub bootstrap: usize,
    /// The confidence level of the interval, in (0, 1) (default 0.95).
    pub confidence: f64,
}

impl Default for GainSpec {
    fn default() -> Self {
        GainSpec {
            grid_axis: "grid".into(),
            porosity_axis: "mu_ca".into(),
            replicate_axis: "seed".into(),
            bootstrap: 2000,
            confidence: 0.95,
        }
    }
}

/// A study file, as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudySpec {
    /// The study's name (letters, digits, `-`, `_`, `.`): the default output folder
    /// `pavegrid-out/study/<name>` and the name the folder is stamped with.
    pub name: String,
    /// A specimen preset as the base of every case (see [`crate::spec::PRESETS`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base: Option<String>,
    /// A specimen file as the base instead (relative to the study file).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_file: Option<String>,
    /// Overrides of the base, by key path or alias.
    #[serde(default)]
    pub set: BTreeMap<String, toml::Value>,
    /// The axes: key path or alias → the values it takes (dotted keys may be written as
    /// TOML tables: `packing.seed = [1, 2]` or `[axes.packing] seed = [1, 2]`).
    #[serde(default)]
    pub axes: BTreeMap<String, toml::Value>,
    /// Parts: each adds its own `set` and `axes` to the study's (the cases are the union of
    /// the parts' products), for studies that are not one full product (Table 6.7: suctions
    /// 1 / 5 / 30 kPa at friction 0.6, 1 / 60 kPa at 0.4).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub part: Vec<PartSpec>,
    /// How gain factors are formed.
    #[serde(default)]
    pub gain: GainSpec,
}

/// A part of a study (`[[part]]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PartSpec {
    /// Overrides of the base for this part's cases.
    #[serde(default)]
    pub set: BTreeMap<String, toml::Value>,
    /// This part's axes (in addition to the study's).
    #[serde(default)]
    pub axes: BTreeMap<String, toml::Value>,
}

/// One case of a study: a complete specimen spec and where it came from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Case {
    /// The case key (16 hex digits).
    pub key: String,
    /// The key of its genesis (shared by cases that differ only in moisture and test).
    pub genesis_key: String,
    /// The axis values of this case, by axis key as written in the study (values as JSON).
    pub axes: BTreeMap<String, Value>,
    /// The complete specimen spec (its name is the case key).
    pub spec: SpecimenSpec,
}

/// A study expanded: its spec, the base, and the cases in order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// The study as written.
    pub study: StudySpec,
    /// The base spec after `set`.
    pub base: SpecimenSpec,
    /// The cases (Cartesian product of the axes, keys sorted).
    pub cases: Vec<Case>,
}

impl Plan {
    /// The distinct genesis keys, in the order of the cases' first use, with the first case of each.
    pub fn geneses(&self) -> Vec<(&str, &Case)> {
        let mut seen = std::collections::BTreeSet::new();
        let mut out = Vec::new();
        for c in &self.cases {
            if seen.insert(c.genesis_key.as_str()) {
                out.push((c.genesis_key.as_str(), c));
            }
        }
        out
    }

    /// The case with this key.
    pub fn case(&self, key: &str) -> Option<&Case> {
        self.cases.iter().find(|c| c.key == key)
    }
}

impl StudySpec {
    /// Parses a study file (`source_name` names it in messages).
    ///
    /// # Errors
    /// [`Error::Config`] for a parse error or an unknown key (the message names it).
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self> {
        toml::from_str(text).map_err(|e| Error::Config {
            source_name: source_name.to_string(),
            message: e.to_string(),
        })
    }

    /// Reads and parses a study file.
    ///
    /// # Errors
    /// [`Error::File`] when it cannot be read, and those of [`StudySpec::from_toml`].
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::File {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        Self::from_toml(&text, &path.display().to_string())
    }

    /// Expands the study into its cases. `dir` is the study file's folder (for `base_file`).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `name`, `base`, `set.<key>`, `axes.<key>` or
    /// `gain.<field>`: a bad name, no base or two, an empty axis, an unknown key path, a value
    /// of the wrong type or out of range (the specimen's own message follows the axis).
    pub fn plan(&self, dir: Option<&Path>) -> Result<Plan> {
        if self.name.is_empty()
            || !self
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c))
            || self.name.starts_with('.')
        {
            return Err(Error::invalid(
                "name",
                format!("{:?}", self.name),
                "must be non-empty letters, digits, '-', '_' or '.' (not starting with '.')",
            ));
        }
        let base = match (&self.base, &self.base_file) {
            (Some(p), None) => SpecimenSpec::preset(p).map_err(|e| prefix("base", e))?,
            (None, Some(f)) => {
                let path = dir.map(|d| d.join(f)).unwrap_or_else(|| f.into());
                let text = std::fs::read_to_string(&path).map_err(|e| Error::File {
                    path: path.clone(),
                    message: format!("base_file: {e}"),
                })?;
                SpecimenSpec::from_toml(&text, &path.display().to_string())?
            }
            _ => {
                return Err(Error::invalid(
                    "base",
                    "base and base_file",
                    "give exactly one of base (a preset name) and base_file (a specimen file)",
                ));
            }
        };
        let g = &self.gain;
        if g.bootstrap < 100 || g.bootstrap > 1_000_000 {
            return Err(Error::invalid(
                "gain.bootstrap",
                g.bootstrap,
                "must lie in [100, 1000000]",
            ));
        }
        if !(g.confidence > 0.0 && g.confidence < 1.0) {
            return Err(Error::invalid(
                "gain.confidence",
                g.confidence,
                "must lie in (0, 1)",
            ));
        }
        let mut base_json = to_json(&base)?;
        for (k, v) in flatten_set(&self.set) {
            let field = format!("set.{k}");
            apply(&mut base_json, &k, &toml_to_json(v), &field)?;
        }
        // Blocks: the top-level axes alone, or each part's set and axes with them.
        let top = self.axis_lists()?;
        let base = match from_json(base_json.clone(), "set") {
            Ok(b) => b,
            // A set that is a whole specimen only with an axis (`gap` set, `suction` an axis, on
            // a dry base): the base shown is the set with each top-level axis' first value; every
            // case is still read and validated on its own below.
            Err(e) => {
                let mut json = base_json.clone();
                for (k, vals) in &top {
                    apply(
                        &mut json,
                        k,
                        &toml_to_json(&vals[0]),
                        &format!("axes.{k}[0]"),
                    )?;
                }
                from_json(json, "set").map_err(|_| e)?
            }
        };
        base.validate().map_err(|e| prefix("set", e))?;

        let mut blocks: Vec<(Value, AxisLists, String)> = Vec::new();
        if self.part.is_empty() {
            blocks.push((base_json.clone(), top.clone(), String::new()));
        }
        for (i, p) in self.part.iter().enumerate() {
            let at = format!("part[{i}]");
            let mut json = base_json.clone();
            for (k, v) in flatten_set(&p.set) {
                apply(&mut json, &k, &toml_to_json(v), &format!("{at}.set.{k}"))?;
            }
            let mut axes = top.clone();
            for (k, vals) in axis_lists_of(&p.axes, &format!("{at}.axes"))? {
                if axes.iter().any(|(t, _)| *t == k) {
                    return Err(Error::invalid(
                        format!("{at}.axes.{k}"),
                        "an axis of the study too",
                        "give an axis either at the top (all parts) or in a part",
                    ));
                }
                axes.push((k, vals));
            }
            axes.sort_by(|a, b| a.0.cmp(&b.0));
            blocks.push((json, axes, at));
        }
        let total: usize = blocks
            .iter()
            .map(|(_, a, _)| a.iter().map(|(_, v)| v.len()).product::<usize>())
            .sum();
        if total > 100_000 {
            return Err(Error::invalid(
                "axes",
                format!("{total} cases"),
                "a study holds at most 100000 cases",
            ));
        }
        let mut cases = Vec::with_capacity(total);
        let mut keys = std::collections::BTreeSet::new();
        for (block_json, axes, at) in &blocks {
            let prefix_at = if at.is_empty() {
                String::new()
            } else {
                format!("{at}.")
            };
            // Cartesian product, last axis fastest.
            let n: usize = axes.iter().map(|(_, v)| v.len()).product();
            for i in 0..n {
                let mut rest = i;
                let mut idx = vec![0; axes.len()];
                for (j, (_, vals)) in axes.iter().enumerate().rev() {
                    idx[j] = rest % vals.len();
                    rest /= vals.len();
                }
                let mut json = block_json.clone();
                let mut values = BTreeMap::new();
                for (j, (k, vals)) in axes.iter().enumerate() {
                    let v = toml_to_json(&vals[idx[j]]);
                    let field = format!("{prefix_at}axes.{k}[{}]", idx[j]);
                    apply(&mut json, k, &v, &field)?;
                    values.insert(k.clone(), v);
                }
                let what = describe(&values);
                let mut spec: SpecimenSpec = from_json(json, &what)?;
                spec.validate().map_err(|e| prefix(&what, e))?;
                let key = case_key(&spec)?;
                if !keys.insert(key.clone()) {
                    return Err(Error::invalid(
                        "axes",
                        what,
                        "two cases have the same inputs (an axis repeats a value, two axes set the same field, or two parts overlap)",
                    ));
                }
                let genesis_key = genesis_key(&spec)?;
                spec.name = key.clone();
                cases.push(Case {
                    key,
                    genesis_key,
                    axes: values,
                    spec,
                });
            }
        }
        Ok(Plan {
            study: self.clone(),
            base,
            cases,
        })
    }
}

impl StudySpec {
    /// The axes as (key, values), dotted keys joined, sorted by key.
    ///
    /// # Errors
    /// An axis that is not a list, or an empty one.
    pub fn axis_lists(&self) -> Result<Vec<(String, Vec<toml::Value>)>> {
        axis_lists_of(&self.axes, "axes")
    }

    /// Every axis key of the study (top level and parts), sorted.
    pub fn axis_keys(&self) -> Vec<String> {
        let mut keys: std::collections::BTreeSet<String> = self
            .axis_lists()
            .unwrap_or_default()
            .into_iter()
            .map(|(k, _)| k)
            .collect();
        for p in &self.part {
            if let Ok(a) = axis_lists_of(&p.axes, "part") {
                keys.extend(a.into_iter().map(|(k, _)| k));
            }
        }
        keys.into_iter().collect()
    }
}

/// Axes as (key, values).
type AxisLists = Vec<(String, Vec<toml::Value>)>;

/// An axes table as (key, values), dotted keys joined, sorted by key; `at` names it in errors.
fn axis_lists_of(
    axes: &BTreeMap<String, toml::Value>,
    at: &str,
) -> Result<Vec<(String, Vec<toml::Value>)>> {
    fn walk(
        at: &str,
        prefix: &str,
        v: &toml::Value,
        out: &mut Vec<(String, Vec<toml::Value>)>,
    ) -> Result<()> {
        match v {
            toml::Value::Array(a) if a.is_empty() => Err(Error::invalid(
                format!("{at}.{prefix}"),
                "[]",
                "an axis needs at least one value",
            )),
            toml::Value::Array(a) => {
                out.push((prefix.to_string(), a.clone()));
                Ok(())
            }
            toml::Value::Table(t) => {
                for (k, v) in t {
                    walk(at, &format!("{prefix}.{k}"), v, out)?;
                }
                Ok(())
            }
            other => Err(Error::invalid(
                format!("{at}.{prefix}"),
                other.to_string(),
                "an axis is a list of values, e.g. seed = [1, 2]",
            )),
        }
    }
    let mut out = Vec::new();
    for (k, v) in axes {
        walk(at, k, v, &mut out)?;
    }
    out.sort_by(|a, b| a.0.cmp(&b.0));
    Ok(out)
}

/// `set` with the tables of the specimen's sections (`[set.packing]`, `packing.seed = 1`)
/// opened into key paths; deeper tables stay whole values.
fn flatten_set(set: &BTreeMap<String, toml::Value>) -> Vec<(String, &toml::Value)> {
    let mut out = Vec::new();
    for (k, v) in set {
        match v {
            toml::Value::Table(t)
                if ["vessel", "material", "packing", "test"].contains(&k.as_str()) =>
            {
                for (k2, v2) in t {
                    out.push((format!("{k}.{k2}"), v2));
                }
            }
            _ => out.push((k.clone(), v)),
        }
    }
    out
}

/// The key path an axis key sets.
pub fn axis_path(key: &str) -> &str {
    AXIS_ALIASES
        .iter()
        .find(|(a, _)| *a == key)
        .map(|(_, p)| *p)
        .unwrap_or(key)
}

fn describe(values: &BTreeMap<String, Value>) -> String {
    let parts: Vec<String> = values.iter().map(|(k, v)| format!("{k}={v}")).collect();
    format!("case {{{}}}", parts.join(", "))
}

fn prefix(at: &str, e: Error) -> Error {
    match e {
        Error::InvalidParameter {
            field,
            value,
            allowed,
        } => Error::InvalidParameter {
            field: format!("{at}: {field}"),
            value,
            allowed,
        },
        other => other,
    }
}

fn to_json(s: &SpecimenSpec) -> Result<Value> {
    serde_json::to_value(s).map_err(|e| Error::Config {
        source_name: "<study>".into(),
        message: e.to_string(),
    })
}

fn from_json(v: Value, what: &str) -> Result<SpecimenSpec> {
    serde_json::from_value(v).map_err(|e| Error::Config {
        source_name: what.to_string(),
        message: e.to_string(),
    })
}

/// TOML to JSON (datetimes as strings).
pub(crate) fn toml_to_json(v: &toml::Value) -> Value {
    match v {
        toml::Value::String(s) => Value::String(s.clone()),
        toml::Value::Integer(i) => Value::from(*i),
        toml::Value::Float(f) => serde_json::Number::from_f64(*f)
            .map(Value::Number)
            .unwrap_or(Value::Null),
        toml::Value::Boolean(b) => Value::Bool(*b),
        toml::Value::Datetime(d) => Value::String(d.to_string()),
        toml::Value::Array(a) => Value::Array(a.iter().map(toml_to_json).collect()),
        toml::Value::Table(t) => Value::Object(
            t.iter()
                .map(|(k, v)| (k.clone(), toml_to_json(v)))
                .collect(),
        ),
    }
}

/// The top-level fields of a specimen file, and those of each table under it.
fn known_fields(path: &[&str]) -> Option<&'static [&'static str]> {
    Some(match path {
        [] => &[
            "name", "vessel", "material", "packing", "grid", "moisture", "test",
        ],
        ["packing"] => &[
            "seed",
            "material_pressure",
            "pressure_tolerance",
            "equilibrium_ratio",
            "max_cycles",
            "cloud_porosity",
            "grain_count",
            "packing_friction",
            "max_wall_velocity",
            "servo_gain",
            "check_interval",
            "max_grains",
            "calm_interval",
            "timestep_interval",
        ],
        ["material"] => &[
            "gradation",
            "density",
            "friction",
            "local_damping",
            "contact",
        ],
        ["moisture"] => &["suction", "gap"],
        ["test"] => &[
            "confinement",
            "cycles",
            "strain_rate",
            "ramp_fraction",
            "samples_per_leg",
            "measure_every",
            "max_cycles",
            "max_axial_strain",
        ],
        _ => return None,
    })
}

/// Sets `key` (an alias or key path) to `v` in the spec's JSON.
fn apply(json: &mut Value, key: &str, v: &Value, field: &str) -> Result<()> {
    let bad = |allowed: &str| Error::invalid(field, v.to_string(), allowed);
    let path = axis_path(key);
    let value = match key {
        "grid" => match v {
            Value::String(s) if s == "none" => Value::Null,
            Value::String(s) => serde_json::json!({ "preset": s }),
            Value::Object(_) => v.clone(),
            _ => return Err(bad("\"none\", a geogrid preset name or a [grid] table")),
        },
        "gradation" => match v {
            Value::String(s) => serde_json::json!({ "type": "preset", "name": s }),
            Value::Object(_) => v.clone(),
            _ => return Err(bad("a gradation preset name or a material.gradation table")),
        },
        "moisture" => match v {
            Value::String(s) if s == "dry" => Value::Null,
            Value::Object(_) => v.clone(),
            _ => return Err(bad("\"dry\" or { suction = Pa, gap = m }")),
        },
        "strain" => match v {
            Value::Number(_) => serde_json::json!([{ "axial_strain": v }]),
            Value::Array(a) if !a.is_empty() && a.iter().all(Value::is_number) => Value::Array(
                a.iter()
                    .map(|e| serde_json::json!({ "axial_strain": e }))
                    .collect(),
            ),
            _ => return Err(bad("an axial strain, or a non-empty list of them")),
        },
        "strain_increment" => match v {
            Value::Number(_) => serde_json::json!([{ "axial_strain_increment": v }]),
            Value::Array(a) if !a.is_empty() && a.iter().all(Value::is_number) => Value::Array(
                a.iter()
                    .map(|e| serde_json::json!({ "axial_strain_increment": e }))
                    .collect(),
            ),
            _ => {
                return Err(bad(
                    "an axial strain increment, or a non-empty list of them",
                ));
            }
        },
        _ => v.clone(),
    };
    let parts: Vec<&str> = path.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(Error::invalid(
            field,
            format!("{key:?}"),
            "a key path is names joined by '.'",
        ));
    }
    let mut at = json;
    for (i, p) in parts.iter().enumerate() {
        if let Some(known) = known_fields(&parts[..i])
            && !known.contains(p)
        {
            let aliases: Vec<&str> = AXIS_ALIASES.iter().map(|(a, _)| *a).collect();
            return Err(Error::invalid(
                field,
                format!("key {key:?}"),
                format!(
                    "unknown key {:?}: use a key path of the specimen file ({} under {}) or an alias ({})",
                    p,
                    known.join(", "),
                    if i == 0 {
                        "the top".to_string()
                    } else {
                        parts[..i].join(".")
                    },
                    aliases.join(", ")
                ),
            ));
        }
        if !at.is_object() {
            if at.is_null() {
                *at = Value::Object(Default::default());
            } else {
                return Err(Error::invalid(
                    field,
                    format!("key {key:?}"),
                    format!("{} is not a table", parts[..i].join(".")),
                ));
            }
        }
        let obj = at.as_object_mut().expect("an object");
        if i + 1 == parts.len() {
            obj.insert((*p).to_string(), value);
            return Ok(());
        }
        // A missing test table is the default test; a missing moisture starts empty.
        if !obj.contains_key(*p) || obj[*p].is_null() {
            let fill = if *p == "test" {
                serde_json::to_value(TestSpec::default()).unwrap_or(Value::Null)
            } else {
                Value::Null
            };
            obj.insert((*p).to_string(), fill);
        }
        at = obj.get_mut(*p).expect("inserted");
    }
    Ok(())
}

/// FNV-1a over bytes, 128 bits.
fn fnv1a_128(bytes: &[u8]) -> u128 {
    const OFFSET: u128 = 0x6c62272e07bb014262b821756295c58d;
    const PRIME: u128 = 0x0000000001000000000000000000013B;
    let mut h = OFFSET;
    for b in bytes {
        h ^= *b as u128;
        h = h.wrapping_mul(PRIME);
    }
    h
}

fn key_of(spec: &SpecimenSpec) -> Result<String> {
    let mut s = spec.clone();
    s.name = String::new();
    let text = serde_json::to_string(&s).map_err(|e| Error::Config {
        source_name: "<study>".into(),
        message: e.to_string(),
    })?;
    let h = fnv1a_128(format!("{FORMAT}\n{text}").as_bytes());
    Ok(format!("{:016x}", (h >> 64) as u64 ^ h as u64))
}

/// The key of a case: the hash of its complete spec (name left out).
///
/// # Errors
/// Serialization errors (none expected).
pub fn case_key(spec: &SpecimenSpec) -> Result<String> {
    key_of(spec)
}

/// The key of a case's genesis: the hash of its spec without `moisture` and `test`.
///
/// # Errors
/// Serialization errors (none expected).
pub fn genesis_key(spec: &SpecimenSpec) -> Result<String> {
    let mut s = spec.clone();
    s.moisture = None;
    s.test = TestSpec::default();
    key_of(&s).map(|k| format!("g{}", &k[1..]))
}
