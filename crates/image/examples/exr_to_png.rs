//! Converts an OpenEXR file to PNG and prints what was read.
//!
//! `cargo run -p illum-image --example exr_to_png -- in.exr out.png [exposure] [clamp|reinhard|aces]`

use std::path::PathBuf;
use std::time::Instant;

use illum_image::{Display, ToneMap, read_exr, write_png};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let (Some(input), Some(output)) = (args.next(), args.next()) else {
        return Err("usage: exr_to_png in.exr out.png [exposure] [clamp|reinhard|aces]".into());
    };
    let exposure: f32 = args.next().map_or(Ok(0.0), |e| e.parse())?;
    let tone_map = match args.next().as_deref() {
        None | Some("clamp") => ToneMap::Clamp,
        Some("reinhard") => ToneMap::Reinhard,
        Some("aces") => ToneMap::Aces,
        Some(other) => return Err(format!("unknown tone map {other}").into()),
    };
    let start = Instant::now();
    let image = read_exr(&PathBuf::from(&input))?;
    let read = start.elapsed();
    let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
    let mut non_finite = 0usize;
    for &v in image.pixels().iter().flat_map(|p| &p[..3]) {
        if v.is_finite() {
            lo = lo.min(v);
            hi = hi.max(v);
        } else {
            non_finite += 1;
        }
    }
    let alpha_min = image
        .pixels()
        .iter()
        .map(|p| p[3])
        .fold(f32::INFINITY, f32::min);
    println!(
        "{input}: {}x{}, RGB in [{lo}, {hi}], {non_finite} non-finite, min alpha {alpha_min}, read in {read:?}",
        image.width(),
        image.height()
    );
    let display = Display {
        exposure,
        tone_map,
        alpha: false,
    };
    let start = Instant::now();
    write_png(&PathBuf::from(&output), &image, &display)?;
    println!("{output}: written in {:?}", start.elapsed());
    Ok(())
}
