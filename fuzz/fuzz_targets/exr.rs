//! The EXR reader: any bytes decode into an image or give an error, within the size limits.
//!
//! `decode_exr` turns a panic of the third-party decoder into `ImageError::DecoderPanic`, as the
//! program does; libfuzzer-sys's hook would abort on it first, so this target installs a hook
//! that only notes each distinct panic place once (a panic that escapes the call still aborts:
//! libfuzzer-sys checks the result of its own `catch_unwind`).
#![no_main]

use std::collections::HashSet;
use std::sync::{Mutex, Once};

use libfuzzer_sys::fuzz_target;

static HOOK: Once = Once::new();
static SEEN: Mutex<Option<HashSet<String>>> = Mutex::new(None);

fuzz_target!(|data: &[u8]| {
    HOOK.call_once(|| {
        std::panic::set_hook(Box::new(|info| {
            let place = info
                .location()
                .map_or_else(String::new, |l| format!("{}:{}", l.file(), l.line()));
            let mut seen = SEEN.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
            if seen.get_or_insert_with(HashSet::new).insert(place.clone()) {
                eprintln!("caught decoder panic at {place}: {info}");
            }
        }));
    });
    if let Ok(image) = illum_image::decode_exr(data) {
        assert_eq!(
            image.pixels().len(),
            image.width() as usize * image.height() as usize
        );
        assert!(u64::from(image.width()) * u64::from(image.height()) <= illum_image::MAX_PIXELS);
    }
});
