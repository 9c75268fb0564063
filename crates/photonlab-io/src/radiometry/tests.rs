//! Tests of the radiometric model: an independent literal transcription, round trips, the T420 values.

use super::*;
use photonlab_core::error::CoreError;
use photonlab_core::image::Image;

/// The model written term by term as FORMATS.md states it, without the folding into
/// gain/offset: an independent transcription to check the folded form against.
fn literal(c: &Calibration, s: f64) -> f64 {
    let t = c.atmospheric_temperature;
    let h = c.relative_humidity
        * (1.5587 + 0.06939 * t - 0.00027816 * t * t + 0.00000068455 * t * t * t).exp();
    let d = (c.object_distance / 2.0).sqrt();
    let x = c.atmospheric_trans_x;
    let tau = x * (-d * (c.atmospheric_trans_alpha1 + c.atmospheric_trans_beta1 * h.sqrt())).exp()
        + (1.0 - x)
            * (-d * (c.atmospheric_trans_alpha2 + c.atmospheric_trans_beta2 * h.sqrt())).exp();
    let w =
        |tk: f64| c.planck_r1 / (c.planck_r2 * ((c.planck_b / tk).exp() - c.planck_f)) - c.planck_o;
    let e = c.emissivity;
    let tw = c.ir_window_transmission;
    let s_obj = s / (e * tau * tw * tau)
        - (1.0 - e) / e * w(c.reflected_temperature + 273.15)
        - (1.0 - tau) / (e * tau) * w(t + 273.15)
        - (1.0 - tw) / (e * tau * tw) * w(c.ir_window_temperature + 273.15)
        - (1.0 - tau) / (e * tau * tw * tau) * w(t + 273.15);
    c.planck_b / (c.planck_r1 / (c.planck_r2 * (s_obj + c.planck_o)) + c.planck_f).ln()
}

#[test]
fn folded_model_equals_the_literal_equations() {
    let base = Calibration::example_t420();
    let sets = [
        TemperatureOptions::default(),
        TemperatureOptions {
            emissivity: Some(0.7),
            object_distance: Some(25.0),
            relative_humidity: Some(0.9),
            atmospheric_temperature: Some(35.0),
            reflected_temperature: Some(-5.0),
            ir_window_temperature: Some(40.0),
            ir_window_transmission: Some(0.6),
            ..Default::default()
        },
    ];
    for o in &sets {
        let m = RadiometricModel::new(&base, o).unwrap();
        let c = base.with_overrides(o);
        for s in [15000.0, 17899.0, 18500.5, 19192.0, 30000.0] {
            let a = m.temperature_kelvin(s);
            let b = literal(&c, s);
            assert!((a - b).abs() < 1e-9, "{s}: {a} vs {b}");
        }
    }
}

#[test]
fn without_atmosphere_window_or_reflection_the_model_is_the_planck_inverse() {
    // E = 1, d = 0, τw = 1: S_obj = S, so T = B / ln(R1/(R2(S+O)) + F) exactly.
    let o = TemperatureOptions {
        emissivity: Some(1.0),
        object_distance: Some(0.0),
        ir_window_transmission: Some(1.0),
        ..Default::default()
    };
    let cal = Calibration::example_t420();
    let m = RadiometricModel::new(&cal, &o).unwrap();
    assert_eq!(m.parameters().atmospheric_transmission, 1.0);
    for s in [10000.0, 18000.0, 40000.0] {
        let expect = cal.planck_b
            / (cal.planck_r1 / (cal.planck_r2 * (s + cal.planck_o)) + cal.planck_f).ln();
        assert!((m.temperature_kelvin(s) - expect).abs() < 1e-12);
    }
}

#[test]
fn a_black_body_at_the_surrounding_temperature_reads_that_temperature() {
    // If object, reflections, air and window are all at 30 °C, the camera sees W(30 °C)
    // whatever E, τ and τw: the model must return 30 °C (a closed-form check of step 4).
    let cal = Calibration::example_t420();
    let o = TemperatureOptions {
        emissivity: Some(0.6),
        object_distance: Some(40.0),
        relative_humidity: Some(0.7),
        reflected_temperature: Some(30.0),
        atmospheric_temperature: Some(30.0),
        ir_window_temperature: Some(30.0),
        ir_window_transmission: Some(0.7),
        unit: TemperatureUnit::Celsius,
    };
    let m = RadiometricModel::new(&cal, &o).unwrap();
    let s = cal.blackbody_counts(30.0 + ZERO_CELSIUS);
    assert!((m.temperature_kelvin(s) - ZERO_CELSIUS - 30.0).abs() < 1e-9);
}

#[test]
fn units_convert_both_ways() {
    for u in [
        TemperatureUnit::Celsius,
        TemperatureUnit::Kelvin,
        TemperatureUnit::Fahrenheit,
    ] {
        for k in [0.0, 255.37, 273.15, 300.0] {
            assert!((u.to_kelvin(u.from_kelvin(k)) - k).abs() < 1e-9);
        }
        assert_eq!(u.symbol().parse::<TemperatureUnit>().unwrap(), u);
    }
    assert!((TemperatureUnit::Fahrenheit.from_kelvin(255.372_222_222) - 0.0).abs() < 1e-6);
    assert!("celsius".parse::<TemperatureUnit>().is_ok());
    let e = "R".parse::<TemperatureUnit>().unwrap_err();
    assert!(matches!(e, CoreError::Parameter { name: "unit", .. }));
}

#[test]
fn bad_parameters_are_refused_by_name() {
    let cal = Calibration::example_t420();
    let cases: [(TemperatureOptions, &str); 6] = [
        (
            TemperatureOptions {
                emissivity: Some(1.5),
                ..Default::default()
            },
            "emissivity",
        ),
        (
            TemperatureOptions {
                object_distance: Some(-1.0),
                ..Default::default()
            },
            "object_distance",
        ),
        (
            TemperatureOptions {
                relative_humidity: Some(50.0),
                ..Default::default()
            },
            "relative_humidity",
        ),
        (
            TemperatureOptions {
                reflected_temperature: Some(-300.0),
                ..Default::default()
            },
            "reflected_temperature",
        ),
        (
            TemperatureOptions {
                ir_window_transmission: Some(0.0),
                ..Default::default()
            },
            "ir_window_transmission",
        ),
        (
            TemperatureOptions {
                atmospheric_temperature: Some(f64::NAN),
                ..Default::default()
            },
            "atmospheric_temperature",
        ),
    ];
    for (o, name) in cases {
        match RadiometricModel::new(&cal, &o) {
            Err(CoreError::Parameter { name: n, .. }) => assert_eq!(n, name),
            other => panic!("{name}: expected a parameter error, got {other:?}"),
        }
    }
    let rgb = Image::new(1, 1, vec![vec![1.0], vec![1.0], vec![1.0]]).unwrap();
    assert!(counts_to_temperature(&rgb, &cal, &TemperatureOptions::default()).is_err());
    // Emissivity and window transmission: [0.01, 1], as on FLIR cameras (1e-300 left every
    // pixel NaN).
    for v in [1e-300, 0.0099] {
        for (o, name) in [
            (
                TemperatureOptions {
                    emissivity: Some(v),
                    ..Default::default()
                },
                "emissivity",
            ),
            (
                TemperatureOptions {
                    ir_window_transmission: Some(v),
                    ..Default::default()
                },
                "ir_window_transmission",
            ),
        ] {
            let e = RadiometricModel::new(&cal, &o).unwrap_err();
            assert!(
                matches!(e, CoreError::Parameter { name: n, .. } if n == name),
                "{e}"
            );
            assert!(e.to_string().contains("[0.01, 1]"), "{e}");
        }
    }
    let lowest = TemperatureOptions {
        emissivity: Some(MIN_EMISSIVITY),
        ir_window_transmission: Some(MIN_EMISSIVITY),
        ..Default::default()
    };
    assert!(RadiometricModel::new(&cal, &lowest).is_ok());
}

#[test]
fn undefined_pixels_are_nan_and_counted() {
    let cal = Calibration::example_t420();
    // S + O ≤ 0 has no temperature.
    let counts = Image::grey(3, 1, vec![0.0, 18000.0, 100.0]).unwrap();
    let t = counts_to_temperature(&counts, &cal, &TemperatureOptions::default()).unwrap();
    assert_eq!(t.undefined_pixels, 2);
    assert!(t.image.get(0, 0, 0).is_nan() && t.image.get(0, 1, 0).is_finite());
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(400))]
    // The inverse is exact for any valid parameter set: counts(T(S)) = S.
    #[test]
    fn the_inverse_is_exact_for_any_parameters(
        e in 0.3f64..=1.0,
        d in 0.0f64..200.0,
        rh in 0.0f64..=1.0,
        t_atm in -30.0f64..45.0,
        t_refl in -40.0f64..80.0,
        t_win in -20.0f64..60.0,
        tau_w in 0.4f64..=1.0,
        s in 12000.0f64..40000.0,
    ) {
        let o = TemperatureOptions {
            emissivity: Some(e),
            object_distance: Some(d),
            relative_humidity: Some(rh),
            atmospheric_temperature: Some(t_atm),
            reflected_temperature: Some(t_refl),
            ir_window_temperature: Some(t_win),
            ir_window_transmission: Some(tau_w),
            unit: TemperatureUnit::Kelvin,
        };
        let m = RadiometricModel::new(&Calibration::example_t420(), &o).unwrap();
        let t = m.temperature_kelvin(s);
        // Counts below what the surroundings alone give have no temperature; proptest
        // fails if too many cases are rejected, so the test cannot pass vacuously.
        proptest::prop_assume!(t.is_finite());
        proptest::prop_assert!((m.counts(t) - s).abs() < 1e-6 * s, "{} -> {} -> {}", s, t, m.counts(t));
    }
}

#[test]
fn overrides_are_reported_with_the_values_used() {
    let o = TemperatureOptions {
        object_distance: Some(12.0),
        relative_humidity: Some(0.3),
        ..Default::default()
    };
    let counts = Image::grey(1, 1, vec![18000.0]).unwrap();
    let t = counts_to_temperature(&counts, &Calibration::example_t420(), &o).unwrap();
    assert_eq!(
        t.parameters.overridden,
        vec!["object_distance", "relative_humidity"]
    );
    assert_eq!(t.parameters.object_distance, 12.0);
    assert_eq!(t.parameters.relative_humidity, 0.3);
    assert_eq!(t.parameters.emissivity as f32, 0.95);
    assert!(t.parameters.atmospheric_transmission < 1.0);
}

/// The parameter a refusal names, and whether it is the user's (an override) or the file's.
fn fault(e: &CoreError) -> (&'static str, &'static str) {
    match e {
        CoreError::Parameter { name, .. } => ("override", name),
        CoreError::BadCalibration { field, .. } => ("file", field),
        other => panic!("not a radiometric refusal: {other}"),
    }
}

#[test]
fn a_bad_file_value_is_the_files_fault_and_a_bad_override_the_users() {
    let t420 = Calibration::example_t420();
    let none = TemperatureOptions::default();
    let mut cal = t420.clone();
    cal.emissivity = 0.0;
    let e = RadiometricModel::new(&cal, &none).unwrap_err();
    assert_eq!(fault(&e), ("file", "emissivity"));
    assert!(
        e.to_string().contains("override it with `emissivity`"),
        "{e}"
    );
    // The override replaces the bad file value.
    let fixed = TemperatureOptions {
        emissivity: Some(0.9),
        ..Default::default()
    };
    assert!(RadiometricModel::new(&cal, &fixed).is_ok());
    let mut cal = t420.clone();
    cal.planck_r1 = 0.0;
    let e = RadiometricModel::new(&cal, &none).unwrap_err();
    assert_eq!(fault(&e), ("file", "planck_r1"));
    assert!(e.to_string().contains("cannot be overridden"), "{e}");
    // A distance too long for the file's atmosphere constants: whose value it is decides.
    let far = TemperatureOptions {
        object_distance: Some(50_000.0),
        ..Default::default()
    };
    let e = RadiometricModel::new(&t420, &far).unwrap_err();
    assert_eq!(fault(&e), ("override", "object_distance"));
    assert!(e.to_string().contains("50000 m"), "{e}");
    let mut cal = t420.clone();
    cal.object_distance = 50_000.0;
    let e = RadiometricModel::new(&cal, &none).unwrap_err();
    assert_eq!(fault(&e), ("file", "object_distance"));
    // A file's air too hot for the water-vapour term is the file's atmospheric temperature.
    let mut cal = t420.clone();
    cal.atmospheric_temperature = 1500.0;
    let e = RadiometricModel::new(&cal, &none).unwrap_err();
    assert_eq!(fault(&e), ("file", "atmospheric_temperature"));
}

#[test]
fn every_override_range_is_accepted_to_its_ends_and_refused_past_them() {
    let cal = Calibration::example_t420();
    for (name, (lo, hi)) in [
        ("emissivity", EMISSIVITY_RANGE),
        ("object_distance", DISTANCE_RANGE),
        ("reflected_temperature", TEMPERATURE_RANGE),
        ("atmospheric_temperature", ATMOSPHERE_RANGE),
        ("relative_humidity", HUMIDITY_RANGE),
        ("ir_window_temperature", TEMPERATURE_RANGE),
        ("ir_window_transmission", WINDOW_TRANSMISSION_RANGE),
    ] {
        let base = TemperatureOptions::default();
        for v in [lo, hi] {
            assert!(base.with(name, Some(v)).validate().is_ok(), "{name} {v}");
        }
        for v in [lo - lo.abs().max(1.0) * 1e-6, hi + hi.abs().max(1.0) * 1e-6] {
            let e = base.with(name, Some(v)).validate().unwrap_err();
            assert_eq!(fault(&e), ("override", name));
        }
    }
    // The ends are usable by the model on the T420 frame's calibration, with a dry atmosphere
    // for the longest distance (its constants give no transmission over 100 km of wet air).
    for o in [
        TemperatureOptions {
            object_distance: Some(DISTANCE_RANGE.1),
            relative_humidity: Some(0.0),
            ..Default::default()
        },
        TemperatureOptions {
            atmospheric_temperature: Some(ATMOSPHERE_RANGE.1),
            relative_humidity: Some(1.0),
            ..Default::default()
        },
        TemperatureOptions {
            reflected_temperature: Some(TEMPERATURE_RANGE.1),
            ir_window_temperature: Some(TEMPERATURE_RANGE.1),
            ..Default::default()
        },
    ] {
        assert!(RadiometricModel::new(&cal, &o).is_ok(), "{o:?}");
    }
}

#[test]
fn a_frame_with_no_defined_pixel_is_refused_naming_the_cause() {
    let cal = Calibration::example_t420();
    let counts = Image::grey(3, 1, vec![17899.0, 18500.0, 19192.0]).unwrap();
    // The user's reflected temperature outshines the scene.
    let hot = TemperatureOptions {
        reflected_temperature: Some(2000.0),
        ..Default::default()
    };
    let e = counts_to_temperature(&counts, &cal, &hot).unwrap_err();
    assert_eq!(fault(&e), ("override", "reflected_temperature"));
    assert!(e.to_string().contains("every pixel"), "{e}");
    // The same from the file.
    let mut forged = cal.clone();
    forged.reflected_temperature = 2000.0;
    let e = counts_to_temperature(&counts, &forged, &TemperatureOptions::default()).unwrap_err();
    assert_eq!(fault(&e), ("file", "reflected_temperature"));
    // Planck constants that put every count below the model's domain: nothing overrides them.
    let mut forged = cal.clone();
    forged.planck_f = 0.0;
    forged.planck_r1 = 1e-3;
    let e = counts_to_temperature(&counts, &forged, &TemperatureOptions::default()).unwrap_err();
    assert_eq!(fault(&e), ("file", "Planck constants"));
    assert!(e.to_string().contains("cannot be overridden"), "{e}");
    // Counts that are not numbers.
    let nan = Image::grey(2, 1, vec![f32::NAN, f32::NAN]).unwrap();
    let e = counts_to_temperature(&nan, &cal, &TemperatureOptions::default()).unwrap_err();
    assert_eq!(fault(&e), ("override", "counts"));
    // Some pixels defined: a result, with the undefined ones counted.
    let partly = Image::grey(2, 1, vec![0.0, 18500.0]).unwrap();
    let t = counts_to_temperature(&partly, &cal, &TemperatureOptions::default()).unwrap();
    assert_eq!(t.undefined_pixels, 1);
}

#[test]
fn an_atmosphere_at_distance_zero_transmits_everything_however_humid() {
    let o = TemperatureOptions {
        atmospheric_temperature: Some(1000.0),
        relative_humidity: Some(1.0),
        object_distance: Some(0.0),
        ..Default::default()
    };
    let m = RadiometricModel::new(&Calibration::example_t420(), &o).unwrap();
    assert_eq!(m.parameters().atmospheric_transmission, 1.0);
}
