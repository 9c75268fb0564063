//! Tests of the FFF reader and writer.

use super::*;

fn t420() -> Vec<u8> {
    std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/infrared/flir_t420.fff"))
        .unwrap()
}

#[test]
fn t420_camera_info_matches_exiftool() {
    // Expected values: ExifTool 12.57 (`exiftool -n`) on the same file, and the
    // example calibration of the radiometry module.
    let b = t420();
    let p = Path::new("t420.fff");
    let dir = parse_fff_directory(p, &b).unwrap();
    assert_eq!((dir.version, dir.big_endian), (100, false));
    let rec = dir.find(RECORD_CAMERA_INFO).unwrap();
    assert_eq!((rec.offset, rec.length), (320, 2428));
    let info = parse_camera_info(p, dir.data(&b, rec)).unwrap();
    let c = info.calibration.clone().unwrap();
    assert_eq!(c, Calibration::example_t420());
    assert_eq!(c.planck_r1, 16125.7880859375);
    assert_eq!(c.planck_b, 1420.09997558594_f64 as f32 as f64);
    assert_eq!(c.planck_r2, 0.010903412476182_f64 as f32 as f64);
    assert!((c.reflected_temperature - 21.9999938964844).abs() < 1e-9);
    assert!((c.atmospheric_temperature - 18.9999938964844).abs() < 1e-9);
    assert!((c.ir_window_temperature - 19.9999938964844).abs() < 1e-9);
    assert_eq!(c.relative_humidity, 0.5);
    assert_eq!(c.atmospheric_trans_x, 1.89999997615814_f64 as f32 as f64);
    assert_eq!((info.width, info.height), (320, 240));
    assert_eq!(info.camera_model.as_deref(), Some("FLIR T420 (with SC"));
    assert_eq!(info.camera_part_number.as_deref(), Some("62103-1205"));
    assert_eq!(info.camera_serial_number.as_deref(), Some("62109905"));
    assert_eq!(info.camera_software.as_deref(), Some("27.0.0"));
    assert_eq!(info.lens_model.as_deref(), Some("FOL10"));
    assert_eq!(info.lens_part_number.as_deref(), Some("1196725"));
    assert_eq!(info.lens_serial_number.as_deref(), Some("35308821"));
    assert_eq!(info.filter_model, None);
    assert!((info.field_of_view.unwrap() - 44.9868049621582).abs() < 1e-9);
    assert!((info.camera_temperature_range_max.unwrap() - 119.999993896484).abs() < 1e-9);
    assert!((info.camera_temperature_range_min.unwrap() + 20.0000061035156).abs() < 1e-9);
    assert_eq!(
        (info.raw_value_range_min, info.raw_value_range_max),
        (Some(7481), Some(59029))
    );
    assert_eq!(
        (info.raw_value_median, info.raw_value_range),
        (Some(18044), Some(784))
    );
    assert_eq!(
        info.date_time_original.unwrap().iso8601,
        "2024-08-23T14:29:24.092+00:00"
    );
    assert_eq!(info.focus_step_count, Some(38351));
    assert!((info.focus_distance.unwrap() - 0.368000000715256).abs() < 1e-9);
    assert_eq!(info.frame_rate, Some(30));
}

#[test]
fn camera_info_round_trips_in_both_orders() {
    let b = t420();
    let p = Path::new("t420.fff");
    let dir = parse_fff_directory(p, &b).unwrap();
    let mut info =
        parse_camera_info(p, dir.data(&b, dir.find(RECORD_CAMERA_INFO).unwrap())).unwrap();
    info.date_time_original = Some(FlirDateTime::from_fields(1_700_000_000, 5, -120));
    for big in [false, true] {
        let rec = encode_camera_info(&info, big).unwrap();
        let back = parse_camera_info(p, &rec).unwrap();
        assert_eq!(back, info, "big-endian: {big}");
    }
}

#[test]
fn short_camera_info_has_no_calibration_and_percent_humidity_is_a_fraction() {
    let mut info = CameraInfo::from_calibration(Calibration::example_t420(), 8, 8);
    info.calibration.as_mut().unwrap().relative_humidity = 45.0;
    let rec = encode_camera_info(&info, false).unwrap();
    let back = parse_camera_info(Path::new("x"), &rec).unwrap();
    assert_eq!(back.calibration.unwrap().relative_humidity, 0.45);
    let short = parse_camera_info(Path::new("x"), &rec[..CAMERA_INFO_CALIBRATION_LEN - 1]).unwrap();
    assert!(short.calibration.is_none());
    assert!(parse_camera_info(Path::new("x"), &[7, 7, 7]).is_err());
}

#[test]
fn dates_follow_the_calendar() {
    assert_eq!(civil_from_days(0), (1970, 1, 1));
    assert_eq!(civil_from_days(11_016), (2000, 2, 29));
    assert_eq!(civil_from_days(-1), (1969, 12, 31));
    assert_eq!(civil_from_days(19_958), (2024, 8, 23));
    let d = FlirDateTime::from_fields(86_399, 999, 300);
    assert_eq!(d.iso8601, "1970-01-01T18:59:59.999-05:00");
}

#[test]
fn directory_refuses_records_outside_the_file() {
    let f = build_fff(
        "t",
        false,
        &[FffRecordData {
            record_type: 1,
            subtype: 2,
            version: 100,
            data: vec![0; 40],
        }],
    )
    .unwrap();
    let p = Path::new("x.fff");
    assert!(parse_fff_directory(p, &f).is_ok());
    assert!(parse_fff_directory(p, &f[..f.len() - 1]).is_err());
    let mut forged = f.clone();
    forged[64 + 16..64 + 20].copy_from_slice(&u32::MAX.to_le_bytes());
    assert!(parse_fff_directory(p, &forged).is_err());
    let mut forged = f.clone();
    forged[28..32].copy_from_slice(&u32::MAX.to_le_bytes());
    assert!(parse_fff_directory(p, &forged).is_err());
    let mut forged = f;
    forged[20..24].copy_from_slice(&7u32.to_le_bytes());
    assert!(parse_fff_directory(p, &forged).is_err());
}

#[test]
fn png_byte_order_follows_the_median_hint() {
    let counts = Image::from_u16(4, 4, 1, &[18000; 16]).unwrap();
    let p = Path::new("x");
    let l = DecodeLimits::default();
    for enc in [RawEncoding::PngSwapped, RawEncoding::Png] {
        let rec = encode_raw_record(&counts, enc).unwrap();
        let back = decode_raw_record(p, &rec, Some(18044), l).unwrap();
        assert_eq!((back.counts.clone(), back.encoding), (counts.clone(), enc));
    }
    // Without a hint, the FLIR convention (swapped) is assumed.
    let rec = encode_raw_record(&counts, RawEncoding::Png).unwrap();
    let back = decode_raw_record(p, &rec, None, l).unwrap();
    assert_eq!(back.encoding, RawEncoding::PngSwapped);
    assert_eq!(back.counts.get(0, 0, 0), f32::from(18000u16.swap_bytes()));
}

#[test]
fn raw_record_refuses_forged_sizes() {
    let counts = Image::from_u16(4, 3, 1, &[7; 12]).unwrap();
    let mut rec = encode_raw_record(&counts, RawEncoding::U16Le).unwrap();
    let p = Path::new("x");
    let l = DecodeLimits::default();
    assert!(decode_raw_record(p, &rec[..rec.len() - 1], None, l).is_err());
    rec[2..4].copy_from_slice(&60000u16.to_le_bytes());
    assert!(decode_raw_record(p, &rec, None, l).is_err());
    let tight = DecodeLimits {
        max_dimension: 2,
        max_bytes: 1 << 20,
    };
    let rec = encode_raw_record(&counts, RawEncoding::U16Le).unwrap();
    assert!(matches!(
        decode_raw_record(p, &rec, None, tight),
        Err(CoreError::Limits(_))
    ));
}
