//! [`SceneError`]: a scene-file error with its position (`file:line:column`) and the dotted
//! path of the offending field, plus the helpers that turn byte offsets and toml errors
//! into that form.

use serde::de::{self, Deserialize, Deserializer, MapAccess, SeqAccess, Visitor};
use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};
use toml::Spanned;

/// An error in a scene file. Displays as `{file}:{line}:{column}: {field}: {message}`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SceneError {
    /// The scene file (as given to `load` / `load_str`).
    pub file: PathBuf,
    /// 1-based line of the offending text.
    pub line: usize,
    /// 1-based column (in characters) of the offending text.
    pub column: usize,
    /// Dotted path of the field, e.g. `camera.resolution` or `shape[2].file`.
    pub field: String,
    pub message: String,
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}:{}:{}: {}: {}",
            self.file.display(),
            self.line,
            self.column,
            self.field,
            self.message
        )
    }
}

impl std::error::Error for SceneError {}

/// 1-based (line, column) of byte `offset` in `text` (column counted in characters).
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let mut off = offset.min(text.len());
    while !text.is_char_boundary(off) {
        off -= 1;
    }
    let before = &text[..off];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = before[line_start..].chars().count() + 1;
    (line, column)
}

/// Builds [`SceneError`]s for one scene text.
pub(crate) struct ErrCtx<'a> {
    pub file: &'a Path,
    pub text: &'a str,
}

impl ErrCtx<'_> {
    /// An error at byte offset `span.start`.
    pub fn at(&self, span: Range<usize>, field: impl Into<String>, message: impl Into<String>) -> SceneError {
        let (line, column) = line_column(self.text, span.start);
        SceneError {
            file: self.file.to_path_buf(),
            line,
            column,
            field: field.into(),
            message: message.into(),
        }
    }

    /// An error at the start of the file.
    pub fn at_start(&self, field: impl Into<String>, message: impl Into<String>) -> SceneError {
        self.at(0..0, field, message)
    }

    /// Convert a toml syntax error (the document is not valid TOML).
    pub fn syntax(&self, e: &toml::de::Error) -> SceneError {
        let span = e.span().unwrap_or(0..0);
        self.at(span, "toml", format!("TOML syntax error: {}", one_line(e.message())))
    }

    /// Convert a toml deserialisation error (valid TOML, wrong schema) using the span tree
    /// of the document to name the field.
    pub fn schema(&self, e: &toml::de::Error, tree: &Node) -> SceneError {
        self.schema_at(e.message(), e.span(), tree)
    }

    /// A deserialisation error's `message` at `span` (toml or toml_edit), with the field named
    /// from the span tree.
    pub fn schema_at(&self, message: &str, span: Option<Range<usize>>, tree: &Node) -> SceneError {
        let message = one_line(message);
        let mut path = Vec::new();
        if let Some(span) = &span {
            tree.path_to(span.start, &mut path);
        }
        // serde's "missing field `x`" is reported at the enclosing table: name the field.
        if let Some(name) = message
            .strip_prefix("missing field `")
            .and_then(|r| r.split('`').next())
        {
            path.push(Seg::Key(name.to_string()));
        }
        let span = span.unwrap_or(0..0);
        let field = if path.is_empty() {
            "scene".to_string()
        } else {
            format_path(&path)
        };
        self.at(span, field, message)
    }
}

/// toml's messages may span several lines; join them with "; ".
fn one_line(msg: &str) -> String {
    msg.lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join("; ")
}

/// A number for a message: plain when moderate, scientific when huge or tiny.
pub(crate) fn fmt_num(x: f64) -> String {
    if x.is_finite() && x != 0.0 && !(1e-4..1e7).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// One step of a field path.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Seg {
    Key(String),
    Index(usize),
}

pub(crate) fn format_path(path: &[Seg]) -> String {
    let mut s = String::new();
    for seg in path {
        match seg {
            Seg::Key(k) => {
                if !s.is_empty() {
                    s.push('.');
                }
                s.push_str(k);
            }
            Seg::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

/// The shape of a TOML document with the byte span of every key and value, used to find
/// which field a toml error offset belongs to.
#[derive(Debug)]
pub(crate) enum Node {
    Table(Vec<(Spanned<String>, Spanned<Node>)>),
    Array(Vec<Spanned<Node>>),
    Leaf,
}

fn contains(span: &Range<usize>, off: usize) -> bool {
    span.start <= off && (off < span.end || span.start == span.end)
}

impl Node {
    /// Append to `path` the route to the innermost key or value whose span contains `off`.
    /// Returns false (leaving `path` unchanged) when nothing contains it.
    pub fn path_to(&self, off: usize, path: &mut Vec<Seg>) -> bool {
        match self {
            Node::Leaf => false,
            Node::Table(entries) => {
                for (k, v) in entries {
                    if contains(&k.span(), off) {
                        path.push(Seg::Key(k.get_ref().clone()));
                        return true;
                    }
                    path.push(Seg::Key(k.get_ref().clone()));
                    if v.get_ref().path_to(off, path) || contains(&v.span(), off) {
                        return true;
                    }
                    path.pop();
                }
                false
            }
            Node::Array(items) => {
                for (i, v) in items.iter().enumerate() {
                    path.push(Seg::Index(i));
                    if v.get_ref().path_to(off, path) || contains(&v.span(), off) {
                        return true;
                    }
                    path.pop();
                }
                false
            }
        }
    }
}

impl<'de> Deserialize<'de> for Node {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Node;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("any TOML value")
            }
            fn visit_bool<E: de::Error>(self, _: bool) -> Result<Node, E> {
                Ok(Node::Leaf)
            }
            fn visit_i64<E: de::Error>(self, _: i64) -> Result<Node, E> {
                Ok(Node::Leaf)
            }
            fn visit_u64<E: de::Error>(self, _: u64) -> Result<Node, E> {
                Ok(Node::Leaf)
            }
            fn visit_f64<E: de::Error>(self, _: f64) -> Result<Node, E> {
                Ok(Node::Leaf)
            }
            fn visit_str<E: de::Error>(self, _: &str) -> Result<Node, E> {
                Ok(Node::Leaf)
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut a: A) -> Result<Node, A::Error> {
                let mut items = Vec::new();
                while let Some(v) = a.next_element::<Spanned<Node>>()? {
                    items.push(v);
                }
                Ok(Node::Array(items))
            }
            fn visit_map<A: MapAccess<'de>>(self, mut a: A) -> Result<Node, A::Error> {
                let mut entries = Vec::new();
                while let Some(k) = a.next_key::<Spanned<String>>()? {
                    let v = a.next_value::<Spanned<Node>>()?;
                    entries.push((k, v));
                }
                Ok(Node::Table(entries))
            }
        }
        d.deserialize_any(V)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_column_counts_chars() {
        let t = "ab\ncdé\nx";
        assert_eq!(line_column(t, 0), (1, 1));
        assert_eq!(line_column(t, 3), (2, 1));
        assert_eq!(line_column(t, 8), (3, 1)); // after "é" (2 bytes) and '\n'
        assert_eq!(line_column(t, 6), (2, 3)); // inside "é": snapped back to its start
        assert_eq!(line_column(t, 100), (3, 2));
    }

    #[test]
    fn display_format() {
        let e = SceneError {
            file: "a/b.toml".into(),
            line: 3,
            column: 7,
            field: "camera.fov".into(),
            message: "bad".into(),
        };
        assert_eq!(e.to_string(), "a/b.toml:3:7: camera.fov: bad");
    }

    #[test]
    fn span_tree_paths() {
        let text = "[camera]\nfov = 3\n[[shape]]\na = 1\n[[shape]]\nb = { c = [1, 2] }\n";
        let tree: Node = toml::from_str(text).unwrap();
        let find = |needle: &str| {
            let mut p = Vec::new();
            tree.path_to(text.find(needle).unwrap(), &mut p);
            format_path(&p)
        };
        assert_eq!(find("3"), "camera.fov");
        assert_eq!(find("fov"), "camera.fov");
        assert_eq!(find("a ="), "shape[0].a");
        assert_eq!(find("c ="), "shape[1].b.c");
        assert_eq!(find("2]"), "shape[1].b.c[1]");
    }
}
