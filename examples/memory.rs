//! The photon pipeline's memory and the photon map's build time against the number of photons:
//! the pool's photons traced and stored in a photon map (what `examples/pool.rs` does before
//! baking), at each size in turn.
//!
//! For each size it prints the photons stored, the map's own bytes per stored photon
//! (`PhotonMap::heap_bytes() / len`), and per stored photon the peak of the pipeline (trace and
//! build together) over what the process held before it, counted two ways: the bytes allocated
//! and live (a counting global allocator), and the resident set (`VmHWM` in `/proc/self/status`,
//! reset through `/proc/self/clear_refs` before each size; Linux only, shown as `-` elsewhere).
//! It also prints the time of the trace and the build time per photon.
//!
//! Two paths: `split` traces the photons into a `Vec<Photon>` (`trace_photons`) and builds the
//! map from it (`PhotonMap::build`, timed alone); `direct` traces straight into the map
//! (`PhotonMap::trace`, as the pool does), whose build is timed from the last photon traced.
//!
//! ```text
//! cargo run --release --example memory                                  # 1M, 4M, 16M, 64M photons, both paths
//! cargo run --release --example memory -- --photons 1000000 --path split
//! ```

#[path = "common/mod.rs"]
mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use caustics::photon_map::PhotonMap;
use caustics::trace::{Normals, TraceOptions, TraceStats, trace_photons};

const USAGE: &str = "usage: memory [--photons N,N,...] [--grid QUADS] [--path split|direct|both]
  --photons  photons emitted, one run per size (default 1000000,4000000,16000000,64000000)
  --grid     the water's quads per side (default 256, the pool's)
  --path     split: trace_photons then PhotonMap::build; direct: PhotonMap::trace (default both)
  --row 1    print the row only (each size and path runs so, in a fresh process)";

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

/// A field of `/proc/self/status` in bytes (`None` where there is none).
fn status_bytes(field: &str) -> Option<usize> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with(field))?;
    let kb: usize = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// Where the peaks start: the live bytes and the resident set now, both peaks reset to them.
struct Baseline {
    live: usize,
    rss: Option<usize>,
}

impl Baseline {
    fn now() -> Self {
        let live = LIVE.load(Ordering::Relaxed);
        PEAK.store(live, Ordering::Relaxed);
        // Writing 5 resets the peak resident set to the current one (Linux 4.0 and later).
        let reset = std::fs::write("/proc/self/clear_refs", "5").is_ok();
        Self {
            live,
            rss: reset.then(|| status_bytes("VmRSS:")).flatten(),
        }
    }

    /// The peaks since, over the baseline: live bytes and resident bytes.
    fn peaks(&self) -> (usize, Option<usize>) {
        let live = PEAK.load(Ordering::Relaxed) - self.live;
        let rss = self
            .rss
            .and_then(|base| Some(status_bytes("VmHWM:")?.saturating_sub(base)));
        (live, rss)
    }
}

struct Row {
    stored: usize,
    map_bytes: usize,
    peak_live: usize,
    peak_rss: Option<usize>,
    /// Trace and build.
    total: Duration,
    /// The build alone, where it is apart.
    build: Option<Duration>,
}

fn split(scene: &caustics::scene::Scene, options: &TraceOptions) -> caustics::Result<Row> {
    let base = Baseline::now();
    let t = Instant::now();
    let (photons, _) = trace_photons(scene, options)?.into_parts();
    let trace = t.elapsed();
    let t = Instant::now();
    let map = PhotonMap::build(photons)?;
    let build = t.elapsed();
    let (peak_live, peak_rss) = base.peaks();
    Ok(Row {
        stored: map.len(),
        map_bytes: map.heap_bytes(),
        peak_live,
        peak_rss,
        total: trace + build,
        build: Some(build),
    })
}

fn direct(scene: &caustics::scene::Scene, options: &TraceOptions) -> caustics::Result<Row> {
    let base = Baseline::now();
    let t = Instant::now();
    let (map, _stats): (PhotonMap, TraceStats) = PhotonMap::trace(scene, options)?;
    let total = t.elapsed();
    let (peak_live, peak_rss) = base.peaks();
    Ok(Row {
        stored: map.len(),
        map_bytes: map.heap_bytes(),
        peak_live,
        peak_rss,
        total,
        build: None,
    })
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut sizes = vec![1_000_000usize, 4_000_000, 16_000_000, 64_000_000];
    let mut grid = 256u32;
    let mut paths = vec!["split", "direct"];
    // A child's one run: its row only.
    let mut row_only = false;
    for (name, value) in common::flags(USAGE)? {
        match name.as_str() {
            "photons" => {
                sizes = value
                    .split(',')
                    .map(|v| common::parse(&name, v))
                    .collect::<Result<_, _>>()?;
            }
            "grid" => grid = common::parse(&name, &value)?,
            "path" => {
                paths = match value.as_str() {
                    "split" => vec!["split"],
                    "direct" => vec!["direct"],
                    "both" => vec!["split", "direct"],
                    _ => {
                        return Err(format!("--path {value}: split, direct or both\n{USAGE}").into());
                    }
                }
            }
            "row" => row_only = true,
            _ => return Err(format!("unknown flag --{name}\n{USAGE}").into()),
        }
    }
    let pool = common::pool(&common::regular_water(), grid, 0.0, 16)?;
    if !row_only {
        println!(
            "the pool: {} triangles of water over the floor, {} threads",
            pool.triangles,
            rayon::current_num_threads()
        );
        println!(
            "{:>6} {:>10} {:>10} | {:>9} {:>9} {:>9} {:>7} | {:>8} {:>11}",
            "path",
            "emitted",
            "stored",
            "map B/ph",
            "peak B/ph",
            "RSS B/ph",
            "x map",
            "total s",
            "build ns/ph"
        );
    }
    for &photons in &sizes {
        for &path in &paths {
            if sizes.len() * paths.len() > 1 {
                // Each run in a fresh process, so that none starts from memory the allocator
                // kept from another.
                let out = std::process::Command::new(std::env::current_exe()?)
                    .args(["--photons", &photons.to_string(), "--path", path])
                    .args(["--grid", &grid.to_string(), "--row", "1"])
                    .output()?;
                if !out.status.success() {
                    return Err(String::from_utf8_lossy(&out.stderr).into_owned().into());
                }
                print!("{}", String::from_utf8_lossy(&out.stdout));
                continue;
            }
            let options = TraceOptions::default()
                .photons(photons)
                .seed(1)
                .normals(Normals::Interpolated);
            let row = match path {
                "split" => split(&pool.scene, &options)?,
                _ => direct(&pool.scene, &options)?,
            };
            let per = |bytes: usize| bytes as f64 / row.stored.max(1) as f64;
            let rss = row
                .peak_rss
                .map_or("-".to_string(), |b| format!("{:.1}", per(b)));
            let build = row.build.map_or("-".to_string(), |b| {
                format!("{:.1}", b.as_secs_f64() * 1e9 / row.stored.max(1) as f64)
            });
            println!(
                "{path:>6} {:>10} {:>10} | {:>9.1} {:>9.1} {:>9} {:>7.2} | {:>8.2} {:>11}",
                common::thousands(photons),
                common::thousands(row.stored),
                per(row.map_bytes),
                per(row.peak_live),
                rss,
                row.peak_live as f64 / row.map_bytes.max(1) as f64,
                row.total.as_secs_f64(),
                build,
            );
        }
    }
    Ok(())
}
