//! The wasm boundary in headless Chromium (wasm-bindgen-test): results cross as numbers,
//! bad parameters cross as error strings, never as a panic.
#![cfg(target_arch = "wasm32")]

use bristlebot::wasm::inversion_frequencies;
use wasm_bindgen_test::*;

wasm_bindgen_test_configure!(run_in_browser);

/// Same closed forms as tests/closed_forms.rs (mpmath values quoted there).
#[wasm_bindgen_test]
fn inversion_frequencies_of_the_prototype() {
    let f = inversion_frequencies(10.5, 8.0, 5.0, 3.5, 35.2, 9.81).unwrap();
    assert!((f[0] - 14.056_281_423_310_076).abs() < 1e-10);
    assert!((f[1] - 14.741_459_016_425_25).abs() < 1e-10);
}

#[wasm_bindgen_test]
fn a_bad_parameter_is_an_error_naming_it() {
    let err = inversion_frequencies(-1.0, 8.0, 5.0, 3.5, 35.2, 9.81).unwrap_err();
    let msg = err.as_string().unwrap();
    assert!(msg.contains("mass = -1 g is out of range"), "{msg}");
    let err = inversion_frequencies(10.5, 8.0, 5.0, 0.5, 35.2, 9.81).unwrap_err();
    assert!(err.as_string().unwrap().contains("collapse"));
}
