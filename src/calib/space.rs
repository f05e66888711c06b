//! The search space of a calibration: which parameters are free and their bounds.
//!
//! Bounds default to each parameter's allowed range ([`ParamInfo`]); `NAME=LO:HI` narrows them
//! inside it. The optimiser works in the unit cube [0, 1]^d; [`Space::decode`] maps a point to
//! parameter values (rounding KKW's whole-number parameters).

use crate::models::{ModelSpec, ParamError, ParamInfo};
use serde::{Deserialize, Serialize};

/// One free parameter and, optionally, narrower bounds than its allowed range.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FreeParam {
    /// Parameter name.
    pub name: String,
    /// Lower bound (default: the parameter's allowed minimum).
    #[serde(default)]
    pub lo: Option<f64>,
    /// Upper bound (default: the parameter's allowed maximum).
    #[serde(default)]
    pub hi: Option<f64>,
}

impl FreeParam {
    /// Parses `NAME[=LO:HI][,NAME[=LO:HI]...]`, the CLI's `--free`.
    pub fn parse_list(text: &str) -> Result<Vec<FreeParam>, ParamError> {
        text.split(',')
            .map(|item| {
                let item = item.trim();
                let (name, range) = match item.split_once('=') {
                    Some((n, r)) => (n.trim(), Some(r.trim())),
                    None => (item, None),
                };
                if name.is_empty() {
                    return Err(ParamError::new(
                        "free",
                        format!("`{text}`: expected NAME[=LO:HI][,NAME[=LO:HI]...]"),
                    ));
                }
                let (lo, hi) = match range {
                    None => (None, None),
                    Some(r) => {
                        let bad = || {
                            ParamError::new(
                                name,
                                format!("bounds `{r}`: expected LO:HI, two numbers"),
                            )
                        };
                        let (a, b) = r.split_once(':').ok_or_else(bad)?;
                        let a: f64 = a.trim().parse().map_err(|_| bad())?;
                        let b: f64 = b.trim().parse().map_err(|_| bad())?;
                        (Some(a), Some(b))
                    }
                };
                Ok(FreeParam {
                    name: name.to_string(),
                    lo,
                    hi,
                })
            })
            .collect()
    }
}

/// The free parameters of a model with checked bounds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Space {
    /// The parameters, in the order given.
    pub params: Vec<&'static ParamInfo>,
    /// Lower bound of each parameter.
    pub lo: Vec<f64>,
    /// Upper bound of each parameter.
    pub hi: Vec<f64>,
}

impl Space {
    /// Checks every free parameter against `spec`'s parameters: known names, no repeats, bounds
    /// finite, inside the allowed range and increasing. Errors name the parameter.
    pub fn new(spec: &ModelSpec, free: &[FreeParam]) -> Result<Space, ParamError> {
        if free.is_empty() {
            return Err(ParamError::new(
                "free",
                "no free parameter: name at least one (NAME or NAME=LO:HI)",
            ));
        }
        let info = spec.param_info();
        let mut space = Space {
            params: Vec::new(),
            lo: Vec::new(),
            hi: Vec::new(),
        };
        for f in free {
            let p = info.iter().find(|p| p.name == f.name).ok_or_else(|| {
                let names: Vec<&str> = info.iter().map(|p| p.name).collect();
                ParamError::new(
                    &f.name,
                    format!(
                        "unknown parameter of {}; it has {}",
                        spec.id(),
                        names.join(", ")
                    ),
                )
            })?;
            if space.params.iter().any(|q| q.name == p.name) {
                return Err(ParamError::new(p.name, "named twice as a free parameter"));
            }
            let (lo, hi) = (f.lo.unwrap_or(p.min), f.hi.unwrap_or(p.max));
            let show = crate::budget::readable_number;
            for (what, v) in [("lower", lo), ("upper", hi)] {
                if !v.is_finite() || v < p.min || v > p.max {
                    return Err(ParamError::new(
                        p.name,
                        format!(
                            "{what} bound {} {} is outside the allowed range {} to {} {}",
                            show(v),
                            p.unit,
                            show(p.min),
                            show(p.max),
                            p.unit
                        ),
                    ));
                }
                if v != 0.0 && !v.is_normal() {
                    return Err(ParamError::new(
                        p.name,
                        format!(
                            "{what} bound {} {} is a subnormal number (below {}): too small to search; use 0 or a number of at least {}",
                            show(v),
                            p.unit,
                            show(f64::MIN_POSITIVE),
                            show(f64::MIN_POSITIVE)
                        ),
                    ));
                }
            }
            if lo >= hi {
                return Err(ParamError::new(
                    p.name,
                    format!(
                        "bounds {}:{} are reversed or empty: LO must be below HI",
                        show(lo),
                        show(hi)
                    ),
                ));
            }
            space.params.push(p);
            space.lo.push(lo);
            space.hi.push(hi);
        }
        Ok(space)
    }

    /// Number of free parameters.
    pub fn dim(&self) -> usize {
        self.params.len()
    }

    /// The parameter names, in order.
    pub fn names(&self) -> Vec<&'static str> {
        self.params.iter().map(|p| p.name).collect()
    }

    /// Parameter values of a point `u` of the unit cube (clamped to it; whole-number
    /// parameters rounded).
    pub fn decode(&self, u: &[f64]) -> Vec<f64> {
        (0..self.dim())
            .map(|i| {
                let t = u[i].clamp(0.0, 1.0);
                let v = self.lo[i] + t * (self.hi[i] - self.lo[i]);
                let v = if self.params[i].integer { v.round() } else { v };
                v.clamp(self.lo[i], self.hi[i])
            })
            .collect()
    }

    /// The unit-cube point of parameter values (clamped to the bounds).
    pub fn encode(&self, values: &[f64]) -> Vec<f64> {
        (0..self.dim())
            .map(|i| ((values[i] - self.lo[i]) / (self.hi[i] - self.lo[i])).clamp(0.0, 1.0))
            .collect()
    }

    /// `spec` with the free parameters set to `values`; refused (with the parameter named)
    /// when a value breaks a rule that spans parameters (the Insensitive model's region).
    pub fn apply(&self, spec: &ModelSpec, values: &[f64]) -> Result<ModelSpec, ParamError> {
        let mut s = spec.clone();
        for (p, &v) in self.params.iter().zip(values) {
            s.set(p.name, v)?;
        }
        s.validate()?;
        Ok(s)
    }

    /// The free parameters' current values in `spec` (the start point of a search).
    pub fn values_of(&self, spec: &ModelSpec) -> Vec<f64> {
        self.params
            .iter()
            .map(|p| spec.get(p.name).unwrap_or(p.min))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_default_to_the_allowed_range_and_narrow_inside_it() {
        let spec = ModelSpec::preset("2d-idm").unwrap();
        let free = FreeParam::parse_list("t1, t2=0.5:3,p").unwrap();
        let s = Space::new(&spec, &free).unwrap();
        assert_eq!(s.names(), ["t1", "t2", "p"]);
        let t1 = spec.param_info().iter().find(|p| p.name == "t1").unwrap();
        assert_eq!((s.lo[0], s.hi[0]), (t1.min, t1.max));
        assert_eq!((s.lo[1], s.hi[1]), (0.5, 3.0));
        let v = s.decode(&[0.0, 0.5, 1.0]);
        assert_eq!(v[1], 1.75);
        assert_eq!(s.encode(&v)[1], 0.5);
    }

    #[test]
    fn bad_free_parameters_are_named() {
        let spec = ModelSpec::preset("2d-idm").unwrap();
        let e = |t: &str| Space::new(&spec, &FreeParam::parse_list(t).unwrap()).unwrap_err();
        let x = e("t9");
        assert!(
            x.parameter == "t9" && x.message.contains("unknown parameter"),
            "{x}"
        );
        let x = e("t2=3:1");
        assert!(x.parameter == "t2" && x.message.contains("reversed"), "{x}");
        let x = e("p=0:7");
        assert!(
            x.parameter == "p" && x.message.contains("outside the allowed range"),
            "{x}"
        );
        let x = e("p,p");
        assert!(x.message.contains("twice"), "{x}");
        let x = FreeParam::parse_list("t1=a:b").unwrap_err();
        assert!(x.parameter == "t1" && x.message.contains("LO:HI"), "{x}");
        assert!(Space::new(&spec, &[]).is_err());
    }

    #[test]
    fn whole_number_parameters_are_rounded() {
        let spec = ModelSpec::preset("kkw").unwrap();
        let s = Space::new(&spec, &FreeParam::parse_list("a=1:4").unwrap()).unwrap();
        assert_eq!(s.decode(&[0.4]), [2.0]);
        assert!(s.apply(&spec, &s.decode(&[0.4])).is_ok());
    }
}
