//! Mitsuba 3 (and 0.6) XML scenes: translated into glint's TOML scene text and loaded with
//! the TOML loader; `serialized`, `ply` and face-normal meshes go to it as
//! [`ExtraMesh`]es. Every mapping, approximation and ignored construct is recorded in an
//! [`ImportReport`]. Errors are [`SceneError`]s at the XML element or attribute
//! (`file:line:col: element: message`); errors the loader finds in the translation are
//! moved back to the XML element that produced the TOML table. The mapping is documented in
//! docs/scene-format.md ("Mitsuba 3 XML").

pub use super::Imported;
use super::{toml_number as tn, toml_string as ts, toml_vec as tv, ImportReport, ReportEntry, ReportKind};
use crate::film::srgb_to_linear;
use crate::scene::load::{load_str_with_extras, ExtraMesh};
use crate::scene::obj::load_obj;
use crate::scene::shapes::{tri_cross, Geometry};
use crate::scene::SceneError;
use glam::{DMat3, DMat4, DQuat, DVec3, Vec3};
use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};

type R<T> = Result<T, SceneError>;

/// Import the Mitsuba XML scene at `path`; `defines` are `-D name=value` overrides of its
/// `<default>`s.
pub fn import(path: &Path, defines: &[(String, String)]) -> R<Imported> {
    let text = std::fs::read_to_string(path).map_err(|e| SceneError {
        file: path.to_path_buf(),
        line: 1,
        column: 1,
        field: "scene".into(),
        message: format!("cannot read scene file: {e}"),
    })?;
    import_str(&text, path, defines)
}

/// Import Mitsuba XML `text`; `path` names it in errors and resolves relative file names.
pub fn import_str(text: &str, path: &Path, defines: &[(String, String)]) -> R<Imported> {
    let mut cx = Ctx {
        files: vec![path.to_path_buf()],
        main_dir: path.parent().unwrap_or(Path::new("")).to_path_buf(),
        env: defines.iter().cloned().collect(),
        old: false,
        report: Vec::new(),
        ids: HashMap::new(),
        used_ids: HashSet::new(),
        out: Out::default(),
        materials: Vec::new(),
        bsdf_names: HashMap::new(),
        meshes: Vec::new(),
        env_to_world: None,
        n_shapes: 0,
        camera_origin: None,
        used_materials: HashSet::new(),
        images: Vec::new(),
    };
    let root = cx.parse(text, 0, None)?;
    cx.scene(root)
}

// ---- the parsed XML ------------------------------------------------------------------------

#[derive(Clone, Debug)]
struct Attr {
    name: String,
    value: String,
    line: usize,
    col: usize,
}

#[derive(Clone, Debug)]
struct Elem {
    tag: String,
    attrs: Vec<Attr>,
    children: Vec<Elem>,
    file: usize,
    line: usize,
    col: usize,
}

impl Elem {
    fn attr(&self, name: &str) -> Option<&Attr> {
        self.attrs.iter().find(|a| a.name == name)
    }
    /// `tag(type)` or `tag`.
    fn label(&self) -> String {
        match self.attr("type") {
            Some(t) => format!("{}({})", self.tag, t.value),
            None => self.tag.clone(),
        }
    }
    fn prop_name(&self) -> Option<&str> {
        self.attr("name").map(|a| a.value.as_str())
    }
}

const PROPERTY_TAGS: &[&str] = &[
    "float",
    "integer",
    "boolean",
    "string",
    "rgb",
    "srgb",
    "spectrum",
    "blackbody",
    "vector",
    "point",
    "transform",
];

/// `fooBar` → `foo_bar` (Mitsuba < 2 property names).
fn snake(s: &str) -> String {
    let c: Vec<char> = s.chars().collect();
    let mut out = String::new();
    for (i, &ch) in c.iter().enumerate() {
        if ch.is_ascii_uppercase() && i > 0 && (c[i - 1].is_ascii_lowercase() || c[i - 1].is_ascii_digit()) {
            out.push('_');
        }
        out.push(ch.to_ascii_lowercase());
    }
    out
}

fn nums(s: &str) -> Option<Vec<f64>> {
    s.split(|c: char| c == ',' || c.is_whitespace())
        .filter(|w| !w.is_empty())
        .map(|w| w.parse::<f64>().ok().filter(|x| x.is_finite()))
        .collect()
}

fn tlist(v: &[f64]) -> String {
    format!("[{}]", v.iter().map(|x| tn(*x)).collect::<Vec<_>>().join(", "))
}

/// A Mitsuba spectrum value.
#[derive(Clone, Debug, PartialEq)]
enum Spec {
    Const(f64),
    Rgb([f64; 3]),
    Table(Vec<f64>, Vec<f64>),
    /// Temperature (K) and scale.
    Blackbody(f64, f64),
}

impl Spec {
    fn toml(&self) -> String {
        match self {
            Spec::Const(c) => tn(*c),
            Spec::Rgb(c) => format!("{{ rgb = [{}, {}, {}] }}", tn(c[0]), tn(c[1]), tn(c[2])),
            Spec::Table(nm, v) => format!("{{ nm = {}, values = {} }}", tlist(nm), tlist(v)),
            Spec::Blackbody(t, _) => format!("{{ blackbody = {} }}", tn(*t)),
        }
    }
    fn mean(&self) -> f64 {
        match self {
            Spec::Const(c) => *c,
            Spec::Rgb(c) => (c[0] + c[1] + c[2]) / 3.0,
            Spec::Table(_, v) => v.iter().sum::<f64>() / v.len().max(1) as f64,
            Spec::Blackbody(_, s) => *s,
        }
    }
    /// As an emission or light: (spectrum TOML, scale).
    fn light(&self) -> (String, f64) {
        match self {
            Spec::Const(c) => ("1.0".into(), *c),
            Spec::Blackbody(t, s) => (format!("{{ blackbody = {} }}", tn(*t)), *s),
            other => (other.toml(), 1.0),
        }
    }
    /// Clamped into [0, 1] (reflectances); whether anything changed.
    fn clamp01(&mut self) -> bool {
        let mut changed = false;
        let mut c = |x: &mut f64| {
            if !(0.0..=1.0).contains(x) {
                *x = x.clamp(0.0, 1.0);
                changed = true;
            }
        };
        match self {
            Spec::Const(x) => c(x),
            Spec::Rgb(v) => v.iter_mut().for_each(c),
            Spec::Table(_, v) => v.iter_mut().for_each(c),
            Spec::Blackbody(..) => {}
        }
        changed
    }
}

// ---- the TOML being written ----------------------------------------------------------------

/// Where a TOML table came from.
#[derive(Clone)]
struct Origin {
    toml_line: usize,
    file: usize,
    line: usize,
    col: usize,
    label: String,
}

#[derive(Default)]
struct Out {
    camera: String,
    render: String,
    tables: Vec<(String, String, Origin)>,
}

// ---- the importer --------------------------------------------------------------------------

struct Ctx {
    files: Vec<PathBuf>,
    main_dir: PathBuf,
    env: HashMap<String, String>,
    /// Version < 2: camelCase property names.
    old: bool,
    report: Vec<ReportEntry>,
    ids: HashMap<String, Elem>,
    used_ids: HashSet<String>,
    out: Out,
    /// (glint material name, TOML body lines, origin)
    materials: Vec<(String, Vec<String>, Origin)>,
    /// bsdf key (id or position) → material index
    bsdf_names: HashMap<String, usize>,
    meshes: Vec<ExtraMesh>,
    /// The envmap's to_world linear part, for resampling after loading.
    env_to_world: Option<(DMat3, usize, usize, usize)>,
    n_shapes: usize,
    camera_origin: Option<Origin>,
    /// Materials some shape uses (only these are written).
    used_materials: HashSet<usize>,
    /// Textures baked here (checkerboards), named by `albedo_texture = { embedded = NAME }`.
    images: Vec<(String, crate::scene::UvTexture)>,
}

/// A `bitmap` texture's file (Ctx::bitmap), with the element and attribute that named it.
struct Bitmap {
    name: String,
    path: PathBuf,
    raw: bool,
    png: bool,
    elem: Elem,
    attr: Attr,
}

/// A plugin element being read: which of its children were consumed.
struct P<'a> {
    e: &'a Elem,
    label: String,
    used: Vec<bool>,
}

impl<'a> P<'a> {
    fn new(e: &'a Elem) -> P<'a> {
        P {
            e,
            label: e.label(),
            used: vec![false; e.children.len()],
        }
    }
    fn field(&self, name: &str) -> String {
        format!("{}.{name}", self.label)
    }
}

const SHAPES: &str = "obj, ply, serialized, rectangle, cube, sphere, disk, cylinder";
const BSDFS: &str = "diffuse, dielectric, thindielectric, roughdielectric, conductor, roughconductor, plastic, roughplastic, polarizer, retarder, twosided, bumpmap, normalmap, mask";

/// Marks a polarizing sheet's body line that holds its axis angle in the shape's (u, v) frame
/// (radians, from u toward v); each shape replaces it with the world `axis` (`Ctx::sheet_on`).
const SHEET_ANGLE: &str = "\u{0}sheet_angle=";
const EMITTERS: &str = "area, directional, constant, envmap, sunsky, point, spot";

/// Mitsuba's `sunsky` radiance is physical (W m⁻² sr⁻¹ nm⁻¹) and its film's Y is
/// ∫ L ȳ dλ / ∫ ȳ dλ (∫ ȳ dλ = 106.857 nm); glint's Preetham sky is in kcd/m² (sun: klux) times
/// `scale`, and 1 cd/m² = ∫ L ȳ dλ · 683 lm/W. So Mitsuba's Y of 1 kcd/m² is
/// 1000 / (683 · 106.857) = 0.013702: glint's `scale` for Mitsuba's sky_scale = 1.
const MITSUBA_SUNSKY_SCALE: f64 = 1000.0 / (683.0 * 106.857);

impl Ctx {
    fn file(&self, i: usize) -> PathBuf {
        self.files.get(i).cloned().unwrap_or_default()
    }

    fn err(&self, e: &Elem, field: impl Into<String>, msg: impl Into<String>) -> SceneError {
        SceneError {
            file: self.file(e.file),
            line: e.line,
            column: e.col,
            field: field.into(),
            message: msg.into(),
        }
    }

    fn err_attr(&self, e: &Elem, a: &Attr, field: impl Into<String>, msg: impl Into<String>) -> SceneError {
        SceneError {
            file: self.file(e.file),
            line: a.line,
            column: a.col,
            field: field.into(),
            message: msg.into(),
        }
    }

    fn note(&mut self, e: &Elem, kind: ReportKind, element: impl Into<String>, text: impl Into<String>) {
        self.report.push(ReportEntry {
            file: self.file(e.file),
            line: e.line,
            column: e.col,
            kind,
            element: element.into(),
            text: text.into(),
        });
    }

    fn origin(&self, e: &Elem) -> Origin {
        Origin {
            toml_line: 0,
            file: e.file,
            line: e.line,
            col: e.col,
            label: e.label(),
        }
    }

    // ---- parsing, includes, defaults -----------------------------------------------------

    /// Parse `text` (file index `file`) into an owned tree; `at` is the including element.
    fn parse(&mut self, text: &str, file: usize, at: Option<&Elem>) -> R<Elem> {
        let doc = roxmltree::Document::parse(text).map_err(|e| {
            let p = e.pos();
            SceneError {
                file: self.file(file),
                line: p.row as usize,
                column: p.col as usize,
                field: "xml".into(),
                message: format!("XML syntax error: {e}"),
            }
        })?;
        let root = doc.root_element();
        if root.tag_name().name() != "scene" {
            let p = doc.text_pos_at(root.range().start);
            return Err(SceneError {
                file: self.file(file),
                line: p.row as usize,
                column: p.col as usize,
                field: root.tag_name().name().to_string(),
                message: "the root element must be <scene version=\"...\">".into(),
            });
        }
        fn conv(doc: &roxmltree::Document, n: roxmltree::Node, file: usize) -> Elem {
            let p = doc.text_pos_at(n.range().start);
            Elem {
                tag: n.tag_name().name().to_string(),
                attrs: n
                    .attributes()
                    .map(|a| {
                        let q = doc.text_pos_at(a.range().start);
                        Attr {
                            name: a.name().to_string(),
                            value: a.value().to_string(),
                            line: q.row as usize,
                            col: q.col as usize,
                        }
                    })
                    .collect(),
                children: n
                    .children()
                    .filter(|c| c.is_element())
                    .map(|c| conv(doc, c, file))
                    .collect(),
                file,
                line: p.row as usize,
                col: p.col as usize,
            }
        }
        let e = conv(&doc, root, file);
        if at.is_none() {
            let Some(v) = e.attr("version") else {
                return Err(self.err(
                    &e,
                    "scene.version",
                    "<scene> needs a version attribute, e.g. version=\"3.0.0\"",
                ));
            };
            let major = v.value.split('.').next().and_then(|m| m.trim().parse::<u32>().ok());
            match major {
                Some(m @ 0..=3) => self.old = m < 2,
                _ => {
                    return Err(self.err_attr(
                        &e,
                        v,
                        "scene.version",
                        format!("unsupported version `{}` (expected 0.x, 2.x or 3.x)", v.value),
                    ))
                }
            }
        }
        Ok(e)
    }

    /// Replace `$name` in `s` by the defines / defaults.
    fn subst(&self, e: &Elem, a: &Attr, field: &str) -> R<String> {
        let s = &a.value;
        if !s.contains('$') {
            return Ok(s.clone());
        }
        let mut out = String::new();
        let mut rest = s.as_str();
        while let Some(i) = rest.find('$') {
            out.push_str(&rest[..i]);
            let after = &rest[i + 1..];
            let n = after
                .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
                .unwrap_or(after.len());
            let name = &after[..n];
            if name.is_empty() {
                out.push('$');
            } else {
                match self.env.get(name) {
                    Some(v) => out.push_str(v),
                    None => {
                        return Err(self.err_attr(
                            e,
                            a,
                            field,
                            format!("unknown parameter `${name}` (define it with <default name=\"{name}\" value=\"...\"/> or -D {name}=...)"),
                        ))
                    }
                }
            }
            rest = &after[n..];
        }
        out.push_str(rest);
        Ok(out)
    }

    /// Attribute `name` of `e` after substitution.
    fn attr(&self, e: &Elem, name: &str, field: &str) -> R<Option<(String, Attr)>> {
        match e.attr(name) {
            Some(a) => Ok(Some((self.subst(e, a, field)?, a.clone()))),
            None => Ok(None),
        }
    }

    fn need_attr(&self, e: &Elem, name: &str, field: &str) -> R<(String, Attr)> {
        self.attr(e, name, field)?
            .ok_or_else(|| self.err(e, field, format!("<{}> needs a `{name}` attribute", e.tag)))
    }

    /// Resolve a file name: relative to the element's file, then to the main scene's folder.
    fn resolve(&self, e: &Elem, a: &Attr, name: &str, field: &str, what: &str) -> R<PathBuf> {
        let own = self.file(e.file).parent().unwrap_or(Path::new("")).join(name);
        let main = self.main_dir.join(name);
        for p in [&own, &main] {
            if p.is_file() {
                return Ok(p.clone());
            }
        }
        Err(self.err_attr(e, a, field, format!("{what} {} not found", main.display())))
    }

    /// The path to write in the TOML (relative to the main scene file's folder or absolute).
    fn toml_path(&self, p: &Path) -> String {
        if let Ok(r) = p.strip_prefix(&self.main_dir) {
            return r.to_string_lossy().into_owned();
        }
        std::fs::canonicalize(p)
            .unwrap_or_else(|_| p.to_path_buf())
            .to_string_lossy()
            .into_owned()
    }

    /// The top-level children of `root` with includes spliced and defaults applied.
    fn expand(&mut self, root: Elem, depth: usize, out: &mut Vec<Elem>) -> R<()> {
        for c in root.children {
            match c.tag.as_str() {
                "default" => {
                    let (n, _) = self.need_attr(&c, "name", "default.name")?;
                    let (v, _) = self.need_attr(&c, "value", "default.value")?;
                    self.env.entry(n).or_insert(v);
                }
                "include" => {
                    let (name, a) = self.need_attr(&c, "filename", "include.filename")?;
                    if depth >= 16 {
                        return Err(self.err(&c, "include", "includes nested more than 16 deep (a cycle?)"));
                    }
                    let path = self.resolve(&c, &a, &name, "include.filename", "included file")?;
                    let text = std::fs::read_to_string(&path).map_err(|e| {
                        self.err_attr(
                            &c,
                            &a,
                            "include.filename",
                            format!("cannot read {}: {e}", path.display()),
                        )
                    })?;
                    self.files.push(path);
                    let idx = self.files.len() - 1;
                    let sub = self.parse(&text, idx, Some(&c))?;
                    self.note(&c, ReportKind::Mapped, "include", format!("{name} spliced in"));
                    self.expand(sub, depth + 1, out)?;
                }
                _ => out.push(c),
            }
        }
        Ok(())
    }

    fn register_ids(&mut self, e: &Elem) -> R<()> {
        if e.tag != "ref" {
            if let Some(a) = e.attr("id") {
                let id = self.subst(e, a, &format!("{}.id", e.tag))?;
                if let Some(prev) = self.ids.get(&id) {
                    let where_ = format!("{}:{}", self.file(prev.file).display(), prev.line);
                    return Err(self.err_attr(
                        e,
                        a,
                        format!("{}.id", e.tag),
                        format!("duplicate id `{id}` (first at {where_})"),
                    ));
                }
                self.ids.insert(id, e.clone());
            }
        }
        for c in &e.children {
            self.register_ids(c)?;
        }
        Ok(())
    }

    /// The element `<ref id>` names.
    fn deref(&mut self, r: &Elem) -> R<Elem> {
        let (id, a) = self.need_attr(r, "id", "ref.id")?;
        self.used_ids.insert(id.clone());
        match self.ids.get(&id) {
            Some(e) => Ok(e.clone()),
            None => Err(self.err_attr(r, &a, "ref.id", format!("no element has id `{id}`"))),
        }
    }

    // ---- properties ----------------------------------------------------------------------

    /// The child property `name` (marked used).
    fn prop<'a>(&self, p: &mut P<'a>, name: &str) -> Option<&'a Elem> {
        let e = p.e;
        for (i, c) in e.children.iter().enumerate() {
            let n = c.prop_name().map(|n| if self.old { snake(n) } else { n.to_string() });
            if n.as_deref() == Some(name) {
                p.used[i] = true;
                return Some(c);
            }
        }
        None
    }

    /// The first nested plugin element with `tag` (or a `<ref>` to one), marked used.
    fn child(&mut self, p: &mut P, tag: &str) -> R<Option<Elem>> {
        let e = p.e;
        for (i, c) in e.children.iter().enumerate() {
            if p.used[i] {
                continue;
            }
            if c.tag == tag {
                p.used[i] = true;
                return Ok(Some(c.clone()));
            }
            if c.tag == "ref" && (c.prop_name().is_none() || c.prop_name() == Some(tag)) {
                let t = self.deref(c)?;
                if t.tag == tag {
                    p.used[i] = true;
                    return Ok(Some(t));
                }
            }
        }
        Ok(None)
    }

    fn value_of(&self, c: &Elem, field: &str) -> R<(String, Attr)> {
        self.need_attr(c, "value", field)
    }

    fn float(&self, p: &mut P, name: &str) -> R<Option<f64>> {
        let field = p.field(name);
        let Some(c) = self.prop(p, name) else { return Ok(None) };
        if c.tag != "float" && c.tag != "integer" {
            return Err(self.err(c, &field, format!("`{name}` must be a <float>, found <{}>", c.tag)));
        }
        let (v, a) = self.value_of(c, &field)?;
        match v.trim().parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(Some(x)),
            _ => Err(self.err_attr(c, &a, &field, format!("`{v}` is not a finite number"))),
        }
    }

    fn int(&self, p: &mut P, name: &str) -> R<Option<i64>> {
        let field = p.field(name);
        let Some(c) = self.prop(p, name) else { return Ok(None) };
        if c.tag != "integer" {
            return Err(self.err(c, &field, format!("`{name}` must be an <integer>, found <{}>", c.tag)));
        }
        let (v, a) = self.value_of(c, &field)?;
        v.trim()
            .parse::<i64>()
            .map(Some)
            .map_err(|_| self.err_attr(c, &a, &field, format!("`{v}` is not an integer")))
    }

    fn boolean(&self, p: &mut P, name: &str) -> R<Option<bool>> {
        let field = p.field(name);
        let Some(c) = self.prop(p, name) else { return Ok(None) };
        if c.tag != "boolean" {
            return Err(self.err(c, &field, format!("`{name}` must be a <boolean>, found <{}>", c.tag)));
        }
        let (v, a) = self.value_of(c, &field)?;
        match v.trim() {
            "true" | "1" => Ok(Some(true)),
            "false" | "0" => Ok(Some(false)),
            _ => Err(self.err_attr(c, &a, &field, format!("`{v}` is not true or false"))),
        }
    }

    fn string(&self, p: &mut P, name: &str) -> R<Option<(String, Elem, Attr)>> {
        let field = p.field(name);
        let Some(c) = self.prop(p, name) else { return Ok(None) };
        if c.tag != "string" {
            return Err(self.err(c, &field, format!("`{name}` must be a <string>, found <{}>", c.tag)));
        }
        let (v, a) = self.value_of(c, &field)?;
        Ok(Some((v, c.clone(), a)))
    }

    /// A `<vector>` / `<point>`: x, y, z attributes or value="x, y, z".
    fn vector(&self, p: &mut P, name: &str) -> R<Option<DVec3>> {
        let field = p.field(name);
        let Some(c) = self.prop(p, name) else { return Ok(None) };
        if c.tag != "vector" && c.tag != "point" {
            return Err(self.err(
                c,
                &field,
                format!("`{name}` must be a <vector> or <point>, found <{}>", c.tag),
            ));
        }
        self.xyz(c, &field, 0.0).map(Some)
    }

    fn xyz(&self, c: &Elem, field: &str, default: f64) -> R<DVec3> {
        if let Some((v, a)) = self.attr(c, "value", field)? {
            return match nums(&v).as_deref() {
                Some([x]) => Ok(DVec3::splat(*x)),
                Some([x, y, z]) => Ok(DVec3::new(*x, *y, *z)),
                _ => Err(self.err_attr(c, &a, field, format!("`{v}`: expected 1 or 3 numbers"))),
            };
        }
        let mut v = [default; 3];
        for (k, n) in ["x", "y", "z"].iter().enumerate() {
            if let Some((s, a)) = self.attr(c, n, field)? {
                v[k] = match s.trim().parse::<f64>() {
                    Ok(x) if x.is_finite() => x,
                    _ => return Err(self.err_attr(c, &a, field, format!("`{n}` = `{s}` is not a finite number"))),
                };
            }
        }
        Ok(DVec3::from_array(v))
    }

    fn point3(&self, c: &Elem, name: &str, field: &str) -> R<Option<DVec3>> {
        let Some((v, a)) = self.attr(c, name, field)? else {
            return Ok(None);
        };
        match nums(&v).as_deref() {
            Some([x, y, z]) => Ok(Some(DVec3::new(*x, *y, *z))),
            _ => Err(self.err_attr(c, &a, field, format!("`{name}` = `{v}`: expected 3 numbers"))),
        }
    }

    /// A `<transform>`: its operations composed in order (each applied after the previous).
    fn transform(&self, p: &mut P, name: &str) -> R<Option<DMat4>> {
        let field = p.field(name);
        let Some(t) = self.prop(p, name) else { return Ok(None) };
        if t.tag != "transform" {
            return Err(self.err(t, &field, format!("`{name}` must be a <transform>, found <{}>", t.tag)));
        }
        let mut m = DMat4::IDENTITY;
        for op in &t.children {
            let f = format!("{field}.{}", op.tag);
            let step = match op.tag.as_str() {
                "translate" => DMat4::from_translation(self.xyz(op, &f, 0.0)?),
                "scale" => {
                    let s = self.xyz(op, &f, 1.0)?;
                    DMat4::from_scale(s)
                }
                "rotate" => {
                    let axis = self.xyz(op, &f, 0.0)?;
                    let (ang, a) = self.need_attr(op, "angle", &f)?;
                    let deg: f64 = ang
                        .trim()
                        .parse()
                        .ok()
                        .filter(|x: &f64| x.is_finite())
                        .ok_or_else(|| self.err_attr(op, &a, &f, format!("angle `{ang}` is not a number")))?;
                    let n = axis.normalize_or_zero();
                    if n == DVec3::ZERO {
                        return Err(self.err(op, &f, "rotation axis is zero"));
                    }
                    DMat4::from_axis_angle(n, deg.to_radians())
                }
                "matrix" => {
                    let (v, a) = self.need_attr(op, "value", &f)?;
                    match nums(&v) {
                        Some(x) if x.len() == 16 => {
                            DMat4::from_cols_array(&std::array::from_fn(|i| x[(i % 4) * 4 + i / 4]))
                        }
                        Some(x) if x.len() == 9 => {
                            DMat4::from_mat3(DMat3::from_cols_array(&std::array::from_fn(|i| x[(i % 3) * 3 + i / 3])))
                        }
                        _ => {
                            return Err(self.err_attr(
                                op,
                                &a,
                                &f,
                                "a matrix needs 16 (4x4) or 9 (3x3) numbers, row-major",
                            ))
                        }
                    }
                }
                "lookat" | "lookAt" => {
                    let origin = self.point3(op, "origin", &f)?.unwrap_or(DVec3::ZERO);
                    let target = self.point3(op, "target", &f)?.unwrap_or(DVec3::Z);
                    let dir = (target - origin).normalize_or_zero();
                    if dir == DVec3::ZERO {
                        return Err(self.err(op, &f, "lookat origin equals target"));
                    }
                    let up = match self.point3(op, "up", &f)? {
                        Some(u) => u,
                        None => dir.any_orthonormal_vector(),
                    };
                    let left = up.cross(dir).normalize_or_zero();
                    if left == DVec3::ZERO {
                        return Err(self.err(op, &f, "lookat up is parallel to the view direction"));
                    }
                    let new_up = dir.cross(left);
                    DMat4::from_cols(
                        left.extend(0.0),
                        new_up.extend(0.0),
                        dir.extend(0.0),
                        origin.extend(1.0),
                    )
                }
                other => {
                    return Err(self.err(
                        op,
                        &f,
                        format!(
                            "unknown transform operation <{other}> (expected translate, rotate, scale, matrix, lookat)"
                        ),
                    ))
                }
            };
            m = step * m;
        }
        if !m.is_finite() {
            return Err(self.err(t, &field, "the transform is not finite"));
        }
        Ok(Some(m))
    }

    /// A spectrum-valued property (rgb, spectrum, float, blackbody, or a texture's mean).
    fn spectrum(&mut self, p: &mut P, name: &str) -> R<Option<Spec>> {
        let field = p.field(name);
        let Some(c) = self.prop(p, name) else { return Ok(None) };
        let c = c.clone();
        self.spectrum_elem(&c, &field).map(Some)
    }

    /// Reports that RGB at `e` becomes a spectrum by glint's uplift, not Mitsuba's.
    fn note_uplift(&mut self, e: &Elem, field: &str, what: &str) {
        self.note(
            e,
            ReportKind::Approximated,
            field,
            format!(
                "{what} → spectra by glint's Smits 1999 uplift (Mitsuba: Jakob–Hanika 2019): the same colour, other spectra, \
                 so renders can differ where light is coloured or passes several selective bounces (measured: 1–2 %, \
                 up to 14 % through a plastic coat; docs/scene-format.md)"
            ),
        );
    }

    fn spectrum_elem(&mut self, c: &Elem, field: &str) -> R<Spec> {
        match c.tag.as_str() {
            "float" | "integer" => {
                let (v, a) = self.value_of(c, field)?;
                match v.trim().parse::<f64>() {
                    Ok(x) if x.is_finite() => Ok(Spec::Const(x)),
                    _ => Err(self.err_attr(c, &a, field, format!("`{v}` is not a finite number"))),
                }
            }
            "rgb" | "srgb" => {
                let (v, a) = self.value_of(c, field)?;
                let t = v.trim();
                let rgb = if let Some(h) = t.strip_prefix('#') {
                    let ok = h.len() == 6 && h.chars().all(|c| c.is_ascii_hexdigit());
                    let byte =
                        |i: usize| u8::from_str_radix(h.get(i..i + 2).unwrap_or("00"), 16).unwrap_or(0) as f64 / 255.0;
                    if !ok {
                        return Err(self.err_attr(c, &a, field, format!("`{v}` is not #rrggbb")));
                    }
                    [byte(0), byte(2), byte(4)].map(srgb_to_linear)
                } else {
                    match nums(t).as_deref() {
                        Some([x]) => [*x; 3],
                        Some([r, g, b]) => [*r, *g, *b],
                        _ => {
                            return Err(self.err_attr(
                                c,
                                &a,
                                field,
                                format!("`{v}`: an rgb value needs 1 or 3 numbers"),
                            ))
                        }
                    }
                };
                // A grey is a flat spectrum in both renderers' uplifts.
                if rgb[0] != rgb[1] || rgb[1] != rgb[2] {
                    self.note_uplift(c, field, &format!("rgb {v}"));
                }
                Ok(Spec::Rgb(if c.tag == "srgb" { rgb.map(srgb_to_linear) } else { rgb }))
            }
            "blackbody" => {
                let (v, a) = self.need_attr(c, "temperature", field)?;
                let t = v.trim().trim_end_matches(['k', 'K']).trim();
                let t: f64 = t
                    .parse()
                    .ok()
                    .filter(|x: &f64| *x > 0.0 && x.is_finite())
                    .ok_or_else(|| {
                        self.err_attr(c, &a, field, format!("temperature `{v}` is not a positive number"))
                    })?;
                let s = match self.attr(c, "scale", field)? {
                    Some((s, a)) => s
                        .trim()
                        .parse()
                        .ok()
                        .filter(|x: &f64| x.is_finite())
                        .ok_or_else(|| self.err_attr(c, &a, field, format!("scale `{s}` is not a number")))?,
                    None => 1.0,
                };
                self.note(
                    c,
                    ReportKind::Approximated,
                    field,
                    "blackbody normalised to luminance Y = 1 times scale (Mitsuba: absolute Planck radiance)",
                );
                Ok(Spec::Blackbody(t, s))
            }
            "spectrum" => {
                if let Some(t) = c.attr("type") {
                    if t.value == "blackbody" {
                        let mut q = P::new(c);
                        let temp = self
                            .float(&mut q, "temperature")?
                            .filter(|t| *t > 0.0)
                            .ok_or_else(|| self.err(c, field, "a blackbody spectrum needs a positive `temperature`"))?;
                        let s = self.float(&mut q, "scale")?.unwrap_or(1.0);
                        self.note(
                            c,
                            ReportKind::Approximated,
                            field,
                            "blackbody normalised to luminance Y = 1 times scale (Mitsuba: absolute Planck radiance)",
                        );
                        return Ok(Spec::Blackbody(temp, s));
                    }
                    return Err(self.err_attr(
                        c,
                        t,
                        field,
                        format!(
                            "unsupported spectrum type `{}` (supported: blackbody, or a value)",
                            t.value
                        ),
                    ));
                }
                if let Some((name, a)) = self.attr(c, "filename", field)? {
                    let path = self.resolve(c, &a, &name, field, "spectrum file")?;
                    let text = std::fs::read_to_string(&path)
                        .map_err(|e| self.err_attr(c, &a, field, format!("cannot read {}: {e}", path.display())))?;
                    let (mut nm, mut v) = (Vec::new(), Vec::new());
                    for l in text
                        .lines()
                        .map(str::trim)
                        .filter(|l| !l.is_empty() && !l.starts_with('#'))
                    {
                        match nums(l).as_deref() {
                            Some([a, b]) => {
                                nm.push(*a);
                                v.push(*b);
                            }
                            _ => {
                                return Err(self.err_attr(
                                    c,
                                    &a,
                                    field,
                                    format!("{}: line `{l}` is not `wavelength value`", path.display()),
                                ))
                            }
                        }
                    }
                    return self.table(c, &a, field, nm, v);
                }
                if let (Some((l, a)), Some((x, _))) =
                    (self.attr(c, "wavelengths", field)?, self.attr(c, "values", field)?)
                {
                    return match (nums(&l), nums(&x)) {
                        (Some(l), Some(x)) if l.len() == x.len() => self.table(c, &a, field, l, x),
                        _ => Err(self.err_attr(
                            c,
                            &a,
                            field,
                            "`wavelengths` and `values` must be lists of as many numbers",
                        )),
                    };
                }
                let (v, a) = self.value_of(c, field)?;
                if !v.contains(':') {
                    return match v.trim().parse::<f64>() {
                        Ok(x) if x.is_finite() => Ok(Spec::Const(x)),
                        _ => {
                            Err(self.err_attr(c, &a, field, format!("`{v}` is not a number or a `nm:value, ...` list")))
                        }
                    };
                }
                let (mut nm, mut vals) = (Vec::new(), Vec::new());
                for pair in v.split(',').map(str::trim).filter(|s| !s.is_empty()) {
                    let parsed = pair
                        .split_once(':')
                        .and_then(|(l, x)| Some((l.trim().parse::<f64>().ok()?, x.trim().parse::<f64>().ok()?)))
                        .filter(|(l, x)| l.is_finite() && x.is_finite());
                    match parsed {
                        Some((l, x)) => {
                            nm.push(l);
                            vals.push(x);
                        }
                        None => return Err(self.err_attr(c, &a, field, format!("`{pair}` is not `wavelength:value`"))),
                    }
                }
                self.table(c, &a, field, nm, vals)
            }
            "texture" => self.texture_mean(c, field),
            "ref" => {
                let t = self.deref(c)?;
                if t.tag != "texture" {
                    return Err(self.err(c, field, format!("`<ref>` names a <{}>, expected a <texture>", t.tag)));
                }
                self.texture_mean(&t, field)
            }
            other => Err(self.err(
                c,
                field,
                format!("expected a spectrum (<rgb>, <spectrum>, <float> or a <texture>), found <{other}>"),
            )),
        }
    }

    fn table(&self, c: &Elem, a: &Attr, field: &str, nm: Vec<f64>, v: Vec<f64>) -> R<Spec> {
        if nm.is_empty() || nm.windows(2).any(|w| w[1] <= w[0]) {
            return Err(self.err_attr(c, a, field, "wavelengths must be given in increasing order"));
        }
        Ok(Spec::Table(nm, v))
    }

    /// A Lambertian or plastic albedo property: a `bitmap` texture (directly or by `<ref>`)
    /// becomes glint's `albedo_texture` line with albedo 1; anything else is a spectrum.
    fn albedo(&mut self, p: &mut P, name: &str, default: f64) -> R<(Spec, Option<String>)> {
        let field = p.field(name);
        let Some(c) = self.prop(p, name) else {
            return Ok((Spec::Const(default), None));
        };
        let c = c.clone();
        let t = match c.tag.as_str() {
            "texture" => c.clone(),
            "ref" => self.deref(&c)?,
            _ => return Ok((self.spectrum_elem(&c, &field)?, None)),
        };
        let kind = t.attr("type").map(|a| a.value.clone());
        if t.tag == "texture" && kind.as_deref() == Some("checkerboard") {
            return self.checkerboard(&t, &field).map(|line| (Spec::Const(1.0), Some(line)));
        }
        if t.tag != "texture" || kind.as_deref() != Some("bitmap") {
            return Ok((self.spectrum_elem(&c, &field)?, None));
        }
        let mut tp = P::new(&t);
        let bitmap = self.bitmap(&t, &mut tp, &field)?;
        let srgb = if bitmap.png {
            format!(", srgb = {}", !bitmap.raw)
        } else {
            String::new()
        };
        let (file, path) = (bitmap.name, bitmap.path);
        tp.used.iter_mut().for_each(|u| *u = true);
        self.note(
            &t,
            ReportKind::Mapped,
            &field,
            format!("bitmap {file} → albedo_texture on the mesh's uv (bilinear, repeating: filter_type, wrap_mode and to_uv are not read)"),
        );
        self.note_uplift(&t, &field, &format!("the texels of {file}"));
        Ok((
            Spec::Const(1.0),
            Some(format!(
                "albedo_texture = {{ path = {}{srgb} }}",
                ts(&self.toml_path(&path))
            )),
        ))
    }

    /// A `checkerboard` albedo baked into a texture over the mesh's uv square: Mitsuba's pattern,
    /// color0 where frac(u′) > ½ equals frac(v′) > ½ and color1 elsewhere, at (u′, v′) = to_uv ·
    /// (u, v), with 16 texels per check (at most 2048 a side), so bilinear filtering softens
    /// each edge over 1/16 of a check. Returns the `albedo_texture` line.
    fn checkerboard(&mut self, t: &Elem, field: &str) -> R<String> {
        let mut p = P::new(t);
        let mut colour = |cx: &mut Self, name: &str, default: f64| -> R<[f32; 3]> {
            Ok(match cx.spectrum(&mut p, name)?.unwrap_or(Spec::Const(default)) {
                Spec::Const(c) => [c as f32; 3],
                Spec::Rgb(c) => c.map(|x| x as f32),
                other => {
                    cx.note(
                        t,
                        ReportKind::Approximated,
                        format!("{field}.{name}"),
                        "a spectrum in a checkerboard: its mean as grey",
                    );
                    [other.mean() as f32; 3]
                }
            })
        };
        let c0 = colour(self, "color0", 0.4)?;
        let c1 = colour(self, "color1", 0.2)?;
        let m = self.transform(&mut p, "to_uv")?.unwrap_or(DMat4::IDENTITY);
        self.finish(p);
        // Checks per unit of u and v: twice the lengths of to_uv's u and v axes.
        let checks = |axis: DVec3| 2.0 * DVec3::new(axis.x, axis.y, 0.0).length();
        let size = |n: f64| ((16.0 * n).ceil() as u32).clamp(16, 2048);
        let (w, h) = (size(checks(m.x_axis.truncate())), size(checks(m.y_axis.truncate())));
        let mut rgb = Vec::with_capacity((w * h) as usize);
        for j in 0..h {
            for i in 0..w {
                // Texel centres; row 0 is the top (v near 1).
                let uv = DVec3::new((i as f64 + 0.5) / w as f64, 1.0 - (j as f64 + 0.5) / h as f64, 0.0);
                let q = m.transform_point3(uv);
                let (a, b) = (q.x - q.x.floor() > 0.5, q.y - q.y.floor() > 0.5);
                rgb.push(if a == b { c0 } else { c1 });
            }
        }
        let name = format!("mitsuba_checkerboard_{}", self.images.len());
        self.images.push((
            name.clone(),
            crate::scene::UvTexture {
                path: PathBuf::from(&name),
                width: w,
                height: h,
                rgb,
            },
        ));
        self.note(
            t,
            ReportKind::Mapped,
            field,
            format!("checkerboard → albedo_texture on the mesh's uv, baked to {w}×{h} texels (edges softened over 1/16 of a check)"),
        );
        Ok(format!("albedo_texture = {{ embedded = {} }}", ts(&name)))
    }

    /// A `bitmap` texture's file: its `filename` resolved, `raw`, and whether it is a PNG (else
    /// an EXR; other formats are an error naming the attribute).
    fn bitmap(&mut self, t: &Elem, p: &mut P, field: &str) -> R<Bitmap> {
        let Some((name, elem, attr)) = self.string(p, "filename")? else {
            return Err(self.err(t, format!("{field}.filename"), "a bitmap texture needs `filename`"));
        };
        let path = self.resolve(&elem, &attr, &name, &format!("{field}.filename"), "texture")?;
        let raw = self.boolean(p, "raw")?.unwrap_or(false);
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase());
        let png = match ext.as_deref() {
            Some("png") => true,
            Some("exr") => false,
            _ => {
                return Err(self.err_attr(
                    &elem,
                    &attr,
                    field,
                    format!(
                        "unsupported texture format {} (glint reads .exr and .png)",
                        path.display()
                    ),
                ))
            }
        };
        Ok(Bitmap {
            name,
            path,
            raw,
            png,
            elem,
            attr,
        })
    }

    /// A texture as its mean colour (glint materials take spectra, not textures).
    fn texture_mean(&mut self, t: &Elem, field: &str) -> R<Spec> {
        let kind = t.attr("type").map(|a| a.value.clone()).unwrap_or_default();
        let mut p = P::new(t);
        let spec = match kind.as_str() {
            "bitmap" => {
                let Bitmap {
                    name,
                    path,
                    raw,
                    png,
                    elem: c,
                    attr: a,
                } = self.bitmap(t, &mut p, field)?;
                let rgb = if png {
                    let (_, _, px) = crate::scene::texture::read_gray_texture(&path)
                        .map_err(|e| self.err_attr(&c, &a, field, format!("cannot read texture: {e}")))?;
                    let m = px.iter().map(|&x| x as f64).sum::<f64>() / px.len().max(1) as f64;
                    [if raw { m } else { srgb_to_linear(m) }; 3]
                } else {
                    let (w, h, px) = crate::film::exr::read_exr_rgb(&path)
                        .map_err(|e| self.err_attr(&c, &a, field, format!("cannot read texture: {e}")))?;
                    let n = (w * h).max(1) as f64;
                    let mut s = [0.0f64; 3];
                    for q in &px {
                        for k in 0..3 {
                            s[k] += q[k] as f64;
                        }
                    }
                    s.map(|x| x / n)
                };
                self.note(
                    t,
                    ReportKind::Approximated,
                    field,
                    format!("bitmap {name} replaced by its mean colour {rgb:.3?} (glint takes a spectrum here; diffuse and plastic albedos take the image)"),
                );
                Spec::Rgb(rgb)
            }
            "checkerboard" => {
                let a = self.spectrum(&mut p, "color0")?.unwrap_or(Spec::Const(0.4));
                let b = self.spectrum(&mut p, "color1")?.unwrap_or(Spec::Const(0.2));
                let m = Spec::Const(0.5 * (a.mean() + b.mean()));
                let m = match (&a, &b) {
                    (Spec::Rgb(x), Spec::Rgb(y)) => Spec::Rgb(std::array::from_fn(|k| 0.5 * (x[k] + y[k]))),
                    _ => m,
                };
                self.note(
                    t,
                    ReportKind::Approximated,
                    field,
                    "checkerboard replaced by the mean of its two colours",
                );
                m
            }
            other => {
                return Err(self.err(
                    t,
                    field,
                    format!(
                        "unsupported texture type `{other}` (supported: bitmap, checkerboard, as their mean colour)"
                    ),
                ))
            }
        };
        p.used.iter_mut().for_each(|u| *u = true);
        Ok(spec)
    }

    /// Report every child of `p` that was not consumed.
    fn finish(&mut self, p: P) {
        for (i, c) in p.e.children.iter().enumerate() {
            if p.used[i] {
                continue;
            }
            let what = match c.prop_name() {
                Some(n) if PROPERTY_TAGS.contains(&c.tag.as_str()) => format!("`{n}` (<{}>) not used by glint", c.tag),
                _ => format!("<{}> not used by glint", c.label()),
            };
            self.note(
                c,
                ReportKind::Ignored,
                format!("{}.{}", p.label, c.prop_name().unwrap_or(&c.tag)),
                what,
            );
        }
    }

    // ---- the scene -----------------------------------------------------------------------

    fn scene(mut self, root: Elem) -> R<Imported> {
        let root_pos = root.clone();
        let mut top = Vec::new();
        self.expand(root, 0, &mut top)?;
        for e in &top {
            self.register_ids(e)?;
        }
        let mut have_sensor = false;
        let mut have_integrator = false;
        let mut max_depth: Option<(i64, Elem)> = None;
        for e in &top {
            match e.tag.as_str() {
                "sensor" => {
                    if have_sensor {
                        self.note(e, ReportKind::Ignored, e.label(), "only the first sensor is used");
                        continue;
                    }
                    have_sensor = true;
                    self.sensor(e)?;
                }
                "integrator" => {
                    if have_integrator {
                        self.note(e, ReportKind::Ignored, e.label(), "only the first integrator is used");
                        continue;
                    }
                    have_integrator = true;
                    max_depth = self.integrator(e)?;
                }
                "shape" => self.shape(e)?,
                "emitter" => self.emitter(e)?,
                "bsdf" | "texture" if e.attr("id").is_some() => {}
                "bsdf" | "texture" | "medium" | "phase" | "film" | "sampler" | "rfilter" => {
                    self.note(e, ReportKind::Ignored, e.label(), "not used by glint here")
                }
                other => {
                    return Err(self.err(
                        e,
                        other,
                        format!("unknown element <{other}> (expected sensor, integrator, shape, emitter, bsdf, texture, default, include)"),
                    ))
                }
            }
        }
        if !have_sensor {
            return Err(self.err(&root_pos, "scene", "the scene has no <sensor> (glint needs a camera)"));
        }
        let (depth, depth_elem) = match max_depth {
            Some((d, e)) => (d, Some(e)),
            None => (-1, None),
        };
        // Mitsuba's max_depth counts path segments, glint's scattering vertices.
        let glint_depth = if depth < 0 { 64 } else { (depth - 1).clamp(1, 64) };
        if let Some(e) = &depth_elem {
            let msg =
                format!("max_depth {depth} (path segments) → glint max_depth {glint_depth} (scattering vertices)");
            let kind = if (2..=65).contains(&depth) || depth < 0 {
                ReportKind::Mapped
            } else {
                ReportKind::Approximated
            };
            self.note(e, kind, "integrator.max_depth", msg);
        }
        self.out.render.push_str(&format!("max_depth = {glint_depth}\n"));
        // Unreferenced objects.
        let mut unused: Vec<(String, Elem)> = self
            .ids
            .iter()
            .filter(|(id, e)| {
                !self.used_ids.contains(*id)
                    && matches!(e.tag.as_str(), "bsdf" | "texture" | "emitter")
                    && (e.tag != "emitter" || e.attr("type").is_some_and(|t| t.value == "area"))
            })
            .map(|(id, e)| (id.clone(), e.clone()))
            .collect();
        unused.sort_by_key(|(_, e)| (e.file, e.line, e.col));
        for (id, e) in unused {
            if e.tag != "bsdf" || !self.bsdf_names.contains_key(&id) {
                self.note(
                    &e,
                    ReportKind::Ignored,
                    e.label(),
                    format!("id `{id}` is never referenced"),
                );
            }
        }
        self.assemble(&root_pos)
    }

    fn assemble(mut self, root: &Elem) -> R<Imported> {
        let mut text = String::new();
        let mut origins: Vec<Origin> = Vec::new();
        let mut push = |text: &mut String, head: &str, body: &str, o: Origin| {
            let mut o = o;
            o.toml_line = text.matches('\n').count() + 1;
            origins.push(o);
            text.push_str(head);
            text.push('\n');
            text.push_str(body);
            text.push('\n');
        };
        let cam_origin = self.camera_origin.clone().unwrap_or_else(|| self.origin(root));
        push(&mut text, "[camera]", &self.out.camera.clone(), cam_origin.clone());
        push(&mut text, "[render]", &self.out.render.clone(), cam_origin);
        for (i, (name, body, o)) in self.materials.clone().into_iter().enumerate() {
            if !self.used_materials.contains(&i) {
                continue;
            }
            push(
                &mut text,
                "[[material]]",
                &format!("name = {}\n{}", ts(&name), body.join("\n")),
                o,
            );
        }
        for (head, body, o) in std::mem::take(&mut self.out.tables) {
            push(&mut text, &head, &body, o);
        }
        let main = self.file(0);
        let mut scene = match load_str_with_extras(&text, &main, &self.meshes, &self.images) {
            Ok(s) => s,
            Err(e) => return Err(self.map_error(e, &origins, root)),
        };
        if let Some((m, file, line, col)) = self.env_to_world {
            if let Some(env) = scene.environment.as_mut() {
                if let Some(map) = env.map.as_mut() {
                    resample_envmap(map, m);
                    self.report.push(ReportEntry {
                        file: self.file(file),
                        line,
                        column: col,
                        kind: ReportKind::Mapped,
                        element: "emitter(envmap).to_world".into(),
                        text: "map resampled (bilinear) from Mitsuba's orientation and to_world to glint's equirectangular mapping".into(),
                    });
                }
            }
        }
        Ok(Imported {
            scene,
            report: ImportReport { entries: self.report },
            toml: text,
            shapes: self.n_shapes,
        })
    }

    fn map_error(&self, e: SceneError, origins: &[Origin], root: &Elem) -> SceneError {
        if e.field == "light" {
            return SceneError {
                file: self.file(root.file),
                line: root.line,
                column: root.col,
                field: "scene".into(),
                message: "the scene has no light glint can use (an area emitter with positive radiance, or a directional, constant or envmap emitter)".into(),
            };
        }
        match origins.iter().rev().find(|o| o.toml_line <= e.line) {
            Some(o) => SceneError {
                file: self.file(o.file),
                line: o.line,
                column: o.col,
                field: o.label.clone(),
                message: format!("{} (in the glint translation: {})", e.message, e.field),
            },
            None => e,
        }
    }
}

// ---- sensor, integrator ----------------------------------------------------------------

impl Ctx {
    fn sensor(&mut self, e: &Elem) -> R<()> {
        let kind = e.attr("type").map(|a| a.value.clone()).unwrap_or_default();
        if kind != "perspective" && kind != "thinlens" {
            return Err(self.err(
                e,
                e.label(),
                format!("unsupported sensor type `{kind}` (supported: perspective, thinlens)"),
            ));
        }
        self.camera_origin = Some(self.origin(e));
        let mut p = P::new(e);
        let to_world = self.transform(&mut p, "to_world")?.unwrap_or(DMat4::IDENTITY);
        // Film and sampler.
        let (mut w, mut h) = (768i64, 576i64);
        if let Some(f) = self.child(&mut p, "film")? {
            let mut q = P::new(&f);
            let ft = f.attr("type").map(|a| a.value.as_str()).unwrap_or("");
            if ft != "hdrfilm" {
                self.note(
                    &f,
                    ReportKind::Approximated,
                    f.label(),
                    "read as hdrfilm (glint writes EXR + PNG)",
                );
            }
            w = self.int(&mut q, "width")?.unwrap_or(w);
            h = self.int(&mut q, "height")?.unwrap_or(h);
            for (v, n) in [(w, "width"), (h, "height")] {
                if !(1..=65536).contains(&v) {
                    return Err(self.err(&f, q.field(n), format!("must be in 1..=65536, got {v}")));
                }
            }
            self.note(&f, ReportKind::Mapped, f.label(), format!("resolution {w}x{h}"));
            // glint averages uniform samples over each pixel: Mitsuba's box filter. Mitsuba's
            // default is a Gaussian (stddev 0.5 px), which blurs edges by about a pixel.
            let filter = self.child(&mut q, "rfilter")?;
            let ty = filter.as_ref().and_then(|r| r.attr("type")).map(|a| a.value.clone());
            let at = filter.as_ref().unwrap_or(&f).clone();
            if ty.as_deref() == Some("box") {
                self.note(&at, ReportKind::Mapped, at.label(), "box: glint's pixel filter");
            } else {
                let name = ty.unwrap_or_else(|| "gaussian (the default)".into());
                self.note(
                    &at,
                    ReportKind::Approximated,
                    format!("{}.rfilter", f.label()),
                    format!("{name} rendered with glint's box pixel filter"),
                );
            }
            self.finish(q);
        }
        if let Some(s) = self.child(&mut p, "sampler")? {
            let mut q = P::new(&s);
            if let Some(n) = self.int(&mut q, "sample_count")? {
                if n < 1 {
                    return Err(self.err(&s, q.field("sample_count"), format!("must be at least 1, got {n}")));
                }
                self.out.render.push_str(&format!("spp = {n}\n"));
                self.note(&s, ReportKind::Mapped, s.label(), format!("sample_count {n} → spp"));
            }
            self.finish(q);
        }
        // Field of view → glint's vertical fov.
        let aspect = w as f64 / h as f64;
        let (fov, axis) = match (self.float(&mut p, "fov")?, self.string(&mut p, "focal_length")?) {
            (Some(f), _) => (f, None),
            (None, Some((fl, c, a))) => {
                let mm: f64 = fl
                    .trim()
                    .trim_end_matches("mm")
                    .trim()
                    .parse()
                    .ok()
                    .filter(|x: &f64| *x > 0.0 && x.is_finite())
                    .ok_or_else(|| {
                        self.err_attr(
                            &c,
                            &a,
                            p.field("focal_length"),
                            format!("`{fl}` is not a focal length such as 50mm"),
                        )
                    })?;
                // Mitsuba: the diagonal of a 36 × 24 mm frame.
                (
                    (36f64.hypot(24.0) / (2.0 * mm)).atan().to_degrees() * 2.0,
                    Some("diagonal".to_string()),
                )
            }
            // Mitsuba's default: focal_length 50mm.
            (None, None) => (
                (36f64.hypot(24.0) / 100.0).atan().to_degrees() * 2.0,
                Some("diagonal".to_string()),
            ),
        };
        if !(fov > 0.0 && fov < 180.0) {
            return Err(self.err(e, p.field("fov"), format!("must be in (0, 180) degrees, got {fov}")));
        }
        let axis = match axis {
            Some(a) => a,
            None => self
                .string(&mut p, "fov_axis")?
                .map(|s| s.0)
                .unwrap_or_else(|| "x".into()),
        };
        let t = (fov.to_radians() * 0.5).tan();
        let ty = match axis.as_str() {
            "x" => t / aspect,
            "y" => t,
            "diagonal" => t / aspect.hypot(1.0),
            "smaller" if w < h => t / aspect,
            "smaller" => t,
            "larger" if w > h => t / aspect,
            "larger" => t,
            other => {
                return Err(self.err(
                    e,
                    p.field("fov_axis"),
                    format!("unknown fov_axis `{other}` (x, y, diagonal, smaller, larger)"),
                ))
            }
        };
        let fov_y = 2.0 * ty.atan().to_degrees();
        // Mitsuba's camera looks along +z of to_world with +y up and +x to the image's left, so
        // glint's right = forward × up is the image's right too.
        let pos = to_world.transform_point3(DVec3::ZERO);
        let fwd = to_world.transform_vector3(DVec3::Z).normalize_or_zero();
        let up = to_world.transform_vector3(DVec3::Y).normalize_or_zero();
        let left = to_world.transform_vector3(DVec3::X);
        if fwd == DVec3::ZERO || up == DVec3::ZERO || fwd.cross(up).length() < 1e-9 {
            return Err(self.err(e, p.field("to_world"), "the camera transform is degenerate"));
        }
        if left.dot(up.cross(fwd)) < 0.0 {
            self.note(
                e,
                ReportKind::Approximated,
                p.field("to_world"),
                "to_world mirrors the camera's x axis: glint's image is the mirror image of Mitsuba's",
            );
        }
        let mut cam = format!(
            "position = {}\nlook_at = {}\nup = {}\nfov = {}\nresolution = [{w}, {h}]\n",
            tv(pos),
            tv(pos + fwd),
            tv(up),
            tn(fov_y)
        );
        let focus = self.float(&mut p, "focus_distance")?;
        if kind == "thinlens" {
            let r = self.float(&mut p, "aperture_radius")?.unwrap_or(0.03);
            let f = focus.unwrap_or(0.0);
            if r < 0.0 || f <= 0.0 && r > 0.0 {
                return Err(self.err(
                    e,
                    p.field("focus_distance"),
                    "a thin lens needs aperture_radius >= 0 and focus_distance > 0",
                ));
            }
            cam.push_str(&format!(
                "aperture_radius = {}\nfocus_distance = {}\n",
                tn(r),
                tn(f.max(1e-6))
            ));
        }
        for n in ["near_clip", "far_clip"] {
            if self.float(&mut p, n)?.is_some() {
                self.note(e, ReportKind::Ignored, p.field(n), "glint has no clip planes");
            }
        }
        self.note(
            e,
            ReportKind::Mapped,
            e.label(),
            format!(
                "camera at [{:.4}, {:.4}, {:.4}] looking along [{:.4}, {:.4}, {:.4}], fov {fov} ({axis}) → vertical {fov_y:.4}",
                pos.x, pos.y, pos.z, fwd.x, fwd.y, fwd.z
            ),
        );
        self.out.camera = cam;
        self.finish(p);
        Ok(())
    }

    /// The integrator's max_depth (None: not given).
    fn integrator(&mut self, e: &Elem) -> R<Option<(i64, Elem)>> {
        let kind = e.attr("type").map(|a| a.value.clone()).unwrap_or_default();
        let mut p = P::new(e);
        let inner = if kind == "stokes" {
            self.note(
                e,
                ReportKind::Mapped,
                e.label(),
                "glint is polarimetric throughout; `glint render --stokes` writes the Stokes layers",
            );
            self.child(&mut p, "integrator")?
        } else {
            None
        };
        let r = match &inner {
            Some(i) => {
                let mut q = P::new(i);
                let d = self.int(&mut q, "max_depth")?;
                let ik = i.attr("type").map(|a| a.value.clone()).unwrap_or_default();
                self.integrator_kind(i, &ik);
                let out = d.map(|d| (d, i.clone()));
                self.finish(q);
                out
            }
            None => {
                self.integrator_kind(e, &kind);
                self.int(&mut p, "max_depth")?.map(|d| (d, e.clone()))
            }
        };
        self.finish(p);
        Ok(r)
    }

    fn integrator_kind(&mut self, e: &Elem, kind: &str) {
        match kind {
            "stokes" => {}
            "path" | "volpath" | "volpathmis" => self.note(
                e,
                ReportKind::Mapped,
                e.label(),
                "→ glint's path tracer (media are not imported)",
            ),
            other => self.note(
                e,
                ReportKind::Approximated,
                e.label(),
                format!("`{other}` rendered with glint's path tracer"),
            ),
        }
    }
}

// ---- shapes ------------------------------------------------------------------------------

impl Ctx {
    fn shape(&mut self, e: &Elem) -> R<()> {
        let kind = e.attr("type").map(|a| a.value.clone()).unwrap_or_default();
        let mut p = P::new(e);
        let label = e.label();
        let m = self.transform(&mut p, "to_world")?.unwrap_or(DMat4::IDENTITY);
        let flip = self.boolean(&mut p, "flip_normals")?.unwrap_or(false);
        let face_normals = self.boolean(&mut p, "face_normals")?.unwrap_or(false);
        // Geometry: a TOML shape body (local frame, with the matrix to apply) or a mesh.
        enum G {
            Toml(String, DMat4),
            Mesh(Geometry),
        }
        let g = match kind.as_str() {
            "obj" => {
                let (name, c, a) = self
                    .string(&mut p, "filename")?
                    .ok_or_else(|| self.err(e, p.field("filename"), "an obj shape needs `filename`"))?;
                let path = self.resolve(&c, &a, &name, &p.field("filename"), "OBJ file")?;
                if face_normals {
                    let g = load_obj(&path).map_err(|m| self.err_attr(&c, &a, p.field("filename"), m))?;
                    G::Mesh(flat(&g))
                } else {
                    G::Toml(format!("type = \"obj\"\nfile = {}", ts(&self.toml_path(&path))), m)
                }
            }
            "serialized" | "ply" => {
                let (name, c, a) = self
                    .string(&mut p, "filename")?
                    .ok_or_else(|| self.err(e, p.field("filename"), format!("a {kind} shape needs `filename`")))?;
                let path = self.resolve(&c, &a, &name, &p.field("filename"), &format!("{kind} file"))?;
                let mut g = if kind == "ply" {
                    super::ply::read_ply(&path)
                } else {
                    let idx = self.int(&mut p, "shape_index")?.unwrap_or(0);
                    if idx < 0 {
                        return Err(self.err(e, p.field("shape_index"), "must not be negative"));
                    }
                    super::serialized::read_serialized(&path, idx as u64)
                }
                .map_err(|m| self.err_attr(&c, &a, p.field("filename"), m))?;
                if face_normals {
                    g = flat(&g);
                }
                G::Mesh(g)
            }
            "rectangle" => G::Toml("type = \"quad\"\nsize = [2.0, 2.0]".into(), m),
            "cube" => G::Toml("type = \"box\"\nsize = [2.0, 2.0, 2.0]".into(), m),
            "disk" => G::Toml("type = \"disk\"\nradius = 1.0".into(), m),
            "sphere" => {
                let c = self.vector(&mut p, "center")?.unwrap_or(DVec3::ZERO);
                let r = self.float(&mut p, "radius")?.unwrap_or(1.0);
                if r <= 0.0 {
                    return Err(self.err(e, p.field("radius"), format!("must be positive, got {r}")));
                }
                self.note(
                    e,
                    ReportKind::Approximated,
                    label.clone(),
                    "tessellated: icosphere of 5120 triangles, smooth normals",
                );
                G::Toml(
                    format!("type = \"sphere\"\nradius = {}", tn(r)),
                    m * DMat4::from_translation(c),
                )
            }
            "cylinder" => {
                let p0 = self.vector(&mut p, "p0")?.unwrap_or(DVec3::ZERO);
                let p1 = self.vector(&mut p, "p1")?.unwrap_or(DVec3::Z);
                let r = self.float(&mut p, "radius")?.unwrap_or(1.0);
                let d = p1 - p0;
                if r <= 0.0 || d.length() <= 0.0 {
                    return Err(self.err(e, label.clone(), "a cylinder needs radius > 0 and p0 != p1"));
                }
                self.note(
                    e,
                    ReportKind::Approximated,
                    label.clone(),
                    "tessellated: 64 segments, open (no caps) like Mitsuba's",
                );
                // glint's cylinder runs along local Y, centred.
                let rot = DMat4::from_quat(DQuat::from_rotation_arc(DVec3::Y, d.normalize()));
                G::Toml(
                    format!(
                        "type = \"cylinder\"\nradius = {}\nheight = {}\ncapped = false",
                        tn(r),
                        tn(d.length())
                    ),
                    m * DMat4::from_translation(0.5 * (p0 + p1)) * rot,
                )
            }
            "shapegroup" | "instance" => {
                return Err(self.err(e, label, "shape instancing (shapegroup / instance) is not supported"))
            }
            other => {
                return Err(self.err(
                    e,
                    label,
                    format!("unsupported shape type `{other}` (supported: {SHAPES})"),
                ))
            }
        };
        // Material and area emitter.
        let bsdf = self.child(&mut p, "bsdf")?;
        let emitter = self.child(&mut p, "emitter")?;
        let base = match &bsdf {
            Some(b) => self.material(b)?,
            None => self.default_material(e),
        };
        let material = match &emitter {
            Some(em) => self.emissive(base, em)?,
            None => base,
        };
        let material = match (&g, kind.as_str()) {
            (G::Toml(_, mm), "rectangle") => self.sheet_on(material, Some(*mm), e)?,
            _ => self.sheet_on(material, None, e)?,
        };
        self.n_shapes += 1;
        self.used_materials.insert(material);
        let mat_name = self.materials[material].0.clone();
        match g {
            G::Toml(body, mm) => {
                let mut body = format!("{body}\nmaterial = {}", ts(&mat_name));
                if flip {
                    body.push_str("\nflip_normals = true");
                }
                if mm != DMat4::IDENTITY {
                    let lin = DMat3::from_mat4(mm);
                    if singular(lin) {
                        return Err(self.err(e, p.field("to_world"), "the transform is singular"));
                    }
                    let r = mm.transpose().to_cols_array();
                    body.push_str(&format!("\ntransform = {{ matrix = {} }}", tlist(&r)));
                }
                let o = self.origin(e);
                self.note(
                    e,
                    ReportKind::Mapped,
                    label,
                    format!(
                        "→ [[shape]] {}, material {}",
                        body.lines().next().unwrap_or(""),
                        ts(&mat_name)
                    ),
                );
                self.out.tables.push(("[[shape]]".into(), body, o));
            }
            G::Mesh(mut g) => {
                if flip {
                    g.flip();
                }
                let lin = DMat3::from_mat4(m);
                if singular(lin) {
                    return Err(self.err(e, p.field("to_world"), "the transform is singular"));
                }
                let t = crate::scene::transform::Transform::from_matrix(m.as_mat4());
                t.apply(&mut g);
                self.note(
                    e,
                    ReportKind::Mapped,
                    label,
                    format!("→ mesh of {} triangles, material {}", g.indices.len(), ts(&mat_name)),
                );
                self.meshes.push(ExtraMesh {
                    material: mat_name,
                    geometry: g,
                });
            }
        }
        self.finish(p);
        Ok(())
    }

    /// Material `material` on shape `e`, whose (u, v) frame is the matrix `uv` applied to x̂, ŷ
    /// (None: unknown): a polarizing sheet gets a copy with its world `axis`.
    fn sheet_on(&mut self, material: usize, uv: Option<DMat4>, e: &Elem) -> R<usize> {
        let Some(i) = self.materials[material]
            .1
            .iter()
            .position(|l| l.starts_with(SHEET_ANGLE))
        else {
            return Ok(material);
        };
        let (name, body, o) = self.materials[material].clone();
        let Some(m) = uv else {
            return Err(self.err(
                e,
                e.label(),
                "a `polarizer` or `retarder` bsdf needs a `rectangle` shape: glint's sheet axis is a world direction, and only there does the importer know Mitsuba's u, v directions",
            ));
        };
        let angle: f64 = body[i][SHEET_ANGLE.len()..].parse().unwrap_or(0.0);
        let (u, v) = (
            m.transform_vector3(DVec3::X).normalize(),
            m.transform_vector3(DVec3::Y).normalize(),
        );
        let axis = angle.cos() * u + angle.sin() * v;
        let mut body = body;
        body[i] = format!("axis = {}", tv(axis));
        let n = self
            .materials
            .iter()
            .filter(|m| m.0.starts_with(&format!("{name}@")))
            .count();
        let new = format!("{name}@{}", n + 1);
        self.note(
            e,
            ReportKind::Mapped,
            e.label(),
            format!(
                "→ polarizer material {} (a copy of {} with the sheet's world axis {})",
                ts(&new),
                ts(&name),
                tv(axis)
            ),
        );
        self.materials.push((new, body, o));
        Ok(self.materials.len() - 1)
    }

    fn default_material(&mut self, e: &Elem) -> usize {
        let key = "\u{0}default".to_string();
        if let Some(&i) = self.bsdf_names.get(&key) {
            return i;
        }
        self.note(
            e,
            ReportKind::Mapped,
            e.label(),
            "no bsdf: Mitsuba's default diffuse 0.5",
        );
        let o = self.origin(e);
        self.materials.push((
            "default-diffuse".into(),
            vec!["type = \"lambertian\"".into(), "albedo = 0.5".into()],
            o,
        ));
        self.bsdf_names.insert(key, self.materials.len() - 1);
        self.materials.len() - 1
    }

    /// A copy of material `base` emitting the area emitter `em`'s radiance.
    fn emissive(&mut self, base: usize, em: &Elem) -> R<usize> {
        let kind = em.attr("type").map(|a| a.value.clone()).unwrap_or_default();
        if kind != "area" {
            return Err(self.err(em, em.label(), "an emitter inside a shape must be of type `area`"));
        }
        let mut p = P::new(em);
        let rad = self.spectrum(&mut p, "radiance")?.unwrap_or(Spec::Const(1.0));
        let (spec, scale) = rad.light();
        if scale < 0.0 {
            return Err(self.err(em, p.field("radiance"), "radiance must not be negative"));
        }
        let line = match &rad {
            Spec::Rgb(c) => format!("emission = {{ rgb = [{}, {}, {}] }}", tn(c[0]), tn(c[1]), tn(c[2])),
            _ => format!("emission = {{ spectrum = {spec}, scale = {} }}", tn(scale)),
        };
        let (name, mut body, _) = self.materials[base].clone();
        body.push(line);
        let n = self
            .materials
            .iter()
            .filter(|m| m.0.starts_with(&format!("{name}+emitter")))
            .count();
        let new = format!("{name}+emitter{}", n + 1);
        self.note(
            em,
            ReportKind::Mapped,
            em.label(),
            format!("→ emission on material {} (a copy of {})", ts(&new), ts(&name)),
        );
        let o = self.origin(em);
        self.materials.push((new, body, o));
        self.finish(p);
        Ok(self.materials.len() - 1)
    }
}

// ---- BSDFs -------------------------------------------------------------------------------

/// Mitsuba's named IORs: (name, index, glint table).
const IOR_PRESETS: &[(&str, f64, Option<&str>)] = &[
    ("vacuum", 1.0, None),
    ("helium", 1.00004, None),
    ("hydrogen", 1.00013, None),
    ("air", 1.00028, None),
    ("carbon dioxide", 1.00045, None),
    ("water", 1.3330, Some("water")),
    ("acetone", 1.36, None),
    ("ethanol", 1.361, None),
    ("carbon tetrachloride", 1.461, None),
    ("glycerol", 1.4729, None),
    ("benzene", 1.501, None),
    ("silicone oil", 1.52045, None),
    ("bromine", 1.661, None),
    ("water ice", 1.31, None),
    ("fused quartz", 1.458, Some("sio2")),
    ("pyrex", 1.470, None),
    ("acrylic glass", 1.490, Some("pmma")),
    ("acrylic", 1.490, Some("pmma")),
    ("polypropylene", 1.49, None),
    ("polycarbonate", 1.585, Some("polycarbonate")),
    ("bk7", 1.5046, Some("bk7")),
    ("sodium chloride", 1.544, None),
    ("amber", 1.55, None),
    ("pet", 1.5750, None),
    ("diamond", 2.419, None),
];

/// Mitsuba conductor presets glint has tables for.
const CONDUCTORS: &[(&str, &str)] = &[
    ("ag", "ag"),
    ("al", "al"),
    ("au", "au"),
    ("cr", "cr"),
    ("cu", "cu"),
    ("cu2o", "cu2o"),
    ("cuo", "cuo"),
    ("tio2", "tio2"),
    ("ni_palik", "ni"),
    ("ni", "ni"),
    ("fe", "fe"),
    ("pt", "pt"),
    ("ti", "ti"),
];

/// σ_h (µm) of the Harvey–Shack surfaces that stand in for microfacet roughness: large enough
/// that the specular fraction exp(−(2kσ_h cos θ)²) vanishes over 380–780 nm (§6.4).
const ROUGH_SIGMA_H_UM: f64 = 1.0;
/// Wavelength (µm) at which the Harvey–Shack lobe width is matched to the microfacet one.
const ROUGH_MATCH_UM: f64 = 0.55;

/// An IOR property: (glint TOML, Mitsuba's constant value).
enum IorV {
    Table(&'static str, f64),
    Const(f64),
}

impl IorV {
    fn value(&self) -> f64 {
        match self {
            IorV::Table(_, v) | IorV::Const(v) => *v,
        }
    }
}

impl Ctx {
    /// The glint material (index) of a bsdf element, translated once per id.
    fn material(&mut self, b: &Elem) -> R<usize> {
        let key = match b.attr("id") {
            Some(a) => self.subst(b, a, "bsdf.id")?,
            None => format!("\u{0}{}:{}:{}", b.file, b.line, b.col),
        };
        if let Some(&i) = self.bsdf_names.get(&key) {
            return Ok(i);
        }
        let body = self.bsdf(b)?;
        let mut name = match b.attr("id") {
            Some(_) => key.clone(),
            None => format!("bsdf-{}", self.materials.len() + 1),
        };
        while self.materials.iter().any(|m| m.0 == name) {
            name.push('_');
        }
        self.note(
            b,
            ReportKind::Mapped,
            b.label(),
            format!(
                "→ material {} ({})",
                ts(&name),
                body.first().cloned().unwrap_or_default()
            ),
        );
        let o = self.origin(b);
        self.materials.push((name, body, o));
        self.bsdf_names.insert(key, self.materials.len() - 1);
        Ok(self.materials.len() - 1)
    }

    fn ior(&self, p: &mut P, name: &str, default: &str) -> R<IorV> {
        let field = p.field(name);
        let Some(c) = self.prop(p, name) else {
            let (_, v, t) = IOR_PRESETS
                .iter()
                .find(|x| x.0 == default)
                .copied()
                .unwrap_or(("", 1.5, None));
            return Ok(match t {
                Some(t) => IorV::Table(t, v),
                None => IorV::Const(v),
            });
        };
        let (v, a) = self.value_of(c, &field)?;
        match c.tag.as_str() {
            "float" | "integer" => match v.trim().parse::<f64>() {
                Ok(x) if x.is_finite() && x > 0.0 => Ok(IorV::Const(x)),
                _ => Err(self.err_attr(c, &a, &field, format!("`{v}` is not a positive number"))),
            },
            "string" => {
                let n = v.trim().to_ascii_lowercase();
                match IOR_PRESETS.iter().find(|x| x.0 == n) {
                    Some((_, x, Some(t))) => Ok(IorV::Table(t, *x)),
                    Some((_, x, None)) => Ok(IorV::Const(*x)),
                    None => Err(self.err_attr(
                        c,
                        &a,
                        &field,
                        format!(
                            "unknown IOR name `{v}`; known: {}",
                            IOR_PRESETS.iter().map(|x| x.0).collect::<Vec<_>>().join(", ")
                        ),
                    )),
                }
            }
            other => Err(self.err(
                c,
                &field,
                format!("`{name}` must be a <float> or <string>, found <{other}>"),
            )),
        }
    }

    /// `ior = ...` of a dielectric: int_ior relative to ext_ior.
    fn dielectric_ior(&mut self, b: &Elem, p: &mut P, tables: bool) -> R<String> {
        let int = self.ior(p, "int_ior", "bk7")?;
        let ext_given = self.prop(p, "ext_ior").is_some();
        let ext = self.ior(p, "ext_ior", "air")?;
        let e = ext.value();
        if (e - 1.0).abs() < 1e-3 {
            if e != 1.0 && ext_given {
                self.note(
                    b,
                    ReportKind::Approximated,
                    p.field("ext_ior"),
                    format!("exterior index {e} treated as 1 (glint's exterior is vacuum/air)"),
                );
            }
            return Ok(match int {
                IorV::Table(t, _) if tables => {
                    self.note(
                        b,
                        ReportKind::Mapped,
                        p.field("int_ior"),
                        format!("→ glint's dispersive `{t}` table"),
                    );
                    format!("ior = {}", ts(t))
                }
                IorV::Table(_, v) | IorV::Const(v) => format!("ior = {}", tn(v)),
            });
        }
        let rel = int.value() / e;
        self.note(
            b,
            ReportKind::Approximated,
            p.field("ext_ior"),
            format!("exterior index {e}: relative index {rel:.5} (constant, no dispersion)"),
        );
        Ok(format!("ior = {}", tn(rel)))
    }

    /// `sigma_h` and a Gaussian `psd` whose lobe width matches Beckmann roughness `alpha`.
    fn roughness(&mut self, b: &Elem, p: &mut P) -> R<Vec<String>> {
        let dist = self
            .string(p, "distribution")?
            .map(|s| s.0)
            .unwrap_or_else(|| "beckmann".into());
        let alpha = match (
            self.float(p, "alpha")?,
            self.float(p, "alpha_u")?,
            self.float(p, "alpha_v")?,
        ) {
            (Some(a), _, _) => a,
            (None, Some(u), Some(v)) => {
                self.note(
                    b,
                    ReportKind::Approximated,
                    p.field("alpha_u"),
                    format!("anisotropic roughness: the mean {} of alpha_u, alpha_v", 0.5 * (u + v)),
                );
                0.5 * (u + v)
            }
            (None, Some(u), None) | (None, None, Some(u)) => u,
            (None, None, None) => 0.1,
        };
        if alpha.is_nan() || alpha <= 0.0 {
            return Err(self.err(b, p.field("alpha"), format!("must be positive, got {alpha}")));
        }
        if dist != "beckmann" {
            self.note(
                b,
                ReportKind::Approximated,
                p.field("distribution"),
                format!("`{dist}` matched as if Beckmann (no long tails)"),
            );
        }
        // Beckmann: per-axis slope std α/√2, so near-normal reflection spreads ω_o,xy with std √2 α.
        // Harvey–Shack Gaussian PSD: p(ζ) has per-axis std √2/ℓ, ω_o,xy = ζ/k: √2/(kℓ) (§6.4).
        // Equal at λ_match: ℓ = λ_match / (2π α).
        let ell = ROUGH_MATCH_UM / (2.0 * std::f64::consts::PI * alpha);
        self.note(
            b,
            ReportKind::Approximated,
            p.field("alpha"),
            format!(
                "alpha {alpha} → Harvey–Shack sigma_h = {ROUGH_SIGMA_H_UM} µm, Gaussian PSD ℓ = {ell:.4} µm (lobe width matched at {} nm; wider at longer wavelengths)",
                ROUGH_MATCH_UM * 1000.0
            ),
        );
        Ok(vec![
            format!("sigma_h = {}", tn(ROUGH_SIGMA_H_UM)),
            format!("psd = {{ type = \"gaussian\", correlation_length = {} }}", tn(ell)),
        ])
    }

    fn conductor_ior(&mut self, b: &Elem, p: &mut P) -> R<String> {
        let eta = self.spectrum(p, "eta")?;
        let k = self.spectrum(p, "k")?;
        let mat = self.string(p, "material")?;
        if let Some(eta) = eta {
            let k = k.unwrap_or(Spec::Const(0.0));
            let as_ior = |s: &Spec, me: &mut Ctx| -> String {
                match s {
                    Spec::Rgb(_) | Spec::Blackbody(..) => {
                        me.note(
                            b,
                            ReportKind::Approximated,
                            p.label.clone(),
                            "an rgb eta/k replaced by the mean of its components",
                        );
                        tn(s.mean())
                    }
                    other => other.toml(),
                }
            };
            let (n, kk) = (as_ior(&eta, self), as_ior(&k, self));
            return Ok(format!("ior = {{ n = {n}, k = {kk} }}"));
        }
        let (name, c, a) = mat.unwrap_or_else(|| {
            (
                "none".into(),
                b.clone(),
                Attr {
                    name: String::new(),
                    value: String::new(),
                    line: b.line,
                    col: b.col,
                },
            )
        });
        let n = name.trim().to_ascii_lowercase();
        if n == "none" {
            self.note(
                b,
                ReportKind::Approximated,
                p.field("material"),
                "perfect mirror `none` → n = 1, k = 1000 (R > 0.99999)",
            );
            return Ok("ior = { n = 1.0, k = 1000.0 }".into());
        }
        match CONDUCTORS.iter().find(|x| x.0 == n) {
            Some((_, t)) => Ok(format!("ior = {}", ts(t))),
            None => Err(self.err_attr(
                &c,
                &a,
                p.field("material"),
                format!(
                    "conductor `{name}` has no glint table; supported: Ag, Al, Au, Cr, Cu, Cu2O, CuO, TiO2, Ni_palik, Fe, Pt, Ti, none (or give eta and k spectra)"
                ),
            )),
        }
    }

    /// The TOML body (without name) of a bsdf element.
    fn bsdf(&mut self, b: &Elem) -> R<Vec<String>> {
        let kind = b.attr("type").map(|a| a.value.clone()).unwrap_or_default();
        let mut p = P::new(b);
        let body = match kind.as_str() {
            "diffuse" => {
                let (mut r, texture) = self.albedo(&mut p, "reflectance", 0.5)?;
                if r.clamp01() {
                    self.note(b, ReportKind::Approximated, p.field("reflectance"), "clamped into [0, 1]");
                }
                let mut v = vec!["type = \"lambertian\"".into(), format!("albedo = {}", r.toml())];
                v.extend(texture);
                v
            }
            "dielectric" => vec!["type = \"dielectric\"".into(), self.dielectric_ior(b, &mut p, true)?],
            "thindielectric" => {
                let ior = self.dielectric_ior(b, &mut p, false)?;
                self.note(b, ReportKind::Approximated, b.label(), "→ glint's birefringent plate with Δn = 0, 1 mm thick (two parallel interfaces, no refraction offset)");
                vec![
                    "type = \"birefringent\"".into(),
                    ior,
                    "thickness = 1000.0".into(),
                    "delta_n = 0.0".into(),
                    "direction = [1.0, 0.0, 0.0]".into(),
                ]
            }
            "roughdielectric" => {
                let mut v = vec!["type = \"rough_dielectric\"".into(), self.dielectric_ior(b, &mut p, true)?];
                v.extend(self.roughness(b, &mut p)?);
                v
            }
            "conductor" => vec!["type = \"conductor\"".into(), self.conductor_ior(b, &mut p)?],
            "roughconductor" => {
                let mut v = vec!["type = \"rough_conductor\"".into(), self.conductor_ior(b, &mut p)?];
                v.extend(self.roughness(b, &mut p)?);
                v
            }
            "plastic" | "roughplastic" => {
                let (mut r, texture) = self.albedo(&mut p, "diffuse_reflectance", 0.5)?;
                r.clamp01();
                let int = self.ior(&mut p, "int_ior", "polypropylene")?.value();
                let ext = self.ior(&mut p, "ext_ior", "air")?.value();
                // As for dielectrics, an exterior within 10⁻³ of 1 (Mitsuba's "air") is vacuum.
                let n = if (ext - 1.0).abs() < 1e-3 { int } else { int / ext }.clamp(1.0, 3.0);
                if (ext - 1.0).abs() > 1e-3 {
                    self.note(b, ReportKind::Approximated, p.field("ext_ior"), format!("exterior index {ext}: coat index {n:.5} relative to it"));
                }
                self.note(b, ReportKind::Mapped, b.label(), format!("→ plastic (Lambertian base under a smooth coat of index {n:.4})"));
                if self.boolean(&mut p, "nonlinear")? != Some(true) {
                    self.note(
                        b,
                        ReportKind::Approximated,
                        p.field("nonlinear"),
                        "internal reflections summed as the series 1/(1 − ρ F̄ᵢ), as Mitsuba's nonlinear = true; its default divides by 1 − F̄ᵢ (brighter for a coloured base)",
                    );
                }
                if kind == "roughplastic" {
                    self.note(b, ReportKind::Approximated, b.label(), "the rough coat (alpha, distribution) is rendered smooth");
                }
                for ignored in ["specular_reflectance", "alpha", "distribution", "sample_visible"] {
                    if self.prop(&mut p, ignored).is_some() && !(kind == "roughplastic" && ignored != "specular_reflectance") {
                        self.note(b, ReportKind::Ignored, p.field(ignored), format!("`{ignored}` is not modelled"));
                    }
                }
                p.used.iter_mut().for_each(|u| *u = true);
                let mut v = vec!["type = \"plastic\"".into(), format!("albedo = {}", r.toml()), format!("ior = {}", tn(n))];
                v.extend(texture);
                v
            }
            "twosided" | "bumpmap" | "normalmap" | "mask" => {
                let inner = self
                    .child(&mut p, "bsdf")?
                    .ok_or_else(|| self.err(b, b.label(), format!("a `{kind}` bsdf needs a nested bsdf")))?;
                match kind.as_str() {
                    "twosided" => {
                        if self.child(&mut p, "bsdf")?.is_some() {
                            self.note(b, ReportKind::Approximated, b.label(), "two different sides: the front bsdf is used on both");
                        }
                        self.note(b, ReportKind::Mapped, b.label(), "→ the nested bsdf (glint surfaces are two-sided)");
                    }
                    _ => {
                        self.note(b, ReportKind::Approximated, b.label(), format!("`{kind}` dropped: the nested bsdf is used as is"));
                        p.used.iter_mut().for_each(|u| *u = true);
                    }
                }
                self.bsdf(&inner)?
            }
            "polarizer" | "retarder" => {
                let theta = self.float(&mut p, "theta")?.unwrap_or(0.0);
                let at = b.children.iter().find(|c| c.prop_name() == Some("transmittance")).unwrap_or(b).clone();
                let t = match self.spectrum(&mut p, "transmittance")? {
                    None => 1.0,
                    Some(Spec::Const(c)) => c,
                    Some(other) => {
                        self.note(b, ReportKind::Approximated, p.field("transmittance"), "a spectral transmittance replaced by its mean");
                        other.mean()
                    }
                };
                if !(0.0..=1.0).contains(&t) {
                    return Err(self.err(&at, p.field("transmittance"), format!("must be in [0, 1], got {t}")));
                }
                // Measured against Mitsuba 3.9 (scalar_spectral_polarized, a rectangle in front
                // of the camera): its polarizer's transmission axis lies at θ from u toward −v,
                // its retarder's fast axis at θ from u toward +v.
                let (tp, tc, delta, angle) = if kind == "polarizer" {
                    if self.boolean(&mut p, "polarizing")? == Some(false) {
                        (0.5 * t, 0.5 * t, 0.0, 0.0)
                    } else {
                        (t, 0.0, 0.0, -theta.to_radians())
                    }
                } else {
                    let delta = self.float(&mut p, "delta")?.unwrap_or(90.0);
                    self.note(
                        b,
                        ReportKind::Approximated,
                        p.field("delta"),
                        "circular light's sign: for the same fast axis and δ, Mitsuba's S3 is the negative of glint's (S3 = 2 Im(E_x* E_y), PHYSICS.md §1.4)",
                    );
                    (t, t, delta, theta.to_radians())
                };
                self.note(
                    b,
                    ReportKind::Mapped,
                    b.label(),
                    format!("→ polarizer (T∥ = {tp}, T⊥ = {tc}, δ = {delta}°), its axis at {theta}° in the shape's (u, v) frame"),
                );
                vec![
                    "type = \"polarizer\"".into(),
                    format!("transmittance = {}", tn(tp)),
                    format!("cross_transmittance = {}", tn(tc)),
                    format!("retardance = {}", tn(delta)),
                    format!("{SHEET_ANGLE}{angle}"),
                ]
            }
            "circular" => {
                return Err(self.err(b, b.label(), "the `circular` bsdf is not supported (glint's sheets are linear elements: a `polarizer` with a `retarder` makes a circular polarizer)"))
            }
            other => {
                return Err(self.err(b, b.label(), format!("unsupported bsdf type `{other}` (supported: {BSDFS})")))
            }
        };
        self.finish(p);
        Ok(body)
    }
}

// ---- emitters ----------------------------------------------------------------------------

impl Ctx {
    fn emitter(&mut self, e: &Elem) -> R<()> {
        let kind = e.attr("type").map(|a| a.value.clone()).unwrap_or_default();
        let mut p = P::new(e);
        let o = self.origin(e);
        match kind.as_str() {
            // Used through <ref> from shapes (unreferenced ones are reported at the end).
            "area" if e.attr("id").is_some() => return Ok(()),
            "area" => {
                self.note(
                    e,
                    ReportKind::Ignored,
                    e.label(),
                    "an area emitter outside a shape without an id is never used",
                );
                return Ok(());
            }
            "directional" => {
                let m = self.transform(&mut p, "to_world")?;
                let d = match self.vector(&mut p, "direction")? {
                    Some(d) => d,
                    None => m.unwrap_or(DMat4::IDENTITY).transform_vector3(DVec3::Z),
                };
                if d.length() == 0.0 {
                    return Err(self.err(e, p.field("direction"), "zero-length direction"));
                }
                let irr = self.spectrum(&mut p, "irradiance")?.unwrap_or(Spec::Const(1.0));
                let (spec, scale) = irr.light();
                let body = format!(
                    "type = \"distant\"\ndirection = {}\nirradiance = {}\nspectrum = {spec}",
                    tv(d.normalize()),
                    tn(scale)
                );
                self.note(e, ReportKind::Mapped, e.label(), "→ [[light]] distant");
                self.out.tables.push(("[[light]]".into(), body, o));
            }
            "sunsky" => {
                let m = self.transform(&mut p, "to_world")?.unwrap_or(DMat4::IDENTITY);
                // The model's local +z is up; glint's sky has +y up.
                let up = m.transform_vector3(DVec3::Z).normalize_or_zero();
                if (up - DVec3::Y).length() > 1e-6 {
                    return Err(self.err(
                        e,
                        p.field("to_world"),
                        format!("glint's sky has +y up: a sunsky needs a to_world that turns its local +z (up) onto world +y, which this one turns onto {}", tv(up)),
                    ));
                }
                for t in [
                    "latitude",
                    "longitude",
                    "timezone",
                    "year",
                    "month",
                    "day",
                    "hour",
                    "minute",
                    "second",
                ] {
                    if let Some(c) = self.prop(&mut p, t) {
                        let c = c.clone();
                        return Err(self.err(
                            &c,
                            p.field(t),
                            "glint does not compute the sun's position from a place and time: give `sun_direction` instead",
                        ));
                    }
                }
                let sun = self.vector(&mut p, "sun_direction")?.ok_or_else(|| {
                    self.err(e, p.field("sun_direction"), "a sunsky needs `sun_direction` here (glint does not compute the sun's position from Mitsuba's default place and time)")
                })?;
                let sun = sun.normalize_or_zero();
                if !(sun.y > 0.0) {
                    return Err(self.err(
                        e,
                        p.field("sun_direction"),
                        "the sun must be above the horizon (sun_direction with y > 0)",
                    ));
                }
                let turbidity = self.float(&mut p, "turbidity")?.unwrap_or(3.0);
                if !(1.0..=10.0).contains(&turbidity) {
                    return Err(self.err(e, p.field("turbidity"), format!("must be in [1, 10], got {turbidity}")));
                }
                if turbidity < 2.0 {
                    self.note(
                        e,
                        ReportKind::Approximated,
                        p.field("turbidity"),
                        format!("turbidity {turbidity} rendered at 2, the lower end of Preetham's fits"),
                    );
                }
                let albedo = match self.spectrum(&mut p, "albedo")? {
                    None => 0.3,
                    Some(Spec::Const(c)) => c,
                    Some(other) => {
                        self.note(
                            e,
                            ReportKind::Approximated,
                            p.field("albedo"),
                            "a spectral ground albedo replaced by its mean",
                        );
                        other.mean()
                    }
                };
                let sky_scale = self.float(&mut p, "sky_scale")?.unwrap_or(1.0);
                let sun_scale = self.float(&mut p, "sun_scale")?.unwrap_or(1.0);
                if sky_scale < 0.0 || sun_scale < 0.0 {
                    return Err(self.err(e, e.label(), "sky_scale and sun_scale must not be negative"));
                }
                if sun_scale != 0.0 && sun_scale != sky_scale {
                    self.note(
                        e,
                        ReportKind::Approximated,
                        p.field("sun_scale"),
                        format!("sun_scale {sun_scale}: glint's sky and sun share one scale, sky_scale {sky_scale}"),
                    );
                }
                if let Some(a) = self.float(&mut p, "sun_aperture")? {
                    if (a - 0.5338).abs() > 1e-3 {
                        self.note(
                            e,
                            ReportKind::Approximated,
                            p.field("sun_aperture"),
                            format!("sun aperture {a}°: glint's sun is 0.53° across"),
                        );
                    }
                }
                self.note(
                    e,
                    ReportKind::Approximated,
                    e.label(),
                    "Hošek–Wilkie sky and sun → glint's Preetham 1999 sky and sun of the same sun direction, turbidity and ground albedo, in Mitsuba's absolute units (the two models differ in the sky's brightness distribution and colour)",
                );
                let body = format!(
                    "type = \"sky\"\ndirection = {}\nturbidity = {}\nscale = {}\nground_albedo = {}\nsun = {}",
                    tv(-sun),
                    tn(turbidity.max(2.0)),
                    tn(MITSUBA_SUNSKY_SCALE * sky_scale),
                    tn(albedo.clamp(0.0, 1.0)),
                    sun_scale != 0.0
                );
                self.out.tables.push(("[[light]]".into(), body, o));
            }
            "constant" => {
                let rad = self.spectrum(&mut p, "radiance")?.unwrap_or(Spec::Const(1.0));
                let (spec, scale) = rad.light();
                let body = format!("type = \"environment\"\nradiance = {}\nspectrum = {spec}", tn(scale));
                self.note(e, ReportKind::Mapped, e.label(), "→ [[light]] environment (constant)");
                self.out.tables.push(("[[light]]".into(), body, o));
            }
            "envmap" => {
                let (name, c, a) = self
                    .string(&mut p, "filename")?
                    .ok_or_else(|| self.err(e, p.field("filename"), "an envmap needs `filename`"))?;
                let path = self.resolve(&c, &a, &name, &p.field("filename"), "environment map")?;
                if !path.extension().is_some_and(|x| x.eq_ignore_ascii_case("exr")) {
                    return Err(self.err_attr(
                        &c,
                        &a,
                        p.field("filename"),
                        "glint reads environment maps from .exr files only",
                    ));
                }
                let scale = self.float(&mut p, "scale")?.unwrap_or(1.0);
                let m = self.transform(&mut p, "to_world")?.unwrap_or(DMat4::IDENTITY);
                let lin = DMat3::from_mat4(m);
                if singular(lin) {
                    return Err(self.err(e, p.field("to_world"), "the transform is singular"));
                }
                self.env_to_world = Some((lin, e.file, e.line, e.col));
                let body = format!(
                    "type = \"environment\"\nfile = {}\nscale = {}",
                    ts(&self.toml_path(&path)),
                    tn(scale)
                );
                self.note(
                    e,
                    ReportKind::Mapped,
                    e.label(),
                    format!("→ [[light]] environment map {name}"),
                );
                self.note_uplift(e, &p.field("filename"), &format!("the texels of {name}"));
                self.out.tables.push(("[[light]]".into(), body, o));
            }
            "point" | "spot" => {
                let m = self.transform(&mut p, "to_world")?.unwrap_or(DMat4::IDENTITY);
                let at = match self.vector(&mut p, "position")? {
                    Some(v) => v,
                    None => m.transform_point3(DVec3::ZERO),
                };
                let intensity = self.spectrum(&mut p, "intensity")?.unwrap_or(Spec::Const(1.0));
                let (spec, scale) = intensity.light();
                let mut body = format!(
                    "type = \"{kind}\"\nposition = {}\nintensity = {}\nspectrum = {spec}",
                    tv(at),
                    tn(scale)
                );
                if kind == "spot" {
                    // Mitsuba's spot shines along +z of to_world; its falloff is linear in angle.
                    let axis = m.transform_vector3(DVec3::Z);
                    if axis.length() == 0.0 || !axis.is_finite() {
                        return Err(self.err(e, p.field("to_world"), "the spot's to_world maps +z to zero"));
                    }
                    let cutoff = self.float(&mut p, "cutoff_angle")?.unwrap_or(20.0);
                    let beam = self.float(&mut p, "beam_width")?.unwrap_or(0.75 * cutoff);
                    body.push_str(&format!(
                        "\ndirection = {}\ncutoff_angle = {}\nbeam_width = {}\nfalloff = \"angle\"",
                        tv(axis.normalize()),
                        tn(cutoff),
                        tn(beam)
                    ));
                }
                self.note(e, ReportKind::Mapped, e.label(), format!("→ [[light]] {kind}"));
                self.out.tables.push(("[[light]]".into(), body, o));
            }
            "projector" => {
                return Err(self.err(
                    e,
                    e.label(),
                    "`projector` emitters are not supported: glint has no projector lights".to_string(),
                ))
            }
            other => {
                return Err(self.err(
                    e,
                    e.label(),
                    format!("unsupported emitter type `{other}` (supported: {EMITTERS})"),
                ))
            }
        }
        self.finish(p);
        Ok(())
    }
}

// ---- geometry helpers --------------------------------------------------------------------

/// Whether a linear map is (numerically) singular.
fn singular(m: DMat3) -> bool {
    let d = m.determinant().abs();
    d.is_nan() || d <= 1e-12
}

/// `g` with unshared vertices and face normals.
pub(super) fn flat(g: &Geometry) -> Geometry {
    let mut out = Geometry::default();
    for t in &g.indices {
        let n = tri_cross(&g.positions, t).normalize_or_zero();
        let base = out.positions.len() as u32;
        for &i in t {
            out.positions.push(g.positions[i as usize]);
            out.normals.push(n);
            if let Some(&uv) = g.uvs.get(i as usize) {
                out.uvs.push(uv);
            }
        }
        out.indices.push([base, base + 1, base + 2]);
    }
    out
}

/// Flip triangles whose winding disagrees with their vertex normals (as the OBJ loader does).
pub(super) fn orient_to_normals(g: &mut Geometry) {
    for t in &mut g.indices {
        let ng = tri_cross(&g.positions, t);
        let ns: Vec3 = t.iter().map(|&i| g.normals[i as usize]).sum();
        if ng.dot(ns) < 0.0 {
            t.swap(1, 2);
        }
    }
}

/// Resample an equirectangular map from Mitsuba's envmap orientation (local direction m:
/// u = atan2(m.x, −m.z)/2π, v = acos(m.y)/π, world = to_world · m) to glint's
/// (model::EnvironmentMap: ω = (sin θ cos φ, cos θ, sin θ sin φ), u = φ/2π, v = θ/π).
fn resample_envmap(map: &mut crate::scene::EnvironmentMap, to_world: DMat3) {
    let inv = to_world.inverse();
    let (w, h) = (map.width as usize, map.height as usize);
    let src = std::mem::take(&mut map.rgb);
    let at = |x: i64, y: i64| -> [f32; 3] {
        let x = x.rem_euclid(w as i64) as usize;
        let y = y.clamp(0, h as i64 - 1) as usize;
        src[y * w + x]
    };
    let pi = std::f64::consts::PI;
    let mut out = Vec::with_capacity(w * h);
    for y in 0..h {
        let theta = pi * (y as f64 + 0.5) / h as f64;
        for x in 0..w {
            let phi = 2.0 * pi * (x as f64 + 0.5) / w as f64;
            let g = DVec3::new(theta.sin() * phi.cos(), theta.cos(), theta.sin() * phi.sin());
            let m = (inv * g).normalize_or_zero();
            let u = (m.x.atan2(-m.z) / (2.0 * pi)).rem_euclid(1.0);
            let v = m.y.clamp(-1.0, 1.0).acos() / pi;
            let (fx, fy) = (u * w as f64 - 0.5, v * h as f64 - 0.5);
            let (x0, y0) = (fx.floor() as i64, fy.floor() as i64);
            let (tx, ty) = ((fx - x0 as f64) as f32, (fy - y0 as f64) as f32);
            let mix =
                |a: [f32; 3], b: [f32; 3], t: f32| -> [f32; 3] { std::array::from_fn(|k| a[k] * (1.0 - t) + b[k] * t) };
            out.push(mix(
                mix(at(x0, y0), at(x0 + 1, y0), tx),
                mix(at(x0, y0 + 1), at(x0 + 1, y0 + 1), tx),
                ty,
            ));
        }
    }
    map.rgb = out;
}

#[cfg(test)]
#[path = "tests.rs"]
mod tests;
