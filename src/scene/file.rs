//! Reading a scene file: strict (an unknown key is an error with a suggestion), lenient in what
//! may be left out (every key takes its thesis default; a partial `[bed]` keeps the defaults of
//! its kind), with `--set key=value` overrides, and every error located at its line and column
//! (or at the override that set the key).
//!
//! The file is parsed twice: once into spanned tables (`toml::de::DeTable`) for the location of
//! every key, once into plain values. The user's table, after the overrides, is checked key by
//! key against the documented schema ([`super::keys::key_docs`]), merged onto the default
//! scene's table, and deserialised; a value of the wrong type or an unknown variant is located
//! by finding the key whose value the deserialiser's error span falls in.

use std::collections::BTreeMap;

use serde::Serialize;
use thiserror::Error;
use toml::de::{DeTable, DeValue};
use toml::{Table, Value};

use super::keys::{KeyDoc, children, key_docs};
use super::{BlobSpec, BuiltScene, CheckReport, Scene, SceneError};

/// Where the value of a key came from.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Location {
    /// A line and column (both 1-based, the column in characters) of the scene file.
    File {
        /// Line, from 1.
        line: usize,
        /// Column, from 1.
        column: usize,
    },
    /// A `--set key=value` override.
    Override {
        /// Index of the override among those given.
        index: usize,
        /// Its text, `key=value`.
        text: String,
    },
    /// Not set by the file or an override: the default value.
    Default,
}

/// What went wrong while loading a scene file.
#[derive(Debug, Error)]
pub enum SceneFileErrorKind {
    /// The text is not valid TOML.
    #[error("TOML syntax: {message}")]
    Syntax {
        /// The parser's message.
        message: String,
    },
    /// A key the scene does not have.
    #[error(
        "unknown key `{key}`{}; valid keys{}: {}",
        suggestion.as_ref().map(|s| format!("; did you mean `{s}`?")).unwrap_or_default(),
        match section.strip_suffix("[]") {
            _ if section.is_empty() => " at the top level".to_string(),
            Some(array) => format!(" in [[{array}]]"),
            None => format!(" in [{section}]"),
        },
        valid.join(", ")
    )]
    UnknownKey {
        /// The key path.
        key: String,
        /// The closest valid key of the same table, if one is close.
        suggestion: Option<String>,
        /// The table the key is in (`""` = top level).
        section: String,
        /// The valid keys of that table.
        valid: Vec<String>,
    },
    /// A value of the wrong type or shape, or a name that is no variant.
    #[error("{key} = {value} is invalid: {reason}")]
    BadValue {
        /// The key path.
        key: String,
        /// The value as written.
        value: String,
        /// Why (expected type, valid names).
        reason: String,
    },
    /// A key that must be given (there is no default).
    #[error("{key} is missing: {reason}")]
    Missing {
        /// The key path.
        key: String,
        /// Why it is needed.
        reason: String,
    },
    /// A `--set` override that is not `key=value`.
    #[error("malformed override: {reason}")]
    Override {
        /// Why.
        reason: String,
    },
    /// The scene parsed but does not build ([`Scene::build`] or [`Scene::check`]).
    #[error("{0}")]
    Build(SceneError),
}

/// An error of a scene file, with its origin (the file name, or `--set`) and location.
#[derive(Debug, Error)]
#[error("{}{kind}{}", self.prefix(), self.suffix())]
pub struct SceneFileError {
    /// The file name given to the loader (e.g. `scene.toml`).
    pub origin: String,
    /// Where the offending key is set.
    pub location: Location,
    /// The offending key path, if the error is about one.
    pub key_path: Option<String>,
    /// What went wrong (boxed: the error travels in `Result`s).
    pub kind: Box<SceneFileErrorKind>,
}

impl SceneFileError {
    fn prefix(&self) -> String {
        match &self.location {
            Location::File { line, column } => format!("{}:{line}:{column}: ", self.origin),
            Location::Override { text, .. } => format!("--set {text}: "),
            Location::Default => format!("{}: ", self.origin),
        }
    }

    fn suffix(&self) -> &'static str {
        match (&self.location, self.kind.as_ref(), &self.key_path) {
            (Location::Default, SceneFileErrorKind::Build(_), Some(_)) => {
                " (the key is not in the file: this is its default value)"
            }
            _ => "",
        }
    }

    /// The offending key path, if any.
    pub fn key(&self) -> Option<&str> {
        self.key_path.as_deref()
    }

    /// Line and column in the file, if the error is located in it.
    pub fn line_column(&self) -> Option<(usize, usize)> {
        match self.location {
            Location::File { line, column } => Some((line, column)),
            _ => None,
        }
    }

    /// A build error of a scene loaded from `text` (with `overrides`), located at the key it
    /// names: the CLI's way to print `scene.toml:12:7: contact.e_pg = 1.3 is invalid: …` for
    /// an error [`Scene::build`] found after parsing.
    pub fn from_build(err: SceneError, text: &str, origin: &str, overrides: &[String]) -> Self {
        let mut locations = BTreeMap::new();
        if let Ok(t) = DeTable::parse(text) {
            let index = LineIndex::new(text);
            collect(t.get_ref(), "", &index, &mut locations);
        }
        for (i, o) in overrides.iter().enumerate() {
            if let Some((k, _)) = o.split_once('=') {
                locations.insert(
                    k.trim().to_string(),
                    Location::Override {
                        index: i,
                        text: o.clone(),
                    },
                );
            }
        }
        locate(err, origin, &locations)
    }
}

impl From<SceneFileError> for SceneError {
    fn from(e: SceneFileError) -> Self {
        SceneError::File(Box::new(e))
    }
}

/// A scene loaded from a file, with the location of every key it set: builds and checks report
/// their errors at the line and column of the key they concern.
#[derive(Debug, Clone)]
pub struct SceneFile {
    /// The scene (defaults filled in).
    pub scene: Scene,
    /// The origin given to the loader (the file name).
    pub origin: String,
    locations: BTreeMap<String, Location>,
}

impl SceneFile {
    /// Parses a scene file's `text` (named `origin` in messages), then applies `overrides`
    /// (`"contact.e_pg=0.6"`: the value parsed as a TOML value, a bare word that is not TOML
    /// taken as a string; array elements as `blobs[0].count=50`). An empty text is the thesis
    /// default scene.
    ///
    /// # Errors
    /// [`SceneFileError`]: a syntax error, an unknown key (with the closest valid one), a value
    /// of the wrong type or an unknown variant, a missing `bed.path` — each located.
    pub fn parse(text: &str, origin: &str, overrides: &[String]) -> Result<Self, SceneFileError> {
        let index = LineIndex::new(text);
        let err = |location, key_path, kind| SceneFileError {
            origin: origin.to_string(),
            location,
            key_path,
            kind: Box::new(kind),
        };
        let spanned = DeTable::parse(text).map_err(|e| {
            let loc = e
                .span()
                .map_or(Location::Default, |s| index.location(s.start));
            err(
                loc,
                None,
                SceneFileErrorKind::Syntax {
                    message: e.message().trim().to_string(),
                },
            )
        })?;
        let mut locations = BTreeMap::new();
        collect(spanned.get_ref(), "", &index, &mut locations);
        let mut user: Table = text.parse().map_err(|e: toml::de::Error| {
            err(
                Location::Default,
                None,
                SceneFileErrorKind::Syntax {
                    message: e.message().trim().to_string(),
                },
            )
        })?;
        for (i, o) in overrides.iter().enumerate() {
            let loc = Location::Override {
                index: i,
                text: o.clone(),
            };
            let (key, value) = apply_override(&mut user, o).map_err(|reason| {
                err(loc.clone(), None, SceneFileErrorKind::Override { reason })
            })?;
            let _ = value;
            locations.insert(key, loc);
        }
        let docs = key_docs();
        check_keys(&user, &docs, &locations).map_err(|e| {
            let (key, loc, kind) = *e;
            err(loc, Some(key), kind)
        })?;
        let merged = merge_with_defaults(user).map_err(|(key, reason)| {
            let loc = locations.get(&key).cloned().unwrap_or(Location::Default);
            err(
                loc,
                Some(key),
                SceneFileErrorKind::Missing {
                    key: String::new(),
                    reason,
                },
            )
        });
        let merged = match merged {
            Ok(m) => m,
            Err(mut e) => {
                if let SceneFileErrorKind::Missing { key, .. } = e.kind.as_mut() {
                    *key = e.key_path.clone().unwrap_or_default();
                }
                return Err(e);
            }
        };
        let scene = deserialise(&merged).map_err(|(key, value, reason)| {
            let loc = key
                .as_ref()
                .map_or(Location::Default, |k| lookup(&locations, k));
            err(
                loc,
                key.clone(),
                SceneFileErrorKind::BadValue {
                    key: key.unwrap_or_else(|| "scene".into()),
                    value,
                    reason,
                },
            )
        })?;
        Ok(Self {
            scene,
            origin: origin.to_string(),
            locations,
        })
    }

    /// Where `key` (a path such as `contact.e_pg` or `blobs[0].count`) was set: its own
    /// location, else that of the closest enclosing table the file or an override set, else
    /// [`Location::Default`].
    pub fn location(&self, key: &str) -> Location {
        lookup(&self.locations, key)
    }

    /// `err` located at the first key it names that the file or an override set.
    pub fn locate(&self, err: SceneError) -> SceneFileError {
        locate(err, &self.origin, &self.locations)
    }

    /// [`Scene::build`], its errors located.
    ///
    /// # Errors
    /// [`SceneFileError`] with [`SceneFileErrorKind::Build`].
    pub fn build(&self) -> Result<BuiltScene, SceneFileError> {
        self.scene.build().map_err(|e| self.locate(e))
    }

    /// [`Scene::check`], its errors located.
    ///
    /// # Errors
    /// [`SceneFileError`] with [`SceneFileErrorKind::Build`].
    pub fn check(&self) -> Result<CheckReport, SceneFileError> {
        self.scene.check().map_err(|e| self.locate(e))
    }
}

fn lookup(locations: &BTreeMap<String, Location>, key: &str) -> Location {
    let mut k = key;
    loop {
        if let Some(l) = locations.get(k) {
            return l.clone();
        }
        match k.rfind(['.', '[']) {
            Some(i) => k = &k[..i],
            None => return Location::Default,
        }
    }
}

fn locate(err: SceneError, origin: &str, locations: &BTreeMap<String, Location>) -> SceneFileError {
    if let SceneError::File(e) = err {
        return *e;
    }
    let keys = err.keys();
    let (key, location) = keys
        .iter()
        .map(|k| (k, lookup(locations, k)))
        .find(|(_, l)| *l != Location::Default)
        .map(|(k, l)| (Some(k.clone()), l))
        .unwrap_or_else(|| (keys.first().cloned(), Location::Default));
    SceneFileError {
        origin: origin.to_string(),
        location,
        key_path: key,
        kind: Box::new(SceneFileErrorKind::Build(err)),
    }
}

/// Byte offset → line and column.
struct LineIndex<'a> {
    text: &'a str,
    starts: Vec<usize>,
}

impl<'a> LineIndex<'a> {
    fn new(text: &'a str) -> Self {
        let starts = std::iter::once(0)
            .chain(text.match_indices('\n').map(|(i, _)| i + 1))
            .collect();
        Self { text, starts }
    }

    fn location(&self, offset: usize) -> Location {
        let offset = offset.min(self.text.len());
        let line = self.starts.partition_point(|&s| s <= offset).max(1);
        let start = self.starts[line - 1];
        let column = self
            .text
            .get(start..offset)
            .map_or(offset - start, |s| s.chars().count())
            + 1;
        Location::File { line, column }
    }
}

/// Records the location of every key of `table` (the key's own position for tables, the
/// value's for leaves, where a bad value is), recursing into tables and arrays of tables.
fn collect(
    table: &DeTable<'_>,
    prefix: &str,
    index: &LineIndex<'_>,
    out: &mut BTreeMap<String, Location>,
) {
    for (k, v) in table {
        let path = join(prefix, k.get_ref());
        // The key's own position, where an unknown key is reported.
        out.insert(format!("{path}{KEY_MARK}"), index.location(k.span().start));
        match v.get_ref() {
            DeValue::Table(t) => {
                out.insert(path.clone(), index.location(k.span().start));
                collect(t, &path, index, out);
            }
            DeValue::Array(a) if a.iter().any(|x| x.get_ref().is_table()) => {
                out.insert(path.clone(), index.location(k.span().start));
                for (i, item) in a.iter().enumerate() {
                    let p = format!("{path}[{i}]");
                    out.insert(p.clone(), index.location(item.span().start));
                    if let DeValue::Table(t) = item.get_ref() {
                        collect(t, &p, index, out);
                    }
                }
            }
            _ => {
                out.insert(path, index.location(v.span().start));
            }
        }
    }
}

fn join(prefix: &str, key: &str) -> String {
    if prefix.is_empty() {
        key.to_string()
    } else {
        format!("{prefix}.{key}")
    }
}

/// One segment of an override's key path: a name and an optional array index.
fn segments(key: &str) -> Result<Vec<(String, Option<usize>)>, String> {
    key.split('.')
        .map(|seg| {
            let seg = seg.trim();
            let (name, idx) = match seg.split_once('[') {
                Some((n, rest)) => {
                    let i = rest
                        .strip_suffix(']')
                        .and_then(|i| i.parse::<usize>().ok())
                        .ok_or_else(|| format!("`{seg}`: an index is written `name[0]`"))?;
                    (n, Some(i))
                }
                None => (seg, None),
            };
            if name.is_empty() {
                return Err(format!("empty key segment in `{key}`"));
            }
            Ok((name.to_string(), idx))
        })
        .collect()
}

/// Applies one `key=value` override to the user's table; returns the key path it set.
fn apply_override(user: &mut Table, text: &str) -> Result<(String, Value), String> {
    let (key, raw) = text
        .split_once('=')
        .ok_or_else(|| format!("`{text}` is not `key=value` (e.g. --set contact.e_pg=0.6)"))?;
    let key = key.trim();
    let raw = raw.trim();
    if key.is_empty() {
        return Err(format!("`{text}` has no key before `=`"));
    }
    let value = format!("v = {raw}")
        .parse::<Table>()
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| Value::String(raw.to_string()));
    let segs = segments(key)?;
    let mut table = user;
    let last = segs.len() - 1;
    let mut path = String::new();
    for (n, (name, idx)) in segs.iter().enumerate() {
        path = join(&path, name);
        if let Some(i) = idx {
            let entry = table
                .entry(name.clone())
                .or_insert_with(|| Value::Array(Vec::new()));
            let Value::Array(items) = entry else {
                return Err(format!("`{path}` is not an array of tables"));
            };
            if *i > items.len() {
                return Err(format!(
                    "`{path}[{i}]`: the array has {} element(s); index {} appends one",
                    items.len(),
                    items.len()
                ));
            }
            if *i == items.len() {
                items.push(Value::Table(Table::new()));
            }
            path = format!("{path}[{i}]");
            if n == last {
                items[*i] = value.clone();
                return Ok((path, value));
            }
            let Value::Table(t) = &mut items[*i] else {
                return Err(format!("`{path}` is not a table"));
            };
            table = t;
        } else if n == last {
            table.insert(name.clone(), value.clone());
            return Ok((path, value));
        } else {
            let entry = table
                .entry(name.clone())
                .or_insert_with(|| Value::Table(Table::new()));
            let Value::Table(t) = entry else {
                return Err(format!("`{path}` is a value, not a table"));
            };
            table = t;
        }
    }
    Err(format!("`{text}`: empty key"))
}

type KeyError = (String, Location, SceneFileErrorKind);

/// Suffix of the entries of the location map that hold a key's own position (a leaf's entry
/// holds its value's).
const KEY_MARK: &str = "\u{0}key";

/// Checks every key of the user's table against the schema; reports the first bad key in file
/// order (overrides after the file).
fn check_keys(
    user: &Table,
    docs: &[KeyDoc],
    locations: &BTreeMap<String, Location>,
) -> Result<(), Box<KeyError>> {
    let bed_kind = user
        .get("bed")
        .and_then(|b| b.get("kind"))
        .and_then(Value::as_str)
        .filter(|k| ["powell", "file"].contains(k))
        .unwrap_or("powell")
        .to_string();
    let mut errors = Vec::new();
    walk(user, "", "", docs, &bed_kind, locations, &mut errors);
    let order = |l: &Location| match l {
        Location::File { line, column } => (0, *line, *column),
        Location::Override { index, .. } => (1, *index, 0),
        Location::Default => (2, 0, 0),
    };
    errors.sort_by_key(|(_, l, _)| order(l));
    match errors.into_iter().next() {
        Some(e) => Err(Box::new(e)),
        None => Ok(()),
    }
}

fn walk(
    table: &Table,
    path: &str,
    norm: &str,
    docs: &[KeyDoc],
    bed_kind: &str,
    locations: &BTreeMap<String, Location>,
    errors: &mut Vec<KeyError>,
) {
    let valid = children(docs, norm, bed_kind);
    for (k, v) in table {
        let p = join(path, k);
        let np = join(norm, k);
        let loc = lookup(locations, &p);
        let Some((_, is_table, is_array)) = valid.iter().find(|(n, ..)| n == k) else {
            let loc = locations
                .get(&format!("{p}{KEY_MARK}"))
                .cloned()
                .unwrap_or(loc);
            let names: Vec<String> = valid.iter().map(|(n, ..)| n.clone()).collect();
            // Close in edit distance (a typo) or sharing a long prefix (a shortened name).
            let suggestion = names
                .iter()
                .filter(|n| {
                    strsim::levenshtein(n, k) <= 2.max(n.len() / 3)
                        || strsim::jaro_winkler(n, k) >= 0.85
                })
                .max_by(|a, b| strsim::jaro_winkler(a, k).total_cmp(&strsim::jaro_winkler(b, k)))
                .cloned()
                .or_else(|| other_kind_hint(norm, k, docs));
            errors.push((
                p.clone(),
                loc,
                SceneFileErrorKind::UnknownKey {
                    key: p,
                    suggestion,
                    section: norm.to_string(),
                    valid: names,
                },
            ));
            continue;
        };
        let bad = |reason: &str| {
            (
                p.clone(),
                loc.clone(),
                SceneFileErrorKind::BadValue {
                    key: p.clone(),
                    value: short(v),
                    reason: reason.to_string(),
                },
            )
        };
        match (is_table, is_array, v) {
            (true, false, Value::Table(t)) => {
                walk(t, &p, &np, docs, bed_kind, locations, errors);
            }
            (true, false, _) => errors.push(bad(&format!("`{k}` is a table: write [{np}]"))),
            (true, true, Value::Array(items)) => {
                for (i, item) in items.iter().enumerate() {
                    match item {
                        Value::Table(t) => walk(
                            t,
                            &format!("{p}[{i}]"),
                            &format!("{np}[]"),
                            docs,
                            bed_kind,
                            locations,
                            errors,
                        ),
                        _ => errors.push(bad(&format!(
                            "`{k}` is an array of tables: write [[{np}]] sections"
                        ))),
                    }
                }
            }
            (true, true, _) => errors.push(bad(&format!(
                "`{k}` is an array of tables: write [[{np}]] sections"
            ))),
            (false, _, Value::Table(_)) => {
                errors.push(bad(&format!("`{k}` is a value, not a table")))
            }
            (false, ..) => {}
        }
    }
}

/// For a `[bed]` key of the other kind: the hint that it belongs to it.
fn other_kind_hint(norm: &str, key: &str, docs: &[KeyDoc]) -> Option<String> {
    (norm == "bed")
        .then(|| docs.iter().find(|d| d.path == format!("bed.{key}")))
        .flatten()
        .and_then(|d| d.bed_kind)
        .map(|kind| format!("kind = \"{kind}\""))
}

fn short(v: &Value) -> String {
    let s = v.to_string();
    if s.chars().count() > 60 {
        format!("{}…", s.chars().take(60).collect::<String>())
    } else {
        s
    }
}

/// The default scene as a table.
fn default_table() -> Table {
    Table::try_from(Scene::thesis_default()).expect("the default scene serialises")
}

/// The default of blob `k`: the thesis blob with seed 2 + k (so two blobs left to their
/// defaults do not share a seed).
fn default_blob(k: usize) -> Table {
    let mut b: BlobSpec = Scene::thesis_default().blobs[0].clone();
    b.seed = 2 + k as u64;
    Table::try_from(b).expect("a blob serialises")
}

fn deep_merge(base: &mut Table, user: Table) {
    for (k, v) in user {
        match (base.get_mut(&k), v) {
            (Some(Value::Table(b)), Value::Table(u)) => deep_merge(b, u),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

/// The user's table merged onto the default scene's: tables key by key; `[bed]` onto the
/// defaults of its kind; each element of `blobs` and `particle_materials` onto the default
/// element.
fn merge_with_defaults(user: Table) -> Result<Table, (String, String)> {
    let mut out = default_table();
    for (k, v) in user {
        match (k.as_str(), v) {
            ("bed", Value::Table(b)) => {
                let kind = b.get("kind").and_then(Value::as_str).unwrap_or("powell");
                let mut base = match kind {
                    "file" => {
                        if !b.contains_key("path") {
                            return Err((
                                "bed.path".into(),
                                "a bed of kind = \"file\" reads its spheres from a data file: \
                                 give path = \"….data\""
                                    .into(),
                            ));
                        }
                        let mut t = Table::new();
                        t.insert("kind".into(), Value::String("file".into()));
                        t.insert("frozen_type".into(), Value::Integer(2));
                        t
                    }
                    _ => out
                        .get("bed")
                        .and_then(Value::as_table)
                        .cloned()
                        .unwrap_or_default(),
                };
                deep_merge(&mut base, b);
                out.insert(k, Value::Table(base));
            }
            ("blobs" | "particle_materials", Value::Array(items)) => {
                let merged = items
                    .into_iter()
                    .enumerate()
                    .map(|(i, item)| match item {
                        Value::Table(t) => {
                            let mut base = if k == "blobs" {
                                default_blob(i)
                            } else {
                                Table::try_from(tamis_core::Material::steel())
                                    .expect("a material serialises")
                            };
                            deep_merge(&mut base, t);
                            Value::Table(base)
                        }
                        other => other,
                    })
                    .collect();
                out.insert(k, Value::Array(merged));
            }
            (_, Value::Table(u)) => match out.get_mut(&k) {
                Some(Value::Table(b)) => deep_merge(b, u),
                _ => {
                    out.insert(k, Value::Table(u));
                }
            },
            (_, v) => {
                out.insert(k, v);
            }
        }
    }
    Ok(out)
}

/// Deserialises the merged table; on failure, the key whose value the error's span falls in
/// (found in the merged table rendered as TOML), that value and the reason.
fn deserialise(merged: &Table) -> Result<Scene, (Option<String>, String, String)> {
    let rendered = toml::to_string(merged).map_err(|e| (None, String::new(), e.to_string()))?;
    toml::from_str::<Scene>(&rendered).map_err(|e| {
        let reason = e.message().trim().to_string();
        let found = e.span().and_then(|span| {
            let t = DeTable::parse(&rendered).ok()?;
            let mut best = None;
            find_span(t.get_ref(), "", &span, &mut best);
            best
        });
        match found {
            Some((key, value)) => (Some(key), value, reason),
            None => (None, String::new(), reason),
        }
    })
}

/// The deepest key whose (key or value) span contains `span`: (path, value text).
fn find_span(
    table: &DeTable<'_>,
    prefix: &str,
    span: &std::ops::Range<usize>,
    best: &mut Option<(String, String)>,
) {
    for (k, v) in table {
        let path = join(prefix, k.get_ref());
        let vs = v.span();
        let inside = |s: &std::ops::Range<usize>| {
            s.start <= span.start && span.end <= s.end.max(s.start + 1)
        };
        match v.get_ref() {
            DeValue::Table(t) => {
                if inside(&k.span()) || inside(&vs) {
                    *best = Some((path.clone(), String::from("a table")));
                }
                find_span(t, &path, span, best);
            }
            DeValue::Array(a) if a.iter().any(|x| x.get_ref().is_table()) => {
                for (i, item) in a.iter().enumerate() {
                    let p = format!("{path}[{i}]");
                    if let DeValue::Table(t) = item.get_ref() {
                        if inside(&item.span()) {
                            *best = Some((p.clone(), String::from("a table")));
                        }
                        find_span(t, &p, span, best);
                    }
                }
            }
            other => {
                if inside(&vs) || inside(&k.span()) {
                    let text = match other {
                        DeValue::String(s) => format!("{s:?}"),
                        DeValue::Integer(i) => i.to_string(),
                        DeValue::Float(f) => f.to_string(),
                        DeValue::Boolean(b) => b.to_string(),
                        _ => String::from("…"),
                    };
                    *best = Some((path, text));
                }
            }
        }
    }
}
