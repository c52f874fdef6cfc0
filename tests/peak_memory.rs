//! The live bytes a large mesh costs while it is built, counted by a global allocator: a height
//! field's peak per vertex (what bounds the grid row of the limits table in
//! docs/RELIABILITY.md), and an element's size.
//!
//! One test in this file, so no other test allocates while it counts.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use caustics::scene::{Element, Material, UpAxis};
use glam::Vec2;

/// The system allocator, counting the bytes live and their peak.
struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

fn grow(bytes: usize) {
    let live = LIVE.fetch_add(bytes, Ordering::Relaxed) + bytes;
    PEAK.fetch_max(live, Ordering::Relaxed);
}

fn shrink(bytes: usize) {
    LIVE.fetch_sub(bytes, Ordering::Relaxed);
}

// SAFETY: every call is forwarded to `System` unchanged; only the counters are added.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: the caller's contract is `System`'s.
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            grow(layout.size());
        }
        p
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: as `alloc`.
        let p = unsafe { System.alloc_zeroed(layout) };
        if !p.is_null() {
            grow(layout.size());
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: as `alloc`.
        unsafe { System.dealloc(ptr, layout) };
        shrink(layout.size());
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: as `alloc`.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            if new_size >= layout.size() {
                grow(new_size - layout.size());
            } else {
                shrink(layout.size() - new_size);
            }
        }
        p
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// The peak of the live bytes above those live before `f`, and what `f` returned.
fn peak_of<T>(f: impl FnOnce() -> T) -> (usize, T) {
    let before = LIVE.load(Ordering::Relaxed);
    PEAK.store(before, Ordering::Relaxed);
    let out = f();
    (PEAK.load(Ordering::Relaxed) - before, out)
}

#[test]
fn a_height_field_peaks_at_a_bounded_cost_per_vertex() {
    // The object's own buffers, per vertex of a large grid: a position and a normal (12 bytes
    // each), two triangles (three indices of 4 bytes, three projected corners of 8 bytes and an
    // element each).
    let element = std::mem::size_of::<Element>();
    let own = 12.0 + 12.0 + 2.0 * (12.0 + 24.0 + 32.0);
    let n = 255u32;
    let vertices = f64::from((n + 1) * (n + 1));
    let waves = |x: f32, y: f32| 0.01 * (x * 40.0).sin() * (y * 30.0).cos();
    for up in [UpAxis::Z, UpAxis::Y] {
        let (peak, object) = peak_of(|| {
            up.height_field(
                n,
                n,
                Vec2::splat(-1.0),
                Vec2::splat(1.0),
                waves,
                Material::refractive(1.33).unwrap(),
            )
            .unwrap()
        });
        assert_eq!(object.positions().len() as f64, vertices);
        let per_vertex = peak as f64 / vertices;
        // The vertex normals are the only transient buffers left: a few bytes per vertex for
        // the surface's estimate and its border (they were about 150 before, and the rest
        // points another 8 to 16).
        assert!(
            per_vertex < own + 56.0,
            "{up:?}: {per_vertex:.1} bytes per vertex at the peak, the object's own {own}"
        );
    }
    assert_eq!(element, 32, "an element's size");
}
