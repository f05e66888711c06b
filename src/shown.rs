//! How a model parameter is shown: in the unit the paper writes it in (the registry's
//! [`ParamInfo::paper_unit`](crate::models::ParamInfo::paper_unit): v_max in km/h for the IDM,
//! 2D-IDM, SDAM and Newell models), rounded for reading, and the one conversion back to the
//! model's unit, for the page's forms and the calibration's bounds.

/// How a model parameter is shown: in the unit the paper writes it in (its `paper_unit`:
/// km/h for a `v_max` in m/s; no unit for a dimensionless one), with its range in that unit;
/// `factor` = shown value per stored value (3.6 for m/s shown as km/h, else 1).
pub fn shown_param(info: &crate::models::ParamInfo) -> (crate::models::ParamInfo, f64) {
    let mut shown = *info;
    if info.unit == "1" {
        shown.unit = "";
    }
    if info.unit == "m/s" && info.paper_unit == Some("km/h") {
        let k = 3.6;
        shown.unit = "km/h";
        shown.min = round_shown(info.min * k);
        shown.max = round_shown(info.max * k);
        return (shown, k);
    }
    (shown, 1.0)
}

/// A converted value to 12 significant digits: 33.333333333333336 m/s shows as 120 km/h, not
/// 120.00000000000001.
pub fn round_shown(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    format!("{v:.11e}").parse().unwrap_or(v)
}

/// Parameter `name` of model `model` as it is shown ([`shown_param`]), or `None` for a model
/// or parameter that does not exist.
pub fn shown_param_of(model: &str, name: &str) -> Option<(crate::models::ParamInfo, f64)> {
    let spec = crate::models::ModelSpec::preset(model).ok()?;
    let info = spec.param_info().iter().find(|p| p.name == name)?;
    Some(shown_param(info))
}

/// Shown value per stored value of parameter `name` of model `model`
/// ([`shown_param`]'s factor: 3.6 for a `v_max` the paper writes in km/h, else 1; 1 for a
/// model or parameter that does not exist, which the request's own check then refuses).
pub fn shown_factor(model: &str, name: &str) -> f64 {
    shown_param_of(model, name).map(|(_, k)| k).unwrap_or(1.0)
}

/// A stored value as shown: `stored · factor` to 12 significant digits ([`round_shown`]);
/// 33.333333333333336 m/s shows as 120 km/h.
pub fn to_shown(stored: f64, factor: f64) -> f64 {
    if factor == 1.0 {
        stored
    } else {
        round_shown(stored * factor)
    }
}

/// The one conversion of a value typed in its shown unit to the model's unit, used by every
/// place on the page that reads one (parameter form, calibration bounds, map axes): the
/// shortest stored value (12 significant digits) that gives the typed value back (to 15
/// digits), else the quotient
/// `shown / factor`. So 36 km/h is 10 m/s exactly, as the CLI reads `--free v_max=10:30`, and
/// 120 km/h is 120 / 3.6 = 33.333333333333336, the preset's value.
pub fn to_model(shown: f64, factor: f64) -> f64 {
    if factor == 1.0 || !shown.is_finite() {
        return shown;
    }
    let quotient = shown / factor;
    let short = round_shown(quotient);
    // "shows as typed": equal to 15 significant digits, past the 12 a form shows
    let digits15 = |v: f64| format!("{v:.14e}");
    if digits15(short * factor) == digits15(shown) {
        short
    } else {
        quotient
    }
}

/// `v` to `digits` significant digits as a number (a default shown in a form: a map axis'
/// 16.666666666666668 m/s default reads 60 km/h, 0.3333333 reads 0.3333).
pub fn round_digits(v: f64, digits: usize) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    format!("{v:.*e}", digits.max(1) - 1).parse().unwrap_or(v)
}

/// A calibration's free parameters typed in their shown units (the page's bounds table: v_max
/// in km/h) as the core reads them, in the model's units ([`to_model`]); an empty bound stays
/// empty (the allowed range).
pub fn free_to_model(model: &str, free: &mut [crate::calib::FreeParam]) {
    for f in free {
        let k = shown_factor(model, &f.name);
        f.lo = f.lo.map(|v| to_model(v, k));
        f.hi = f.hi.map(|v| to_model(v, k));
    }
}

/// The inverse of [`free_to_model`]: stored bounds as the page's bounds table shows them.
pub fn free_to_shown(model: &str, free: &mut [crate::calib::FreeParam]) {
    for f in free {
        let k = shown_factor(model, &f.name);
        f.lo = f.lo.map(|v| to_shown(v, k));
        f.hi = f.hi.map(|v| to_shown(v, k));
    }
}

#[cfg(test)]
mod shown_tests {
    use super::*;
    use crate::models::ModelSpec;

    #[test]
    fn v_max_is_shown_as_the_paper_writes_it() {
        let idm = ModelSpec::preset("idm").unwrap();
        let info = idm.param_info().iter().find(|p| p.name == "v_max").unwrap();
        let (shown, k) = shown_param(info);
        assert_eq!((shown.unit, k), ("km/h", 3.6));
        assert_eq!(round_shown(idm.get("v_max").unwrap() * k), 120.0);
        assert_eq!((shown.min, shown.max), (1.8, 360.0));
        // A refusal speaks the shown unit.
        let e = shown.check(400.0).unwrap_err();
        assert_eq!(
            e.message,
            "400 km/h is outside the allowed range 1.8 to 360 km/h"
        );
        // The Insensitive model's v_max = 30 stays in m/s; the 2D-IDM's p has no unit.
        let ins = ModelSpec::preset("insensitive").unwrap();
        let info = ins.param_info().iter().find(|p| p.name == "v_max").unwrap();
        assert_eq!(shown_param(info).0.unit, "m/s");
        let two = ModelSpec::preset("2d-idm").unwrap();
        let p = two.param_info().iter().find(|p| p.name == "p").unwrap();
        assert_eq!(shown_param(p), (ParamInfo { unit: "", ..*p }, 1.0));
        for m in ["2d-idm", "sdam", "newell"] {
            let spec = ModelSpec::preset(m).unwrap();
            let info = spec
                .param_info()
                .iter()
                .find(|p| p.name == "v_max")
                .unwrap();
            let (shown, k) = shown_param(info);
            assert_eq!(shown.unit, "km/h", "{m}");
            assert_eq!(round_shown(spec.get("v_max").unwrap() * k), 120.0, "{m}");
        }
    }

    use crate::models::ParamInfo;

    #[test]
    fn a_value_typed_in_km_h_is_the_cli_s_value_in_m_s() {
        assert_eq!(shown_factor("idm", "v_max"), 3.6);
        assert_eq!(shown_factor("insensitive", "v_max"), 1.0);
        assert_eq!(shown_factor("2d-idm", "t1"), 1.0);
        assert_eq!(shown_factor("idm", "nope"), 1.0);
        // 36–108 km/h are the CLI's 10:30 m/s bit for bit; 120 km/h is the preset's v_max.
        assert_eq!(to_model(36.0, 3.6), 10.0);
        assert_eq!(to_model(108.0, 3.6), 30.0);
        assert_eq!(to_model(1.8, 3.6), 0.5);
        assert_eq!(to_model(360.0, 3.6), 100.0);
        let preset = ModelSpec::preset("idm").unwrap().get("v_max").unwrap();
        assert_eq!(to_model(120.0, 3.6), preset);
        assert_eq!(to_shown(preset, 3.6), 120.0);
        assert_eq!(to_shown(16.666666666666668, 3.6), 60.0);
        // Every value shown to 12 digits comes back to itself.
        for v in [0.5, 7.3, 13.889, 25.0, 33.333333333333336, 99.99] {
            let back = to_model(to_shown(v, 3.6), 3.6);
            assert_eq!(to_shown(back, 3.6), to_shown(v, 3.6), "{v}");
            assert!((back - v).abs() <= 1e-10 * v, "{v} -> {back}");
        }
        assert_eq!(round_digits(16.666666666666668 * 3.6, 4), 60.0);
        assert_eq!(round_digits(0.333333333, 4), 0.3333);
        // The page's bounds table (km/h) read as the core reads the CLI's --free (m/s).
        let mut page = crate::calib::FreeParam::parse_list("v_max=36:108,a_max=0.5:2").unwrap();
        free_to_model("idm", &mut page);
        let cli = crate::calib::FreeParam::parse_list("v_max=10:30,a_max=0.5:2").unwrap();
        assert_eq!(page, cli);
        free_to_shown("idm", &mut page);
        assert_eq!((page[0].lo, page[0].hi), (Some(36.0), Some(108.0)));
        assert_eq!((page[1].lo, page[1].hi), (Some(0.5), Some(2.0)));
    }
}
