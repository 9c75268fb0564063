//! The NUC benchmark's inputs, shared by the `nuc_*` harnesses: the clean scenes (crops of
//! the bundled images, `assets/LICENSES.md`), the NU families, the grid of strengths and
//! noise levels, the real infrared frames, and the order-violation (seam) statistic.

use crate::io::asset;
use crate::Res;
use photonlab_core::{Image, SampleFormat};
use photonlab_nuc::{
    simulate_nu, simulate_nu_family, Axis, NuFamily, NuSimulation, SimulationConfig,
};

/// The four bundled 512² images of the single-frame studies.
pub const IMAGES: [&str; 4] = ["camera", "moon", "brick", "astronaut"];

/// The centred `size x size` grey crop of a bundled image.
pub fn load(name: &str, size: usize) -> Res<Image> {
    let im = asset(&format!("images/{name}.png"))?.to_grey();
    let (x0, y0) = ((im.width() - size) / 2, (im.height() - size) / 2);
    Ok(im.crop(x0, y0, size, size)?)
}

/// One benchmark scene: a clean grey image and its class.
pub struct Scene {
    /// The scene's name in the tables and case ids.
    pub name: &'static str,
    /// `smooth`, `textured` or `man-made`.
    pub kind: &'static str,
    /// The clean grey image.
    pub image: Image,
}

/// The benchmark scenes (256x256 crops, text whole at 448x172).
pub fn scenes() -> Res<Vec<Scene>> {
    let crop = |file: &str, x: usize, y: usize| -> Res<Image> {
        let im = asset(&format!("images/{file}.png"))?.to_grey();
        Ok(im.crop(x, y, 256.min(im.width() - x), 256.min(im.height() - y))?)
    };
    let scene = |name, kind, image| Scene { name, kind, image };
    Ok(vec![
        scene("sky", "smooth", crop("rocket", 200, 0)?),
        scene("moon", "smooth", crop("moon", 128, 128)?),
        scene("grass", "textured", crop("grass", 0, 0)?),
        scene("gravel", "textured", crop("gravel", 0, 0)?),
        scene("fabric", "textured", crop("astronaut", 40, 256)?),
        scene("brick", "man-made", crop("brick", 128, 128)?),
        scene("towers", "man-made", crop("rocket", 0, 100)?),
        scene("text", "man-made", crop("text", 0, 0)?),
        scene("camera", "man-made", crop("camera", 128, 128)?),
    ])
}

/// A benchmark NU family: a transfer-function family along an axis.
#[derive(Clone, Copy)]
pub struct Family {
    /// The family's name in the tables and case ids.
    pub name: &'static str,
    /// The simulator's family.
    pub family: NuFamily,
    /// The lines that carry their own transfer function.
    pub axis: Axis,
}

/// The six families of the benchmark.
pub const FAMILIES: [Family; 6] = [
    Family {
        name: "offset",
        family: NuFamily::Offset,
        axis: Axis::Columns,
    },
    Family {
        name: "gain-offset",
        family: NuFamily::GainOffset,
        axis: Axis::Columns,
    },
    Family {
        name: "gamma",
        family: NuFamily::Gamma,
        axis: Axis::Columns,
    },
    Family {
        name: "bowed",
        family: NuFamily::Bowed,
        axis: Axis::Columns,
    },
    Family {
        name: "drift",
        family: NuFamily::Drift,
        axis: Axis::Columns,
    },
    Family {
        name: "rows",
        family: NuFamily::Bowed,
        axis: Axis::Rows,
    },
];

/// The NU strengths of the benchmark grid.
pub const STRENGTHS: [f64; 4] = [0.25, 0.5, 1.0, 2.0];
/// The noise levels σ of the benchmark grid.
pub const NOISES: [f64; 6] = [0.0, 1.0, 2.0, 4.0, 6.0, 10.0];

/// The real infrared frames: name, asset, axis of the stripes.
pub const REAL: [(&str, &str, Axis); 2] = [
    ("flir_t420", "infrared/flir_t420.fff", Axis::Columns),
    ("megawave", "infrared/megawave_infrared.img", Axis::Rows),
];

/// The 8-bit simulation of `clean` for one family, strength, seed and noise level.
pub fn simulate(clean: &Image, f: Family, strength: f64, seed: u64, noise: f64) -> Res<Image> {
    let cfg = SimulationConfig {
        strength,
        seed,
        noise_sigma: noise,
        axis: f.axis,
        ..SimulationConfig::default()
    };
    Ok(simulate_nu_family(clean, SampleFormat::U8, &cfg, f.family)?.corrupted)
}

/// The 8-bit NU simulation of `clean` at one strength, seed and noise level (the default
/// family, the model of the single-frame studies).
pub fn corrupt(clean: &Image, strength: f64, seed: u64, noise_sigma: f64) -> Res<NuSimulation> {
    let cfg = SimulationConfig {
        strength,
        seed,
        noise_sigma,
        ..SimulationConfig::default()
    };
    Ok(simulate_nu(clean, SampleFormat::U8, &cfg)?)
}

/// Column-order violations: the mean, over pairs of neighbours along the lines, of the part
/// of the output's difference that contradicts the input's order (the whole difference where
/// the input ties). Zero for any per-line non-decreasing map that keeps ties, as every MIRE_s
/// (and every φ_j⁻¹) is: what a blend of patches with different scales adds is an artefact,
/// a seam.
pub fn order_violations(input: &Image, output: &Image, axis: Axis) -> f64 {
    let (w, h) = (input.width(), input.height());
    let (a, b) = (input.plane(0), output.plane(0));
    let (mut sum, mut n) = (0.0f64, 0usize);
    let mut visit = |i: usize, k: usize| {
        let (dx, dy) = (a[k] - a[i], b[k] - b[i]);
        let bad = if dx > 0.0 {
            (-dy).max(0.0)
        } else if dx < 0.0 {
            dy.max(0.0)
        } else {
            dy.abs()
        };
        sum += f64::from(bad);
        n += 1;
    };
    match axis {
        Axis::Columns => {
            (0..h - 1).for_each(|y| (0..w).for_each(|x| visit(y * w + x, (y + 1) * w + x)))
        }
        Axis::Rows => (0..h).for_each(|y| (0..w - 1).for_each(|x| visit(y * w + x, y * w + x + 1))),
    }
    sum / n.max(1) as f64
}
