//! Streaming (non-temporal) stores into the framebuffer.
//!
//! A frame of RGBA `f32` is far larger than the caches (33 MB at 1920 x 1080). An ordinary
//! store first reads its cache line from memory (to own it) and later writes it back: twice
//! the traffic of the image, and the tile's buffers evicted on the way. A streaming store
//! writes whole lines straight to memory. On the project's benchmark machine, writing 33 MB
//! took 4.2 ms with ordinary stores and 1.4 ms streamed on one thread, 5.3 ms against 2.0 ms
//! each with two threads writing at once (see `docs/performance.md`).
//!
//! Pass 2 writes each pixel here as soon as its colour is known, four neighbours of a row one
//! after the other (a whole 64-byte line, where the row is aligned as the framebuffer's are),
//! and an empty tile its rows; each pixel is written once. Streaming stores are weakly
//! ordered: [`fence`] must run before another thread reads them (the end of each band of
//! tiles).
//!
//! On other targets, or when the destination is not 16-byte aligned, these are plain stores.

/// Pixels written one at a time, streamed when their slice is 16-byte aligned (checked once).
pub(crate) struct Pixels<'a> {
    px: &'a mut [[f32; 4]],
    aligned: bool,
}

impl<'a> Pixels<'a> {
    #[inline]
    pub(crate) fn new(px: &'a mut [[f32; 4]]) -> Self {
        #[cfg(target_arch = "x86_64")]
        let aligned = x86::aligned(px);
        #[cfg(not(target_arch = "x86_64"))]
        let aligned = false;
        Self { px, aligned }
    }

    /// The same pixels, borrowed for a shorter while.
    #[inline]
    pub(crate) fn reborrow(&mut self) -> Pixels<'_> {
        Pixels {
            px: &mut *self.px,
            aligned: self.aligned,
        }
    }

    /// `px[i] = v`, streamed.
    ///
    /// # Panics
    /// If `i` is out of range.
    #[inline]
    pub(crate) fn put(&mut self, i: usize, v: [f32; 4]) {
        let dst = &mut self.px[i];
        #[cfg(target_arch = "x86_64")]
        if self.aligned {
            x86::put(dst, v);
            return;
        }
        *dst = v;
    }

    /// `px[i + l] = v[l]` for each lane `l` whose bit is set in `lanes`, streamed: four
    /// neighbours, a whole cache line where they are aligned to 64 bytes.
    ///
    /// # Panics
    /// If `i + 4` is out of range.
    #[inline]
    pub(crate) fn put4(&mut self, i: usize, v: [[f32; 4]; 4], lanes: u8) {
        let dst: &mut [[f32; 4]; 4] = (&mut self.px[i..i + 4]).try_into().unwrap();
        // The branches outside the lane loops, and a whole group without a test a lane: so
        // written, the low-poly frame's pass 2 runs 3.5 % fewer instructions than with one loop
        // storing through a helper that tests the alignment.
        #[cfg(target_arch = "x86_64")]
        if self.aligned {
            if lanes == 0b1111 {
                for (d, v) in dst.iter_mut().zip(v) {
                    x86::put(d, v);
                }
                return;
            }
            for (l, (d, v)) in dst.iter_mut().zip(v).enumerate() {
                if lanes & (1 << l) != 0 {
                    x86::put(d, v);
                }
            }
            return;
        }
        for (l, (d, v)) in dst.iter_mut().zip(v).enumerate() {
            if lanes & (1 << l) != 0 {
                *d = v;
            }
        }
    }
}

/// `dst.fill(v)`, streamed.
#[inline]
pub(crate) fn fill(dst: &mut [[f32; 4]], v: [f32; 4]) {
    #[cfg(target_arch = "x86_64")]
    if x86::aligned(dst) {
        x86::fill(dst, v);
        return;
    }
    dst.fill(v);
}

/// Orders the streaming stores of this thread before its later stores (and so before whatever
/// tells another thread that the pixels are written).
#[inline]
pub(crate) fn fence() {
    #[cfg(target_arch = "x86_64")]
    x86::fence();
}

/// SSE's `movntps`, part of every x86-64 CPU.
#[cfg(target_arch = "x86_64")]
#[allow(unsafe_code)]
mod x86 {
    use std::arch::x86_64::{__m128, _mm_sfence, _mm_stream_ps};

    use glam::Vec4;

    /// Whether every pixel of `dst` is 16-byte aligned, as `movntps` requires (a pixel is 16
    /// bytes, so the first one decides).
    #[inline]
    pub(super) fn aligned(dst: &[[f32; 4]]) -> bool {
        dst.as_ptr().addr().is_multiple_of(16)
    }

    /// Callers check [`aligned`] first.
    #[inline]
    pub(super) fn put(dst: &mut [f32; 4], v: [f32; 4]) {
        debug_assert!(aligned(std::slice::from_ref(dst)));
        let v: __m128 = Vec4::from_array(v).into();
        // SAFETY: `dst` is valid for a write of 16 bytes and 16-byte aligned (`aligned`,
        // checked by the caller); SSE is baseline on x86-64.
        unsafe { _mm_stream_ps(dst.as_mut_ptr(), v) };
    }

    /// Callers check [`aligned`] first.
    #[inline]
    pub(super) fn fill(dst: &mut [[f32; 4]], v: [f32; 4]) {
        debug_assert!(aligned(dst));
        let v: __m128 = Vec4::from_array(v).into();
        for d in dst {
            // SAFETY: as in `put`, for each pixel of `dst`.
            unsafe { _mm_stream_ps(d.as_mut_ptr(), v) };
        }
    }

    #[inline]
    pub(super) fn fence() {
        // SAFETY: SSE is baseline on x86-64.
        unsafe { _mm_sfence() };
    }
}

#[cfg(test)]
mod tests {
    use super::{Pixels, fence, fill};

    #[test]
    fn streamed_pixels_hold_what_plain_stores_would_at_any_alignment() {
        let src: Vec<[f32; 4]> = (0..37)
            .map(|i| {
                let i = i as f32;
                [i, -i, i * 0.5, f32::INFINITY]
            })
            .collect();
        // Offsets of 0 to 3 floats: one 16-byte aligned start (streamed), three not (copied).
        for offset in 0..4 {
            let mut floats = vec![7.0f32; 4 * 50];
            let (pixels, _) = floats[offset..].as_chunks_mut::<4>();
            let (head, rest) = pixels.split_at_mut(2);
            let (row, tail) = rest.split_at_mut(src.len());
            let mut streamed = Pixels::new(row);
            for (i, &s) in src.iter().enumerate() {
                streamed.put(i, s);
            }
            fill(tail, [1.0, 2.0, 3.0, 0.0]);
            fence();
            assert!(head.iter().all(|&p| p == [7.0; 4]));
            assert_eq!(row, &src[..]);
            assert!(tail.iter().all(|&p| p == [1.0, 2.0, 3.0, 0.0]));
        }
    }

    #[test]
    fn groups_of_four_write_only_their_lanes_at_any_alignment() {
        for offset in 0..4 {
            let mut floats = vec![7.0f32; 4 * 70];
            let (pixels, _) = floats[offset..].as_chunks_mut::<4>();
            let row = &mut pixels[..64];
            let mut streamed = Pixels::new(row);
            // Group g at pixels 4g.., lanes g % 16 (every mask from none to all four).
            for g in 0..16 {
                let v = std::array::from_fn(|l| [g as f32, l as f32, 0.5, 1.0]);
                streamed.put4(4 * g, v, g as u8);
            }
            fence();
            for (i, p) in row.iter().enumerate() {
                let (g, l) = (i / 4, i % 4);
                let want = if g & (1 << l) != 0 {
                    [g as f32, l as f32, 0.5, 1.0]
                } else {
                    [7.0; 4]
                };
                assert_eq!(*p, want, "offset {offset}, pixel {i}");
            }
        }
    }
}
