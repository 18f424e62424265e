//! OpenEXR output and input with the `exr` crate.

use std::io::Cursor;
use std::panic::{self, AssertUnwindSafe};
use std::path::Path;

use exr::prelude::{
    AnyChannel, AnyChannels, Blocks, Compression, Encoding, FlatSamples, Layer, LayerAttributes,
    LineOrder, ReadChannels as _, ReadLayers as _, SmallVec, WritableImage as _, f16,
};

use crate::atomic::{read_file, write_atomic};
use crate::{Format, Image, ImageError, MEMORY};

/// Sample type of EXR output. Both are lossless for what they store; F16 halves the file size but
/// keeps only ~3 decimal digits (relative error <= 2^-11) and overflows to inf above 65504.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ExrPrecision {
    /// 32-bit float: the linear values are kept bit for bit.
    #[default]
    F32,
    /// 16-bit half float.
    F16,
}

/// The encoding of every file written: lossless ZIP on blocks of 16 scan lines, stored in
/// increasing line order so that chunks compressed in parallel are still written in a fixed order
/// (the same image always gives the same bytes).
const ENCODING: Encoding = Encoding {
    compression: Compression::ZIP16,
    blocks: Blocks::ScanLines,
    line_order: LineOrder::Increasing,
};

/// Writes `image` as a single-layer RGBA OpenEXR file (ZIP compressed, scan lines), atomically.
///
/// Values are stored linear and unchanged: with [`ExrPrecision::F32`] a round trip through
/// [`read_exr`] is bit-exact (negative, > 1, inf and NaN values included). Coverage is the `A` channel.
pub fn write_exr(path: &Path, image: &Image, precision: ExrPrecision) -> Result<(), ImageError> {
    let bytes = encode(image, precision, path, true)?;
    write_atomic(path, &bytes)
}

/// Encodes `image` as an OpenEXR file in memory; the bytes [`write_exr`] writes.
pub fn encode_exr(image: &Image, precision: ExrPrecision) -> Result<Vec<u8>, ImageError> {
    encode(image, precision, Path::new(MEMORY), true)
}

pub(crate) fn encode(
    image: &Image,
    precision: ExrPrecision,
    path: &Path,
    parallel: bool,
) -> Result<Vec<u8>, ImageError> {
    let pixels = image.pixels();
    let channel = |name: &'static str, c: usize| {
        let samples = match precision {
            ExrPrecision::F32 => FlatSamples::F32(pixels.iter().map(|p| p[c]).collect()),
            ExrPrecision::F16 => {
                FlatSamples::F16(pixels.iter().map(|p| f16::from_f32(p[c])).collect())
            }
        };
        AnyChannel::new(name, samples)
    };
    let channels = AnyChannels::sort(SmallVec::from_vec(vec![
        channel("R", 0),
        channel("G", 1),
        channel("B", 2),
        channel("A", 3),
    ]));
    let size = (image.width() as usize, image.height() as usize);
    let layer = Layer::new(size, LayerAttributes::default(), ENCODING, channels);
    let exr_image = exr::prelude::Image::from_layer(layer);
    let mut bytes = Vec::new();
    let writer = exr_image.write();
    let writer = if parallel {
        writer
    } else {
        writer.non_parallel()
    };
    writer
        .to_buffered(Cursor::new(&mut bytes))
        .map_err(|source| ImageError::Exr {
            path: path.to_path_buf(),
            source,
        })?;
    Ok(bytes)
}

/// Reads an OpenEXR file: the first layer with RGB, Y, or one single colour channel.
///
/// Accepts scan-line and tiled files, half, float and uint samples, and every compression the `exr`
/// crate decodes (none, RLE, ZIP, PIZ, PXR24, B44, ...). Of mip/rip-mapped files the full resolution
/// level is read. Channels are looked up per layer, then per channel-name prefix (`diffuse.R` belongs
/// to layer `diffuse` in single-part files), unprefixed names first:
/// - `R`, `G`, `B` (and `A`) are used as they are;
/// - else `Y` is replicated to RGB;
/// - else a single non-alpha channel (e.g. only `G` or `Z`) is replicated to RGB.
///
/// A missing `A` reads as 1. The image is the layer's data window (display window and offsets are
/// ignored). Corrupt or truncated files give [`ImageError::Exr`], never a panic.
pub fn read_exr(path: &Path) -> Result<Image, ImageError> {
    let bytes = read_file(path)?;
    decode(&bytes, path)
}

/// Decodes an OpenEXR file held in memory; see [`read_exr`].
pub fn decode_exr(bytes: &[u8]) -> Result<Image, ImageError> {
    decode(bytes, Path::new(MEMORY))
}

/// Why [`decode`] stopped inside the guarded region.
enum SizeOrExr {
    Size(ImageError),
    Exr(exr::error::Error),
}

impl From<exr::error::Error> for SizeOrExr {
    fn from(e: exr::error::Error) -> Self {
        Self::Exr(e)
    }
}

/// Refuses files whose headers declare more than [`MAX_SIDE`](crate::MAX_SIDE) pixels a side or
/// more than [`MAX_PIXELS`](crate::MAX_PIXELS) pixels over all layers, from the headers alone:
/// the decoder allocates every channel of every layer up front, so a few bytes claiming a
/// 10^5 x 10^5 image would otherwise exhaust memory (found by fuzzing).
fn check_size(bytes: &[u8], path: &Path) -> Result<(), SizeOrExr> {
    let meta = exr::meta::MetaData::read_from_buffered(Cursor::new(bytes), false)?;
    let (mut samples, mut too_large, mut width, mut height) = (0u64, false, 0u64, 0u64);
    for h in &meta.headers {
        let (w, hh) = (h.layer_size.0 as u64, h.layer_size.1 as u64);
        let pixels = w.saturating_mul(hh);
        if pixels >= width * height {
            (width, height) = (w, hh);
        }
        too_large |= w > u64::from(crate::MAX_SIDE) || hh > u64::from(crate::MAX_SIDE);
        too_large |= pixels > PIXEL_BUDGET;
        // Each channel is a buffer of its own: many-channel or many-layer files add up.
        let channels = h.channels.list.len() as u64;
        samples = samples.saturating_add(pixels.saturating_mul(channels));
    }
    // RGBA is four channels: four samples per pixel of the budget.
    if too_large || samples > 4 * PIXEL_BUDGET {
        return Err(SizeOrExr::Size(ImageError::TooLarge {
            path: path.to_path_buf(),
            width,
            height,
            layers: meta.headers.len(),
        }));
    }
    Ok(())
}

/// [`MAX_PIXELS`](crate::MAX_PIXELS), smaller under `cargo fuzz` so that the largest image the
/// fuzzer can declare stays inside its memory limit (the logic is the same).
#[allow(unexpected_cfgs)]
const PIXEL_BUDGET: u64 = if cfg!(fuzzing) {
    1 << 20
} else {
    crate::MAX_PIXELS
};

fn decode(bytes: &[u8], path: &Path) -> Result<Image, ImageError> {
    let exr_error = |source| ImageError::Exr {
        path: path.to_path_buf(),
        source,
    };
    // The decoder is third-party code fed with untrusted bytes; turn a panic on malformed input into
    // an error. Nothing it touches outlives the call, so unwind safety is not a concern.
    let read = panic::catch_unwind(AssertUnwindSafe(|| {
        check_size(bytes, path)?;
        exr::prelude::read()
            .no_deep_data()
            .largest_resolution_level()
            .all_channels()
            .all_layers()
            .all_attributes()
            .from_buffered(Cursor::new(bytes))
            .map_err(SizeOrExr::Exr)
    }))
    .map_err(|_| ImageError::DecoderPanic {
        path: path.to_path_buf(),
        format: Format::Exr,
    })?
    .map_err(|e| match e {
        SizeOrExr::Size(e) => e,
        SizeOrExr::Exr(e) => exr_error(e),
    })?;

    let mut found = Vec::new();
    for layer in &read.layer_data {
        let list = &layer.channel_data.list;
        let names: Vec<String> = list.iter().map(|c| c.name.to_string()).collect();
        let area = layer.size.0 * layer.size.1;
        if let Some(selection) = select_channels(&names, |i| list[i].sample_data.len() == area) {
            // exr data windows are bounded by i32, so the size fits u32.
            let mut image = Image::filled(layer.size.0 as u32, layer.size.1 as u32, [1.0; 4]);
            let pixels = image.pixels_mut();
            for (c, &source) in selection.rgba.iter().enumerate() {
                if let Some(source) = source {
                    fill_channel(pixels, c, &list[source].sample_data);
                }
            }
            return Ok(image);
        }
        found.extend(names);
    }
    Err(ImageError::UnsupportedChannels {
        path: path.to_path_buf(),
        channels: if found.is_empty() {
            "none".to_string()
        } else {
            found.join(", ")
        },
    })
}

/// Which channel index feeds R, G, B and A (`None` = keep the fill value 1 for A).
#[derive(Debug, PartialEq, Eq)]
struct Selection {
    rgba: [Option<usize>; 4],
}

/// Picks the colour channels of one layer from its channel names (`usable(i)` rejects subsampled
/// channels). Prefix groups are tried unprefixed first, then in the order they appear.
fn select_channels(names: &[String], usable: impl Fn(usize) -> bool) -> Option<Selection> {
    let split = |name: &str| -> (String, String) {
        match name.rfind('.') {
            Some(dot) => (name[..dot].to_string(), name[dot + 1..].to_string()),
            None => (String::new(), name.to_string()),
        }
    };
    let mut prefixes: Vec<String> = Vec::new();
    for name in names {
        let (prefix, _) = split(name);
        if !prefixes.contains(&prefix) {
            prefixes.push(prefix);
        }
    }
    // Stable sort: the unprefixed group first, the others keep their order.
    prefixes.sort_by_key(|p| !p.is_empty());
    for prefix in &prefixes {
        let members: Vec<(usize, String)> = names
            .iter()
            .enumerate()
            .filter(|&(i, _)| usable(i))
            .filter_map(|(i, n)| {
                let (p, base) = split(n);
                (&p == prefix).then(|| (i, base.to_ascii_uppercase()))
            })
            .collect();
        let find = |wanted: &str| members.iter().find(|(_, b)| b == wanted).map(|&(i, _)| i);
        let alpha = find("A");
        if let (Some(r), Some(g), Some(b)) = (find("R"), find("G"), find("B")) {
            return Some(Selection {
                rgba: [Some(r), Some(g), Some(b), alpha],
            });
        }
        if let Some(y) = find("Y") {
            return Some(Selection {
                rgba: [Some(y), Some(y), Some(y), alpha],
            });
        }
        let mut colour = members.iter().filter(|(_, b)| b != "A");
        if let (Some(&(single, _)), None) = (colour.next(), colour.next()) {
            return Some(Selection {
                rgba: [Some(single), Some(single), Some(single), alpha],
            });
        }
    }
    None
}

/// Copies one channel's samples into channel `c` of every pixel, converting to `f32`.
fn fill_channel(pixels: &mut [[f32; 4]], c: usize, samples: &FlatSamples) {
    match samples {
        FlatSamples::F16(v) => pixels
            .iter_mut()
            .zip(v)
            .for_each(|(p, s)| p[c] = s.to_f32()),
        FlatSamples::F32(v) => pixels.iter_mut().zip(v).for_each(|(p, &s)| p[c] = s),
        FlatSamples::U32(v) => pixels.iter_mut().zip(v).for_each(|(p, &s)| p[c] = s as f32),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parallel_and_sequential_encodings_are_identical() {
        // 200 rows = 13 chunks of 16 lines, compressed on several threads.
        let mut image = Image::new(97, 200);
        for (i, p) in image.pixels_mut().iter_mut().enumerate() {
            let v = (i as f32 * 0.618).fract();
            *p = [v, v * v, 1.0 - v, 0.5];
        }
        let parallel = encode(&image, ExrPrecision::F32, Path::new("p"), true).unwrap();
        let sequential = encode(&image, ExrPrecision::F32, Path::new("s"), false).unwrap();
        assert_eq!(parallel, sequential);
        assert_eq!(decode_exr(&parallel).unwrap(), image);
    }

    fn names(list: &[&str]) -> Vec<String> {
        list.iter().map(|s| (*s).to_string()).collect()
    }

    #[test]
    fn selects_rgba_y_and_single_channels() {
        let all = |_| true;
        assert_eq!(
            select_channels(&names(&["A", "B", "G", "R"]), all),
            Some(Selection {
                rgba: [Some(3), Some(2), Some(1), Some(0)]
            })
        );
        assert_eq!(
            select_channels(&names(&["B", "G", "R"]), all),
            Some(Selection {
                rgba: [Some(2), Some(1), Some(0), None]
            })
        );
        assert_eq!(
            select_channels(&names(&["A", "Y"]), all),
            Some(Selection {
                rgba: [Some(1), Some(1), Some(1), Some(0)]
            })
        );
        assert_eq!(
            select_channels(&names(&["G"]), all),
            Some(Selection {
                rgba: [Some(0), Some(0), Some(0), None]
            })
        );
        // Two unrelated channels: ambiguous, no colour.
        assert_eq!(select_channels(&names(&["U", "V"]), all), None);
        // Prefixed legacy layers: the unprefixed group wins, then the first prefix.
        assert_eq!(
            select_channels(
                &names(&["diffuse.B", "diffuse.G", "diffuse.R", "Z", "spec.R"]),
                all
            ),
            Some(Selection {
                rgba: [Some(3), Some(3), Some(3), None]
            })
        );
        assert_eq!(
            select_channels(&names(&["diffuse.B", "diffuse.G", "diffuse.R"]), all),
            Some(Selection {
                rgba: [Some(2), Some(1), Some(0), None]
            })
        );
        // Subsampled channels are skipped.
        assert_eq!(
            select_channels(&names(&["B", "G", "R", "Y"]), |i| i == 3),
            Some(Selection {
                rgba: [Some(3), Some(3), Some(3), None]
            })
        );
    }
}
