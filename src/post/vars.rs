//! PartVTK's `-vars:` selection (fixtures/partvtk/README.md, "Default variables").
//!
//! Output order never follows the request: built-in variables come in PartVTK's fixed order
//! (Zone, Idp, Vel, Rhop, Mass, Press, Vol, Ace, Vor, EnKin, EnPot, EnInt, EnTot, Type, Mk) and the
//! user arrays of the Part file come last, sorted by name. A component request (`+vel.x`) writes a
//! scalar array named `Vel.x` in the slot of its variable.

use super::data::{ArrayData, PartData};
use crate::cli::args::parse_sign_list;

/// Built-in (computed or standard) variables, in output order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Builtin {
    /// Zone of variable resolution (always 0 without VRes).
    Zone,
    /// Particle id.
    Idp,
    /// Velocity.
    Vel,
    /// Density.
    Rhop,
    /// Mass.
    Mass,
    /// Pressure (EOS or the file's `Press` array).
    Press,
    /// Volume = mass / density.
    Vol,
    /// Acceleration from the SPH momentum equation.
    Ace,
    /// Vorticity.
    Vor,
    /// Kinetic energy.
    EnKin,
    /// Potential energy.
    EnPot,
    /// Internal (elastic) energy.
    EnInt,
    /// Total energy.
    EnTot,
    /// 0 fixed, 1 moving, 2 floating, 3 fluid.
    Type,
    /// Mk of the particle's block.
    Mk,
}

/// All built-ins in output order.
pub const BUILTINS: [Builtin; 15] = [
    Builtin::Zone,
    Builtin::Idp,
    Builtin::Vel,
    Builtin::Rhop,
    Builtin::Mass,
    Builtin::Press,
    Builtin::Vol,
    Builtin::Ace,
    Builtin::Vor,
    Builtin::EnKin,
    Builtin::EnPot,
    Builtin::EnInt,
    Builtin::EnTot,
    Builtin::Type,
    Builtin::Mk,
];

impl Builtin {
    /// Name as written in output files.
    pub fn name(self) -> &'static str {
        match self {
            Builtin::Zone => "Zone",
            Builtin::Idp => "Idp",
            Builtin::Vel => "Vel",
            Builtin::Rhop => "Rhop",
            Builtin::Mass => "Mass",
            Builtin::Press => "Press",
            Builtin::Vol => "Vol",
            Builtin::Ace => "Ace",
            Builtin::Vor => "Vor",
            Builtin::EnKin => "EnKin",
            Builtin::EnPot => "EnPot",
            Builtin::EnInt => "EnInt",
            Builtin::EnTot => "EnTot",
            Builtin::Type => "Type",
            Builtin::Mk => "Mk",
        }
    }

    /// True for 3-component variables.
    pub fn is_triple(self) -> bool {
        matches!(self, Builtin::Vel | Builtin::Ace | Builtin::Vor)
    }

    fn from_name(lower: &str) -> Option<Builtin> {
        BUILTINS
            .iter()
            .copied()
            .find(|b| b.name().eq_ignore_ascii_case(lower))
    }
}

/// Names of file arrays that are not user arrays: the standard arrays and those that replace a
/// computed variable (`Press`, `Mass`).
pub fn is_standard_array(name: &str) -> bool {
    matches!(
        name,
        "Idp" | "Pos" | "Posd" | "Vel" | "Rhop" | "Press" | "Mass" | "Zone"
    )
}

/// What is selected of one variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Sel {
    /// Not written.
    #[default]
    Off,
    /// Written whole.
    Full,
    /// Only some components of a triple, as scalar arrays `Name.x` etc.
    Comps([bool; 3]),
}

impl Sel {
    fn add_comp(self, c: usize) -> Sel {
        match self {
            Sel::Full => Sel::Full,
            Sel::Off => {
                let mut m = [false; 3];
                m[c] = true;
                Sel::Comps(m)
            }
            Sel::Comps(mut m) => {
                m[c] = true;
                Sel::Comps(m)
            }
        }
    }

    fn remove_comp(self, c: usize) -> Sel {
        let mut m = match self {
            Sel::Off => return Sel::Off,
            Sel::Full => [true; 3],
            Sel::Comps(m) => m,
        };
        m[c] = false;
        if m.iter().any(|&b| b) {
            Sel::Comps(m)
        } else {
            Sel::Off
        }
    }
}

/// A user array of the Part file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UserArray {
    /// Name with the file's spelling.
    pub name: String,
    /// True for triples.
    pub triple: bool,
}

/// The resolved variable selection of one output group.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct VarSelection {
    /// Selection of each built-in, indexed like [`BUILTINS`].
    pub builtins: [Sel; 15],
    /// User arrays sorted by name, with their selection.
    pub users: Vec<(UserArray, Sel)>,
}

/// One array to write, in output order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum OutVar {
    /// A built-in variable, whole or one component (0..3).
    Builtin(Builtin, Option<usize>),
    /// A user array (name with the file's spelling), whole or one component.
    User(String, Option<usize>),
}

impl OutVar {
    /// Name written in the output.
    pub fn name(&self) -> String {
        let (base, c) = match self {
            OutVar::Builtin(b, c) => (b.name().to_string(), *c),
            OutVar::User(n, c) => (n.clone(), *c),
        };
        match c {
            None => base,
            Some(c) => format!("{base}.{}", ["x", "y", "z"][c.min(2)]),
        }
    }
}

/// User arrays of a PART: file arrays other than the standard ones, sorted by name.
pub fn user_arrays(part: &PartData) -> Vec<UserArray> {
    let mut v: Vec<UserArray> = part
        .arrays
        .iter()
        .filter(|a| !is_standard_array(&a.name))
        .map(|a| UserArray {
            name: a.name.clone(),
            triple: a.data.is_triple(),
        })
        .collect();
    v.sort_by(|a, b| a.name.cmp(&b.name));
    v
}

/// PartVTK's list of valid variables, as printed in its error message: the file arrays in file
/// order (`3:` marks triples), then the computed variables that the file does not provide.
pub fn valid_list(part: &PartData) -> String {
    let mut items: Vec<String> = part
        .arrays
        .iter()
        .map(|a| {
            if a.data.is_triple() {
                format!("3:{}", a.name)
            } else {
                a.name.clone()
            }
        })
        .collect();
    for n in [
        "Zone", "Press", "Mass", "Vol", "Type", "Mk", "3:Ace", "3:Vor", "EnKin", "EnPot", "EnInt",
        "EnTot",
    ] {
        let bare = n.trim_start_matches("3:");
        if part.array(bare).is_none() {
            items.push(n.to_string());
        }
    }
    format!("[{}]", items.join(","))
}

impl VarSelection {
    /// PartVTK's default selection: `idp,vel,rhop,press,type`.
    pub fn default_for(part: &PartData) -> Self {
        let mut s = VarSelection {
            builtins: [Sel::Off; 15],
            users: user_arrays(part)
                .into_iter()
                .map(|u| (u, Sel::Off))
                .collect(),
        };
        for b in [
            Builtin::Idp,
            Builtin::Vel,
            Builtin::Rhop,
            Builtin::Press,
            Builtin::Type,
        ] {
            s.set(b, Sel::Full);
        }
        s
    }

    fn set(&mut self, b: Builtin, sel: Sel) {
        if let Some(i) = BUILTINS.iter().position(|&x| x == b) {
            self.builtins[i] = sel;
        }
    }

    fn get(&self, b: Builtin) -> Sel {
        BUILTINS
            .iter()
            .position(|&x| x == b)
            .map_or(Sel::Off, |i| self.builtins[i])
    }

    fn set_all(&mut self, sel: Sel) {
        self.builtins = [sel; 15];
        for u in &mut self.users {
            u.1 = sel;
        }
    }

    /// Applies one `-vars:` list. Errors carry PartVTK's message.
    pub fn apply(&mut self, list: &str, part: &PartData) -> Result<(), String> {
        for item in parse_sign_list(list) {
            let lower = item.name.to_ascii_lowercase();
            if lower == "all" {
                self.set_all(if item.add { Sel::Full } else { Sel::Off });
                continue;
            }
            if lower == "energy" {
                for b in [
                    Builtin::EnKin,
                    Builtin::EnPot,
                    Builtin::EnInt,
                    Builtin::EnTot,
                ] {
                    self.set(b, if item.add { Sel::Full } else { Sel::Off });
                }
                continue;
            }
            let (base, comp) = split_component(&lower);
            if base == "pos" || base == "posd" {
                // Positions are the points of the output; nothing to select.
                continue;
            }
            let bad = || {
                format!(
                    "Variable '{}' is not defined in list of valid variables {}.",
                    item.name,
                    valid_list(part)
                )
            };
            if let Some(b) = Builtin::from_name(base) {
                if comp.is_some() && !b.is_triple() {
                    return Err(bad());
                }
                let cur = self.get(b);
                self.set(b, update(cur, item.add, comp));
                continue;
            }
            let Some(u) = self
                .users
                .iter_mut()
                .find(|u| u.0.name.eq_ignore_ascii_case(base))
            else {
                return Err(bad());
            };
            if comp.is_some() && !u.0.triple {
                return Err(bad());
            }
            u.1 = update(u.1, item.add, comp);
        }
        Ok(())
    }

    /// Arrays to write, in output order.
    pub fn outputs(&self) -> Vec<OutVar> {
        let mut out = Vec::new();
        for (i, b) in BUILTINS.iter().enumerate() {
            push_sel(&mut out, self.builtins[i], |c| OutVar::Builtin(*b, c));
        }
        for (u, sel) in &self.users {
            push_sel(&mut out, *sel, |c| OutVar::User(u.name.clone(), c));
        }
        out
    }

    /// True when the built-in `b` (whole or in part) is written.
    pub fn uses(&self, b: Builtin) -> bool {
        self.get(b) != Sel::Off
    }
}

fn push_sel(out: &mut Vec<OutVar>, sel: Sel, make: impl Fn(Option<usize>) -> OutVar) {
    match sel {
        Sel::Off => {}
        Sel::Full => out.push(make(None)),
        Sel::Comps(m) => {
            for (c, on) in m.iter().enumerate() {
                if *on {
                    out.push(make(Some(c)));
                }
            }
        }
    }
}

fn update(cur: Sel, add: bool, comp: Option<usize>) -> Sel {
    match (add, comp) {
        (true, None) => Sel::Full,
        (false, None) => Sel::Off,
        (true, Some(c)) => cur.add_comp(c),
        (false, Some(c)) => cur.remove_comp(c),
    }
}

/// `vel.x` → (`vel`, Some(0)); names without a component suffix are returned whole.
fn split_component(lower: &str) -> (&str, Option<usize>) {
    if let Some((b, c)) = lower.rsplit_once('.') {
        let c = match c {
            "x" => Some(0),
            "y" => Some(1),
            "z" => Some(2),
            _ => None,
        };
        if c.is_some() {
            return (b, c);
        }
    }
    (lower, None)
}

/// Type of the data of a user array, for callers that need it without the part.
pub fn user_data<'a>(part: &'a PartData, name: &str) -> Option<&'a ArrayData> {
    part.array(name)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::post::data::NamedArray;

    fn part() -> PartData {
        let a = |n: &str, d: ArrayData| NamedArray {
            name: n.into(),
            data: d,
        };
        PartData {
            cpart: 1,
            time: 0.0,
            arrays: vec![
                a("Idp", ArrayData::U32(vec![0])),
                a("Pos", ArrayData::F32x3(vec![[0.0; 3]])),
                a("Vel", ArrayData::F32x3(vec![[0.0; 3]])),
                a("Rhop", ArrayData::F32(vec![1000.0])),
                a("Pressure", ArrayData::F32(vec![0.0])),
                a("GradP", ArrayData::F32x3(vec![[0.0; 3]])),
                a("Cnt", ArrayData::I32(vec![0])),
            ],
        }
    }

    fn names(s: &VarSelection) -> Vec<String> {
        s.outputs().iter().map(OutVar::name).collect()
    }

    #[test]
    fn default_and_user_order() {
        let p = part();
        let mut s = VarSelection::default_for(&p);
        assert_eq!(names(&s), ["Idp", "Vel", "Rhop", "Press", "Type"]);
        s.apply("+pressure,+mk", &p).unwrap();
        assert_eq!(
            names(&s),
            ["Idp", "Vel", "Rhop", "Press", "Type", "Mk", "Pressure"]
        );
        s.apply("-all,+GradP.y,+vel.x,+Cnt", &p).unwrap();
        assert_eq!(names(&s), ["Vel.x", "Cnt", "GradP.y"]);
    }

    #[test]
    fn unknown_variable_message() {
        let p = part();
        let mut s = VarSelection::default_for(&p);
        let e = s.apply("+Nope", &p).unwrap_err();
        assert_eq!(
            e,
            "Variable 'Nope' is not defined in list of valid variables [Idp,3:Pos,3:Vel,Rhop,Pressure,3:GradP,Cnt,\
             Zone,Press,Mass,Vol,Type,Mk,3:Ace,3:Vor,EnKin,EnPot,EnInt,EnTot]."
        );
    }
}
