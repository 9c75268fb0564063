//! Frame ranges of every kind of source, and `.seq`/`.csq` files read through the index.

use super::*;
use crate::stream::FrameSink;
use photonlab_core::image::Image;

fn frame(k: u16) -> Image {
    let d: Vec<u16> = (0..12).map(|i| i * 10 + k).collect();
    Image::from_u16(4, 3, 1, &d).unwrap()
}

fn firsts(src: FrameSource) -> Vec<std::result::Result<f32, String>> {
    src.map(|f| f.map(|l| l.image.plane(0)[0]).map_err(|e| e.to_string()))
        .collect()
}

#[test]
fn every_kind_of_source_selects_the_same_frames() {
    let dir = tempfile::tempdir().unwrap();
    let tiff = dir.path().join("s.tiff");
    let folder = dir.path().join("frames");
    for p in [&tiff, &folder] {
        let mut sink = FrameSink::create(p, SampleFormat::U16, "png").unwrap();
        (0..6).for_each(|k| sink.push(&frame(k)).unwrap());
        sink.finish().unwrap();
    }
    let raw = dir.path().join("s.raw");
    let bytes: Vec<u8> = (0..6)
        .flat_map(|k| frame(k).to_u16_interleaved())
        .flat_map(|v| v.to_le_bytes())
        .collect();
    std::fs::write(&raw, bytes).unwrap();
    let spec: RawSpec = "4x3:u16le".parse().unwrap();
    let limits = DecodeLimits::default();
    for (range, want) in [
        ("1:5:2", vec![1.0, 3.0]),
        ("4:", vec![4.0, 5.0]),
        ("0", vec![0.0]),
    ] {
        let r: FrameRange = range.parse().unwrap();
        for (p, spec) in [(&tiff, None), (&folder, None), (&raw, Some(spec))] {
            let src = FrameSource::open(p, spec, limits)
                .unwrap()
                .select(r)
                .unwrap();
            let got: Vec<f32> = firsts(src).into_iter().map(|f| f.unwrap()).collect();
            assert_eq!(got, want, "{range} of {}", p.display());
        }
    }
    // Past the end: at once where the length is known, after the frames otherwise.
    let r: FrameRange = "5:9".parse().unwrap();
    let e = FrameSource::open(&folder, None, limits)
        .unwrap()
        .select(r)
        .unwrap_err();
    assert!(
        matches!(e, CoreError::Parameter { name: "frames", .. }),
        "{e}"
    );
    for (p, spec) in [(&tiff, None), (&raw, Some(spec))] {
        let got = firsts(
            FrameSource::open(p, spec, limits)
                .unwrap()
                .select(r)
                .unwrap(),
        );
        assert_eq!(got[0], Ok(5.0));
        let e = got[1].as_ref().unwrap_err();
        assert!(e.contains("holds 6 frames"), "{e}");
    }
}

#[test]
fn a_sequence_file_reads_through_its_index_with_the_stream_errors() {
    let t420 = std::fs::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/infrared/flir_t420.fff"
    ))
    .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("s.csq");
    let mut bytes = t420.repeat(4);
    bytes.extend_from_slice(&t420[..500]);
    std::fs::write(&p, &bytes).unwrap();
    let limits = DecodeLimits::default();
    let src = FrameSource::open(&p, None, limits).unwrap();
    assert_eq!(src.remaining(), Some(4));
    let got: Vec<_> = src.collect();
    assert_eq!(got.len(), 5);
    assert!(matches!(
        got[4],
        Err(StreamError::Truncated {
            complete: 4,
            extra: 500,
            ..
        })
    ));
    // A range: the frames and their calibration, by index; the cut frame is not met.
    let flir: Vec<FlirFile> = FrameSource::open(&p, None, limits)
        .unwrap()
        .select("1:4:2".parse().unwrap())
        .unwrap()
        .into_flir_frames()
        .unwrap()
        .collect::<std::result::Result<_, _>>()
        .unwrap();
    let idx: Vec<_> = flir.iter().map(|f| f.metadata.frame_index).collect();
    assert_eq!(idx, vec![Some(1), Some(3)]);
    assert!(flir[1].calibration().is_ok());
    // The same frames from a reader that cannot seek.
    let stdin = FrameSource::seq_reader(&p, Box::new(std::io::Cursor::new(bytes)), limits)
        .select("1:4:2".parse().unwrap())
        .unwrap();
    let counts: Vec<Image> = stdin.map(|f| f.unwrap().image).collect();
    assert_eq!(counts, vec![flir[0].counts.clone(), flir[1].counts.clone()]);
    // An empty file delivers nothing; one with only a cut frame, the truncation.
    std::fs::write(&p, b"").unwrap();
    assert_eq!(FrameSource::open(&p, None, limits).unwrap().count(), 0);
    std::fs::write(&p, &t420[..100]).unwrap();
    let got: Vec<_> = FrameSource::open(&p, None, limits).unwrap().collect();
    assert!(matches!(
        got[..],
        [Err(StreamError::Truncated { complete: 0, .. })]
    ));
}
