//! The repository's paths and the `.npy` files exchanged with the peer tools of
//! `bench/nuc_peers.py` (2-D float arrays, C order).

use crate::Res;
use photonlab_core::Image;
use photonlab_io::read_image;
use std::path::{Path, PathBuf};

/// The repository root (this crate sits one level below it).
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// A path under the bundled `assets/`.
pub fn asset_path(rel: &str) -> PathBuf {
    repo_root().join("assets").join(rel)
}

/// A bundled asset read as an image.
pub fn asset(rel: &str) -> Res<Image> {
    Ok(read_image(&asset_path(rel))?.image)
}

/// Writes a `height x width` little-endian float32 C-order `.npy`.
pub fn write_npy(path: &Path, width: usize, height: usize, data: &[f32]) -> Res<()> {
    use npyz::WriterBuilder;
    let dtype = npyz::DType::Plain("<f4".parse::<npyz::TypeStr>()?);
    let file = std::io::BufWriter::new(std::fs::File::create(path)?);
    let mut w = npyz::WriteOptions::new()
        .dtype(dtype)
        .shape(&[height as u64, width as u64])
        .writer(file)
        .begin_nd()?;
    w.extend(data.iter().copied())?;
    w.finish()?;
    Ok(())
}

/// Reads a 2-D float32 or float64 C-order `.npy` as a grey image.
pub fn read_npy(path: &Path) -> Res<Image> {
    let named = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let bytes = std::fs::read(path).map_err(|e| named(&e))?;
    let npy = npyz::NpyFile::new(&bytes[..]).map_err(|e| named(&e))?;
    if npy.order() != npyz::Order::C {
        return Err(named(&"Fortran order").into());
    }
    let [h, w] = *npy.shape() else {
        return Err(named(&"not 2-D").into());
    };
    let (w, h) = (usize::try_from(w)?, usize::try_from(h)?);
    let data: Vec<f32> = match npy.try_data::<f32>() {
        Ok(d) => d.collect::<std::io::Result<_>>().map_err(|e| named(&e))?,
        Err(npy) => match npy.try_data::<f64>() {
            Ok(d) => d
                .map(|v| v.map(|v| v as f32))
                .collect::<std::io::Result<_>>()
                .map_err(|e| named(&e))?,
            Err(_) => return Err(named(&"dtype is not float32 or float64").into()),
        },
    };
    if data.len() != w * h {
        return Err(named(&"truncated").into());
    }
    Ok(Image::grey(w, h, data)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn npy_round_trip() -> Res<()> {
        let dir = tempfile::tempdir()?;
        let p = dir.path().join("a.npy");
        let data: Vec<f32> = (0..12).map(|i| i as f32 * 0.5).collect();
        write_npy(&p, 4, 3, &data)?;
        let im = read_npy(&p)?;
        assert_eq!((im.width(), im.height()), (4, 3));
        assert_eq!(im.plane(0), &data[..]);
        Ok(())
    }

    #[test]
    fn reads_float64_and_refuses_other_shapes() -> Res<()> {
        use npyz::WriterBuilder;
        let dir = tempfile::tempdir()?;
        let write = |name: &str, shape: &[u64]| -> Res<PathBuf> {
            let p = dir.path().join(name);
            let mut w = npyz::WriteOptions::new()
                .default_dtype()
                .shape(shape)
                .writer(std::fs::File::create(&p)?)
                .begin_nd()?;
            w.extend((0..6).map(|i| f64::from(i) + 0.25))?;
            w.finish()?;
            Ok(p)
        };
        let im = read_npy(&write("f8.npy", &[2, 3])?)?;
        assert_eq!((im.width(), im.height()), (3, 2));
        assert_eq!(im.plane(0), &[0.25, 1.25, 2.25, 3.25, 4.25, 5.25]);
        let e = read_npy(&write("flat.npy", &[6])?).unwrap_err().to_string();
        assert!(e.contains("not 2-D"), "{e}");
        Ok(())
    }
}
