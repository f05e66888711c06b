//! Parameter structs with literature defaults, declared once with their units and allowed ranges
//! so that the CLI (`--set NAME=VALUE`), the page's forms and validation share one description.

use serde::{Deserialize, Serialize};
use std::fmt;

/// Description of one model parameter: what the forms show and what validation enforces.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ParamInfo {
    /// Name as typed in `--set NAME=VALUE` and shown in the page.
    pub name: &'static str,
    /// Unit of the stored value (SI unless the model works in cells).
    pub unit: &'static str,
    /// Smallest allowed value (inclusive).
    pub min: f64,
    /// Largest allowed value (inclusive).
    pub max: f64,
    /// The value must be a whole number (KKW's cell quantities).
    pub integer: bool,
    /// The unit the paper writes the parameter in where it is not [`ParamInfo::unit`]
    /// (`km/h` for the `v_max` of the IDM, 2D-IDM, SDAM and Newell models): the page shows it
    /// in that unit ([`crate::shown`]).
    pub paper_unit: Option<&'static str>,
    /// One line saying what it is, in the paper's words.
    pub doc: &'static str,
}

/// A parameter value that was refused, with the reason and the allowed range.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParamError {
    /// The parameter's name (or `model`, `scenario.*` for non-model settings).
    pub parameter: String,
    /// A sentence saying what is wrong and what is allowed.
    pub message: String,
}

impl ParamError {
    /// The error for `parameter` with this message.
    pub fn new(parameter: impl Into<String>, message: impl Into<String>) -> Self {
        ParamError {
            parameter: parameter.into(),
            message: message.into(),
        }
    }

    /// The name [`ParamError::out_of_memory`] gives: the request asked for more memory than
    /// could be allocated (the Python binding raises `MemoryError` for it).
    pub const MEMORY: &'static str = "memory";
    /// The name [`ParamError::stopped`] gives: the work was stopped before its end.
    pub const STOPPED: &'static str = "stopped";

    /// `bytes` of memory for `what` could not be allocated (a fallible allocation failed,
    /// where an infallible one would abort the process).
    pub fn out_of_memory(what: &str, bytes: u128) -> Self {
        ParamError::new(
            Self::MEMORY,
            format!(
                "could not allocate {} bytes for {what}; ask for less (fewer cars in scenario.n_vehicles, a longer scenario.trajectory_interval or fewer scenario.trace_cars)",
                crate::budget::readable_count(bytes)
            ),
        )
    }

    /// The work was stopped before its end (a stop flag was set between two slices of runs).
    pub fn stopped() -> Self {
        ParamError::new(Self::STOPPED, "the runs were stopped before their end")
    }

    /// True for [`ParamError::out_of_memory`].
    pub fn is_out_of_memory(&self) -> bool {
        self.parameter == Self::MEMORY
    }

    /// True for [`ParamError::stopped`].
    pub fn is_stopped(&self) -> bool {
        self.parameter == Self::STOPPED
    }
}

/// A vector of `n` copies of `value`, allocated fallibly: `Err`
/// ([`ParamError::out_of_memory`] naming `what`) where `vec![value; n]` would abort.
pub fn try_filled<T: Clone>(n: usize, value: T, what: &str) -> Result<Vec<T>, ParamError> {
    let mut v = try_with_capacity(n, what)?;
    v.resize(n, value);
    Ok(v)
}

/// An empty vector with room for `n` items, allocated fallibly ([`try_filled`]).
pub fn try_with_capacity<T>(n: usize, what: &str) -> Result<Vec<T>, ParamError> {
    let mut v = Vec::new();
    v.try_reserve_exact(n).map_err(|_| {
        ParamError::out_of_memory(what, n as u128 * std::mem::size_of::<T>() as u128)
    })?;
    Ok(v)
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "parameter `{}`: {}", self.parameter, self.message)
    }
}

impl std::error::Error for ParamError {}

/// A budget refusal as a parameter's: the thing refused (a flag, a JSON field, a file) and the
/// sentence with its size, limit and the way to raise it.
impl From<crate::budget::BudgetError> for ParamError {
    fn from(e: crate::budget::BudgetError) -> Self {
        ParamError::new(e.what.clone(), e.message())
    }
}

impl ParamInfo {
    /// Checks one value against this description.
    pub fn check(&self, value: f64) -> Result<(), ParamError> {
        // Dimensionless parameters have the unit "1", which is not written after a number.
        let unit = match self.unit {
            "1" | "" => String::new(),
            u => format!(" {u}"),
        };
        let shown = crate::budget::readable_number(value);
        if !value.is_finite() {
            return Err(ParamError::new(
                self.name,
                format!(
                    "{shown} is not a finite number; the allowed range is {} to {}{unit}",
                    self.min, self.max
                ),
            ));
        }
        if value < self.min || value > self.max {
            return Err(ParamError::new(
                self.name,
                format!(
                    "{shown}{unit} is outside the allowed range {} to {}{unit}",
                    self.min, self.max
                ),
            ));
        }
        if self.integer && value.fract() != 0.0 {
            return Err(ParamError::new(
                self.name,
                format!("{shown}{unit} is not allowed: it must be a whole number"),
            ));
        }
        Ok(())
    }
}

/// Name-based access shared by every parameter struct.
pub trait Params: Clone + Default + fmt::Debug {
    /// Every parameter, in display order.
    const INFO: &'static [ParamInfo];
    /// The current value of a parameter by name.
    fn get(&self, name: &str) -> Option<f64>;
    /// Stores a value without checking it (use [`Params::set`]).
    fn set_unchecked(&mut self, name: &str, value: f64) -> bool;

    /// Sets a parameter by name, refusing unknown names and values outside the range.
    fn set(&mut self, name: &str, value: f64) -> Result<(), ParamError> {
        let info = Self::INFO.iter().find(|p| p.name == name).ok_or_else(|| {
            let names: Vec<&str> = Self::INFO.iter().map(|p| p.name).collect();
            ParamError::new(
                name,
                format!("unknown parameter; this model has {}", names.join(", ")),
            )
        })?;
        info.check(value)?;
        self.set_unchecked(name, value);
        Ok(())
    }

    /// Checks every value against its range (structs may also arrive through serde).
    fn validate(&self) -> Result<(), ParamError> {
        for info in Self::INFO {
            let value = self.get(info.name).expect("INFO lists only real fields");
            info.check(value)?;
        }
        Ok(())
    }

    /// `(name, value)` pairs in display order.
    fn values(&self) -> Vec<(&'static str, f64)> {
        Self::INFO
            .iter()
            .map(|p| {
                (
                    p.name,
                    self.get(p.name).expect("INFO lists only real fields"),
                )
            })
            .collect()
    }
}

/// Declares a parameter struct: fields (all `f64`), defaults, units, ranges and docs in one place.
macro_rules! model_params {
    (
        $(#[$meta:meta])*
        pub struct $name:ident {
            $(
                #[doc = $doc:literal]
                $field:ident : $unit:literal = $default:expr, [$min:expr, $max:expr] $(, $int:ident)?;
            )*
        }
    ) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
        #[serde(default, deny_unknown_fields)]
        pub struct $name {
            $(
                #[doc = $doc]
                #[doc = concat!("Unit: ", $unit, ".")]
                pub $field: f64,
            )*
        }

        impl Default for $name {
            fn default() -> Self {
                $name { $($field: $default,)* }
            }
        }

        impl $crate::models::params::Params for $name {
            const INFO: &'static [$crate::models::params::ParamInfo] = &[
                $(
                    $crate::models::params::ParamInfo {
                        name: stringify!($field),
                        unit: $unit,
                        min: $min,
                        max: $max,
                        integer: model_params!(@int $($int)?),
                        paper_unit: model_params!(@paper_unit $($int)?),
                        doc: $doc.trim_ascii(),
                    },
                )*
            ];

            fn get(&self, name: &str) -> Option<f64> {
                match name {
                    $(stringify!($field) => Some(self.$field),)*
                    _ => None,
                }
            }

            fn set_unchecked(&mut self, name: &str, value: f64) -> bool {
                match name {
                    $(stringify!($field) => { self.$field = value; true })*
                    _ => false,
                }
            }
        }
    };
    (@int integer) => { true };
    (@int km_h) => { false };
    (@int) => { false };
    (@paper_unit km_h) => { Some("km/h") };
    (@paper_unit integer) => { None };
    (@paper_unit) => { None };
}

pub(crate) use model_params;

#[cfg(test)]
mod budget_tests {
    use super::ParamError;
    use crate::budget::Limits;

    #[test]
    fn a_budget_refusal_is_the_parameter_s_named_by_the_thing_refused() {
        let e = Limits::default()
            .check_bytes("f.csv", (64 << 20) + 1)
            .unwrap_err();
        let p: ParamError = e.into();
        assert_eq!(p.parameter, "f.csv");
        assert!(p.message.starts_with("67108865 bytes"), "{p}");
    }
}
