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

use bristlebot::wasm::Explorer;
use wasm_bindgen::JsCast;
use web_sys::{CanvasRenderingContext2d, HtmlCanvasElement};

fn canvas(width: u32, height: u32) -> HtmlCanvasElement {
    let document = web_sys::window().unwrap().document().unwrap();
    let canvas: HtmlCanvasElement = document
        .create_element("canvas")
        .unwrap()
        .dyn_into()
        .unwrap();
    canvas.set_width(width);
    canvas.set_height(height);
    document.body().unwrap().append_child(&canvas).unwrap();
    canvas
}

/// Count pixels that differ from the top-left (background) pixel.
fn drawn_pixels(c: &HtmlCanvasElement) -> usize {
    let ctx: CanvasRenderingContext2d = c.get_context("2d").unwrap().unwrap().dyn_into().unwrap();
    let data = ctx
        .get_image_data(0.0, 0.0, c.width() as f64, c.height() as f64)
        .unwrap()
        .data();
    let bg = [data[0], data[1], data[2]];
    data.chunks(4).filter(|p| p[0..3] != bg).count()
}

#[wasm_bindgen_test]
fn the_chart_and_the_bot_are_drawn_on_canvases() {
    let mut explorer = Explorer::new().unwrap();
    while explorer.advance() {}
    let chart = canvas(800, 450);
    explorer
        .draw_chart(chart.clone(), 1.0, false, false)
        .unwrap();
    let drawn = drawn_pixels(&chart);
    // Axes, three curves, markers, legend: thousands of pixels, far from blank.
    assert!(drawn > 5_000, "only {drawn} chart pixels drawn");
    let geometry = explorer.plot_geometry();
    assert!(geometry.contains("x_px"), "{geometry}");
    let bot = canvas(600, 240);
    explorer.set_animation_view(20.0, 10.0, true);
    explorer.draw_bot(bot.clone(), 0.3, 1.0, false).unwrap();
    assert!(drawn_pixels(&bot) > 2_000);
}

#[wasm_bindgen_test]
fn a_bad_setting_is_an_error_and_the_state_is_kept() {
    let mut explorer = Explorer::new().unwrap();
    let before = explorer.readouts();
    let err = explorer.set("k", -1.0).unwrap_err().as_string().unwrap();
    assert!(err.contains("stiffness = -1 mN·m is out of range"), "{err}");
    let err = explorer
        .set("M", f64::NAN)
        .unwrap_err()
        .as_string()
        .unwrap();
    assert!(err.contains("mass = NaN"), "{err}");
    let err = explorer
        .set("nonsense", 1.0)
        .unwrap_err()
        .as_string()
        .unwrap();
    assert!(err.contains("unknown setting"), "{err}");
    assert_eq!(explorer.readouts(), before);
    // a bad canvas-free call still works afterwards
    explorer.set("f", 9.0).unwrap();
    assert!(explorer.readouts().contains("\"f_hz\":9.0"));
}

#[wasm_bindgen_test]
fn hostile_query_values_are_reported_not_applied() {
    let mut explorer = Explorer::new().unwrap();
    let warnings = explorer.load_query("?k=NaN&alpha=%3Cimg%20src%3Dx%3E&f=1e308&M=&eta=0.2");
    for needle in [
        "stiffness = NaN",
        "'<img src=x>' is not a number",
        "frequency = 1e308",
        "'' is not a number",
    ] {
        assert!(warnings.contains(needle), "{needle} not in {warnings}");
    }
    assert!(explorer.query().contains("eta=0.2"));
    assert!(explorer.query().contains("k=3.5"));
}

#[wasm_bindgen_test]
fn the_travel_view_moves_by_the_mean_speed_and_a_second_lane_runs_beside_it() {
    let mut explorer = Explorer::new().unwrap();
    explorer.load_query("f=7&eta=0.2&f2=21");
    let bot = canvas(800, 300);
    explorer.draw_bot(bot.clone(), 0.0, 1.0, false).unwrap();
    for _ in 0..120 {
        explorer.advance_travel(1.0 / 60.0);
    }
    let json = explorer.draw_bot(bot.clone(), 0.0, 1.0, false).unwrap();
    let drawn: serde_json::Value = serde_json::from_str(&json).unwrap();
    let travel = &drawn["travel"];
    assert_eq!(travel["view"], "travel");
    let (mm, elapsed) = (
        travel["travel_mm"].as_f64().unwrap(),
        travel["elapsed_s"].as_f64().unwrap(),
    );
    let readouts: serde_json::Value = serde_json::from_str(&explorer.readouts()).unwrap();
    let v = readouts["full"]["mean_velocity_mm_s"].as_f64().unwrap();
    assert!(
        mm > 0.0 && (mm / elapsed - v).abs() <= 1e-9 * v,
        "{mm} mm in {elapsed} s, <v> = {v}"
    );
    assert!(travel["travel_mm_2"].as_f64().unwrap() < 0.0, "{travel}");
    assert!(drawn_pixels(&bot) > 2_000);
    assert!(explorer.set_compare_frequency("5000").is_err());
    explorer.set_compare_frequency("").unwrap();
    assert!(explorer.set_view("sideways").is_err());
    explorer.set_view("slow").unwrap();
    let json = explorer.draw_bot(bot, 0.3, 1.0, false).unwrap();
    assert!(json.contains("\"view\":\"slow\""), "{json}");
    assert_eq!(
        explorer.view_options(),
        r#"{"view":"slow","f2":null,"time_lapse":null,"query":"&view=slow"}"#
    );
    // A time-lapse factor the user picks is kept and told; a bad one is named with the
    // valid range and changes nothing.
    let bad = explorer
        .set_time_lapse("0.5")
        .unwrap_err()
        .as_string()
        .unwrap();
    assert!(
        bad.contains("time-lapse = '0.5'") && bad.contains("from 1 to 10000"),
        "{bad}"
    );
    explorer.set_time_lapse("50").unwrap();
    assert!(explorer.view_options().contains(r#""time_lapse":50"#));
    explorer.set_time_lapse("auto").unwrap();
    assert!(explorer.view_options().contains(r#""time_lapse":null"#));
}
