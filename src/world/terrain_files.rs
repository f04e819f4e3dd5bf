//! A terrain's heights from a file: a grey PNG (16 or 8 bits) through the
//! `png` crate, a one-band GeoTIFF (float32, float64, int16 or uint16)
//! through the `tiff` crate. Each gives its width, height and samples in
//! the file's order, top row first.

use std::io::BufReader;
use std::path::Path;

use crate::error::{Error, Result};

/// Width, height and the samples of a file, row by row from its top.
pub(super) type Grid = (usize, usize, Vec<f64>);

fn open(path: &Path, field: &str) -> Result<BufReader<std::fs::File>> {
    std::fs::File::open(path).map(BufReader::new).map_err(|e| Error::Io {
        path: path.display().to_string(),
        message: format!("{field}: {e}"),
    })
}

/// A grey PNG's samples (16 or 8 bits, one channel).
pub(super) fn read_png(path: &Path) -> Result<Grid> {
    let bad = |m: String| Error::invalid("terrain.png", format!("{}: {m}", path.display()));
    let mut reader = png::Decoder::new(open(path, "terrain.png")?)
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

/// A one-band GeoTIFF's samples.
pub(super) fn read_geotiff(path: &Path) -> Result<Grid> {
    use tiff::decoder::{Decoder, DecodingResult};
    let bad = |m: String| Error::invalid("terrain.geotiff", format!("{}: {m}", path.display()));
    let mut dec = Decoder::new(open(path, "terrain.geotiff")?).map_err(|e| bad(e.to_string()))?;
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
