//! The JSON view of a bundle (`sharp inspect --json`): every matrix and table, so that any tool
//! can check a bundle without parsing the binary.

use crate::bundle::{Bundle, NamedCoefficients};
use crate::display_space::DisplaySpace;
use nalgebra::DMatrix;
use serde_json::{Map, Value, json};

fn rows(m: &DMatrix<f64>) -> Value {
    Value::Array(
        (0..m.nrows())
            .map(|r| json!((0..m.ncols()).map(|c| m[(r, c)]).collect::<Vec<_>>()))
            .collect(),
    )
}

fn by_name(t: &[NamedCoefficients]) -> Value {
    Value::Object(
        t.iter()
            .map(|e| (e.name.clone(), json!(e.coeffs)))
            .collect::<Map<_, _>>(),
    )
}

impl Bundle {
    /// Everything in the bundle as JSON. Matrices are arrays of rows. Keys: `format_version`
    /// (`"1.0"`), `tool_version`, `checksum` (CRC-32 hex), `grid` {`start_nm`, `end_nm`,
    /// `step_nm`, `n`}, `observer`, `white`, `m`, `basis` (Q~, n rows of m), `pinv` (m rows of
    /// n), `Q`, `T`, `cmfs` (n rows of x̄ ȳ z̄), `to_rgb` {`srgb-linear`, `rec2020`, `acescg`,
    /// `xyz`: 3 rows of m}, `lights` and `materials` {name: m coefficients}, `light_order`,
    /// `material_order`, `two_bounce_pairs`, `spectra` (when embedded) and `report` (the
    /// FitReport, plus `cond_T`, the same number as `cond_t`).
    pub fn to_json(&self) -> Value {
        let p = &self.parts;
        let g = self.grid();
        let mut to_rgb = Map::new();
        for s in DisplaySpace::ALL {
            to_rgb.insert(s.name().to_string(), rows(self.to_rgb(s)));
        }
        let mut report = serde_json::to_value(&p.report).expect("a FitReport always serialises");
        if let Value::Object(o) = &mut report {
            o.insert("cond_T".into(), json!(p.report.cond_t));
        }
        let mut out = json!({
            "format_version": format!("{}.{}", self.format_version.0, self.format_version.1),
            "tool_version": p.tool_version,
            "checksum": self.checksum_hex(),
            "grid": {"start_nm": g.start_nm(), "end_nm": g.end_nm(), "step_nm": g.step_nm(), "n": g.len()},
            "observer": p.observer,
            "white": {
                "reference": p.white.reference,
                "white_xyz": p.white.white_xyz,
                "cat": p.white.cat,
                "xyz_scale": p.white.xyz_scale,
            },
            "m": self.m(),
            "basis": rows(&p.basis.basis),
            "pinv": rows(&p.basis.pinv),
            "Q": rows(&p.basis.q),
            "T": rows(&p.basis.t),
            "cmfs": rows(&p.cmfs),
            "to_rgb": to_rgb,
            "lights": by_name(&p.lights),
            "materials": by_name(&p.materials),
            "light_order": p.lights.iter().map(|e| e.name.clone()).collect::<Vec<_>>(),
            "material_order": p.materials.iter().map(|e| e.name.clone()).collect::<Vec<_>>(),
            "two_bounce_pairs": p.two_bounce_pairs.iter().map(|&(j, k)| [j, k]).collect::<Vec<_>>(),
            "report": report,
        });
        if let (Some(s), Value::Object(o)) = (&p.spectra, &mut out) {
            let named = |t: &[NamedCoefficients], v: &[Vec<f64>]| {
                Value::Object(
                    t.iter()
                        .zip(v)
                        .map(|(e, r)| (e.name.clone(), json!(r)))
                        .collect::<Map<_, _>>(),
                )
            };
            o.insert(
                "spectra".into(),
                json!({"lights": named(&p.lights, &s.lights), "materials": named(&p.materials, &s.materials)}),
            );
        }
        out
    }
}
