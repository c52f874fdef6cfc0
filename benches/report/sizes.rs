//! What every part of the report measures with: the sizes of a run, the repetitions, the timer
//! that keeps the best of them, and the note of what is measured next.

use std::time::Instant;

/// The sizes of one run.
pub struct Sizes {
    pub name: &'static str,
    /// Photons emitted at the main size.
    pub photons: usize,
    /// Water grid at the main size: `quads x quads` quads, two triangles each.
    pub quads: u32,
    /// Texture side at the main size.
    pub texels: u32,
    /// `k` of every gather.
    pub k: usize,
    /// Photons traced by brute force through the main grid (more through smaller grids, so
    /// that each takes about as long).
    pub brute_photons: usize,
    /// Texels of the linear scan (spread evenly over the texture).
    pub scan_texels: usize,
    pub photon_sweep: Vec<usize>,
    pub texel_sweep: Vec<u32>,
    pub quad_sweep: Vec<u32>,
    pub brute_quads: Vec<u32>,
    /// Light counts of the many-lights rows, each light with `light_photons`.
    pub light_counts: Vec<usize>,
    pub light_photons: usize,
    /// Subdivisions of the glass icosphere of the per-ray rows (`20 * 4^n` triangles).
    pub sphere_subdivisions: u32,
    /// Photons of the traces through the glass icosphere (reflections off, default, split).
    pub sphere_photons: usize,
    /// Shards in the soup of the per-ray rows.
    pub shards: usize,
    /// Rays of each set of the per-ray rows, at most (the light's emission grid).
    pub kernel_rays: usize,
    /// The large row: its water grid (`quads x quads` quads), its photons, and the few photons
    /// of the trace that is about all builds.
    pub large_quads: u32,
    pub large_photons: usize,
    pub few_photons: usize,
    /// The beam rows: the cells of the light's grid (which bound a beam's size), the pool
    /// example's water grid, the glass spheres' subdivisions and their texture side.
    pub beam_cells: usize,
    pub example_quads: u32,
    pub beam_spheres: Vec<u32>,
    pub sphere_texels: u32,
    /// The cell counts at which the landed flux is compared with the exact answer's.
    pub flux_cells: Vec<usize>,
    /// The cells of the lamps' rows (point and spot lights over the flat pool).
    pub lamp_cells: usize,
    /// The glass-on-table rows: the photons of the job beams are held against, of the
    /// converged reference, and the beams' cells.
    pub glass_photons: usize,
    pub glass_reference: usize,
    pub glass_cells: usize,
}

impl Sizes {
    /// The full sizes: the main job at a million photons, its sweeps and the large row.
    pub fn full() -> Self {
        Self {
            name: "full",
            photons: 1_000_000,
            quads: 128,
            texels: 512,
            k: 16,
            brute_photons: 2048,
            scan_texels: 256,
            photon_sweep: vec![100_000, 300_000, 1_000_000, 2_000_000, 4_000_000],
            texel_sweep: vec![128, 256, 512, 1024],
            quad_sweep: vec![16, 32, 64, 128, 256],
            brute_quads: vec![16, 32, 64, 128],
            light_counts: vec![1, 10, 100],
            light_photons: 10_000,
            sphere_subdivisions: 6,
            sphere_photons: 1_000_000,
            shards: 20_000,
            kernel_rays: 1 << 16,
            large_quads: 1024,
            large_photons: 1_000_000,
            few_photons: 1024,
            beam_cells: 10_000,
            example_quads: 256,
            beam_spheres: vec![4, 6],
            sphere_texels: 256,
            flux_cells: vec![10_000, 100_000, 1_000_000],
            lamp_cells: 100_000,
            glass_photons: 2_000_000,
            glass_reference: 16_000_000,
            glass_cells: 10_000,
        }
    }

    /// Small sizes, for a quick check.
    pub fn small() -> Self {
        Self {
            name: "small",
            photons: 50_000,
            quads: 32,
            texels: 128,
            k: 16,
            brute_photons: 512,
            scan_texels: 64,
            photon_sweep: vec![10_000, 20_000, 50_000, 100_000],
            texel_sweep: vec![32, 64, 128, 256],
            quad_sweep: vec![8, 16, 32, 64],
            brute_quads: vec![8, 16, 32],
            light_counts: vec![1, 10],
            light_photons: 2_000,
            sphere_subdivisions: 4,
            sphere_photons: 50_000,
            shards: 2_000,
            kernel_rays: 1 << 12,
            large_quads: 128,
            large_photons: 50_000,
            few_photons: 256,
            beam_cells: 2_000,
            example_quads: 64,
            beam_spheres: vec![3],
            sphere_texels: 64,
            flux_cells: vec![10_000, 20_000],
            lamp_cells: 10_000,
            glass_photons: 100_000,
            glass_reference: 400_000,
            glass_cells: 500,
        }
    }

    /// Whether these are the sizes, at which its targets are judged.
    pub fn is_full(&self) -> bool {
        self.photons == 1_000_000
            && self.quads == 128
            && self.texels == 512
            && self.k == 16
            && self.sphere_subdivisions == 6
            && self.sphere_photons == 1_000_000
            && self.shards == 20_000
            && self.large_quads == 1024
            && self.large_photons == 1_000_000
    }
}

/// Repetitions of each measurement unless `--reps` says otherwise.
pub const DEFAULT_REPS: usize = 3;

/// The shortest wall time of `reps` runs of `run` in seconds, each on a fresh input from `setup`
/// (not timed), and the last run's output.
pub fn best<I, T>(
    reps: usize,
    mut setup: impl FnMut() -> I,
    mut run: impl FnMut(I) -> T,
) -> (f64, T) {
    let mut best = f64::INFINITY;
    let mut out = None;
    for _ in 0..reps {
        let input = setup();
        let t = Instant::now();
        let o = std::hint::black_box(run(input));
        best = best.min(t.elapsed().as_secs_f64());
        out = Some(o);
    }
    (best, out.expect("at least one repetition"))
}

/// A line on standard error saying what is measured next.
pub fn note(what: &str) {
    eprintln!("  {what}");
}
