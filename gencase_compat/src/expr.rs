//! User variables and `#` expressions (gencase.md §9). Numeric attributes starting with `#` are
//! evaluated with the variables; text attributes may hold `[expr]` substitutions.

use std::collections::BTreeMap;

/// A variable value.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// Number (booleans are 1/0).
    Num(f64),
    /// Text.
    Str(String),
}

/// One variable and whether the user defined it (user variables go to `<uservars>`).
#[derive(Debug, Clone, PartialEq)]
pub struct Var {
    /// Value.
    pub value: Value,
    /// Defined with `newvarcte`/`newvarstrcte` (cannot be changed).
    pub constant: bool,
    /// Defined by the user (exported to `<uservars>`), not a predefined one.
    pub user: bool,
}

/// The variable table; a `BTreeMap` so that `<uservars>` comes out sorted by name as GenCase does.
#[derive(Debug, Clone, Default)]
pub struct Vars {
    /// name → variable.
    pub map: BTreeMap<String, Var>,
}

impl Vars {
    /// Set a predefined (non-exported) variable.
    pub fn set_predef(&mut self, name: &str, v: Value) {
        self.map.insert(
            name.to_string(),
            Var {
                value: v,
                constant: false,
                user: false,
            },
        );
    }
    /// Define or change a user variable; changing a constant is an error.
    pub fn set_user(&mut self, name: &str, v: Value, constant: bool) -> Result<(), String> {
        if let Some(old) = self.map.get(name) {
            if old.constant {
                return Err(format!(
                    "variable '{name}' is constant and cannot be changed"
                ));
            }
        }
        self.map.insert(
            name.to_string(),
            Var {
                value: v,
                constant,
                user: true,
            },
        );
        Ok(())
    }
    /// Look a variable up.
    pub fn get(&self, name: &str) -> Option<&Value> {
        self.map.get(name).map(|v| &v.value)
    }
}

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Num(f64),
    Str(String),
    Ident(String),
    Op(&'static str),
}

fn tokenize(s: &str) -> Result<Vec<Tok>, String> {
    let b = s.as_bytes();
    let mut i = 0;
    let mut out = Vec::new();
    const OPS: [&str; 22] = [
        "&&", "||", "==", "!=", "<=", ">=", "+", "-", "*", "/", "%", "^", "(", ")", ",", "<", ">",
        "!", "[", "]", "?", ":",
    ];
    while i < b.len() {
        let c = b[i];
        if c.is_ascii_whitespace() {
            i += 1;
            continue;
        }
        if c.is_ascii_digit() || (c == b'.' && i + 1 < b.len() && b[i + 1].is_ascii_digit()) {
            let st = i;
            while i < b.len() && (b[i].is_ascii_digit() || b[i] == b'.') {
                i += 1;
            }
            if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
                let save = i;
                i += 1;
                if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
                    i += 1;
                }
                if i < b.len() && b[i].is_ascii_digit() {
                    while i < b.len() && b[i].is_ascii_digit() {
                        i += 1;
                    }
                } else {
                    i = save;
                }
            }
            let t = &s[st..i];
            out.push(Tok::Num(
                t.parse().map_err(|_| format!("malformed number '{t}'"))?,
            ));
            continue;
        }
        if c.is_ascii_alphabetic() || c == b'_' {
            let st = i;
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
                i += 1;
            }
            out.push(Tok::Ident(s[st..i].to_string()));
            continue;
        }
        if c == b'"' || c == b'\'' {
            let q = c;
            let st = i + 1;
            i += 1;
            while i < b.len() && b[i] != q {
                i += 1;
            }
            if i >= b.len() {
                return Err("unterminated string".into());
            }
            out.push(Tok::Str(s[st..i].to_string()));
            i += 1;
            continue;
        }
        let mut found = false;
        for op in OPS {
            if s[i..].starts_with(op) {
                out.push(Tok::Op(op));
                i += op.len();
                found = true;
                break;
            }
        }
        if !found {
            return Err(format!(
                "unexpected character '{}'",
                s[i..].chars().next().unwrap_or('?')
            ));
        }
    }
    Ok(out)
}

struct Parser<'a> {
    t: Vec<Tok>,
    p: usize,
    vars: &'a Vars,
}

fn num(v: &Value) -> Result<f64, String> {
    match v {
        Value::Num(x) => Ok(*x),
        Value::Str(s) => Err(format!("text value \"{s}\" used as a number")),
    }
}

fn truth(x: f64) -> Value {
    Value::Num(if x != 0.0 { 1.0 } else { 0.0 })
}

impl Parser<'_> {
    fn peek_op(&self, op: &str) -> bool {
        matches!(self.t.get(self.p), Some(Tok::Op(o)) if *o == op)
    }
    fn eat(&mut self, op: &str) -> bool {
        if self.peek_op(op) {
            self.p += 1;
            true
        } else {
            false
        }
    }
    fn expect(&mut self, op: &str) -> Result<(), String> {
        if self.eat(op) {
            Ok(())
        } else {
            Err(format!("expected '{op}'"))
        }
    }
    fn ternary(&mut self) -> Result<Value, String> {
        let c = self.or()?;
        if self.eat("?") {
            let a = self.ternary()?;
            self.expect(":")?;
            let b = self.ternary()?;
            return Ok(if num(&c)? != 0.0 { a } else { b });
        }
        Ok(c)
    }
    fn or(&mut self) -> Result<Value, String> {
        let mut l = self.and()?;
        while self.eat("||") {
            let r = self.and()?;
            l = truth(((num(&l)? != 0.0) || (num(&r)? != 0.0)) as i32 as f64);
        }
        Ok(l)
    }
    fn and(&mut self) -> Result<Value, String> {
        let mut l = self.eq()?;
        while self.eat("&&") {
            let r = self.eq()?;
            l = truth(((num(&l)? != 0.0) && (num(&r)? != 0.0)) as i32 as f64);
        }
        Ok(l)
    }
    fn eq(&mut self) -> Result<Value, String> {
        let mut l = self.cmp()?;
        loop {
            let ne = if self.eat("==") {
                false
            } else if self.eat("!=") {
                true
            } else {
                return Ok(l);
            };
            let r = self.cmp()?;
            let same = match (&l, &r) {
                (Value::Str(a), Value::Str(b)) => a == b,
                _ => num(&l)? == num(&r)?,
            };
            l = truth((same != ne) as i32 as f64);
        }
    }
    fn cmp(&mut self) -> Result<Value, String> {
        let mut l = self.add()?;
        loop {
            let op = ["<=", ">=", "<", ">"].into_iter().find(|o| self.peek_op(o));
            let Some(op) = op else { return Ok(l) };
            self.p += 1;
            let r = self.add()?;
            let (a, b) = (num(&l)?, num(&r)?);
            let v = match op {
                "<=" => a <= b,
                ">=" => a >= b,
                "<" => a < b,
                _ => a > b,
            };
            l = truth(v as i32 as f64);
        }
    }
    fn add(&mut self) -> Result<Value, String> {
        let mut l = self.mul()?;
        loop {
            if self.eat("+") {
                let r = self.mul()?;
                l = match (l, r) {
                    (Value::Str(a), Value::Str(b)) => Value::Str(a + &b),
                    (a, b) => Value::Num(num(&a)? + num(&b)?),
                };
            } else if self.eat("-") {
                let r = self.mul()?;
                l = Value::Num(num(&l)? - num(&r)?);
            } else {
                return Ok(l);
            }
        }
    }
    fn mul(&mut self) -> Result<Value, String> {
        let mut l = self.unary()?;
        loop {
            let op = ["*", "/", "%"].into_iter().find(|o| self.peek_op(o));
            let Some(op) = op else { return Ok(l) };
            self.p += 1;
            let r = self.unary()?;
            let (a, b) = (num(&l)?, num(&r)?);
            l = Value::Num(match op {
                "*" => a * b,
                "/" => a / b,
                _ => a % b,
            });
        }
    }
    fn unary(&mut self) -> Result<Value, String> {
        if self.eat("-") {
            return Ok(Value::Num(-num(&self.unary()?)?));
        }
        if self.eat("+") {
            return Ok(Value::Num(num(&self.unary()?)?));
        }
        if self.eat("!") {
            return Ok(truth((num(&self.unary()?)? == 0.0) as i32 as f64));
        }
        self.power()
    }
    fn power(&mut self) -> Result<Value, String> {
        let b = self.primary()?;
        if self.eat("^") {
            let e = self.unary()?;
            return Ok(Value::Num(num(&b)?.powf(num(&e)?)));
        }
        Ok(b)
    }
    fn args(&mut self) -> Result<Vec<Value>, String> {
        let mut a = Vec::new();
        if self.eat(")") {
            return Ok(a);
        }
        loop {
            a.push(self.ternary()?);
            if self.eat(")") {
                return Ok(a);
            }
            self.expect(",")?;
        }
    }
    fn primary(&mut self) -> Result<Value, String> {
        let t = self
            .t
            .get(self.p)
            .cloned()
            .ok_or("unexpected end of expression")?;
        self.p += 1;
        match t {
            Tok::Num(x) => Ok(Value::Num(x)),
            Tok::Str(s) => Ok(Value::Str(s)),
            Tok::Op("(") => {
                let v = self.ternary()?;
                self.expect(")")?;
                Ok(v)
            }
            Tok::Op(o) => Err(format!("unexpected '{o}'")),
            Tok::Ident(id) => {
                if self.eat("(") {
                    let a = self.args()?;
                    return call(&id, &a);
                }
                let v = match id.as_str() {
                    "true" => Value::Num(1.0),
                    "false" => Value::Num(0.0),
                    _ => self
                        .vars
                        .get(&id)
                        .cloned()
                        .ok_or(format!("unknown variable '{id}'"))?,
                };
                if self.eat("[") {
                    let i = num(&self.ternary()?)?;
                    self.expect("]")?;
                    return index(&id, &v, i);
                }
                Ok(v)
            }
        }
    }
}

fn index(id: &str, v: &Value, i: f64) -> Result<Value, String> {
    // Arrays are comma-separated lists, indexed from 0.
    let text = match v {
        Value::Str(s) => s.clone(),
        Value::Num(x) => fmt_g(*x),
    };
    let items: Vec<&str> = text.split(',').collect();
    let k = i as i64;
    if k < 0 || k as usize >= items.len() || (k as f64) != i {
        return Err(format!("index {i} out of range for '{id}'"));
    }
    let it = items[k as usize].trim();
    Ok(match it.parse::<f64>() {
        Ok(x) => Value::Num(x),
        Err(_) => Value::Str(it.to_string()),
    })
}

fn call(f: &str, a: &[Value]) -> Result<Value, String> {
    let n = |i: usize| -> Result<f64, String> {
        num(a
            .get(i)
            .ok_or_else(|| format!("function {f}() needs more arguments"))?)
    };
    let want = |k: usize| -> Result<(), String> {
        if a.len() == k {
            Ok(())
        } else {
            Err(format!(
                "function {f}() takes {k} argument(s), got {}",
                a.len()
            ))
        }
    };
    let one = |g: fn(f64) -> f64| -> Result<Value, String> {
        want(1)?;
        Ok(Value::Num(g(n(0)?)))
    };
    match f {
        "pi" => {
            want(0)?;
            Ok(Value::Num(std::f64::consts::PI))
        }
        "e" => {
            want(0)?;
            Ok(Value::Num(std::f64::consts::E))
        }
        "float" => one(|x| x),
        "int" => one(f64::trunc),
        "floor" => one(f64::floor),
        "ceil" => one(f64::ceil),
        "round" => one(|x| (x + 0.5).floor()),
        "abs" => one(f64::abs),
        "sqrt" => one(f64::sqrt),
        "exp" => one(f64::exp),
        "log" => one(f64::ln),
        "log10" => one(f64::log10),
        "sin" => one(f64::sin),
        "cos" => one(f64::cos),
        "tan" => one(f64::tan),
        "asin" => one(f64::asin),
        "acos" => one(f64::acos),
        "atan" => one(f64::atan),
        "sinh" => one(f64::sinh),
        "cosh" => one(f64::cosh),
        "tanh" => one(f64::tanh),
        "sindg" => one(|x| x.to_radians().sin()),
        "cosdg" => one(|x| x.to_radians().cos()),
        "tandg" => one(|x| x.to_radians().tan()),
        "atan2" => {
            want(2)?;
            Ok(Value::Num(n(0)?.atan2(n(1)?)))
        }
        "pow" => {
            want(2)?;
            Ok(Value::Num(n(0)?.powf(n(1)?)))
        }
        "fmod" => {
            want(2)?;
            Ok(Value::Num(n(0)? % n(1)?))
        }
        "fmodr" => {
            want(2)?;
            let (x, y) = (n(0)?, n(1)?);
            Ok(Value::Num(x - (x / y).floor() * y))
        }
        "min" | "max" => {
            if a.len() < 2 || a.len() > 3 {
                return Err(format!("function {f}() takes 2 or 3 arguments"));
            }
            let mut r = n(0)?;
            for i in 1..a.len() {
                let v = n(i)?;
                r = if f == "min" { r.min(v) } else { r.max(v) };
            }
            Ok(Value::Num(r))
        }
        "eval" => {
            want(3)?;
            Ok(if n(0)? != 0.0 {
                a[1].clone()
            } else {
                a[2].clone()
            })
        }
        "roundpos" => {
            want(3)?;
            let (p, m, d) = (n(0)?, n(1)?, n(2)?);
            Ok(Value::Num(m + ((p - m) / d + 0.5).floor() * d))
        }
        _ => Err(format!("unknown function '{f}()'")),
    }
}

/// Evaluate an expression text (without the leading `#`).
pub fn eval(src: &str, vars: &Vars) -> Result<Value, String> {
    let t = tokenize(src)?;
    if t.is_empty() {
        return Err("empty expression".into());
    }
    let mut p = Parser { t, p: 0, vars };
    let v = p.ternary()?;
    if p.p != p.t.len() {
        return Err(format!("unexpected text after expression in '{src}'"));
    }
    Ok(v)
}

/// Parse a plain number the way the XML reader does (decimal or scientific, surrounding blanks allowed).
pub fn parse_number(s: &str) -> Option<f64> {
    let t = s.trim();
    if t.is_empty() {
        return None;
    }
    let ok = t
        .bytes()
        .all(|c| c.is_ascii_digit() || b"+-.eE".contains(&c));
    if !ok {
        return None;
    }
    t.parse::<f64>().ok()
}

/// A numeric attribute: plain number or `#expression`.
pub fn eval_num(s: &str, vars: &Vars) -> Result<f64, String> {
    if let Some(e) = s.trim_start().strip_prefix('#') {
        return num(&eval(e, vars)?);
    }
    parse_number(s).ok_or_else(|| format!("'{s}' is not a number"))
}

/// Replace `[expr]` in text attributes by the value of the expression.
pub fn substitute(s: &str, vars: &Vars) -> Result<String, String> {
    if !s.contains('[') {
        return Ok(s.to_string());
    }
    let mut out = String::new();
    let mut rest = s;
    while let Some(a) = rest.find('[') {
        out.push_str(&rest[..a]);
        let after = &rest[a + 1..];
        let b = after
            .find(']')
            .ok_or_else(|| format!("missing ']' in '{s}'"))?;
        match eval(&after[..b], vars)? {
            Value::Num(x) => out.push_str(&fmt_g(x)),
            Value::Str(t) => out.push_str(&t),
        }
        rest = &after[b + 1..];
    }
    out.push_str(rest);
    Ok(out)
}

/// C `%g` (6 significant digits, trailing zeros removed), used for most numbers GenCase prints.
pub fn fmt_g(v: f64) -> String {
    fmt_gp(v, 6)
}

/// C `%.{p}g`.
pub fn fmt_gp(v: f64, p: usize) -> String {
    if v == 0.0 {
        return if v.is_sign_negative() {
            "-0".into()
        } else {
            "0".into()
        };
    }
    if !v.is_finite() {
        return if v.is_nan() {
            "nan".into()
        } else if v > 0.0 {
            "inf".into()
        } else {
            "-inf".into()
        };
    }
    let p = p.max(1);
    let e = format!("{:.*e}", p - 1, v);
    let (mant, exp) = e.split_once('e').unwrap_or((&e, "0"));
    let x: i32 = exp.parse().unwrap_or(0);
    if x < -4 || x >= p as i32 {
        let m = strip_zeros(mant);
        let sign = if x < 0 { '-' } else { '+' };
        format!("{m}e{sign}{:02}", x.abs())
    } else {
        let dec = (p as i32 - 1 - x).max(0) as usize;
        strip_zeros(&format!("{:.*}", dec, v))
    }
}

fn strip_zeros(s: &str) -> String {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn expressions() {
        let mut v = Vars::default();
        v.set_user("W", Value::Num(1.0), true).unwrap();
        v.set_user("a", Value::Str("1,2,3".into()), false).unwrap();
        assert_eq!(eval_num("#W/2", &v).unwrap(), 0.5);
        assert_eq!(eval_num("#max(W,3)*2-1", &v).unwrap(), 5.0);
        assert_eq!(eval_num("#a[1+1]", &v).unwrap(), 3.0);
        assert_eq!(eval_num("#W!=0.1==(true||false)", &v).unwrap(), 1.0);
        assert!(eval_num("#Q*2", &v)
            .unwrap_err()
            .contains("unknown variable 'Q'"));
        assert!(eval_num("1.2.3", &v).is_err());
        assert_eq!(substitute("x_[W*100]", &v).unwrap(), "x_100");
    }

    #[test]
    fn g_format() {
        assert_eq!(fmt_g(0.0085), "0.0085");
        assert_eq!(fmt_g(-9.81), "-9.81");
        assert_eq!(fmt_g(1.68377e-17), "1.68377e-17");
        assert_eq!(fmt_g(171496.0), "171496");
        assert_eq!(fmt_g(1234567.0), "1.23457e+06");
        assert_eq!(fmt_g(0.6725), "0.6725");
    }
}
