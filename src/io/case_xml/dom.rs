//! A minimal element tree over quick-xml, remembering each element's line and byte span.
//!
//! Case.xml files are small (kilobytes), and DualSPHysics reads them by path
//! (`case.execution.constants.dp`), so a tree is simpler to query than a streaming reader; the
//! spans let us hand out the raw text of sections (e.g. `<motion>`) parsed elsewhere.

use crate::io::error::{Error, Result};
use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;

#[derive(Debug, Clone)]
pub(crate) struct Node {
    pub name: String,
    pub attrs: Vec<(String, String)>,
    pub children: Vec<Node>,
    pub line: u64,
    /// Byte range of the whole element in the source (`<name` ... `</name>` or `/>`).
    pub start: usize,
    pub end: usize,
}

impl Node {
    /// Child elements with this name (elements starting with `_` are never returned by
    /// name lookups of real names, so GenCase's `_summary` etc. are ignored naturally).
    pub fn child(&self, name: &str) -> Option<&Node> {
        self.children.iter().find(|c| c.name == name)
    }
    pub fn attr(&self, name: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == name)
            .map(|(_, v)| v.as_str())
    }
}

/// Line number (1-based) of byte offset `pos` in `src`.
pub(crate) fn line_of(src: &str, pos: usize) -> u64 {
    1 + src.as_bytes()[..pos.min(src.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count() as u64
}

fn make_node(src: &str, e: &BytesStart, start: usize, file: &str) -> Result<Node> {
    let name = e.name().as_ref().to_string();
    let line = line_of(src, start);
    let mut attrs = Vec::new();
    for a in e.attributes() {
        let a = a.map_err(|err| Error::Xml {
            file: file.to_string(),
            line,
            element: name.clone(),
            msg: format!("expected well-formed attributes: {err}"),
        })?;
        let key = a.key.as_ref().to_string();
        let val = a
            .normalized_value(quick_xml::XmlVersion::Implicit1_0)
            .map_err(|err| Error::Xml {
                file: file.to_string(),
                line,
                element: name.clone(),
                msg: format!("attribute \"{key}\": expected a valid value: {err}"),
            })?
            .into_owned();
        attrs.push((key, val));
    }
    Ok(Node {
        name,
        attrs,
        children: Vec::new(),
        line,
        start,
        end: start,
    })
}

/// Parses the whole document and returns its root element.
pub(crate) fn parse(src: &str, file: &str) -> Result<Node> {
    let mut r = Reader::from_str(src);
    r.config_mut().trim_text(true);
    let mut stack: Vec<Node> = Vec::new();
    let mut root: Option<Node> = None;
    loop {
        let before = r.buffer_position() as usize;
        let ev = r.read_event().map_err(|err| {
            let pos = r.error_position() as usize;
            Error::Xml {
                file: file.to_string(),
                line: line_of(src, pos),
                element: stack.last().map_or("?".into(), |n| n.name.clone()),
                msg: format!("expected well-formed XML: {err}"),
            }
        })?;
        let after = r.buffer_position() as usize;
        // The event may start after skipped whitespace; find its '<'.
        let start = src
            .get(before..after)
            .and_then(|s| s.find('<'))
            .map_or(before, |k| before + k);
        match ev {
            Event::Start(e) => stack.push(make_node(src, &e, start, file)?),
            Event::Empty(e) => {
                let mut n = make_node(src, &e, start, file)?;
                n.end = after;
                match stack.last_mut() {
                    Some(p) => p.children.push(n),
                    None => root = root.or(Some(n)),
                }
            }
            Event::End(_) => {
                if let Some(mut n) = stack.pop() {
                    n.end = after;
                    match stack.last_mut() {
                        Some(p) => p.children.push(n),
                        None => root = root.or(Some(n)),
                    }
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    if let Some(n) = stack.last() {
        return Err(Error::Xml {
            file: file.to_string(),
            line: n.line,
            element: n.name.clone(),
            msg: "expected a closing tag before the end of the file".into(),
        });
    }
    root.ok_or_else(|| Error::Xml {
        file: file.to_string(),
        line: 1,
        element: "case".into(),
        msg: "expected a root element".into(),
    })
}
