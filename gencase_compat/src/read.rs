//! Typed access to attributes with error locations (file, row, element) and `#` expressions.

use crate::error::{GenCaseError, Result};
use crate::expr::{self, Vars};
use crate::xml::Element;
use std::path::PathBuf;

/// Reading context: the file (for error messages) and the variable table.
#[derive(Debug, Clone)]
pub struct Ctx {
    /// Definition file.
    pub file: PathBuf,
    /// Variables (predefined and user).
    pub vars: Vars,
}

/// Attributes allowed on every element.
const ALWAYS: [&str; 2] = ["comment", "units_comment"];

impl Ctx {
    /// Error located at an element.
    pub fn err(&self, e: &Element, msg: impl Into<String>) -> GenCaseError {
        GenCaseError {
            file: self.file.clone(),
            line: e.line,
            element: e.name.clone(),
            message: msg.into(),
        }
    }
    /// Reject attributes outside `allowed` (plus `comment`/`units_comment`).
    pub fn check_attrs(&self, e: &Element, allowed: &[&str]) -> Result<()> {
        for (k, _) in &e.attrs {
            if !allowed.contains(&k.as_str()) && !ALWAYS.contains(&k.as_str()) {
                let exp = if allowed.is_empty() {
                    "no attributes".to_string()
                } else {
                    format!("one of: {}", allowed.join(", "))
                };
                return Err(self.err(e, format!("unknown attribute '{k}' (expected {exp})")));
            }
        }
        Ok(())
    }
    /// Reject child elements outside `allowed` (children starting with `_` are comments).
    pub fn check_children(&self, e: &Element, allowed: &[&str]) -> Result<()> {
        for c in e.active_elements() {
            if !allowed.contains(&c.name.as_str()) {
                return Err(self.err(
                    c,
                    format!(
                        "unknown element inside <{}> (expected {})",
                        e.name,
                        allowed.join(", ")
                    ),
                ));
            }
        }
        Ok(())
    }
    /// Required numeric attribute.
    pub fn num(&self, e: &Element, name: &str) -> Result<f64> {
        self.num_opt(e, name)?
            .ok_or_else(|| self.err(e, format!("missing attribute '{name}' (a number)")))
    }
    /// Optional numeric attribute.
    pub fn num_opt(&self, e: &Element, name: &str) -> Result<Option<f64>> {
        match e.attr(name) {
            None => Ok(None),
            Some(s) => expr::eval_num(s, &self.vars)
                .map(Some)
                .map_err(|m| self.err(e, format!("attribute '{name}': {m}"))),
        }
    }
    /// Numeric attribute with default.
    pub fn num_or(&self, e: &Element, name: &str, d: f64) -> Result<f64> {
        Ok(self.num_opt(e, name)?.unwrap_or(d))
    }
    /// Required integer attribute.
    pub fn int(&self, e: &Element, name: &str) -> Result<i64> {
        self.int_opt(e, name)?
            .ok_or_else(|| self.err(e, format!("missing attribute '{name}' (an integer)")))
    }
    /// Optional integer attribute.
    pub fn int_opt(&self, e: &Element, name: &str) -> Result<Option<i64>> {
        let Some(s) = e.attr(name) else {
            return Ok(None);
        };
        let v = if s.trim_start().starts_with('#') {
            self.num(e, name)?
        } else {
            let t = s.trim();
            return t
                .parse::<i64>()
                .map(Some)
                .map_err(|_| self.err(e, format!("attribute '{name}': '{s}' is not an integer")));
        };
        if v.fract() != 0.0 || !v.is_finite() {
            return Err(self.err(e, format!("attribute '{name}': {v} is not an integer")));
        }
        Ok(Some(v as i64))
    }
    /// Optional boolean attribute (`true`/`false` any case, `1`/`0`).
    pub fn bool_opt(&self, e: &Element, name: &str) -> Result<Option<bool>> {
        let Some(s) = e.attr(name) else {
            return Ok(None);
        };
        let t = s.trim();
        if let Some(x) = t.strip_prefix('#') {
            let v = expr::eval(x, &self.vars)
                .map_err(|m| self.err(e, format!("attribute '{name}': {m}")))?;
            return match v {
                expr::Value::Num(n) => Ok(Some(n != 0.0)),
                expr::Value::Str(_) => {
                    Err(self.err(e, format!("attribute '{name}': not a boolean")))
                }
            };
        }
        match t.to_ascii_lowercase().as_str() {
            "true" | "1" => Ok(Some(true)),
            "false" | "0" => Ok(Some(false)),
            _ => Err(self.err(
                e,
                format!("attribute '{name}': '{s}' is not a boolean (true/false/1/0)"),
            )),
        }
    }
    /// Boolean attribute with default.
    pub fn bool_or(&self, e: &Element, name: &str, d: bool) -> Result<bool> {
        Ok(self.bool_opt(e, name)?.unwrap_or(d))
    }
    /// Required text attribute with `[expr]` substitution.
    pub fn text(&self, e: &Element, name: &str) -> Result<String> {
        let s = e
            .attr(name)
            .ok_or_else(|| self.err(e, format!("missing attribute '{name}'")))?;
        expr::substitute(s, &self.vars).map_err(|m| self.err(e, format!("attribute '{name}': {m}")))
    }
    /// `x y z` attributes (each defaulting to `d` when absent if `d` is given).
    pub fn xyz(&self, e: &Element, d: Option<f64>) -> Result<[f64; 3]> {
        let mut o = [0.0; 3];
        for (i, n) in ["x", "y", "z"].iter().enumerate() {
            o[i] = match d {
                Some(d) => self.num_or(e, n, d)?,
                None => self.num(e, n)?,
            };
        }
        Ok(o)
    }
    /// Required child element.
    pub fn child<'a>(&self, e: &'a Element, name: &str) -> Result<&'a Element> {
        e.child(name)
            .ok_or_else(|| self.err(e, format!("missing child element <{name}>")))
    }
    /// `active` attribute (absent = true).
    pub fn active(&self, e: &Element) -> Result<bool> {
        self.bool_or(e, "active", true)
    }
}
