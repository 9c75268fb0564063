//! A Zarr v3 array of frames through `zarrs`: shape `[t, y, x]` (`[t, y, x, c]` for colour),
//! one uncompressed chunk per frame, the caller's attributes and a `frames` list of per-frame
//! metadata; the metadata (`zarr.json`) is written once, with the final shape, at finish.

use photonlab_core::error::{CoreError, Result};
use photonlab_core::image::{Image, SampleFormat};
use serde_json::{Map, Value};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use zarrs::array::{data_type, Array, ArrayBuilder, ArrayMetadataOptions};
use zarrs::filesystem::FilesystemStore;

pub(super) struct ZarrWriter {
    /// The store's directory (a staging directory).
    root: PathBuf,
    /// The target as the user named it, for errors.
    shown: PathBuf,
    format: SampleFormat,
    /// Created at the first frame, when the frame size is known.
    array: Option<Array<FilesystemStore>>,
    /// The frame shape `[y, x]` or `[y, x, c]`.
    frame_shape: Vec<u64>,
    attributes: Map<String, Value>,
    frames: Vec<Value>,
}

impl ZarrWriter {
    pub(super) fn new(root: &Path, shown: &Path, format: SampleFormat) -> Self {
        ZarrWriter {
            root: root.to_path_buf(),
            shown: shown.to_path_buf(),
            format,
            array: None,
            frame_shape: Vec::new(),
            attributes: Map::new(),
            frames: Vec::new(),
        }
    }

    fn fail(&self, e: impl std::fmt::Display) -> CoreError {
        // The store only writes files into a directory this run made: a failure is the disk's.
        CoreError::io(&self.shown, std::io::Error::other(e.to_string()))
    }

    pub(super) fn set_attribute(&mut self, key: &str, value: Value) {
        self.attributes.insert(key.to_string(), value);
    }

    fn build(&self, frames: u64) -> Result<Array<FilesystemStore>> {
        let store = Arc::new(FilesystemStore::new(&self.root).map_err(|e| self.fail(e))?);
        let (shape, chunk) = if self.frame_shape.is_empty() {
            // No frame: an empty stack (a chunk side must be positive).
            (vec![0, 0, 0], vec![1, 1, 1])
        } else {
            let shape: Vec<u64> = std::iter::once(frames)
                .chain(self.frame_shape.iter().copied())
                .collect();
            let chunk: Vec<u64> = std::iter::once(1)
                .chain(self.frame_shape.iter().copied())
                .collect();
            (shape, chunk)
        };
        let mut b = match self.format {
            SampleFormat::U8 => ArrayBuilder::new(shape, chunk.as_slice(), data_type::uint8(), 0u8),
            SampleFormat::U16 => {
                ArrayBuilder::new(shape, chunk.as_slice(), data_type::uint16(), 0u16)
            }
            // NaN: what a float frame holds where nothing is defined (temperatures).
            SampleFormat::F32 => {
                ArrayBuilder::new(shape, chunk.as_slice(), data_type::float32(), f32::NAN)
            }
        };
        let names: &[&str] = if self.frame_shape.len() == 3 {
            &["t", "y", "x", "c"]
        } else {
            &["t", "y", "x"]
        };
        b.dimension_names(Some(names.iter().copied()));
        b.build(store, "/").map_err(|e| self.fail(e))
    }

    pub(super) fn push(&mut self, frame: &Image, metadata: Value) -> Result<()> {
        let (h, w, c) = (
            frame.height() as u64,
            frame.width() as u64,
            frame.channels() as u64,
        );
        let index = self.frames.len() as u64;
        let shape = if c == 1 { vec![h, w] } else { vec![h, w, c] };
        if self.array.is_none() {
            self.frame_shape = shape;
            self.array = Some(self.build(1)?);
        } else if shape != self.frame_shape {
            return Err(CoreError::param(
                "out",
                format!(
                    "{}: frame {index} is {w}x{h}x{c}, the first frame {:?}: a Zarr array \
                     holds frames of one size",
                    self.shown.display(),
                    self.frame_shape
                ),
            ));
        }
        let chunk: Vec<u64> = std::iter::once(index)
            .chain(self.frame_shape.iter().map(|_| 0))
            .collect();
        let Some(array) = self.array.as_mut() else {
            unreachable!("built above")
        };
        let full: Vec<u64> = std::iter::once(index + 1)
            .chain(self.frame_shape.iter().copied())
            .collect();
        // The grid grows with the frames; the shape on disk is written once, at finish.
        array
            .set_shape(full)
            .map_err(|e| CoreError::io(&self.shown, std::io::Error::other(e.to_string())))?;
        let stored = match self.format {
            SampleFormat::U8 => array.store_chunk(&chunk, frame.to_u8_interleaved()),
            SampleFormat::U16 => array.store_chunk(&chunk, frame.to_u16_interleaved()),
            SampleFormat::F32 if c == 1 => array.store_chunk(&chunk, frame.plane(0)),
            SampleFormat::F32 => {
                let interleaved: Vec<f32> = (0..frame.len())
                    .flat_map(|i| frame.planes().iter().map(move |p| p[i]))
                    .collect();
                array.store_chunk(&chunk, interleaved)
            }
        };
        stored.map_err(|e| CoreError::io(&self.shown, std::io::Error::other(e.to_string())))?;
        let mut entry = Map::new();
        entry.insert("index".into(), Value::from(index));
        match metadata {
            Value::Object(m) => entry.extend(m.into_iter().filter(|(k, _)| k != "index")),
            Value::Null => {}
            other => {
                entry.insert("metadata".into(), other);
            }
        }
        self.frames.push(Value::Object(entry));
        Ok(())
    }

    pub(super) fn finish(self) -> Result<()> {
        let mut array = match &self.array {
            Some(_) => self.build(self.frames.len() as u64)?,
            None => self.build(0)?,
        };
        let attrs = array.attributes_mut();
        attrs.extend(self.attributes.clone());
        attrs.insert("frames".into(), Value::Array(self.frames.clone()));
        let options = ArrayMetadataOptions::default().with_include_zarrs_metadata(false);
        array.store_metadata_opt(&options).map_err(|e| self.fail(e))
    }
}
