//! The camera-info record (FFF type 32): calibration, camera, lens, date.

use super::*;

/// A date and time as FLIR cameras record it: seconds since 1970-01-01 UTC, milliseconds,
/// and the camera's time-zone offset.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct FlirDateTime {
    /// Seconds since 1970-01-01 00:00:00 UTC.
    pub unix_seconds: i64,
    /// Milliseconds within the second.
    pub milliseconds: u16,
    /// Offset of the camera's local time from UTC, in minutes (east positive).
    pub utc_offset_minutes: i32,
    /// The local date and time in ISO 8601, e.g. `2024-08-23T14:29:24.092+00:00`.
    pub iso8601: String,
}

impl FlirDateTime {
    /// Builds the date from the three stored fields: `unix_seconds` (UTC), `milliseconds`,
    /// and the stored zone field, which counts minutes *west* of UTC (local time is
    /// `unix − zone·60`, as ExifTool renders it).
    ///
    /// ```
    /// use photonlab_io::flir_meta::FlirDateTime;
    /// let d = FlirDateTime::from_fields(1724423364, 92, 0);
    /// assert_eq!(d.iso8601, "2024-08-23T14:29:24.092+00:00");
    /// let d = FlirDateTime::from_fields(0, 0, -90);
    /// assert_eq!(d.iso8601, "1970-01-01T01:30:00.000+01:30");
    /// ```
    pub fn from_fields(unix_seconds: u32, milliseconds: u32, zone_minutes_west: i16) -> Self {
        let offset = -i32::from(zone_minutes_west);
        let local = i64::from(unix_seconds) + i64::from(offset) * 60;
        let days = local.div_euclid(86_400);
        let secs = local.rem_euclid(86_400);
        let (y, m, d) = civil_from_days(days);
        let ms = (milliseconds % 1000) as u16;
        let sign = if offset < 0 { '-' } else { '+' };
        let iso8601 = format!(
            "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}.{ms:03}{sign}{:02}:{:02}",
            secs / 3600,
            secs % 3600 / 60,
            secs % 60,
            offset.abs() / 60,
            offset.abs() % 60
        );
        FlirDateTime {
            unix_seconds: i64::from(unix_seconds),
            milliseconds: ms,
            utc_offset_minutes: offset,
            iso8601,
        }
    }
}

/// Proleptic Gregorian (year, month, day) of a day count from 1970-01-01, by the standard
/// era decomposition (400-year cycles of 146097 days).
pub(crate) fn civil_from_days(days: i64) -> (i64, u32, u32) {
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    let y = yoe + era * 400 + i64::from(m <= 2);
    (y, m, d)
}

/// The camera-info record (FFF type 32): calibration, object parameters, camera, lens and
/// date. Byte offsets from the start of the record (ExifTool FLIR CameraInfo tags):
///
/// | offset | field | stored as |
/// |---|---|---|
/// | 0 | byte-order marker (2) | u16 |
/// | 2, 4 | image width, height | u16 |
/// | 32 | emissivity | f32 |
/// | 36 | object distance (m) | f32 |
/// | 40, 44, 48 | reflected apparent, atmospheric, IR-window temperature | f32, kelvin |
/// | 52 | IR-window transmission | f32 |
/// | 60 | relative humidity | f32, fraction (a value above 2 is a percentage) |
/// | 88, 92, 96 | Planck R1, B, F | f32 |
/// | 112..128 | atmospheric α1, α2, β1, β2, X | f32 |
/// | 144, 148 | camera temperature range max, min | f32, kelvin |
/// | 212 | camera model | 32 chars |
/// | 244, 260, 276 | camera part number, serial number, software | 16 chars each |
/// | 368 | lens model | 32 chars |
/// | 400, 416 | lens part number, serial number | 16 chars each |
/// | 436 | field of view (degrees) | f32 |
/// | 492, 508, 540 | filter model (16), part number (32), serial number (32) | chars |
/// | 776 | Planck O | i32 |
/// | 780 | Planck R2 | f32 |
/// | 784, 786 | raw value range min, max | u16 |
/// | 824, 828 | raw value median, range | u16 |
/// | 900 | date: u32 seconds since 1970 UTC, u32 milliseconds (low 16 bits), i16 zone (minutes west) | |
/// | 912 | focus step count | u16 |
/// | 1116 | focus distance (m) | f32 |
/// | 1124 | frame rate (Hz) | u16 |
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CameraInfo {
    /// The calibration and object parameters, `None` when the record is too short to hold
    /// them (fewer than 784 bytes).
    pub calibration: Option<Calibration>,
    /// Image width the record announces, in pixels.
    pub width: usize,
    /// Image height the record announces, in pixels.
    pub height: usize,
    /// Camera model, e.g. `FLIR T420`.
    pub camera_model: Option<String>,
    /// Camera part number.
    pub camera_part_number: Option<String>,
    /// Camera serial number.
    pub camera_serial_number: Option<String>,
    /// Camera software version.
    pub camera_software: Option<String>,
    /// Lens model, e.g. `FOL10`.
    pub lens_model: Option<String>,
    /// Lens part number.
    pub lens_part_number: Option<String>,
    /// Lens serial number.
    pub lens_serial_number: Option<String>,
    /// Filter model.
    pub filter_model: Option<String>,
    /// Filter part number.
    pub filter_part_number: Option<String>,
    /// Filter serial number.
    pub filter_serial_number: Option<String>,
    /// Horizontal field of view, in degrees.
    pub field_of_view: Option<f64>,
    /// Upper end of the camera's temperature range, in °C.
    pub camera_temperature_range_max: Option<f64>,
    /// Lower end of the camera's temperature range, in °C.
    pub camera_temperature_range_min: Option<f64>,
    /// Smallest raw value of the camera's range, in counts.
    pub raw_value_range_min: Option<u16>,
    /// Largest raw value of the camera's range, in counts.
    pub raw_value_range_max: Option<u16>,
    /// Median raw value of the image, in counts.
    pub raw_value_median: Option<u16>,
    /// Spread of the raw values of the image, in counts.
    pub raw_value_range: Option<u16>,
    /// Date and time of the capture.
    pub date_time_original: Option<FlirDateTime>,
    /// Focus step count.
    pub focus_step_count: Option<u16>,
    /// Focus distance, in metres.
    pub focus_distance: Option<f64>,
    /// Frame rate, in Hz.
    pub frame_rate: Option<u16>,
}

/// Parses a camera-info record (the data of an FFF type-32 entry).
///
/// ```
/// use photonlab_io::flir_meta::{parse_camera_info, parse_fff_directory, RECORD_CAMERA_INFO};
/// let bytes = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/infrared/flir_t420.fff"))?;
/// let p = std::path::Path::new("t420.fff");
/// let dir = parse_fff_directory(p, &bytes)?;
/// let info = parse_camera_info(p, dir.data(&bytes, dir.find(RECORD_CAMERA_INFO).unwrap()))?;
/// assert_eq!(info.lens_model.as_deref(), Some("FOL10"));
/// assert_eq!(info.calibration.unwrap().planck_o, -5588.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn parse_camera_info(path: &Path, data: &[u8]) -> Result<CameraInfo> {
    let o = record_order(data).ok_or_else(|| {
        CoreError::decoding(
            path,
            "FLIR camera-info record does not start with the byte-order marker 2",
        )
    })?;
    let f = |at| f32_at(data, at, o);
    let kelvin_to_c = |at| f(at).map(|k| k - ZERO_CELSIUS);
    let u16f = |at| u16_at(data, at, o);
    let calibration = if data.len() >= CAMERA_INFO_CALIBRATION_LEN {
        let get = |at: usize| f(at).unwrap_or(f64::NAN);
        let rh = get(60);
        Some(Calibration {
            planck_r1: get(88),
            planck_r2: get(780),
            planck_b: get(92),
            planck_f: get(96),
            planck_o: f64::from(u32_at(data, 776, o).unwrap_or(0) as i32),
            emissivity: get(32),
            object_distance: get(36),
            reflected_temperature: get(40) - ZERO_CELSIUS,
            atmospheric_temperature: get(44) - ZERO_CELSIUS,
            // Some FFF writers store a percentage: ExifTool reads a value above 2 as one.
            relative_humidity: if rh > 2.0 { rh / 100.0 } else { rh },
            ir_window_temperature: get(48) - ZERO_CELSIUS,
            ir_window_transmission: get(52),
            atmospheric_trans_alpha1: get(112),
            atmospheric_trans_alpha2: get(116),
            atmospheric_trans_beta1: get(120),
            atmospheric_trans_beta2: get(124),
            atmospheric_trans_x: get(128),
        })
    } else {
        None
    };
    let date_time_original = match (
        u32_at(data, 900, o),
        u32_at(data, 904, o),
        u16_at(data, 908, o),
    ) {
        (Some(s), Some(ms), Some(tz)) if s != 0 => {
            Some(FlirDateTime::from_fields(s, ms & 0xffff, tz as i16))
        }
        _ => None,
    };
    Ok(CameraInfo {
        calibration,
        width: usize::from(u16f(2).unwrap_or(0)),
        height: usize::from(u16f(4).unwrap_or(0)),
        camera_model: non_empty(string_at(data, 212, 32)),
        camera_part_number: non_empty(string_at(data, 244, 16)),
        camera_serial_number: non_empty(string_at(data, 260, 16)),
        camera_software: non_empty(string_at(data, 276, 16)),
        lens_model: non_empty(string_at(data, 368, 32)),
        lens_part_number: non_empty(string_at(data, 400, 16)),
        lens_serial_number: non_empty(string_at(data, 416, 16)),
        filter_model: non_empty(string_at(data, 492, 16)),
        filter_part_number: non_empty(string_at(data, 508, 32)),
        filter_serial_number: non_empty(string_at(data, 540, 32)),
        field_of_view: f(436),
        camera_temperature_range_max: kelvin_to_c(144),
        camera_temperature_range_min: kelvin_to_c(148),
        raw_value_range_min: u16f(784),
        raw_value_range_max: u16f(786),
        raw_value_median: u16f(824),
        raw_value_range: u16f(828),
        date_time_original,
        focus_step_count: u16f(912),
        focus_distance: f(1116),
        frame_rate: u16f(1124),
    })
}

/// Encodes `info` as a camera-info record of [`CAMERA_INFO_LEN`] bytes in the given byte
/// order (the inverse of [`parse_camera_info`] for every field it reads; the date is written
/// in UTC with its zone).
///
/// ```
/// use photonlab_io::flir_meta::{encode_camera_info, parse_camera_info, CameraInfo};
/// use photonlab_io::radiometry::Calibration;
/// let info = CameraInfo::from_calibration(Calibration::example_t420(), 320, 240);
/// let rec = encode_camera_info(&info, true)?;
/// let back = parse_camera_info(std::path::Path::new("x"), &rec)?;
/// assert_eq!(back.calibration, info.calibration);
/// # Ok::<(), photonlab_core::CoreError>(())
/// ```
pub fn encode_camera_info(info: &CameraInfo, big_endian: bool) -> Result<Vec<u8>> {
    let o = Order::big(big_endian);
    let mut r = vec![0u8; CAMERA_INFO_LEN];
    let dim = |v: usize, name: &'static str| {
        u16::try_from(v).map_err(|_| CoreError::param(name, format!("{v} does not fit a u16")))
    };
    put_u16(&mut r, 0, 2, o);
    put_u16(&mut r, 2, dim(info.width, "width")?, o);
    put_u16(&mut r, 4, dim(info.height, "height")?, o);
    if let Some(c) = &info.calibration {
        put_f32(&mut r, 32, c.emissivity, o);
        put_f32(&mut r, 36, c.object_distance, o);
        put_f32(&mut r, 40, c.reflected_temperature + ZERO_CELSIUS, o);
        put_f32(&mut r, 44, c.atmospheric_temperature + ZERO_CELSIUS, o);
        put_f32(&mut r, 48, c.ir_window_temperature + ZERO_CELSIUS, o);
        put_f32(&mut r, 52, c.ir_window_transmission, o);
        put_f32(&mut r, 60, c.relative_humidity, o);
        put_f32(&mut r, 88, c.planck_r1, o);
        put_f32(&mut r, 92, c.planck_b, o);
        put_f32(&mut r, 96, c.planck_f, o);
        put_f32(&mut r, 112, c.atmospheric_trans_alpha1, o);
        put_f32(&mut r, 116, c.atmospheric_trans_alpha2, o);
        put_f32(&mut r, 120, c.atmospheric_trans_beta1, o);
        put_f32(&mut r, 124, c.atmospheric_trans_beta2, o);
        put_f32(&mut r, 128, c.atmospheric_trans_x, o);
        put_u32(&mut r, 776, c.planck_o.round() as i32 as u32, o);
        put_f32(&mut r, 780, c.planck_r2, o);
    }
    let strings: [(&Option<String>, usize, usize); 10] = [
        (&info.camera_model, 212, 32),
        (&info.camera_part_number, 244, 16),
        (&info.camera_serial_number, 260, 16),
        (&info.camera_software, 276, 16),
        (&info.lens_model, 368, 32),
        (&info.lens_part_number, 400, 16),
        (&info.lens_serial_number, 416, 16),
        (&info.filter_model, 492, 16),
        (&info.filter_part_number, 508, 32),
        (&info.filter_serial_number, 540, 32),
    ];
    for (s, at, len) in strings {
        if let Some(s) = s {
            let b = s.as_bytes();
            // Keep a terminating NUL.
            let n = b.len().min(len - 1);
            r[at..at + n].copy_from_slice(&b[..n]);
        }
    }
    let floats = [
        (info.field_of_view, 436, 0.0),
        (info.camera_temperature_range_max, 144, ZERO_CELSIUS),
        (info.camera_temperature_range_min, 148, ZERO_CELSIUS),
        (info.focus_distance, 1116, 0.0),
    ];
    for (v, at, add) in floats {
        if let Some(v) = v {
            put_f32(&mut r, at, v + add, o);
        }
    }
    let shorts = [
        (info.raw_value_range_min, 784),
        (info.raw_value_range_max, 786),
        (info.raw_value_median, 824),
        (info.raw_value_range, 828),
        (info.focus_step_count, 912),
        (info.frame_rate, 1124),
    ];
    for (v, at) in shorts {
        if let Some(v) = v {
            put_u16(&mut r, at, v, o);
        }
    }
    if let Some(d) = &info.date_time_original {
        let secs = u32::try_from(d.unix_seconds)
            .map_err(|_| CoreError::param("date_time_original", "before 1970 or after 2106"))?;
        put_u32(&mut r, 900, secs, o);
        put_u32(&mut r, 904, u32::from(d.milliseconds), o);
        put_u16(&mut r, 908, (-d.utc_offset_minutes) as i16 as u16, o);
    }
    Ok(r)
}

impl CameraInfo {
    /// A camera-info record holding only `calibration` and the frame size (for writers of
    /// synthetic files).
    ///
    /// ```
    /// use photonlab_io::flir_meta::CameraInfo;
    /// use photonlab_io::radiometry::Calibration;
    /// let info = CameraInfo::from_calibration(Calibration::example_t420(), 64, 48);
    /// assert_eq!((info.width, info.height), (64, 48));
    /// ```
    pub fn from_calibration(calibration: Calibration, width: usize, height: usize) -> Self {
        CameraInfo {
            calibration: Some(calibration),
            width,
            height,
            camera_model: None,
            camera_part_number: None,
            camera_serial_number: None,
            camera_software: None,
            lens_model: None,
            lens_part_number: None,
            lens_serial_number: None,
            filter_model: None,
            filter_part_number: None,
            filter_serial_number: None,
            field_of_view: None,
            camera_temperature_range_max: None,
            camera_temperature_range_min: None,
            raw_value_range_min: None,
            raw_value_range_max: None,
            raw_value_median: None,
            raw_value_range: None,
            date_time_original: None,
            focus_step_count: None,
            focus_distance: None,
            frame_rate: None,
        }
    }
}
