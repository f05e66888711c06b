//! Platoon Lab: the car-following models of Tian, Jiang, Jia, Gao & Ma, "Empirical analysis and
//! simulation of the concave growth pattern of traffic oscillations", run on a platoon, with the
//! paper's analysis (std-of-speed curves, exponential fit, concavity, RMSE/RMSPE, linear
//! stability), NGSIM import and the import of experiment platoon files.
//!
//! The core (`models`, `sim`, `analysis`, `ngsim`, `experiment`, `plot`) has no web dependency; `web` is the
//! thin wasm-bindgen layer, compiled only for wasm32.

#![warn(missing_docs)]

/// Declares a fieldless enum and its `ALL`: every variant, in declaration order, so that no
/// variant can be left out of the list.
macro_rules! enum_with_all {
    (
        $(#[$meta:meta])*
        $vis:vis enum $name:ident {
            $($(#[$vmeta:meta])* $variant:ident,)*
        }
    ) => {
        $(#[$meta])*
        $vis enum $name {
            $($(#[$vmeta])* $variant,)*
        }

        impl $name {
            /// Every variant, in declaration order.
            pub const ALL: [$name; [$($name::$variant),*].len()] = [$($name::$variant),*];
        }
    };
}

pub mod analysis;
pub mod budget;
pub mod calib;
pub mod experiment;
pub mod field;
pub mod format;
pub mod growth;
pub mod lab_state;
pub mod models;
pub mod ngsim;
pub mod plot;
pub mod shown;
pub mod sim;
#[cfg(target_arch = "wasm32")]
pub mod web;
