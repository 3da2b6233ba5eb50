//! Reading a `[[material]]` table into its kind's model: each kind deserializes its own serde
//! struct (`deny_unknown_fields`) from the table's fields other than `name`, `type` and
//! `emission`, then validates it (`ParseMaterial::parse`).

use crate::scene::load::{Builder, R};
use serde::de::DeserializeOwned;
use std::ops::Range;

/// One material table as its kind's parser sees it.
pub(crate) struct KindCx {
    /// The material's index in the file.
    pub index: usize,
    /// Its `type`.
    pub type_name: &'static str,
    /// Where `type` is written (errors about missing fields point there).
    pub type_span: Range<usize>,
    /// The kind's fields (the table without `name`, `type` and `emission`), spans intact.
    pub table: toml_edit::Table,
}

impl KindCx {
    /// The dotted name of field `name` of this material.
    pub fn field(&self, name: &str) -> String {
        format!("material[{}].{name}", self.index)
    }

    /// `v`, or an error that the kind needs field `name` (`what` says what it is).
    pub fn need<'v, T>(&self, b: &Builder, v: &'v Option<T>, name: &str, what: &str) -> R<&'v T> {
        match v {
            Some(v) => Ok(v),
            None => b.err(
                self.type_span.clone(),
                &self.field(name),
                format!("a `{}` material needs `{name}` ({what})", self.type_name),
            ),
        }
    }
}

/// A material kind's TOML reader.
pub(crate) trait ParseMaterial: Sized {
    /// Its fields, as written.
    type Raw: DeserializeOwned;
    /// Validates the fields into the model.
    fn parse(b: &mut Builder, raw: Self::Raw, cx: &KindCx) -> R<Self>;
}

/// Deserializes `T::Raw` from the table and parses it. An unknown field gets the message that
/// names the fields the kind takes.
pub(crate) fn parse_as<T: ParseMaterial>(b: &mut Builder, cx: &KindCx) -> R<T> {
    let doc = toml_edit::DocumentMut::from(cx.table.clone());
    let raw: T::Raw = match toml_edit::de::from_document(doc) {
        Ok(raw) => raw,
        Err(e) => {
            let message = e.message();
            let unknown = message
                .strip_prefix("unknown field `")
                .and_then(|r| r.split('`').next())
                .filter(|name| cx.table.key(name).and_then(|k| k.span()) == e.span());
            // Point at the value, as every other field error does.
            let at = unknown
                .and_then(|name| cx.table.get(name).and_then(|v| v.span()))
                .or(e.span());
            if let (Some(name), Some(span)) = (unknown, at) {
                let mut takes = vec!["name", "type"];
                takes.extend(serde_fields::<T::Raw>());
                takes.push("emission");
                return b.err(
                    span,
                    &cx.field(name),
                    format!(
                        "`{name}` is not a field of a `{}` material (it takes: {})",
                        cx.type_name,
                        takes.join(", ")
                    ),
                );
            }
            return Err(b.schema_error(message, e.span()));
        }
    };
    T::parse(b, raw, cx)
}

/// The field names of a serde struct, as its derived `Deserialize` declares them.
fn serde_fields<T: DeserializeOwned>() -> &'static [&'static str] {
    use serde::de::{self, Visitor};
    struct Capture(&'static [&'static str]);
    impl<'de> de::Deserializer<'de> for &mut Capture {
        type Error = de::value::Error;
        fn deserialize_any<V: Visitor<'de>>(self, _v: V) -> Result<V::Value, Self::Error> {
            Err(de::Error::custom("not a struct"))
        }
        fn deserialize_struct<V: Visitor<'de>>(
            self,
            _name: &'static str,
            fields: &'static [&'static str],
            _v: V,
        ) -> Result<V::Value, Self::Error> {
            self.0 = fields;
            Err(de::Error::custom("captured"))
        }
        serde::forward_to_deserialize_any! {
            bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf
            option unit unit_struct newtype_struct seq tuple tuple_struct map enum identifier
            ignored_any
        }
    }
    let mut c = Capture(&[]);
    let _ = T::deserialize(&mut c);
    c.0
}

/// The `[[material]]` tables of a scene text, in order (array-of-tables or inline tables).
pub(crate) fn material_tables(text: &str) -> Vec<toml_edit::Table> {
    let Ok(doc) = toml_edit::ImDocument::parse(text) else {
        return Vec::new();
    };
    match doc.get("material") {
        Some(toml_edit::Item::ArrayOfTables(a)) => a.iter().cloned().collect(),
        Some(toml_edit::Item::Value(toml_edit::Value::Array(a))) => a
            .iter()
            .filter_map(|v| v.as_inline_table().map(|t| t.clone().into_table()))
            .collect(),
        _ => Vec::new(),
    }
}
