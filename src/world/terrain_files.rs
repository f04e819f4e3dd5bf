//! A terrain's heights from a file: a grey PNG (16 or 8 bits) through the
//! `png` crate, a one-band GeoTIFF (float32, float64, int16 or uint16)
//! through the `tiff` crate. Each gives its width, height and samples in
//! the file's order, top row first. The files come from the map's folder
//! or, where there is no file system (the browser), from bytes embedded
//! in the program or chosen by the user with the map ([`TerrainFiles`]).

use std::io::Cursor;
use std::path::Path;

use crate::error::{Error, Result};

/// Width, height and the samples of a file, row by row from its top.
pub type Grid = (usize, usize, Vec<f64>);

/// Which way an image's top row faces.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ImageTop {
    /// The top row is the north (+y): the usual way of maps and DEMs.
    North,
    /// The top row is the south: rows run along +y from the top.
    South,
}

/// Where a map's terrain files are read from.
#[derive(Clone, Copy, Debug)]
pub enum TerrainFiles<'a> {
    /// Relative to this folder (the map file's).
    Folder(&'a Path),
    /// From these (path as the map names it, bytes) pairs: a map embedded
    /// in the program with its files.
    Embedded(&'a [(&'a str, &'a [u8])]),
    /// From these (file name, bytes) pairs, matched by file name alone:
    /// files the user chose together with the map (the browser's picker
    /// gives no folders).
    Chosen(&'a [(&'a str, &'a [u8])]),
}

impl TerrainFiles<'_> {
    /// The bytes of `rel` (as the map names it), read for `field`.
    pub(super) fn read(&self, rel: &Path, field: &str) -> Result<(String, Vec<u8>)> {
        match self {
            TerrainFiles::Folder(dir) => {
                let path = dir.join(rel);
                let shown = path.display().to_string();
                std::fs::read(&path).map(|b| (shown.clone(), b)).map_err(|e| Error::Io {
                    path: shown,
                    message: format!("{field}: {e}"),
                })
            }
            TerrainFiles::Embedded(files) => files
                .iter()
                .find(|(name, _)| Path::new(name) == rel)
                .map(|(name, bytes)| (name.to_string(), bytes.to_vec()))
                .ok_or_else(|| {
                    Error::invalid(
                        field,
                        format!("{}: not among the files embedded with this map", rel.display()),
                    )
                }),
            TerrainFiles::Chosen(files) => {
                let name = rel
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default();
                files
                    .iter()
                    .find(|(chosen, _)| *chosen == name)
                    .map(|(chosen, bytes)| (chosen.to_string(), bytes.to_vec()))
                    .ok_or_else(|| {
                        Error::invalid(
                            field,
                            format!(
                                "{}: choose {name} together with the map file (it was not among the files chosen)",
                                rel.display()
                            ),
                        )
                    })
            }
        }
    }
}

/// A grey PNG's samples (16 or 8 bits, one channel); `name` for messages.
pub(super) fn read_png(name: &str, bytes: &[u8]) -> Result<Grid> {
    let bad = |m: String| Error::invalid("terrain.png", format!("{name}: {m}"));
    let mut reader = png::Decoder::new(Cursor::new(bytes))
        .read_info()
        .map_err(|e| bad(e.to_string()))?;
    let (color, depth) = reader.output_color_type();
    if color != png::ColorType::Grayscale {
        return Err(bad(format!("is {color:?}: a terrain is one grey channel")));
    }
    let size = reader
        .output_buffer_size()
        .ok_or_else(|| bad("too large to decode".into()))?;
    let mut buf = vec![0; size];
    let info = reader.next_frame(&mut buf).map_err(|e| bad(e.to_string()))?;
    let (w, h) = (info.width as usize, info.height as usize);
    let samples: Vec<f64> = match depth {
        png::BitDepth::Sixteen => buf[..w * h * 2]
            .chunks_exact(2)
            .map(|b| f64::from(u16::from_be_bytes([b[0], b[1]])))
            .collect(),
        png::BitDepth::Eight => buf[..w * h].iter().map(|&b| f64::from(b)).collect(),
        other => return Err(bad(format!("has {other:?}-bit samples: 8 or 16 are read"))),
    };
    Ok((w, h, samples))
}

/// A one-band GeoTIFF's width, height and samples, row by row from the
/// image's top, read as a terrain's are; `name` for messages.
pub fn read_geotiff(name: &str, bytes: &[u8]) -> Result<Grid> {
    use tiff::decoder::{Decoder, DecodingResult};
    let bad = |m: String| Error::invalid("terrain.geotiff", format!("{name}: {m}"));
    let mut dec = Decoder::new(Cursor::new(bytes)).map_err(|e| bad(e.to_string()))?;
    let (w, h) = dec.dimensions().map_err(|e| bad(e.to_string()))?;
    let color = dec.colortype().map_err(|e| bad(e.to_string()))?;
    if !matches!(color, tiff::ColorType::Gray(_)) {
        return Err(bad(format!("is {color:?}: a terrain is one band")));
    }
    let samples: Vec<f64> = match dec.read_image().map_err(|e| bad(e.to_string()))? {
        DecodingResult::F32(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::F64(v) => v,
        DecodingResult::I16(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::U16(v) => v.into_iter().map(f64::from).collect(),
        _ => return Err(bad("its samples are not float32, float64, int16 or uint16".into())),
    };
    let (w, h) = (w as usize, h as usize);
    if samples.len() != w * h {
        return Err(bad(format!("{} samples for {w} x {h}", samples.len())));
    }
    Ok((w, h, samples))
}
