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
//! With several sizes it also prints the marginal bytes per photon between the two largest:
//! the growth of the peak over the growth of the photons stored, which leaves out what does not
//! grow with them (the trace's acceleration structures, the allocator's own).
//!
//! ```text
//! cargo run --release --example memory                          # 1M, 4M, 16M, 64M photons
//! cargo run --release --example memory -- --photons 1000000,4000000
//! ```

use caustics_examples as common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use caustics::photon_map::PhotonMap;
use caustics::trace::{Normals, TraceOptions, trace_photons};

const USAGE: &str = "usage: memory [--photons N,N,...] [--grid QUADS]
  --photons  photons emitted, one run per size (default 1000000,4000000,16000000,64000000)
  --grid     the water's quads per side (default 256, the pool's)
  --row 1    print the row only (each size runs so, in a fresh process)";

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
    trace: Duration,
    build: Duration,
}

/// The pipeline: the photons traced, then the map built from them.
fn pipeline(scene: &caustics::scene::Scene, options: &TraceOptions) -> caustics::Result<Row> {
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
        trace,
        build,
    })
}

impl Row {
    /// The row as printed, and parsed back by the parent process.
    fn line(&self, emitted: usize) -> String {
        let per = |bytes: usize| bytes as f64 / self.stored.max(1) as f64;
        format!(
            "{emitted} {} {} {} {} {} {}",
            self.stored,
            self.map_bytes,
            self.peak_live,
            self.peak_rss.map_or(-1, |b| b as i64),
            self.trace.as_nanos(),
            self.build.as_nanos(),
        ) + &format!(" # {:.1}", per(self.map_bytes))
    }

    fn parse(line: &str) -> Option<(usize, Self)> {
        let f: Vec<i128> = line
            .split('#')
            .next()?
            .split_whitespace()
            .map(|v| v.parse().ok())
            .collect::<Option<_>>()?;
        let [
            emitted,
            stored,
            map_bytes,
            peak_live,
            peak_rss,
            trace,
            build,
        ] = f[..]
        else {
            return None;
        };
        Some((
            emitted as usize,
            Self {
                stored: stored as usize,
                map_bytes: map_bytes as usize,
                peak_live: peak_live as usize,
                peak_rss: usize::try_from(peak_rss).ok(),
                trace: Duration::from_nanos(trace as u64),
                build: Duration::from_nanos(build as u64),
            },
        ))
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut sizes = vec![1_000_000usize, 4_000_000, 16_000_000, 64_000_000];
    let mut grid = 256u32;
    // A child's one run: its row only, for the parent to parse.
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
            "row" => row_only = true,
            _ => return Err(format!("unknown flag --{name}\n{USAGE}").into()),
        }
    }
    if row_only {
        let pool = common::pool(&common::regular_water(), grid, 0.0, 16)?;
        let options = TraceOptions::default()
            .photons(sizes[0])
            .seed(1)
            .normals(Normals::Interpolated);
        println!("{}", pipeline(&pool.scene, &options)?.line(sizes[0]));
        return Ok(());
    }
    println!(
        "the pool ({grid} x {grid} quads of water over the floor), interpolated normals, {} threads",
        rayon::current_num_threads()
    );
    println!(
        "per stored photon: the map's bytes, the pipeline's peak (trace + build) over the start,"
    );
    println!("in live bytes and in resident bytes, the peak over the map; the build's time");
    println!(
        "{:>10} {:>10} | {:>8} {:>9} {:>8} {:>6} | {:>7} {:>11}",
        "emitted", "stored", "map B", "peak B", "RSS B", "x map", "trace s", "build ns"
    );
    let mut rows = Vec::new();
    for &photons in &sizes {
        // Each run in a fresh process, so that none starts from memory the allocator kept from
        // another.
        let out = std::process::Command::new(std::env::current_exe()?)
            .args([
                "--photons",
                &photons.to_string(),
                "--grid",
                &grid.to_string(),
            ])
            .args(["--row", "1"])
            .output()?;
        if !out.status.success() {
            return Err(String::from_utf8_lossy(&out.stderr).into_owned().into());
        }
        let text = String::from_utf8_lossy(&out.stdout);
        let (_, row) = Row::parse(text.trim()).ok_or(format!("unexpected output {text}"))?;
        let per = |bytes: usize| bytes as f64 / row.stored.max(1) as f64;
        println!(
            "{:>10} {:>10} | {:>8.1} {:>9.1} {:>8} {:>6.2} | {:>7.2} {:>11.1}",
            common::thousands(photons),
            common::thousands(row.stored),
            per(row.map_bytes),
            per(row.peak_live),
            row.peak_rss
                .map_or("-".to_string(), |b| format!("{:.1}", per(b))),
            row.peak_live as f64 / row.map_bytes.max(1) as f64,
            row.trace.as_secs_f64(),
            row.build.as_secs_f64() * 1e9 / row.stored.max(1) as f64,
        );
        rows.push(row);
    }
    if let [.., a, b] = &rows[..]
        && b.stored > a.stored
    {
        let slope = |x: usize, y: usize| (y as f64 - x as f64) / (b.stored - a.stored) as f64;
        println!(
            "marginal, the two largest: map {:.1} B, peak {:.1} B, RSS {} B per photon",
            slope(a.map_bytes, b.map_bytes),
            slope(a.peak_live, b.peak_live),
            match (a.peak_rss, b.peak_rss) {
                (Some(x), Some(y)) => format!("{:.1}", slope(x, y)),
                _ => "-".to_string(),
            }
        );
    }
    Ok(())
}
