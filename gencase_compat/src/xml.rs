//! A small XML tree with row numbers, read with quick-xml and written back in the TinyXML style GenCase
//! uses for `Case.xml` (4-space indent, `<a x="1" />`, text-only elements on one line). GenCase writes
//! the *input* document back with additions, so the tree keeps attribute text verbatim and comments.

use crate::error::{GenCaseError, Result};
use quick_xml::events::Event;
use quick_xml::Reader;
use std::path::Path;

/// One node of the tree.
#[derive(Debug, Clone, PartialEq)]
pub enum Node {
    /// An element.
    Element(Element),
    /// `<!-- text -->`.
    Comment(String),
    /// Non-blank character data (already unescaped).
    Text(String),
}

/// An element with attributes in document order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Element {
    /// Tag name.
    pub name: String,
    /// Attributes (name, unescaped value) in document order.
    pub attrs: Vec<(String, String)>,
    /// Child nodes.
    pub children: Vec<Node>,
    /// 1-based row of the start tag.
    pub line: usize,
}

/// A parsed document: declaration, nodes before the root (comments), root element.
#[derive(Debug, Clone, PartialEq)]
pub struct Document {
    /// Raw declaration content, e.g. `xml version="1.0" encoding="UTF-8" `.
    pub decl: Option<String>,
    /// Comments before the root element.
    pub prolog: Vec<Node>,
    /// The root element.
    pub root: Element,
}

impl Element {
    /// New element without attributes.
    pub fn new(name: &str) -> Self {
        Element {
            name: name.to_string(),
            ..Default::default()
        }
    }
    /// Builder: append an attribute.
    pub fn with(mut self, k: &str, v: impl Into<String>) -> Self {
        self.attrs.push((k.to_string(), v.into()));
        self
    }
    /// Raw attribute text.
    pub fn attr(&self, name: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == name)
            .map(|(_, v)| v.as_str())
    }
    /// Set or append an attribute (keeps the position of an existing one).
    pub fn set_attr(&mut self, name: &str, v: impl Into<String>) {
        let v = v.into();
        if let Some(a) = self.attrs.iter_mut().find(|(k, _)| k == name) {
            a.1 = v;
        } else {
            self.attrs.push((name.to_string(), v));
        }
    }
    /// Child elements (comments and text skipped).
    pub fn elements(&self) -> impl Iterator<Item = &Element> {
        self.children.iter().filter_map(|n| match n {
            Node::Element(e) => Some(e),
            _ => None,
        })
    }
    /// Child elements that are not commented out with a leading `_`.
    pub fn active_elements(&self) -> impl Iterator<Item = &Element> {
        self.elements().filter(|e| !e.name.starts_with('_'))
    }
    /// First child element with this name.
    pub fn child(&self, name: &str) -> Option<&Element> {
        self.elements().find(|e| e.name == name)
    }
    /// Mutable first child element with this name.
    pub fn child_mut(&mut self, name: &str) -> Option<&mut Element> {
        self.children.iter_mut().find_map(|n| match n {
            Node::Element(e) if e.name == name => Some(e),
            _ => None,
        })
    }
    /// Concatenated text content of the element.
    pub fn text(&self) -> String {
        let mut s = String::new();
        for n in &self.children {
            if let Node::Text(t) = n {
                s.push_str(t);
            }
        }
        s
    }
    /// Append a child element.
    pub fn push(&mut self, e: Element) {
        self.children.push(Node::Element(e));
    }
}

fn unescape(raw: &str) -> String {
    if !raw.contains('&') {
        return raw.to_string();
    }
    let mut out = String::with_capacity(raw.len());
    let mut rest = raw;
    while let Some(p) = rest.find('&') {
        out.push_str(&rest[..p]);
        let after = &rest[p + 1..];
        if let Some(e) = after.find(';') {
            let ent = &after[..e];
            if let Some(c) = resolve_entity(ent) {
                out.push(c);
                rest = &after[e + 1..];
                continue;
            }
        }
        out.push('&');
        rest = after;
    }
    out.push_str(rest);
    out
}

fn resolve_entity(ent: &str) -> Option<char> {
    match ent {
        "lt" => Some('<'),
        "gt" => Some('>'),
        "amp" => Some('&'),
        "quot" => Some('"'),
        "apos" => Some('\''),
        _ => {
            let num = ent.strip_prefix('#')?;
            let v = if let Some(h) = num.strip_prefix('x') {
                u32::from_str_radix(h, 16).ok()?
            } else {
                num.parse().ok()?
            };
            char::from_u32(v)
        }
    }
}

fn line_at(src: &str, pos: usize, cache: &mut (usize, usize)) -> usize {
    // Rows are counted incrementally: events arrive in document order.
    let pos = pos.min(src.len());
    if pos >= cache.0 {
        cache.1 += src.as_bytes()[cache.0..pos]
            .iter()
            .filter(|&&b| b == b'\n')
            .count();
        cache.0 = pos;
    }
    cache.1 + 1
}

/// Parse XML text; `file` only labels errors.
pub fn parse_str(src: &str, file: &Path) -> Result<Document> {
    let err = |line: usize, msg: String| GenCaseError {
        file: file.to_path_buf(),
        line,
        element: String::new(),
        message: msg,
    };
    let mut reader = Reader::from_str(src);
    let mut stack: Vec<Element> = Vec::new();
    let mut decl = None;
    let mut prolog = Vec::new();
    let mut root: Option<Element> = None;
    let mut cache = (0usize, 0usize);
    loop {
        let before = reader.buffer_position() as usize;
        let ev = reader.read_event().map_err(|e| {
            let l = line_at(src, reader.buffer_position() as usize, &mut cache);
            err(l, format!("malformed XML: {e}"))
        })?;
        // The event starts after leading whitespace of the span we just consumed.
        let start = before + src[before.min(src.len())..].len()
            - src[before.min(src.len())..].trim_start().len();
        let line = line_at(src, start, &mut cache);
        match ev {
            Event::Decl(d) => {
                decl = Some(d.to_string());
            }
            Event::Start(s) => {
                let el = build_element(&s, line, file)?;
                stack.push(el);
            }
            Event::Empty(s) => {
                let el = build_element(&s, line, file)?;
                close(&mut stack, &mut root, el, file, line)?;
            }
            Event::End(_) => {
                let el = stack
                    .pop()
                    .ok_or_else(|| err(line, "unexpected end tag".into()))?;
                close(&mut stack, &mut root, el, file, line)?;
            }
            Event::Text(t) => {
                let s = t.to_string();
                push_text(&mut stack, &unescape(&s));
            }
            Event::GeneralRef(r) => {
                let s = r.to_string();
                match resolve_entity(&s) {
                    Some(c) => push_text(&mut stack, &c.to_string()),
                    None => return Err(err(line, format!("unknown entity '&{s};'"))),
                }
            }
            Event::CData(t) => {
                let s = t.to_string();
                push_text(&mut stack, &s);
            }
            Event::Comment(c) => {
                let s = c.to_string();
                match stack.last_mut() {
                    Some(p) => p.children.push(Node::Comment(s)),
                    None if root.is_none() => prolog.push(Node::Comment(s)),
                    None => {}
                }
            }
            Event::PI(_) | Event::DocType(_) => {}
            Event::Eof => break,
        }
    }
    if !stack.is_empty() {
        let l = line_at(src, src.len(), &mut cache);
        return Err(err(
            l,
            format!("element <{}> is not closed", stack[stack.len() - 1].name),
        ));
    }
    let root = root.ok_or_else(|| err(1, "no root element".into()))?;
    // Whitespace-only text is layout, not content.
    Ok(Document {
        decl,
        prolog,
        root: strip_blank(root),
    })
}

fn build_element(
    s: &quick_xml::events::BytesStart<'_>,
    line: usize,
    file: &Path,
) -> Result<Element> {
    let name = s.name().as_ref().to_string();
    let mut el = Element {
        name,
        line,
        ..Default::default()
    };
    for a in s.attributes() {
        let a = a.map_err(|e| GenCaseError {
            file: file.to_path_buf(),
            line,
            element: el.name.clone(),
            message: format!("malformed attribute: {e}"),
        })?;
        let k = a.key.as_ref().to_string();
        let v = unescape(&a.value);
        el.attrs.push((k, v));
    }
    Ok(el)
}

fn push_text(stack: &mut [Element], s: &str) {
    if let Some(p) = stack.last_mut() {
        if let Some(Node::Text(t)) = p.children.last_mut() {
            t.push_str(s);
        } else {
            p.children.push(Node::Text(s.to_string()));
        }
    }
}

fn close(
    stack: &mut [Element],
    root: &mut Option<Element>,
    el: Element,
    file: &Path,
    line: usize,
) -> Result<()> {
    match stack.last_mut() {
        Some(p) => p.children.push(Node::Element(el)),
        None => {
            if root.is_some() {
                return Err(GenCaseError {
                    file: file.to_path_buf(),
                    line,
                    element: el.name,
                    message: "more than one root element".into(),
                });
            }
            *root = Some(el);
        }
    }
    Ok(())
}

fn strip_blank(mut e: Element) -> Element {
    let mut out = Vec::with_capacity(e.children.len());
    for n in e.children.drain(..) {
        match n {
            Node::Text(t) if t.trim().is_empty() => {}
            Node::Element(c) => out.push(Node::Element(strip_blank(c))),
            other => out.push(other),
        }
    }
    e.children = out;
    e
}

/// Read and parse a file.
pub fn parse_file(path: &Path) -> Result<Document> {
    let src = std::fs::read_to_string(path).map_err(|e| GenCaseError {
        file: path.to_path_buf(),
        line: 0,
        element: String::new(),
        message: format!("cannot read file: {e}"),
    })?;
    parse_str(&src, path)
}

fn escape_attr(v: &str) -> String {
    // TinyXML escapes & and " (and writes < and > back as themselves, as GenCase does).
    v.replace('&', "&amp;").replace('"', "&quot;")
}

fn escape_text(v: &str) -> String {
    v.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Write one element (and its subtree) at `depth` levels of 4-space indentation.
pub fn write_element(out: &mut String, e: &Element, depth: usize) {
    let ind = "    ".repeat(depth);
    out.push_str(&ind);
    out.push('<');
    out.push_str(&e.name);
    for (k, v) in &e.attrs {
        out.push(' ');
        out.push_str(k);
        out.push_str("=\"");
        out.push_str(&escape_attr(v));
        out.push('"');
    }
    if e.children.is_empty() {
        out.push_str(" />\n");
        return;
    }
    if e.children.len() == 1 {
        if let Node::Text(t) = &e.children[0] {
            out.push('>');
            out.push_str(&escape_text(t));
            out.push_str("</");
            out.push_str(&e.name);
            out.push_str(">\n");
            return;
        }
    }
    out.push_str(">\n");
    for c in &e.children {
        match c {
            Node::Element(ce) => write_element(out, ce, depth + 1),
            Node::Comment(t) => {
                out.push_str(&"    ".repeat(depth + 1));
                out.push_str("<!--");
                out.push_str(t);
                out.push_str("-->\n");
            }
            Node::Text(t) => {
                out.push_str(&"    ".repeat(depth + 1));
                out.push_str(&escape_text(t));
                out.push('\n');
            }
        }
    }
    out.push_str(&ind);
    out.push_str("</");
    out.push_str(&e.name);
    out.push_str(">\n");
}

/// Write a whole document (declaration, prolog comments, root).
pub fn write_document(doc: &Document) -> String {
    let mut out = String::new();
    if let Some(d) = &doc.decl {
        out.push_str("<?");
        out.push_str(d.trim_end());
        out.push_str(" ?>\n");
    }
    for n in &doc.prolog {
        if let Node::Comment(t) = n {
            out.push_str("<!--");
            out.push_str(t);
            out.push_str("-->\n");
        }
    }
    write_element(&mut out, &doc.root, 0);
    out
}
