//! The input and output flags of a single-frame correction (`nuc mire|admire|tvline|colstats`,
//! `denoise dct`): reading one frame (or a FLIR frame's counts with `--temperature`), planning
//! `--out` and `--display`, and running the same correction over a folder.

use super::thermal::{read_radiometric, ThermalInput};
use crate::common::{check_holds, load_image_page};
use crate::error::{CliError, CliResult};
use crate::folder::{Batch, BatchArgs};
use clap::Args;
use photonlab_app::output::{Kind, OutFile, Outputs};
use photonlab_core::{Image, SampleFormat};
use photonlab_io::radiometry::TemperatureOptions;
use photonlab_io::RawSpec;
use photonlab_nuc::Axis;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// Input and output flags shared by every correction.
#[derive(Debug, Args)]
pub struct IoArgs {
    /// Input frame: .png, .tif/.tiff, .pgm, .fff (FLIR raw thermal block), .jpg (FLIR
    /// radiometric JPEG counts, or a plain JPEG), .img (MegaWave), or any file with --raw; or a
    /// folder of them (a directory, or a pattern such as 'frames/*.fff').
    #[arg(long)]
    pub input: PathBuf,
    /// Read --input as a headerless raw frame WIDTHxHEIGHT:u8|u16le|u16be|f32le.
    #[arg(long, value_name = "WxH:TYPE")]
    pub raw: Option<RawSpec>,
    /// The page of a multi-page TIFF --input to correct, counted from 0 (the whole sequence:
    /// `photonlab nuc video`).
    #[arg(long, value_name = "N", conflicts_with = "raw")]
    pub page: Option<usize>,
    /// Output file (.png, .tif/.tiff, .pgm, .raw), written with the input's bit depth and range;
    /// with a folder --input, a directory (outputs named after the inputs).
    #[arg(long)]
    pub out: PathBuf,
    /// Write 32-bit float samples (TIFF or raw) instead of the input's integer depth.
    #[arg(long)]
    pub float: bool,
    /// Also write a contrast-stretched 8-bit view for people (PNG).
    #[arg(long, value_name = "FILE")]
    pub display: Option<PathBuf>,
    /// Which lines carry their own transfer function.
    #[arg(long, value_enum, default_value = "columns")]
    pub axis: Axis,
    /// Print JSON instead of a table (one line per file with a folder --input).
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub batch: BatchArgs,
}

/// The planned files of a correction.
pub struct Planned {
    outputs: Outputs,
    out: OutFile,
    display: Option<OutFile>,
    format: SampleFormat,
    /// The calibration of the frame, with `--temperature`.
    pub thermal: Option<ThermalInput>,
}

/// Reads one input frame: an image, or with `thermal` options a FLIR frame's counts and
/// calibration (its format is then float32, for temperatures).
fn load_frame(
    io: &IoArgs,
    input: &Path,
    thermal: Option<&TemperatureOptions>,
) -> CliResult<(Image, SampleFormat, Option<ThermalInput>)> {
    match thermal {
        None => {
            let (image, format) = load_image_page("--input", input, io.raw, io.page)?;
            let format = if io.float { SampleFormat::F32 } else { format };
            Ok((image, format, None))
        }
        Some(opts) => {
            if io.raw.is_some() || io.page.is_some() {
                return Err(CliError::usage(
                    "--temperature reads a FLIR file's counts and calibration; drop --raw and --page",
                ));
            }
            let file = read_radiometric(input)?;
            let t = ThermalInput::of(&file, opts)?;
            Ok((file.counts, SampleFormat::F32, Some(t)))
        }
    }
}

impl IoArgs {
    /// Runs a correction on every file of a folder `--input` into the `--out` directory.
    /// `one` corrects a loaded frame (counts with `--temperature`) and returns the image to
    /// write and its JSON report.
    pub fn run_batch<F>(
        &self,
        label: &'static str,
        thermal: Option<TemperatureOptions>,
        one: F,
    ) -> CliResult
    where
        F: Fn(&Image, Option<&ThermalInput>) -> CliResult<(Image, Value)> + Sync,
    {
        for (flag, set) in [
            ("--raw", self.raw.is_some()),
            ("--page", self.page.is_some()),
            ("--display", self.display.is_some()),
        ] {
            if set {
                return Err(CliError::usage(format!(
                    "{flag} is not available with a folder --input"
                )));
            }
        }
        if thermal.is_some()
            && self
                .batch
                .format
                .as_deref()
                .is_some_and(|f| !matches!(f, "tif" | "tiff" | "raw"))
        {
            return Err(CliError::usage(
                "--format: temperatures are float32; use tiff or raw",
            ));
        }
        let inputs: &[&str] = if thermal.is_some() {
            &["fff", "jpg", "jpeg"]
        } else {
            &crate::folder::IMAGE_INPUTS
        };
        Batch {
            input: &self.input,
            out: &self.out,
            inputs,
            fixed_format: thermal.as_ref().map(|_| "tiff"),
            args: &self.batch,
            json: self.json,
            label,
        }
        .run(|input, output| {
            let (image, format, th) = load_frame(self, input, thermal.as_ref())?;
            let (out, v) = one(&image, th.as_ref())?;
            crate::folder::write_one(input, output, &out, format)?;
            Ok(v)
        })
    }
}

impl IoArgs {
    /// Declares the input, plans `--out` and `--display` (all checked before any work), then
    /// reads the input and checks that `--out` can hold the samples to be written.
    pub fn open(&self, thermal: Option<&TemperatureOptions>) -> CliResult<(Image, Planned)> {
        self.batch.refuse_single()?;
        let mut outputs = Outputs::new();
        crate::common::input_file(&mut outputs, "input", &self.input)?;
        let out = outputs.file("out", &self.out, Kind::Image)?;
        let display = self
            .display
            .as_ref()
            .map(|p| outputs.file("display", p, Kind::Image))
            .transpose()?;
        let (image, format, thermal) = load_frame(self, &self.input, thermal)?;
        check_holds("--out", &self.out, image.channels(), format)?;
        if let Some(d) = &self.display {
            check_holds("--display", d, image.channels(), SampleFormat::U8)?;
        }
        Ok((
            image,
            Planned {
                outputs,
                out,
                display,
                format,
                thermal,
            },
        ))
    }
}

impl Planned {
    /// Writes the result with the planned depth and the optional display view, all or none.
    pub fn write(self, image: &Image) -> CliResult {
        self.outputs.write_image(self.out, image, self.format)?;
        if let Some(d) = self.display {
            self.outputs
                .write_image(d, &image.stretched_to_u8_range(), SampleFormat::U8)?;
        }
        Ok(self.outputs.commit()?)
    }
}
