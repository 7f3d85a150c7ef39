//! DualSPHysics-style command-line options (formats.md §4.1), shared by every `isph` tool.
//!
//! The DualSPHysics tools do not use a getopt-like syntax: an option is `-key[:arg[:arg…]]`, the
//! keyword is case-insensitive, a `#` inside an option starts a comment, lists inside an argument
//! are `,`-separated with `+`/`-` prefixes, `-opt <file>` splices options read from a file, and a
//! few options (tool-specific: `-dirdata`, `-savevtk`, …) take the *next* argument as their value.
//! This module only tokenises; each tool interprets the keys it knows, in order, because order
//! matters (PartVTK applies the filters given before each output option).

use std::fmt;

/// Maximum nesting of `-opt` files, as in DualSPHysics.
const MAX_OPT_DEPTH: usize = 10;

/// One parsed option.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Opt {
    /// Keyword in lower case, without the leading `-` and without the `:` arguments.
    pub key: String,
    /// The `:`-separated arguments after the keyword (empty when there are none).
    pub args: Vec<String>,
    /// The separate value for options declared as taking one (`-dirdata dir`).
    pub value: Option<String>,
    /// The option as written (after comment removal), for error messages.
    pub text: String,
}

impl Opt {
    /// Argument `i`, if present.
    pub fn arg(&self, i: usize) -> Option<&str> {
        self.args.get(i).map(String::as_str)
    }

    /// Boolean value: bare option = true, otherwise `:0`/`:1` (any non-zero number is true).
    pub fn bool_value(&self) -> Result<bool, ArgsError> {
        match self.arg(0) {
            None => Ok(true),
            Some(s) => match s.trim().parse::<i64>() {
                Ok(v) => Ok(v != 0),
                Err(_) => match s.trim().to_ascii_lowercase().as_str() {
                    "true" => Ok(true),
                    "false" => Ok(false),
                    _ => Err(ArgsError::new(format!(
                        "Invalid boolean value in option '{}'.",
                        self.text
                    ))),
                },
            },
        }
    }

    /// The arguments joined back with `:` (for options whose value may itself contain `:`).
    pub fn joined_args(&self) -> String {
        self.args.join(":")
    }
}

/// A positional argument or an option, in command-line order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Token {
    /// Something not starting with `-` (case names, directories).
    Positional(String),
    /// An option.
    Opt(Opt),
}

/// Error while tokenising.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ArgsError {
    /// Human-readable message, phrased like DualSPHysics's.
    pub message: String,
}

impl ArgsError {
    fn new(message: String) -> Self {
        Self { message }
    }
}

impl fmt::Display for ArgsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for ArgsError {}

/// Tokenises `args` (without the program name). `with_value` lists the keywords (lower case)
/// that take the next argument as their value. `-opt <file>` is expanded in place.
pub fn parse(args: &[String], with_value: &[&str]) -> Result<Vec<Token>, ArgsError> {
    let mut out = Vec::new();
    parse_into(args, with_value, 0, &mut out)?;
    Ok(out)
}

fn parse_into(
    args: &[String],
    with_value: &[&str],
    depth: usize,
    out: &mut Vec<Token>,
) -> Result<(), ArgsError> {
    let mut i = 0;
    while i < args.len() {
        let raw = &args[i];
        i += 1;
        let Some(body) = raw
            .strip_prefix('-')
            .filter(|b| !b.is_empty() && !looks_numeric(raw))
        else {
            out.push(Token::Positional(raw.clone()));
            continue;
        };
        // `#` starts a comment inside an option.
        let body = body.split('#').next().unwrap_or("").trim_end();
        if body.is_empty() {
            continue;
        }
        let mut parts = body.split(':');
        let key = parts.next().unwrap_or("").to_ascii_lowercase();
        let opt_args: Vec<String> = parts.map(str::to_string).collect();
        let text = format!("-{body}");
        if key == "opt" {
            let Some(file) = args.get(i) else {
                return Err(ArgsError::new(
                    "The option -opt needs a file name.".to_string(),
                ));
            };
            i += 1;
            if depth >= MAX_OPT_DEPTH {
                return Err(ArgsError::new(format!(
                    "Too many nested -opt files ('{file}')."
                )));
            }
            let content = std::fs::read_to_string(file).map_err(|_| {
                ArgsError::new(format!("Cannot open the file '{file}' of options."))
            })?;
            let sub = split_opt_file(&content);
            parse_into(&sub, with_value, depth + 1, out)?;
            continue;
        }
        let value = if with_value.contains(&key.as_str()) {
            match args.get(i) {
                Some(v) => {
                    i += 1;
                    Some(v.clone())
                }
                None => {
                    return Err(ArgsError::new(format!(
                        "The option '{text}' needs a value."
                    )))
                }
            }
        } else {
            None
        };
        out.push(Token::Opt(Opt {
            key,
            args: opt_args,
            value,
            text,
        }));
    }
    Ok(())
}

/// A negative number given as a positional argument is not an option.
fn looks_numeric(s: &str) -> bool {
    s.parse::<f64>().is_ok()
}

/// Splits the contents of an `-opt` file into arguments: whitespace-separated words, double
/// quotes group words, and a line starting with `#` (or the rest of a line after a word that
/// starts with `#`) is a comment.
pub fn split_opt_file(content: &str) -> Vec<String> {
    let mut out = Vec::new();
    for line in content.lines() {
        let mut cur = String::new();
        let mut in_quotes = false;
        let mut has = false;
        for c in line.chars() {
            match c {
                '"' => {
                    in_quotes = !in_quotes;
                    has = true;
                }
                '#' if !in_quotes && !has => break,
                c if c.is_whitespace() && !in_quotes => {
                    if has {
                        out.push(std::mem::take(&mut cur));
                        has = false;
                    }
                }
                c => {
                    cur.push(c);
                    has = true;
                }
            }
        }
        if has {
            out.push(cur);
        }
    }
    out
}

/// One entry of a `+/-` list (`-onlytype:-all,+fluid`): `add` is false for a `-` prefix.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ListItem {
    /// True for `+name` or a bare `name`.
    pub add: bool,
    /// The name without its sign, as written.
    pub name: String,
}

/// Parses a `,`-separated `+/-` list. Empty items are skipped.
pub fn parse_sign_list(s: &str) -> Vec<ListItem> {
    s.split(',')
        .map(str::trim)
        .filter(|t| !t.is_empty())
        .map(|t| {
            if let Some(n) = t.strip_prefix('-') {
                ListItem {
                    add: false,
                    name: n.trim().to_string(),
                }
            } else {
                ListItem {
                    add: true,
                    name: t.strip_prefix('+').unwrap_or(t).trim().to_string(),
                }
            }
        })
        .collect()
}

/// Parses an id/number list such as `0-4,1001-1005,7` into inclusive ranges.
pub fn parse_ranges(s: &str) -> Option<Vec<(u64, u64)>> {
    let mut out = Vec::new();
    for t in s.split(',').map(str::trim).filter(|t| !t.is_empty()) {
        if let Some((a, b)) = t.split_once('-') {
            let a: u64 = a.trim().parse().ok()?;
            let b: u64 = b.trim().parse().ok()?;
            out.push((a.min(b), a.max(b)));
        } else {
            let a: u64 = t.parse().ok()?;
            out.push((a, a));
        }
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(v: &[&str]) -> Vec<String> {
        v.iter().map(|x| x.to_string()).collect()
    }

    fn opts(t: Vec<Token>) -> Vec<Opt> {
        t.into_iter()
            .filter_map(|t| match t {
                Token::Opt(o) => Some(o),
                Token::Positional(_) => None,
            })
            .collect()
    }

    #[test]
    fn keys_are_case_insensitive_and_args_split() {
        let t = parse(
            &s(&["-DirData", "d", "-First:5", "-onlypos:-1:0:0:1:2:3"]),
            &["dirdata"],
        )
        .unwrap();
        let o = opts(t);
        assert_eq!(o[0].key, "dirdata");
        assert_eq!(o[0].value.as_deref(), Some("d"));
        assert_eq!(o[1].key, "first");
        assert_eq!(o[1].args, vec!["5"]);
        assert_eq!(o[2].args.len(), 6);
        assert_eq!(o[2].arg(0), Some("-1"));
    }

    #[test]
    fn comments_and_bools() {
        let o = opts(parse(&s(&["-createdirs:0#no dirs", "-svres"]), &[]).unwrap());
        assert_eq!(o[0].args, vec!["0"]);
        assert!(!o[0].bool_value().unwrap());
        assert!(o[1].bool_value().unwrap());
    }

    #[test]
    fn missing_value_is_an_error() {
        assert!(parse(&s(&["-savevtk"]), &["savevtk"]).is_err());
    }

    #[test]
    fn opt_file_is_spliced() {
        let dir = std::env::temp_dir().join(format!("isph_args_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("o.txt");
        std::fs::write(&f, "# comment\n-first:2  -dirdata \"a b\"\n").unwrap();
        let o = opts(parse(&s(&["-opt", f.to_str().unwrap(), "-last:3"]), &["dirdata"]).unwrap());
        assert_eq!(o.len(), 3);
        assert_eq!(o[1].value.as_deref(), Some("a b"));
        assert_eq!(o[2].key, "last");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn sign_lists_and_ranges() {
        let l = parse_sign_list("-all,+fluid,bound");
        assert_eq!(
            l[0],
            ListItem {
                add: false,
                name: "all".into()
            }
        );
        assert!(l[1].add && l[2].add);
        assert_eq!(
            parse_ranges("0-4,7,10-8"),
            Some(vec![(0, 4), (7, 7), (8, 10)])
        );
        assert_eq!(parse_ranges("x"), None);
    }
}
