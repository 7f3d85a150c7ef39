//! The root values shared by `Part_%04u.bi4`, `PartInfo.ibi4` and `Case.bi4` (formats.md §3.2).
//!
//! One struct for all three because DualSPHysics writes them with the same class; the only
//! differences are which optional values are present (GenCase omits `Symmetry`/`Splitting`),
//! which the `Option` fields capture so each file kind round-trips exactly.

use super::error::Result;
use super::fields::{put_extra, put_opt, Fields};
use super::jbd::{Item, Value};

/// Root values of a Part / PartInfo / Case file, in DualSPHysics v5.4 order.
#[derive(Debug, Clone, PartialEq)]
pub struct RunHeader {
    pub piece: u32,
    pub npiece: u32,
    /// `"00000000"` unless DualSPHysics ran with `-nortimes:0` (and always real in PartInfo).
    pub run_code: String,
    /// `"???"` or `dd-mm-yyyy hh:mm:ss`.
    pub date: String,
    pub app_name: String,
    pub case_name: String,
    pub data2d: bool,
    /// Absent in DualSPHysics 4 files.
    pub data2d_posy: Option<f64>,
    pub map_pos_min: [f64; 3],
    pub map_pos_max: [f64; 3],
    /// 0 none, 1 X, 2 Y, 4 Z, 3 XY, 5 XZ, 6 YZ, 96 unknown (GenCase). Read from the legacy
    /// name `PeriActive` when `PeriMode` is absent; always written as `PeriMode`.
    pub peri_mode: i32,
    pub peri_xinc: [f64; 3],
    pub peri_yinc: [f64; 3],
    pub peri_zinc: [f64; 3],
    /// 0 none, 99 unknown (GenCase).
    pub axis_div: i32,
    pub case_np: u64,
    pub case_nfixed: u64,
    pub case_nmoving: u64,
    pub case_nfloat: u64,
    pub case_nfluid: u64,
    pub case_pos_min: [f64; 3],
    pub case_pos_max: [f64; 3],
    pub np_dynamic: Option<bool>,
    pub reuse_ids: Option<bool>,
    pub dp: f64,
    /// DualSPHysics stores these six rounded to float32 then widened; GenCase full doubles.
    /// See [`RunHeader::round_constants_f32`].
    pub h: f64,
    pub b: f64,
    pub rhop0: f64,
    pub gamma: f64,
    pub mass_bound: f64,
    pub mass_fluid: f64,
    /// Absent in GenCase's Case.bi4 and DualSPHysics 4 files.
    pub symmetry: Option<bool>,
    pub splitting: Option<bool>,
    /// Any further root values, in file order, written after the known ones.
    pub extra: Vec<(String, Value)>,
}

impl Default for RunHeader {
    /// DualSPHysics v5.4's defaults for a non-periodic run with `-nortimes` (the default).
    fn default() -> Self {
        RunHeader {
            piece: 0,
            npiece: 1,
            run_code: "00000000".into(),
            date: "???".into(),
            app_name: String::new(),
            case_name: String::new(),
            data2d: false,
            data2d_posy: Some(0.0),
            map_pos_min: [0.0; 3],
            map_pos_max: [0.0; 3],
            peri_mode: 0,
            peri_xinc: [0.0; 3],
            peri_yinc: [0.0; 3],
            peri_zinc: [0.0; 3],
            axis_div: 0,
            case_np: 0,
            case_nfixed: 0,
            case_nmoving: 0,
            case_nfloat: 0,
            case_nfluid: 0,
            case_pos_min: [0.0; 3],
            case_pos_max: [0.0; 3],
            np_dynamic: Some(false),
            reuse_ids: Some(false),
            dp: 0.0,
            h: 0.0,
            b: 0.0,
            rhop0: 0.0,
            gamma: 0.0,
            mass_bound: 0.0,
            mass_fluid: 0.0,
            symmetry: Some(false),
            splitting: Some(false),
            extra: Vec::new(),
        }
    }
}

impl RunHeader {
    /// Rounds H, B, Rhop0, Gamma, MassBound, MassFluid to float32 as DualSPHysics does (it keeps
    /// them as float internally); needed for bit-identical Part headers.
    pub fn round_constants_f32(&mut self) {
        for x in [
            &mut self.h,
            &mut self.b,
            &mut self.rhop0,
            &mut self.gamma,
            &mut self.mass_bound,
            &mut self.mass_fluid,
        ] {
            *x = *x as f32 as f64;
        }
    }

    /// Number of boundary particles of the initial case (fixed + moving + floating).
    pub fn case_nbound(&self) -> u64 {
        self.case_nfixed + self.case_nmoving + self.case_nfloat
    }

    /// Reads the header from a root item; `file` names the file in errors.
    pub fn from_item(root: &Item, file: &str) -> Result<RunHeader> {
        let mut f = Fields::new(root, file);
        let h = RunHeader {
            piece: f.req("Piece")?,
            npiece: f.req("Npiece")?,
            run_code: f.req("RunCode")?,
            date: f.req("Date")?,
            app_name: f.req("AppName")?,
            case_name: f.req("CaseName")?,
            data2d: f.req("Data2d")?,
            data2d_posy: f.opt("Data2dPosY")?,
            map_pos_min: f.req("MapPosMin")?,
            map_pos_max: f.req("MapPosMax")?,
            peri_mode: match f.opt("PeriMode")? {
                Some(m) => m,
                None => f.req("PeriActive")?,
            },
            peri_xinc: f.req("PeriXinc")?,
            peri_yinc: f.req("PeriYinc")?,
            peri_zinc: f.req("PeriZinc")?,
            axis_div: f.req("AxisDiv")?,
            case_np: f.req("CaseNp")?,
            case_nfixed: f.req("CaseNfixed")?,
            case_nmoving: f.req("CaseNmoving")?,
            case_nfloat: f.req("CaseNfloat")?,
            case_nfluid: f.req("CaseNfluid")?,
            case_pos_min: f.req("CasePosMin")?,
            case_pos_max: f.req("CasePosMax")?,
            np_dynamic: f.opt("NpDynamic")?,
            reuse_ids: f.opt("ReuseIds")?,
            dp: f.req("Dp")?,
            h: f.req("H")?,
            b: f.req("B")?,
            rhop0: f.req("Rhop0")?,
            gamma: f.req("Gamma")?,
            mass_bound: f.req("MassBound")?,
            mass_fluid: f.req("MassFluid")?,
            symmetry: f.opt("Symmetry")?,
            splitting: f.opt("Splitting")?,
            extra: Vec::new(),
        };
        Ok(RunHeader {
            extra: f.rest(),
            ..h
        })
    }

    /// Writes the values into `it` in DualSPHysics' order.
    pub fn put_into(&self, it: &mut Item) {
        it.put("Piece", self.piece);
        it.put("Npiece", self.npiece);
        it.put("RunCode", self.run_code.as_str());
        it.put("Date", self.date.as_str());
        it.put("AppName", self.app_name.as_str());
        it.put("CaseName", self.case_name.as_str());
        it.put("Data2d", self.data2d);
        put_opt(it, "Data2dPosY", self.data2d_posy);
        it.put("MapPosMin", self.map_pos_min);
        it.put("MapPosMax", self.map_pos_max);
        it.put("PeriMode", self.peri_mode);
        it.put("PeriXinc", self.peri_xinc);
        it.put("PeriYinc", self.peri_yinc);
        it.put("PeriZinc", self.peri_zinc);
        it.put("AxisDiv", self.axis_div);
        it.put("CaseNp", self.case_np);
        it.put("CaseNfixed", self.case_nfixed);
        it.put("CaseNmoving", self.case_nmoving);
        it.put("CaseNfloat", self.case_nfloat);
        it.put("CaseNfluid", self.case_nfluid);
        it.put("CasePosMin", self.case_pos_min);
        it.put("CasePosMax", self.case_pos_max);
        put_opt(it, "NpDynamic", self.np_dynamic);
        put_opt(it, "ReuseIds", self.reuse_ids);
        it.put("Dp", self.dp);
        it.put("H", self.h);
        it.put("B", self.b);
        it.put("Rhop0", self.rhop0);
        it.put("Gamma", self.gamma);
        it.put("MassBound", self.mass_bound);
        it.put("MassFluid", self.mass_fluid);
        put_opt(it, "Symmetry", self.symmetry);
        put_opt(it, "Splitting", self.splitting);
        put_extra(it, &self.extra);
    }
}
