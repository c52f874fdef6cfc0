//! Beams: the flux between neighbouring rays of a light's grid, followed as one.
//!
//! Each cell of a light's [`EmissionGrid`] is bounded by four corner rays. Where the four take the
//! same path (meet the same elements in the same order and land on the same element of a
//! receiver), the cell's flux lands on the quadrilateral their landing points span: for flat
//! elements and a directional light every refraction maps the parallel beam affinely, so the
//! footprint is exactly that parallelogram and the flux is spread evenly over it. Cells whose
//! corners part ways are cut into triangles, split exactly at the edges of the elements they
//! straddle where that applies, subdivided otherwise, down to a limit; what is left at the limit
//! is traced as photons.

use glam::{Vec2, Vec3};
use rayon::prelude::*;

use super::interface::interface;
use super::intersect::Prepared;
use super::path::{self, Fate, FirstRay, Observer, Structures, on_axis_plane};
use super::{GridWork, Hit, Photon, Ray, RaySpace, SceneLayer, TraceOptions};
use crate::Rgb;
use crate::error::Result;
use crate::geometry::{
    clip_convex, convex_polygon, mix_into, near_outline, turns_one_way, twice_area,
};
use crate::progress::Progress;
use crate::scene::{EmissionGrid, Material, ObjectId, Scene, project};

/// The flux of one cell (or part of a cell) of a light's grid of rays, landed on a receiver
/// element and spread evenly over the polygon `corners`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Beam {
    /// The receiver it landed on.
    pub object: ObjectId,
    /// The element of that receiver.
    pub element: u32,
    /// The footprint on the element, corner after corner around it; a triangle repeats its
    /// third corner.
    pub corners: [Vec3; 4],
    /// Its power, W per RGB channel.
    pub power: Rgb,
    /// Its unit direction of travel when it landed (the mean of its corner rays').
    pub direction: Vec3,
}

impl Beam {
    /// The footprint's area (of its polygon, in the scene's units squared).
    #[must_use]
    pub fn area(&self) -> f32 {
        let c = &self.corners;
        let twice = (c[1] - c[0]).cross(c[2] - c[0]) + (c[2] - c[0]).cross(c[3] - c[0]);
        0.5 * twice.length()
    }
}

/// What [`trace_beams`] made of the light's flux.
#[derive(Clone, Debug, Default, PartialEq)]
#[non_exhaustive]
pub struct BeamTrace {
    /// The beams, in emission order (cell by cell, row by row).
    pub beams: Vec<Beam>,
    /// The photons of the parts of cells still parting ways at the subdivision limit, each
    /// carrying its part's flux, in emission order.
    pub photons: Vec<Photon>,
    /// Cells of the lights' grids.
    pub cells: usize,
    /// Rays traced in all (corners, subdivisions and photons).
    pub rays: usize,
    /// Total power emitted, W per channel.
    pub emitted_power: Rgb,
    /// Total power of the beams and photons, W per channel: what landed on receivers.
    pub stored_power: Rgb,
}

/// Cell rows traced together: the grain of parallel work.
const BAND: usize = 8;

/// The largest [`TraceOptions::beam_subdivisions`].
pub const MAX_SUBDIVISIONS: u32 = 8;

/// Traces the flux of every light as beams: the beam counterpart of
/// [`trace_photons`](super::trace_photons), for [`Estimator::Beams`](crate::bake::Estimator::Beams).
///
/// [`TraceOptions::photons`] is the number of grid cells (shared between the lights as for
/// photons); each cell's four corner rays are traced as photons are (Fresnel, the objects'
/// transmittance, total internal reflection, [`TraceOptions::normals`], up to
/// [`TraceOptions::max_depth`] events; jitter does not apply). A cell whose corners take the same
/// path onto one receiver element becomes one [`Beam`] over the quadrilateral they span, with the
/// cell's power times the mean of the corners' transmittances. Otherwise the cell is cut along the
/// diagonal that keeps more of it whole, and a triangle whose corners still part ways is split
/// exactly where it can be: clipped, on the emission plane, by the elements its rays meet first,
/// each piece carried along its element's path onto its exact footprint (with a few more rays to
/// find elements no corner met, and one from each piece's centroid to check its path). Where it
/// cannot (a corner's path diverging after its first element, an element in front shadowing
/// another, a footprint over a receiver's edge), the triangle is split in four, up to
/// [`TraceOptions::beam_subdivisions`] times; a triangle left at the limit sends one photon from
/// its centroid with its share of the flux. Light that escapes, is absorbed, or reaches a
/// receiver directly is not stored, as for photons.
///
/// For flat elements ([`Normals::Flat`](super::Normals::Flat)) a beam's footprint and power are
/// exact: the irradiance it deposits is the exact irradiance, provided no element smaller than a
/// cell lies between its corners. With interpolated normals the footprint is the polygon of the
/// corners, exact as the cells shrink.
///
/// Deterministic: the same scene and options give the same bits at any thread count.
///
/// Flat water over a floor, light straight down: the floor under the water gets the transmitted
/// irradiance `T E` exactly, its radiance `T E / pi`:
///
/// ```
/// use caustics::bake::{bake_texture, BakeOptions};
/// use caustics::photon_map::PhotonMap;
/// use caustics::scene::{surfaces, DirectionalLight, Material, Scene};
/// use caustics::trace::{fresnel_transmittance, trace_beams, TraceOptions};
/// use glam::{Vec2, Vec3};
/// # fn main() -> caustics::Result<()> {
/// let mut scene = Scene::new();
/// let (lo, hi) = (Vec2::splat(-1.0), Vec2::splat(1.0));
/// scene.add_object(surfaces::rectangle(lo, hi, 1.0, Material::refractive(1.33)?)?);
/// let floor = scene.add_object(surfaces::rectangle(lo, hi, 0.0, Material::receiver())?);
/// scene.add_light(DirectionalLight::new(Vec3::NEG_Z, Vec3::splat(1000.0))?);
///
/// let traced = trace_beams(&scene, &TraceOptions::default().photons(10_000))?;
/// let map = PhotonMap::build_beams(traced)?;
/// let texture = bake_texture(&scene, floor, &map, &BakeOptions::default().resolution(32, 32))?;
///
/// let exact = fresnel_transmittance(1.0, 1.0, 1.0, 1.33) * 1000.0 / std::f32::consts::PI;
/// let centre = texture.texel(16, 16).x;
/// assert!((centre / exact - 1.0).abs() < 1e-4, "{centre} vs {exact}");
/// # Ok(()) }
/// ```
///
/// # Errors
/// As [`trace_photons`](super::trace_photons).
pub fn trace_beams(scene: &Scene, options: &TraceOptions) -> Result<BeamTrace> {
    trace_beams_impl(scene, options, None)
}

/// [`trace_beams`], reporting to `progress` (cells traced of the total) and stopping with
/// [`Error::Cancelled`](crate::Error::Cancelled) soon after [`Progress::cancel`].
///
/// # Errors
/// As [`trace_beams`], and [`Error::Cancelled`](crate::Error::Cancelled).
pub fn trace_beams_with_progress(
    scene: &Scene,
    options: &TraceOptions,
    progress: &Progress,
) -> Result<BeamTrace> {
    trace_beams_impl(scene, options, Some(progress))
}

fn trace_beams_impl(
    scene: &Scene,
    options: &TraceOptions,
    progress: Option<&Progress>,
) -> Result<BeamTrace> {
    let Some(grids) = super::light_grids(scene, options, progress)? else {
        return Ok(BeamTrace::default());
    };
    let mut out = BeamTrace::default();
    let mut layer = SceneLayer::default();
    let mut emitted = glam::DVec3::ZERO;
    for (run, single) in super::runs(scene, options, &grids) {
        if let Some(p) = progress {
            p.check()?;
        }
        for (grid, _) in run {
            let work = BeamWork {
                scene,
                options,
                grid,
                progress,
            };
            // A grid with structures of its own is a run of one: it is the one they serve.
            let bands = layer.with(scene, options, single, work)?;
            out.cells += grid.len();
            emitted += grid.photon_power().as_dvec3() * grid.len() as f64;
            for band in bands {
                out.beams.extend_from_slice(&band.beams);
                out.photons.extend_from_slice(&band.photons);
                out.rays += band.rays;
            }
        }
    }
    out.emitted_power = emitted.as_vec3();
    // Summed in f64, as for photons.
    let stored = out
        .beams
        .iter()
        .map(|b| b.power.as_dvec3())
        .sum::<glam::DVec3>()
        + out
            .photons
            .iter()
            .map(|p| p.power.as_dvec3())
            .sum::<glam::DVec3>();
    out.stored_power = stored.as_vec3();
    Ok(out)
}

/// One band's beams, photons and ray count, and scratch buffers.
#[derive(Default)]
struct Band {
    beams: Vec<Beam>,
    photons: Vec<Photon>,
    rays: usize,
    clip: Vec<glam::DVec2>,
    piece: Vec<glam::DVec2>,
    spare: Vec<glam::DVec2>,
    /// The refractive hits of every ray of the band, each ray's in a range.
    arena: Vec<Hit>,
}

/// Where [`Tracer::split_exactly`] probes a triangle for the elements its corners did not meet,
/// in barycentric coordinates: the edges' midpoints and thirds, the centroid.
const PROBES: [[f32; 3]; 10] = [
    [0.5, 0.5, 0.0],
    [0.0, 0.5, 0.5],
    [0.5, 0.0, 0.5],
    [1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0],
    [2.0 / 3.0, 1.0 / 3.0, 0.0],
    [1.0 / 3.0, 2.0 / 3.0, 0.0],
    [0.0, 2.0 / 3.0, 1.0 / 3.0],
    [0.0, 1.0 / 3.0, 2.0 / 3.0],
    [1.0 / 3.0, 0.0, 2.0 / 3.0],
    [2.0 / 3.0, 0.0, 1.0 / 3.0],
];

/// The largest part of a triangle, uncovered by the pieces of the elements found in it, that is
/// given to the pieces rather than subdivided for.
const SLIVER: f64 = 0.01;

/// The most corners of a piece of a triangle clipped by an element.
const MAX_PIECE: usize = 16;

/// Where one ray of a grid ended.
#[derive(Clone, Copy, Debug)]
struct End {
    /// The path: a hash of every element met, in order, and of how it ended. Equal paths have
    /// equal keys.
    key: u64,
    /// Landed on a receiver after at least one specular event.
    stored: bool,
    position: Vec3,
    direction: Vec3,
    power: Rgb,
    object: ObjectId,
    element: u32,
    /// The first element met, if it was refractive.
    first: Option<(ObjectId, u32)>,
    /// Its refractive hits: `arena[path.0..path.0 + path.1]` of its band.
    path: (u32, u32),
}

/// A corner of a cell or triangle: its grid coordinates and where its ray ended.
type Corner = (Vec2, End);

/// Tracing the beams of one grid.
struct BeamWork<'a> {
    scene: &'a Scene,
    options: &'a TraceOptions,
    grid: &'a EmissionGrid,
    progress: Option<&'a Progress>,
}

impl GridWork for BeamWork<'_> {
    type Output = Result<Vec<Band>>;

    fn run<I: Prepared>(self, structures: Structures<'_, I>) -> Self::Output {
        trace_grid(
            self.scene,
            structures,
            self.options,
            self.grid,
            self.progress,
        )
    }
}

struct Tracer<'a, I> {
    scene: &'a Scene,
    structures: Structures<'a, I>,
    options: &'a TraceOptions,
    grid: &'a EmissionGrid,
    space: RaySpace,
    inv: Vec3,
}

fn trace_grid<I: Prepared>(
    scene: &Scene,
    structures: Structures<'_, I>,
    options: &TraceOptions,
    grid: &EmissionGrid,
    progress: Option<&Progress>,
) -> Result<Vec<Band>> {
    let direction = grid.direction();
    let tracer = Tracer {
        scene,
        structures,
        options,
        grid,
        space: RaySpace::new(&Ray::new(grid.point(0.0, 0.0), direction)),
        inv: direction.recip(),
    };
    let (nu, nv) = grid.dims();
    (0..nv.div_ceil(BAND))
        .into_par_iter()
        .map(|b| {
            if let Some(p) = progress {
                p.check()?;
            }
            let rows = b * BAND..((b + 1) * BAND).min(nv);
            let mut band = Band::default();
            // The corner rays of the band's cells, row by row.
            let mut corners = Vec::with_capacity((nu + 1) * (rows.len() + 1));
            for j in rows.start..=rows.end {
                for i in 0..=nu {
                    corners.push(tracer.corner(i as f32, j as f32, &mut band.arena));
                }
            }
            band.rays += corners.len();
            for j in 0..rows.len() {
                for i in 0..nu {
                    let at = |di: usize, dj: usize| corners[(j + dj) * (nu + 1) + i + di];
                    tracer.cell([at(0, 0), at(1, 0), at(1, 1), at(0, 1)], &mut band);
                }
            }
            if let Some(p) = progress {
                p.advance((rows.len() * nu) as u64);
            }
            Ok(band)
        })
        .collect()
}

/// What a corner ray's path leaves behind: the hash of every element it meets, its refractive
/// hits, and its first hit if that was refractive.
struct Seen<'a> {
    key: u64,
    arena: &'a mut Vec<Hit>,
    first: Option<(ObjectId, u32)>,
}

impl Observer for Seen<'_> {
    fn hit(&mut self, hit: &Hit) {
        self.key = mix_into(
            self.key,
            (u64::from(hit.object.0) << 32) | u64::from(hit.element),
        );
    }

    fn refracted(&mut self, hit: &Hit) {
        // Every hit before a refracted one was refracted too (a receiver ends the path): the
        // first refracted hit is the path's first hit.
        if self.first.is_none() {
            self.first = Some((hit.object, hit.element));
        }
        self.arena.push(*hit);
    }
}

/// The key's last value for each way a path ends.
const ESCAPED: u64 = 1 << 62;
const DIRECT: u64 = 2 << 62;
const ENDED: u64 = 3 << 62;

impl<I: Prepared> Tracer<'_, I> {
    /// The ray from grid coordinates `(a, b)`, followed to its end, its hits kept in `arena`.
    fn corner(&self, a: f32, b: f32, arena: &mut Vec<Hit>) -> Corner {
        (Vec2::new(a, b), self.follow((a, b), arena))
    }

    /// Follows the grid's ray from grid coordinates `ab` through the one path loop, as
    /// [`trace_photons`](super::trace_photons) follows a photon, hashing the elements it meets.
    fn follow(&self, ab: (f32, f32), arena: &mut Vec<Hit>) -> End {
        let start = arena.len() as u32;
        let origin = self.grid.point(ab.0, ab.1);
        let first = FirstRay {
            space: self.space.moved_to(origin),
            inv: self.inv,
            grid_coordinates: ab,
        };
        let mut seen = Seen {
            key: 0,
            arena,
            first: None,
        };
        let ray = Ray::new(origin, self.grid.direction());
        let power = self.grid.photon_power();
        let fate = path::follow(
            self.scene,
            self.structures,
            self.options,
            ray,
            first,
            power,
            &mut seen,
        );
        let Seen { key, arena, first } = seen;
        let path = (start, arena.len() as u32 - start);
        let ended = |fate: u64| End {
            path,
            key: mix_into(key, fate),
            stored: false,
            position: Vec3::ZERO,
            direction: Vec3::ZERO,
            power: Vec3::ZERO,
            object: ObjectId(0),
            element: 0,
            first,
        };
        match fate {
            Fate::Stored(p) => End {
                key,
                stored: true,
                position: p.position,
                direction: p.direction,
                power: p.power,
                object: p.object,
                element: p.element,
                first,
                path,
            },
            Fate::Escaped => ended(ESCAPED),
            Fate::Direct => ended(DIRECT),
            Fate::TooDeep | Fate::Absorbed => ended(ENDED),
        }
    }

    /// One cell, its corners in order around it.
    fn cell(&self, c: [Corner; 4], band: &mut Band) {
        let e = c.map(|(_, e)| e);
        if same(&e) {
            if !e[0].stored {
                return;
            }
            let corners = e.map(|e| e.position);
            if convex(
                &corners,
                &self.scene.objects()[e[0].object.index()],
                e[0].element,
            ) {
                band.beams.push(beam(&e, corners, 1.0));
                return;
            }
        }
        // Cut along the diagonal that leaves more of the cell whole.
        let whole = |a: usize, b: usize, d: usize| usize::from(same(&[e[a], e[b], e[d]]));
        let (first, second) = if whole(0, 1, 2) + whole(0, 2, 3) >= whole(0, 1, 3) + whole(1, 2, 3)
        {
            ([c[0], c[1], c[2]], [c[0], c[2], c[3]])
        } else {
            ([c[0], c[1], c[3]], [c[1], c[2], c[3]])
        };
        self.triangle(first, 0, 0.5, band);
        self.triangle(second, 0, 0.5, band);
    }

    /// A triangle of `fraction` of a cell, subdivided `level` times so far.
    fn triangle(&self, t: [Corner; 3], level: u32, fraction: f32, band: &mut Band) {
        let e = t.map(|(_, e)| e);
        if same(&e) {
            if e[0].stored {
                let p = e.map(|e| e.position);
                band.beams
                    .push(beam(&e, [p[0], p[1], p[2], p[2]], fraction));
            }
            return;
        }
        if self.split_exactly(&t, fraction, band) {
            return;
        }
        if level < self.options.beam_subdivisions {
            let mut mid = |a: usize, b: usize| {
                band.rays += 1;
                self.corner_at((t[a].0 + t[b].0) * 0.5, &mut band.arena)
            };
            let (m01, m12, m20) = (mid(0, 1), mid(1, 2), mid(2, 0));
            let quarter = fraction * 0.25;
            for child in [
                [t[0], m01, m20],
                [m01, t[1], m12],
                [m20, m12, t[2]],
                [m01, m12, m20],
            ] {
                self.triangle(child, level + 1, quarter, band);
            }
            return;
        }
        band.rays += 1;
        let (_, end) = self.corner_at((t[0].0 + t[1].0 + t[2].0) / 3.0, &mut band.arena);
        if end.stored {
            band.photons.push(Photon {
                position: end.position,
                direction: end.direction,
                power: end.power * fraction,
                object: end.object,
                element: end.element,
            });
        }
    }

    /// Splits triangle `t` (of `fraction` of a cell), whose corners part ways at their first
    /// element, exactly: the triangle is clipped, on the emission plane, by the projection of
    /// each first element its rays meet; each piece's path is that of the rays that met its
    /// element (which must agree, with one more ray from the piece's centroid: an element in
    /// front shadowing part of the piece would change it), and its corners are carried along
    /// that path plane by plane,
    /// giving the piece's exact footprint for flat elements. Where the pieces leave part of the
    /// triangle to an element no corner met, the triangle is probed with a few more rays and
    /// clipped again. `false` (nothing added) where that does not apply: no ray meeting a
    /// refractive element, rays through one element taking different paths after it, a first
    /// element that is not convex, or pieces that still leave more than a sliver uncovered while
    /// every ray met an element.
    fn split_exactly(&self, t: &[Corner; 3], fraction: f32, band: &mut Band) -> bool {
        let mut rays = [t[0]; 3 + PROBES.len()];
        rays[..3].copy_from_slice(t);
        match self.pieces(t, &rays[..3], fraction, band) {
            Some(true) => return true,
            Some(false) => {}
            None => return false,
        }
        // The pieces leave part of the triangle to elements no corner met: probe it for them,
        // and try once more.
        for (ray, [a, b, c]) in rays[3..].iter_mut().zip(PROBES) {
            band.rays += 1;
            *ray = self.corner_at(t[0].0 * a + t[1].0 * b + t[2].0 * c, &mut band.arena);
        }
        self.pieces(t, &rays, fraction, band) == Some(true)
    }

    /// The beams of triangle `t` clipped by the projections of the first elements of `rays`
    /// (its corners, and perhaps probes): `Some(true)` with the beams added, `Some(false)`
    /// (nothing added) if the pieces leave part of the triangle uncovered while every ray met an
    /// element, `None` (nothing added) if the exact split does not apply.
    fn pieces(
        &self,
        t: &[Corner; 3],
        rays: &[Corner],
        fraction: f32,
        band: &mut Band,
    ) -> Option<bool> {
        let tri = [t[0].0.as_dvec2(), t[1].0.as_dvec2(), t[2].0.as_dvec2()];
        let tri_area = twice_area(&tri).abs();
        if !(tri_area > 0.0) {
            return None;
        }
        // Whether a ray met no refractive element: then the part the pieces leave is light that
        // misses them.
        let missed = rays.iter().any(|(_, e)| e.first.is_none());
        let mark = band.beams.len();
        let mut covered = 0.0;
        let mut any = false;
        for (i, (_, ray)) in rays.iter().enumerate() {
            let Some((object, element)) = ray.first else {
                continue;
            };
            if rays[..i].iter().any(|(_, e)| e.first == ray.first) {
                continue; // that element's piece is done
            }
            any = true;
            // Every ray through the element must take the same path after it.
            if rays[i + 1..]
                .iter()
                .any(|(_, e)| e.first == ray.first && e.key != ray.key)
            {
                band.beams.truncate(mark);
                return None;
            }
            let o = &self.scene.objects()[object.index()];
            band.clip.clear();
            band.clip
                .extend(o.element_vertices(element as usize).iter().map(|&v| {
                    self.grid
                        .grid_coordinates(o.positions()[v as usize])
                        .as_dvec2()
                }));
            if !clip_convex(&tri, &band.clip, &mut band.piece, &mut band.spare)
                || band.piece.len() > MAX_PIECE
            {
                band.beams.truncate(mark);
                return None;
            }
            let piece = &band.piece;
            let area = twice_area(piece).abs();
            if piece.len() < 3 || !(area > 0.0) {
                continue;
            }
            let centroid = piece.iter().copied().sum::<glam::DVec2>() / piece.len() as f64;
            let c = centroid.as_vec2();
            band.rays += 1;
            let (_, check) = self.corner(c.x, c.y, &mut band.arena);
            if check.first != ray.first || check.key != ray.key {
                band.beams.truncate(mark);
                return None;
            }
            let piece = &band.piece;
            covered += area;
            if !ray.stored {
                continue;
            }
            let path = &band.arena[ray.path.0 as usize..(ray.path.0 + ray.path.1) as usize];
            // The footprint must lie on the receiver's element: a piece wider than the rays
            // through it could hang over the element's edge.
            let receiver = &self.scene.objects()[ray.object.index()];
            let axis = receiver.elements()[ray.element as usize].dominant_axis();
            let outline = receiver.projected_corners(ray.element as usize);
            let mut landed = [Vec3::ZERO; MAX_PIECE];
            for (l, q) in landed.iter_mut().zip(piece.iter()) {
                match self.carry(*q, path, ray.object, ray.element) {
                    Some(p) if on_or_in(project(p, axis), outline) => *l = p,
                    _ => {
                        band.beams.truncate(mark);
                        return None;
                    }
                }
            }
            // The piece's flux, fanned into quadrilaterals (convex, as the piece) by their share
            // of its area on the emission plane: the map is affine, so the shares are the same
            // on the receiver.
            let power = ray.power * (fraction * (area / tri_area) as f32);
            let n = piece.len();
            // Interpolated normals bend the map: a quadrilateral could fold, a triangle cannot.
            let step = if self.options.normals == super::Normals::Flat {
                2
            } else {
                1
            };
            let mut k = 1;
            while k + 1 < n {
                let j = (k + step).min(n - 1);
                let share = twice_area(&[piece[0], piece[k], piece[k + 1], piece[j]]).abs() / area;
                band.beams.push(Beam {
                    object: ray.object,
                    element: ray.element,
                    corners: [landed[0], landed[k], landed[k + 1], landed[j]],
                    power: power * share as f32,
                    direction: ray.direction,
                });
                k += step;
            }
        }
        // Pieces that overlap mean elements that overlap as the light sees them: one shadows
        // another, which the clipping does not know.
        if !any || covered > tri_area * (1.0 + 1e-9) {
            band.beams.truncate(mark);
            return None;
        }
        if missed {
            return Some(true);
        }
        if covered < tri_area * (1.0 - SLIVER) {
            band.beams.truncate(mark);
            return Some(false);
        }
        // A sliver of an element no ray met (a corner of a neighbour) may be left: its flux goes
        // to the pieces, in proportion.
        if covered < tri_area {
            let scale = (tri_area / covered) as f32;
            for beam in &mut band.beams[mark..] {
                beam.power *= scale;
            }
        }
        Some(true)
    }

    /// The ray from grid coordinates `q` carried along `path` (the refractive hits of a ray
    /// near it) plane by plane, onto the plane of the receiver's `element`: where it lands, or
    /// `None` if a plane is parallel to it.
    fn carry(&self, q: glam::DVec2, path: &[Hit], object: ObjectId, element: u32) -> Option<Vec3> {
        let mut origin = self.grid.point(q.x as f32, q.y as f32);
        let mut direction = self.grid.direction();
        let mut power = Vec3::ONE;
        let plane_hit = |origin: Vec3, direction: Vec3, object: ObjectId, element: u32| {
            let e = &self.scene.objects()[object.index()].elements()[element as usize];
            let n = e.normal();
            let denominator = n.dot(direction);
            let t = -(n.dot(origin) + e.offset()) / denominator;
            (t.is_finite()).then(|| (t, origin + direction * t))
        };
        for hit in path {
            let (t, position) = plane_hit(origin, direction, hit.object, hit.element)?;
            let o = &self.scene.objects()[hit.object.index()];
            let Material::Refractive(medium) = o.material() else {
                return None;
            };
            let at = Hit {
                t,
                position,
                object: hit.object,
                element: hit.element,
            };
            direction = interface(o, at, direction, medium, self.options, &mut power);
            origin = position;
        }
        let (_, landed) = plane_hit(origin, direction, object, element)?;
        let e = &self.scene.objects()[object.index()].elements()[element as usize];
        Some(on_axis_plane(landed, e))
    }

    fn corner_at(&self, at: Vec2, arena: &mut Vec<Hit>) -> Corner {
        self.corner(at.x, at.y, arena)
    }
}

/// `true` if `p` is inside the convex or concave `polygon` or within rounding of its outline.
fn on_or_in(p: Vec2, polygon: &[Vec2]) -> bool {
    crate::scene::point_in_polygon(p, polygon) || near_outline(p, polygon)
}

/// `true` if every ray took the same path.
fn same(ends: &[End]) -> bool {
    ends.iter()
        .all(|e| e.key == ends[0].key && e.stored == ends[0].stored)
}

/// `true` if the quadrilateral `corners` on element `element` of `object` is convex and turns
/// one way (a fold, where the beam crosses a caustic, is not), seen along the element's dominant
/// axis.
fn convex(corners: &[Vec3; 4], object: &crate::scene::Object, element: u32) -> bool {
    let axis = object.elements()[element as usize].dominant_axis();
    turns_one_way(&corners.map(|c| project(c, axis)))
}

/// The beam of rays `e` (which took one path) over `corners`, carrying `fraction` of a cell.
fn beam<const N: usize>(e: &[End; N], corners: [Vec3; 4], fraction: f32) -> Beam {
    let n = N as f32;
    let power = e.iter().map(|e| e.power).sum::<Vec3>() * (fraction / n);
    let direction = e
        .iter()
        .map(|e| e.direction)
        .sum::<Vec3>()
        .normalize_or(e[0].direction);
    Beam {
        object: e[0].object,
        element: e[0].element,
        corners,
        power,
        direction,
    }
}

/// Checks a beam given by hand: what [`PhotonMap::with_beams`](crate::photon_map::PhotonMap)
/// accepts.
pub(crate) fn invalid_reason(beam: &Beam) -> Option<&'static str> {
    if !beam.corners.iter().all(|c| c.is_finite()) {
        return Some("a corner is not finite");
    }
    if !(beam.power.is_finite() && beam.power.min_element() >= 0.0) {
        return Some("its power is not finite and non-negative");
    }
    if !(beam.direction.is_finite() && beam.direction != Vec3::ZERO) {
        return Some("its direction is not finite and non-zero");
    }
    if !convex_polygon(&beam.corners) {
        return Some("its corners do not go around a convex polygon");
    }
    None
}
