//! Size limits of the readers: a header that declares a huge image is refused before the
//! decoder allocates its pixels.

use illum_image::{ExrPrecision, Image, ImageError, MAX_PIXELS, MAX_SIDE, decode_exr, encode_exr};

/// A valid 1x1 EXR whose data window is rewritten to `(0, 0)..=(w - 1, h - 1)`.
fn exr_claiming(w: i32, h: i32) -> Vec<u8> {
    let mut bytes = encode_exr(&Image::filled(1, 1, [0.5; 4]), ExrPrecision::F32).unwrap();
    let key = b"dataWindow\0box2i\0";
    let at = bytes
        .windows(key.len())
        .position(|k| k == key)
        .expect("dataWindow attribute")
        + key.len()
        + 4;
    for (i, v) in [0, 0, w - 1, h - 1].into_iter().enumerate() {
        bytes[at + 4 * i..at + 4 * i + 4].copy_from_slice(&v.to_le_bytes());
    }
    bytes
}

fn too_large(bytes: &[u8]) -> (u64, u64) {
    match decode_exr(bytes) {
        Err(ImageError::TooLarge { width, height, .. }) => (width, height),
        other => panic!("expected TooLarge, got {other:?}"),
    }
}

#[test]
fn the_patched_header_is_read_as_declared() {
    // The helper itself: a claim within the limits gets past the size check and fails only
    // because the pixel data is missing.
    let small = exr_claiming(1, 1);
    assert_eq!(decode_exr(&small).unwrap().pixels(), &[[0.5; 4]]);
    assert!(matches!(
        decode_exr(&exr_claiming(64, 64)),
        Err(ImageError::Exr { .. })
    ));
}

#[test]
fn a_side_above_the_limit_is_refused() {
    let side = MAX_SIDE as i32 + 1;
    assert_eq!(
        too_large(&exr_claiming(side, 1)),
        (u64::from(MAX_SIDE) + 1, 1)
    );
    assert_eq!(
        too_large(&exr_claiming(1, side)),
        (1, u64::from(MAX_SIDE) + 1)
    );
}

#[test]
fn too_many_pixels_are_refused_even_with_sides_in_range() {
    // 20000 x 20000 = 4e8 > 2^28 pixels, each side below 32768.
    const { assert!(20_000u64 * 20_000 > MAX_PIXELS) };
    assert_eq!(too_large(&exr_claiming(20_000, 20_000)), (20_000, 20_000));
    let message = decode_exr(&exr_claiming(20_000, 20_000))
        .unwrap_err()
        .to_string();
    assert!(
        message.starts_with("<memory>: image of 20000x20000"),
        "{message}"
    );
}

/// Found by `cargo fuzz run exr`: a 439-byte scan-line file whose data window is 167772164 x 4
/// pixels made the decoder allocate its channels up front (over 2 GB, out of memory).
#[test]
fn fuzz_oom_header_is_an_error() {
    let bytes = include_bytes!("data/fuzz-oom-huge-data-window.exr");
    assert_eq!(too_large(bytes), (167_772_164, 4));
}
