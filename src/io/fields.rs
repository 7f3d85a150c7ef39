//! Typed access to an item's values for the file-kind modules.
//!
//! It records which values were taken so that whatever a file carries beyond the documented
//! list ends up in an `extra` list, in file order, and is written back: that is what lets the
//! typed structs round-trip real files exactly without modelling every optional value.

use super::error::{Error, Result};
use super::jbd::{FromValue, Item, Value};

pub(crate) struct Fields<'a> {
    item: &'a Item,
    file: &'a str,
    used: Vec<bool>,
}

impl<'a> Fields<'a> {
    pub fn new(item: &'a Item, file: &'a str) -> Self {
        Fields {
            item,
            file,
            used: vec![false; item.values.len()],
        }
    }

    /// An optional value: absent is `None`, present with another type is an error.
    pub fn opt<T: FromValue>(&mut self, name: &str) -> Result<Option<T>> {
        let Some(k) = self.item.values.iter().position(|(n, _)| n == name) else {
            return Ok(None);
        };
        self.used[k] = true;
        let v = &self.item.values[k].1;
        T::from_value(v).map(Some).ok_or_else(|| {
            Error::content(
                self.file,
                format!(
                    "item \"{}\": expected value \"{name}\" of type {}, found type {}",
                    self.item.name,
                    T::TYPE.name(),
                    v.type_code().name()
                ),
            )
        })
    }

    /// A required value.
    pub fn req<T: FromValue>(&mut self, name: &str) -> Result<T> {
        self.opt(name)?.ok_or_else(|| {
            Error::content(
                self.file,
                format!(
                    "item \"{}\": expected value \"{name}\" of type {}, it is absent",
                    self.item.name,
                    T::TYPE.name()
                ),
            )
        })
    }

    /// The values not taken, in file order.
    pub fn rest(self) -> Vec<(String, Value)> {
        self.item
            .values
            .iter()
            .zip(self.used)
            .filter(|(_, u)| !u)
            .map(|(nv, _)| nv.clone())
            .collect()
    }
}

/// Sets `name` only when `v` is `Some`.
pub(crate) fn put_opt<T: Into<Value>>(it: &mut Item, name: &str, v: Option<T>) {
    if let Some(v) = v {
        it.put(name, v);
    }
}

/// Appends extra values (those a typed struct does not model) after the modelled ones.
pub(crate) fn put_extra(it: &mut Item, extra: &[(String, Value)]) {
    for (n, v) in extra {
        it.set_value(n, v.clone());
    }
}
