//! [`GridStream`] never holds the mesh: its peak heap use is two planes of
//! vertex ids and the output buffer, however many layers the lattice has.
//! (Its own test binary, so that the counting allocator sees only this test.)

use hantun_gen::{GridParams, GridStream};
use std::alloc::{GlobalAlloc, Layout, System};
use std::io;
use std::sync::atomic::{AtomicUsize, Ordering::Relaxed};

/// The system allocator, counting live bytes and their peak.
struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards every call to `System` unchanged; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = System.alloc(layout);
        if !p.is_null() {
            let live = LIVE.fetch_add(layout.size(), Relaxed) + layout.size();
            PEAK.fetch_max(live, Relaxed);
        }
        p
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout);
        LIVE.fetch_sub(layout.size(), Relaxed);
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

/// Peak heap bytes allocated while `f` runs, above what was live before.
fn peak_during(f: impl FnOnce()) -> usize {
    let before = LIVE.load(Relaxed);
    PEAK.store(before, Relaxed);
    f();
    PEAK.load(Relaxed) - before
}

#[test]
fn streaming_memory_is_two_planes() {
    let (s, t) = (20u32, 10u32);
    // A deep lattice: the planes stay small, the mesh does not.
    let p = GridParams {
        a: 2,
        b: 2,
        c: 20,
        spacing: s,
        thickness: t,
    };
    let side = (2 * s + t + 1) as usize;
    let planes = 2 * side * side * 4;
    let mesh = p.vertex_count() as usize * 24 + p.triangle_count() as usize * 12;
    let buffer = 1 << 20;
    for ascii in [false, true] {
        for g in [
            GridStream::lattice(&p),
            GridStream::lattice(&p).rotate(1).noise(0.1, 2),
        ] {
            let peak = peak_during(|| g.write_ply(io::sink(), ascii).unwrap());
            assert!(
                peak < planes + buffer + (64 << 10),
                "peak {peak} bytes, planes {planes}, held mesh {mesh}"
            );
        }
    }
    // The bound is meaningful: the held mesh would be far above it.
    assert!(mesh > 4 * (planes + buffer), "held mesh {mesh} bytes");
    let held = peak_during(|| drop(hantun_gen::lattice(&p)));
    assert!(held >= mesh, "held {held}, mesh {mesh}");
}
