//! The golden test, natively (plain `cargo test`): a seeded run of every model, the branchless
//! choices and the normal draws give the literals of tests/golden_common, which tests/web.rs
//! checks the same way in the browser; and every model of the registry has its golden row.

mod golden_common;

use golden_common::*;

#[cfg(not(target_arch = "wasm32"))]
#[test]
fn normal_draws_match_the_literal_natively() {
    assert_eq!(
        normal_draws_hash(),
        NORMAL_DRAWS_HASH,
        "{:#018x}",
        normal_draws_hash()
    );
}

#[cfg(not(target_arch = "wasm32"))]
#[test]
fn branchless_choices_equal_the_scalar_rules_natively() {
    let bad = branchless_mismatches();
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

#[cfg(not(target_arch = "wasm32"))]
#[test]
fn golden_runs_match_the_literal_natively() {
    let bad = golden_mismatches();
    assert!(bad.is_empty(), "golden hashes differ:\n{}", bad.join("\n"));
}

/// Every model of the registry has its golden row, in the registry's order: a model added
/// without one fails here instead of going untested by the hashes.
#[cfg(not(target_arch = "wasm32"))]
#[test]
fn every_model_has_a_golden_row() {
    let golden: Vec<&str> = GOLDEN.iter().map(|(m, _)| *m).collect();
    let models: Vec<&str> = platoon_lab::models::MODELS.iter().map(|m| m.id).collect();
    assert_eq!(
        golden, models,
        "GOLDEN needs one row per model of models::MODELS"
    );
}
