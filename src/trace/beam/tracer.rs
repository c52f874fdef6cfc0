//! The beam tracer: a grid's corner rays followed through the path loop and hashed by the
//! elements they meet, each cell made a beam where its corners agree, cut into triangles and
//! subdivided where they do not, and the photons left at the subdivision limit.

use glam::{DVec2, Vec2, Vec3};

use super::share::Share;
use super::visibility::Occluders;
use super::{Band, Beam};
use crate::Rgb;
use crate::geometry::{mix_into, turns_one_way};
use crate::scene::{Object, ObjectId, Scene, project};
use crate::trace::emission::EmissionGrid;
use crate::trace::first;
use crate::trace::interface::Losses;
use crate::trace::layer::Seed;
use crate::trace::path::{self, Fate, Observer, Path, Split, Structures};
use crate::trace::query::Accelerator;
use crate::trace::stats::Ended;
use crate::trace::{Hit, Normals, Photon, RaySpace, TraceOptions};

/// Where one ray of a grid ended.
#[derive(Clone, Copy, Debug)]
pub(super) struct End {
    /// The path: a hash of every element met, in order, and of how it ended. Equal paths have
    /// equal keys.
    pub(super) key: u64,
    /// Landed on a receiver after at least one specular event.
    pub(super) stored: bool,
    pub(super) position: Vec3,
    pub(super) direction: Vec3,
    pub(super) power: Rgb,
    pub(super) object: ObjectId,
    pub(super) element: u32,
    /// The first element met, if it was refractive.
    pub(super) first: Option<(ObjectId, u32)>,
    /// Its refractive hits: `arena[path.0..path.0 + path.1]` of its band.
    pub(super) path: (u32, u32),
    /// How it ended (`power` is the power it ended with, whatever the fate), and what it lost
    /// on its way: its share of the trace's accounting ([`Band::account`]).
    pub(super) ended: Ended,
    pub(super) losses: Losses,
    /// The image of the grid's sun disc about where it landed ([`Tracer::disc_spread`]);
    /// zero for a grid of one direction.
    pub(super) spread: [Vec3; 2],
    /// The partial (Fresnel) reflections it met.
    pub(super) partial: u32,
}

/// A corner of a cell or triangle: its grid coordinates and where its ray ended.
pub(super) type Corner = (Vec2, End);

/// The beam tracer of one grid: the scene, the structures that find its rays' hits, and the
/// grid's ray space.
pub(super) struct Tracer<'a, I> {
    pub(super) scene: &'a Scene,
    pub(super) structures: Structures<'a, I>,
    pub(super) options: &'a TraceOptions,
    /// [`BeamOptions::subdivisions`].
    pub(super) subdivisions: u32,
    pub(super) grid: &'a EmissionGrid,
    /// A parallel grid's ray space and reciprocal direction, computed once.
    pub(super) parallel: Option<(RaySpace, Vec3)>,
    /// The pass's code: the partial reflections at which its paths take the reflected part
    /// ([`Split::Code`]).
    pub(super) code: u32,
    /// The most partial reflections any ray of the pass met.
    pub(super) partial: &'a std::sync::atomic::AtomicU32,
    /// The fraction of a cell down to which a beam started from an element is cut where its
    /// rays part ways: what a cell's triangles are cut to, [`BeamOptions::subdivisions`]
    /// times.
    pub(super) finest: f32,
    /// What the pass is worth to the progress, reported cell by cell (piece by piece).
    pub(super) share: Share<'a>,
    /// The elements as the grid sees them, for beams from cells: where a cell's rays agree,
    /// whether an element lies between them.
    pub(super) occluders: Option<&'a Occluders>,
}

/// How far an edge's middle ray of a beam from an element may land from the middle of its
/// corners' landing points, as a fraction of the footprint's longest side, before the beam is
/// cut for the smooth surface's warp ([`Normals::Interpolated`]): the irradiance of a beam is
/// uniform over its footprint, so a bent map would spread it unevenly where the beam spreads it
/// evenly.
pub(super) const WARP: f32 = 0.005;

/// How far an edge's middle ray's power may lie from the mean of its corners', as a fraction of
/// the strongest corner's, before a smooth surface's beam is cut: the Fresnel transmittance and
/// reflectance vary along a curved surface faster than linearly (near grazing, where the
/// interpolated normal tilts towards the rays), and a beam carries its corners' mean.
pub(super) const POWER_WARP: f32 = 0.01;

/// Cells of a row past which a grid is traced row by row, each row cut in pieces of this many
/// cells: a long strip of cells is shared between threads too, and its pieces follow one
/// another in emission order.
pub(super) const WIDE: usize = 4096;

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

    fn specular(&mut self, hit: &Hit) {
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
const ELSEWHERE: u64 = (3 << 62) | 1;

impl<I: Accelerator> Tracer<'_, I> {
    /// An empty band of the tracer's pass, for its pieces' accounting ([`Band::account`]).
    pub(super) fn band(&self) -> Band {
        Band {
            ray_power: self.grid.corner_power(),
            reflection: self.code != 0,
            ..Band::default()
        }
    }

    /// The ray from grid coordinates `(a, b)`, followed to its end, its hits kept in `arena`.
    pub(super) fn corner(&self, a: f32, b: f32, arena: &mut Vec<Hit>) -> Corner {
        (Vec2::new(a, b), self.follow((a, b), None, arena))
    }

    /// The ray from grid coordinates `at` for the band's current beam: aimed at its element
    /// where it started from one.
    /// The band keeps the most partial reflections its current piece's rays met
    /// ([`Band::partial`]).
    pub(super) fn corner_in(&self, at: Vec2, band: &mut Band) -> Corner {
        let end = self.follow((at.x, at.y), band.seed, &mut band.arena);
        band.partial = band.partial.max(end.partial);
        (at, end)
    }

    /// Follows the grid's ray from grid coordinates `ab` through the one path loop, as
    /// [`trace_photons`](crate::trace::trace_photons) follows a photon, hashing the elements it
    /// meets; aimed at element `seed`, if given ([`FirstRay::seed`]).
    pub(super) fn follow(&self, ab: (f32, f32), seed: Option<Seed>, arena: &mut Vec<Hit>) -> End {
        let start = arena.len() as u32;
        let (ray, first) = first::emitted_ray(self.grid, ab, self.parallel, seed);
        let mut seen = Seen {
            key: 0,
            arena,
            first: None,
        };
        let path = Path::emitted(ray, self.grid.corner_power());
        let mut losses = Losses::default();
        let (fate, partial) = path::follow(
            self.scene,
            self.structures,
            self.options,
            path,
            first,
            &mut losses,
            &mut Split::Code(self.code),
            &mut seen,
        );
        self.partial
            .fetch_max(partial, std::sync::atomic::Ordering::Relaxed);
        let Seen { key, arena, first } = seen;
        let path = (start, arena.len() as u32 - start);
        let (ended, left) = Ended::of(&fate);
        let ended = |kind: u64| End {
            path,
            ended,
            losses,
            key: mix_into(key, kind),
            stored: false,
            position: Vec3::ZERO,
            direction: Vec3::ZERO,
            power: left,
            object: ObjectId(0),
            element: 0,
            first,
            spread: [Vec3::ZERO; 2],
            partial,
        };
        match fate {
            Fate::Stored(p) => End {
                spread: self.disc_spread(
                    &arena[start as usize..],
                    (p.object, p.element),
                    p.position,
                ),
                key,
                stored: true,
                position: p.position,
                direction: p.direction,
                power: p.power,
                object: p.object,
                element: p.element,
                first,
                path,
                ended: Ended::Stored,
                losses,
                partial,
            },
            Fate::Escaped(_) => ended(ESCAPED),
            Fate::Direct(_) => ended(DIRECT),
            Fate::TooDeep(_) | Fate::Absorbed | Fate::NoPath => ended(ENDED),
            Fate::Elsewhere => ended(ELSEWHERE),
        }
    }

    /// One cell, its corners in order around it.
    pub(super) fn cell(&self, c: [Corner; 4], band: &mut Band) {
        let e = c.map(|(_, e)| e);
        if same(&e) && !self.passes_between(&c.map(|(q, _)| q), e[0].first, &mut Vec::new()) {
            if !e[0].stored {
                band.account(&e, 1.0);
                return;
            }
            let corners = e.map(|e| e.position);
            if convex(
                &corners,
                &self.scene.objects()[e[0].object.index()],
                e[0].element,
            ) {
                band.beams.push(beam(&e, corners, 1.0, band.factor));
                band.account(&e, 1.0);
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

    /// A triangle of `fraction` of a cell, subdivided `level` times so far (a triangle of a
    /// beam started from an element: where its corners part ways, down to the size a cell's
    /// triangles are cut to). With [`Normals::Interpolated`] a beam from an element is also cut
    /// where the smooth surface's warp bends it: where an edge's middle ray lands further than
    /// [`WARP`] of the footprint's size from the middle of its corners' landing points, or
    /// carries a power further than [`POWER_WARP`] of the strongest corner's from their mean.
    pub(super) fn triangle(&self, t: [Corner; 3], level: u32, fraction: f32, band: &mut Band) {
        let e = t.map(|(_, e)| e);
        let seeded = band.seed.is_some();
        // Rays that agree may still pass an element between them (beams from cells); rays that
        // part ways are split knowing every element in front between them.
        let mut passed = Vec::new();
        let one_path = same(&e);
        let first = if one_path { e[0].first } else { None };
        let between = self.passes_between(&t.map(|(q, _)| q), first, &mut passed);
        let agree = one_path && !between;
        if agree {
            if !e[0].stored {
                band.account(&e, fraction);
                return;
            }
            let p = e.map(|e| e.position);
            if seeded && self.options.normals == Normals::Interpolated && level < self.subdivisions
            {
                let mids = self.middles(&t, band);
                let size = (p[1] - p[0])
                    .length()
                    .max((p[2] - p[1]).length())
                    .max((p[0] - p[2]).length());
                let strongest = e.iter().map(|e| e.power.max_element()).fold(0.0, f32::max);
                let bent = mids
                    .iter()
                    .zip([(0, 1), (1, 2), (2, 0)])
                    .any(|((_, m), (a, b))| {
                        !same(&[e[0], *m])
                            || m.position.distance((p[a] + p[b]) * 0.5) > WARP * size
                            || (m.power - (e[a].power + e[b].power) * 0.5)
                                .abs()
                                .max_element()
                                > POWER_WARP * strongest
                    });
                if bent {
                    self.quarters(&t, mids, level, fraction, band);
                    return;
                }
            }
            band.beams
                .push(beam(&e, [p[0], p[1], p[2], p[2]], fraction, band.factor));
            band.account(&e, fraction);
            return;
        }
        // A beam from an element is cut at its element's edges already: what parts its rays
        // is an element in front of it (subdivided for) or a later one (split there).
        let split = if seeded {
            self.split_later(&t, fraction, band)
        } else {
            self.split_exactly(&t, fraction, &passed, band)
        };
        if split {
            return;
        }
        let deeper = if seeded {
            fraction > self.finest
        } else {
            level < self.subdivisions
        };
        if deeper {
            let mids = self.middles(&t, band);
            self.quarters(&t, mids, level, fraction, band);
            return;
        }
        band.rays += 1;
        let (_, end) = self.corner_in((t[0].0 + t[1].0 + t[2].0) / 3.0, band);
        band.account(&[end], fraction);
        if end.stored {
            band.photons.push(Photon {
                position: end.position,
                direction: end.direction,
                power: end.power * fraction * band.factor,
                object: end.object,
                element: end.element,
            });
        }
    }

    /// The rays from the middles of `t`'s edges `01`, `12`, `20`.
    fn middles(&self, t: &[Corner; 3], band: &mut Band) -> [Corner; 3] {
        band.rays += 3;
        [(0, 1), (1, 2), (2, 0)].map(|(a, b)| self.corner_in((t[a].0 + t[b].0) * 0.5, band))
    }

    /// `t` split in four at the middles of its edges, each quarter traced as a triangle.
    fn quarters(
        &self,
        t: &[Corner; 3],
        [m01, m12, m20]: [Corner; 3],
        level: u32,
        fraction: f32,
        band: &mut Band,
    ) {
        let quarter = fraction * 0.25;
        for child in [
            [t[0], m01, m20],
            [m01, t[1], m12],
            [m20, m12, t[2]],
            [m01, m12, m20],
        ] {
            self.triangle(child, level + 1, quarter, band);
        }
    }
}

impl<I: Accelerator> Tracer<'_, I> {
    /// Whether rays around the convex polygon `at` (on the grid's plane), all meeting element
    /// `first` first, pass an element between them that lies in front of it (any specular
    /// element between them, where `first` is `None`: rays that met none, or that part ways):
    /// each such element, with a point inside it, is left in `points`. Always `false` for beams
    /// from the elements, which start from what the light sees of each.
    pub(super) fn passes_between(
        &self,
        at: &[Vec2],
        first: Option<(ObjectId, u32)>,
        points: &mut Vec<(DVec2, (ObjectId, u32))>,
    ) -> bool {
        let Some(occluders) = self.occluders else {
            return false;
        };
        let mut poly = [DVec2::ZERO; 4];
        let n = at.len().min(poly.len());
        for (p, q) in poly.iter_mut().zip(at) {
            *p = q.as_dvec2();
        }
        occluders.passed(&poly[..n], first, points);
        !points.is_empty()
    }
}

/// `true` if every ray took the same path.
pub(super) fn same(ends: &[End]) -> bool {
    ends.iter()
        .all(|e| e.key == ends[0].key && e.stored == ends[0].stored)
}

/// `true` if the quadrilateral `corners` on element `element` of `object` is convex and turns
/// one way (a fold, where the beam crosses a caustic, is not), seen along the element's dominant
/// axis.
fn convex(corners: &[Vec3; 4], object: &Object, element: u32) -> bool {
    let axis = object.elements()[element as usize].dominant_axis();
    turns_one_way(&corners.map(|c| project(c, axis)))
}

/// The beam of rays `e` (which took one path) over `corners`, carrying `fraction` of a cell
/// whose beams' factor is `factor` ([`EmissionGrid::cell_factor`]).
pub(super) fn beam<const N: usize>(
    e: &[End; N],
    corners: [Vec3; 4],
    fraction: f32,
    factor: Rgb,
) -> Beam {
    let n = N as f32;
    let power = e.iter().map(|e| e.power).sum::<Vec3>() * (fraction / n) * factor;
    let direction = e
        .iter()
        .map(|e| e.direction)
        .sum::<Vec3>()
        .normalize_or(e[0].direction);
    let spread = [0, 1].map(|k| e.iter().map(|e| e.spread[k]).sum::<Vec3>() / n);
    Beam {
        object: e[0].object,
        element: e[0].element,
        corners,
        power,
        direction,
        spread,
    }
}
