//! Temperatures of the bundled FLIR T420 frame against flirpy's `get_radiometric_image`
//! (reference values committed in `tests/data/flirpy_t420_reference.json`, made by
//! `bench/flirpy_reference.py`), and the inverse model over the whole frame.

use photonlab_io::flir::read_flir;
use photonlab_io::radiometry::{
    counts_to_temperature, temperature_to_counts, TemperatureOptions, TemperatureUnit,
};
use serde_json::Value;
use std::collections::HashMap;
use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn reference() -> Value {
    let text = std::fs::read_to_string(root().join("tests/data/flirpy_t420_reference.json"))
        .expect("reference file");
    serde_json::from_str(&text).expect("reference JSON")
}

fn options(overrides: &Value) -> TemperatureOptions {
    let get = |k: &str| overrides.get(k).and_then(Value::as_f64);
    TemperatureOptions {
        emissivity: get("emissivity"),
        object_distance: get("object_distance"),
        reflected_temperature: get("reflected_temperature"),
        atmospheric_temperature: get("atmospheric_temperature"),
        relative_humidity: get("relative_humidity"),
        ir_window_temperature: get("ir_window_temperature"),
        ir_window_transmission: get("ir_window_transmission"),
        unit: TemperatureUnit::Celsius,
    }
}

#[test]
fn temperatures_match_flirpy_on_every_pixel_of_the_t420_frame() {
    let r = reference();
    assert_eq!(r["provenance"]["flirpy_version"], "0.6.2");
    let f = read_flir(&root().join("../../assets/infrared/flir_t420.fff")).unwrap();
    let cal = f.calibration().unwrap();
    let counts: Vec<u16> = r["frame"]["distinct_counts"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_u64().unwrap() as u16)
        .collect();
    let sets = r["parameter_sets"].as_array().unwrap();
    assert!(sets.len() >= 5);
    let mut exercised_atmosphere = false;
    for set in sets {
        let name = set["name"].as_str().unwrap();
        let want: HashMap<u16, f64> = counts
            .iter()
            .copied()
            .zip(
                set["temperatures_c"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|v| v.as_f64().unwrap()),
            )
            .collect();
        let opts = options(&set["overrides"]);
        let t = counts_to_temperature(&f.counts, cal, &opts).unwrap();
        assert_eq!(t.undefined_pixels, 0);
        if t.parameters.atmospheric_transmission < 0.999 {
            exercised_atmosphere = true;
        }
        // Every pixel of the frame, looked up by its count.
        let mut max_diff = 0.0f64;
        for (&s, &got) in f.counts.plane(0).iter().zip(t.image.plane(0)) {
            let w = want[&(s as u16)];
            max_diff = max_diff.max((f64::from(got) - w).abs());
        }
        let mean = t.image.mean(0);
        let (lo, hi) = t.image.min_max();
        eprintln!(
            "{name:24} max |dT| = {max_diff:.3e} C (tau = {:.6}); min {lo:.6} max {hi:.6} mean {mean:.6}",
            t.parameters.atmospheric_transmission
        );
        // The bound for every set.
        assert!(max_diff <= 0.01, "{name}: max |dT| {max_diff}");
        assert!((f64::from(lo) - set["frame_min_c"].as_f64().unwrap()).abs() <= 0.01);
        assert!((f64::from(hi) - set["frame_max_c"].as_f64().unwrap()).abs() <= 0.01);
        assert!((mean - set["frame_mean_c"].as_f64().unwrap()).abs() <= 0.01);
        if set["exact_inputs"].as_bool().unwrap() {
            // Same inputs as flirpy: only the f32 output rounding (≈ 2e-6 °C at 30 °C) remains.
            assert!(max_diff < 1e-5, "{name}: max |dT| {max_diff}");
        }
    }
    assert!(exercised_atmosphere, "no set has a transmission below 1");
}

#[test]
fn flirpy_default_differs_only_by_its_273_14_conversion() {
    // flirpy converts the stored kelvin to °C with 273.14: adding 0.01 K to the three
    // temperatures reproduces its default output to the f32 rounding.
    let r = reference();
    let set = &r["parameter_sets"][0];
    assert_eq!(set["name"], "flirpy_default");
    let f = read_flir(&root().join("../../assets/infrared/flir_t420.fff")).unwrap();
    let cal = f.calibration().unwrap();
    let opts = TemperatureOptions {
        reflected_temperature: Some(cal.reflected_temperature + 0.01),
        atmospheric_temperature: Some(cal.atmospheric_temperature + 0.01),
        ir_window_temperature: Some(cal.ir_window_temperature + 0.01),
        ..Default::default()
    };
    let t = counts_to_temperature(&f.counts, cal, &opts).unwrap();
    let counts = r["frame"]["distinct_counts"].as_array().unwrap();
    let temps = set["temperatures_c"].as_array().unwrap();
    let want: HashMap<u16, f64> = counts
        .iter()
        .zip(temps)
        .map(|(c, t)| (c.as_u64().unwrap() as u16, t.as_f64().unwrap()))
        .collect();
    let max_diff = f
        .counts
        .plane(0)
        .iter()
        .zip(t.image.plane(0))
        .map(|(&s, &got)| (f64::from(got) - want[&(s as u16)]).abs())
        .fold(0.0, f64::max);
    assert!(max_diff < 1e-5, "{max_diff}");
}

#[test]
fn the_inverse_round_trips_every_pixel_within_half_a_count() {
    let f = read_flir(&root().join("../../assets/infrared/flir_t420.fff")).unwrap();
    let cal = f.calibration().unwrap();
    let r = reference();
    let mut sets: Vec<TemperatureOptions> = r["parameter_sets"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| options(&s["overrides"]))
        .collect();
    for unit in [TemperatureUnit::Kelvin, TemperatureUnit::Fahrenheit] {
        sets.push(TemperatureOptions {
            unit,
            ..Default::default()
        });
    }
    let mut worst = 0.0f64;
    for opts in &sets {
        let t = counts_to_temperature(&f.counts, cal, opts).unwrap();
        let back = temperature_to_counts(&t.image, cal, opts).unwrap();
        let max_err = f
            .counts
            .plane(0)
            .iter()
            .zip(back.plane(0))
            .map(|(&a, &b)| (f64::from(a) - f64::from(b)).abs())
            .fold(0.0, f64::max);
        worst = worst.max(max_err);
        assert!(max_err <= 0.5, "{opts:?}: {max_err}");
    }
    eprintln!(
        "inverse round trip: max |dS| = {worst:.3e} counts over {} parameter sets",
        sets.len()
    );
}
