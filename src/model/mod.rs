//! Model files: TOML schema ([`schema`]), validation and assembly ([`validate`]), and
//! the models embedded in the binary (the defaults of every study).

pub mod compose;
pub mod flexible_frame;
pub mod schema;
pub mod train;
pub mod validate;

use std::path::Path;

use crate::error::{InputError, InputErrors};
use crate::system::System;

pub use schema::ModelFile;

/// A parsed, validated model: where it came from, its schema data and its assembled system.
#[derive(Debug, Clone)]
pub struct Model {
    /// File path, or `<embedded:NAME>` for built-in models.
    pub source: String,
    /// The file's raw text (kept for the report: which parameters produced a figure).
    pub text: String,
    /// The models it extends, root first: (name, text).
    pub extends: Vec<(String, String)>,
    /// The axle-box test, when the model was loaded through an axle-box study file
    /// ([`load_study`], [`embedded_study`]); vehicle files never hold one.
    pub axlebox_test: Option<schema::AxleboxTestSpec>,
    /// Parsed data.
    pub spec: ModelFile,
    /// The assembled system.
    pub system: System,
}

/// Built-in study files: (name, TOML text). A study names a vehicle and describes a test.
pub const EMBEDDED_STUDIES: &[(&str, &str)] = &[
    (
        "axlebox_detailed",
        include_str!("../../studies/axlebox_detailed.toml"),
    ),
    (
        "axlebox_equivalent",
        include_str!("../../studies/axlebox_equivalent.toml"),
    ),
];

/// Built-in model files: (name, TOML text).
pub const EMBEDDED: &[(&str, &str)] = &[
    (
        "axlebox_detailed",
        include_str!("../../models/axlebox_detailed.toml"),
    ),
    (
        "axlebox_equivalent",
        include_str!("../../models/axlebox_equivalent.toml"),
    ),
    ("y25_axlebox", include_str!("../../models/y25_axlebox.toml")),
    ("y25_tare", include_str!("../../models/y25_tare.toml")),
    ("y25_laden", include_str!("../../models/y25_laden.toml")),
    (
        "y25_tare_eq15",
        include_str!("../../models/y25_tare_eq15.toml"),
    ),
    (
        "y25_laden_eq15",
        include_str!("../../models/y25_laden_eq15.toml"),
    ),
    (
        "y25_tare_flex",
        include_str!("../../models/y25_tare_flex.toml"),
    ),
    (
        "y25_laden_flex",
        include_str!("../../models/y25_laden_flex.toml"),
    ),
    ("cooperrider", include_str!("../../models/cooperrider.toml")),
];

/// Parse and validate a model from TOML text; `source` names it in errors (and, for a
/// model that `extends` another, is the path its reference is resolved against).
pub fn parse(text: &str, source: &str) -> Result<Model, InputErrors> {
    let src = compose::Source::from_display(source);
    parse_source(text, &src)
}

fn parse_source(text: &str, src: &compose::Source) -> Result<Model, InputErrors> {
    let source = src.display();
    let source = source.as_str();
    if compose::parse_table(text, source)?.contains_key("extends") {
        return parse_composed(text, src);
    }
    let spec: ModelFile = crate::error::parse_toml(text, source)?;
    let system = validate::assemble(&spec, source)?;
    Ok(Model {
        source: source.to_string(),
        text: text.to_string(),
        extends: Vec::new(),
        axlebox_test: None,
        spec,
        system,
    })
}

/// A model that extends another: merge, then deserialise and validate the merged
/// document, every error relocated to the file and line its value came from.
fn parse_composed(text: &str, src: &compose::Source) -> Result<Model, InputErrors> {
    let c = compose::compose_text(src, Some(text))?;
    let source = src.display();
    let relocate = |mut errs: InputErrors| {
        for e in &mut errs.0 {
            c.origins.relocate(e);
        }
        errs
    };
    let value = toml::Value::Table(c.table.clone());
    let spec: ModelFile = serde_path_to_error::deserialize(value).map_err(|e| {
        let path = e.path().to_string();
        let field = if path == "." { String::new() } else { path };
        relocate(InputErrors(vec![InputError::new(
            &source,
            field,
            e.inner().to_string(),
        )]))
    })?;
    let system = validate::assemble(&spec, &source).map_err(relocate)?;
    let mut files = c.files;
    files.pop(); // the model's own file
    Ok(Model {
        source,
        text: text.to_string(),
        extends: files,
        axlebox_test: None,
        spec,
        system,
    })
}

/// A model from a document already merged (every `extends` resolved, e.g. a composed
/// model with a sweep point's edits): deserialised and validated, errors naming `source`.
pub fn from_table(table: toml::Table, source: &str) -> Result<Model, InputErrors> {
    let value = toml::Value::Table(table.clone());
    let spec: ModelFile = serde_path_to_error::deserialize(value).map_err(|e| {
        let path = e.path().to_string();
        let field = if path == "." { String::new() } else { path };
        InputErrors(vec![InputError::new(
            source,
            field,
            e.inner().message().trim().to_string(),
        )])
    })?;
    let system = validate::assemble(&spec, source)?;
    Ok(Model {
        source: source.to_string(),
        text: toml::to_string(&table).unwrap_or_default(),
        extends: Vec::new(),
        axlebox_test: None,
        spec,
        system,
    })
}

/// Load a model from a file.
pub fn load(path: &Path) -> Result<Model, InputErrors> {
    let source = path.display().to_string();
    let text = crate::error::read_text_file(path, &source).map_err(|e| InputErrors(vec![e]))?;
    parse(&text, &source)
}

/// Load a built-in model by name.
pub fn embedded(name: &str) -> Result<Model, InputErrors> {
    let (_, text) = EMBEDDED.iter().find(|(n, _)| *n == name).ok_or_else(|| {
        InputErrors(vec![InputError::new(
            format!("<embedded:{name}>"),
            "",
            "no such built-in model",
        )])
    })?;
    parse(text, &format!("<embedded:{name}>"))
}

/// Parse an axle-box study (TOML text from `source`): load its vehicle, check the test
/// against it, and return the model with the test attached.
pub fn parse_study(text: &str, source: &compose::Source) -> Result<Model, InputErrors> {
    let name = source.display();
    let study: schema::AxleboxStudyFile = crate::error::parse_toml(text, &name)?;
    let vehicle = study_vehicle(source, &study.vehicle)?;
    let vtext = vehicle.read().map_err(|e| {
        InputErrors(
            e.0.into_iter()
                .map(|v| InputError::new(&name, "vehicle", format!("{}: {}", v.file, v.reason)))
                .collect(),
        )
    })?;
    let mut model = parse_source(&vtext, &vehicle)?;
    validate::axlebox_test(&model.spec, &study.axlebox_test, &name)?;
    model.axlebox_test = Some(study.axlebox_test);
    Ok(model)
}

/// The vehicle a study names: a file next to the study, else an embedded vehicle of that
/// name. A reference that resolves to the study file itself (`studies/X.toml` naming
/// `X.toml`, the project's layout with vehicles in `models/`) is the embedded vehicle
/// when there is one, and an error otherwise.
fn study_vehicle(
    source: &compose::Source,
    reference: &str,
) -> Result<compose::Source, InputErrors> {
    let vehicle = source.resolve(reference);
    let same = |a: &Path, b: &Path| match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => a == b,
    };
    match (&vehicle, source) {
        (compose::Source::File(v), compose::Source::File(s)) if same(v, s) => {
            let stem = reference.strip_suffix(".toml").unwrap_or(reference);
            let stem = Path::new(stem)
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            if EMBEDDED.iter().any(|(n, _)| *n == stem) {
                Ok(compose::Source::Embedded(stem))
            } else {
                Err(InputErrors(vec![InputError::new(
                    source.display(),
                    "vehicle",
                    format!(
                        "`{reference}` is this study file itself, and no built-in vehicle has that name: name the vehicle file"
                    ),
                )]))
            }
        }
        _ => Ok(vehicle),
    }
}

/// Load an axle-box study file.
pub fn load_study(path: &Path) -> Result<Model, InputErrors> {
    let source = compose::Source::File(path.to_path_buf());
    let text =
        crate::error::read_text_file(path, &source.display()).map_err(|e| InputErrors(vec![e]))?;
    parse_study(&text, &source)
}

/// Load a built-in axle-box study by name (`axlebox_detailed`, `axlebox_equivalent`).
pub fn embedded_study(name: &str) -> Result<Model, InputErrors> {
    let (_, text) = EMBEDDED_STUDIES
        .iter()
        .find(|(n, _)| *n == name)
        .ok_or_else(|| {
            InputErrors(vec![InputError::new(
                format!("<embedded:studies/{name}>"),
                "",
                "no such built-in study",
            )])
        })?;
    parse_study(text, &compose::Source::Embedded(name.to_string()))
}
