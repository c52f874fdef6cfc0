//! The exact split of a triangle of a cell whose corners part ways at their first element: the
//! triangle clipped, on the emission plane, by the projections of the first elements its rays
//! meet, each piece carried along its element's path onto its exact footprint.

use glam::{DVec2, Vec2, Vec3};

use super::tracer::{Corner, End, Tracer};
use super::{Band, Beam};
use crate::geometry::{clip_convex, convex_polygon, near_outline, twice_area};
use crate::scene::{ObjectId, point_in_polygon, project};
use crate::trace::query::Accelerator;
use crate::trace::{Hit, Normals};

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

impl<I: Accelerator> Tracer<'_, I> {
    /// Splits triangle `t` (of `fraction` of a cell), whose corners part ways at their first
    /// element, exactly: the triangle is clipped, on the emission plane, by the projection of
    /// each first element its rays meet; each piece's path is that of the rays that met its
    /// element (which must agree, with one more ray from the piece's centroid: an element in
    /// front shadowing part of the piece would change it), and its corners are carried along
    /// that path plane by plane, giving the piece's exact footprint for flat elements. Where the
    /// pieces leave part of the triangle to an element no corner met, the triangle is probed
    /// with a few more rays (and one in each element of `passed`, which corners that agree pass
    /// between) and clipped again. `false` (nothing added) where that does not apply: no ray meeting a
    /// refractive element, rays through one element taking different paths after it, a first
    /// element that is not convex, or pieces that still leave more than a sliver uncovered while
    /// every ray met an element.
    pub(super) fn split_exactly(
        &self,
        t: &[Corner; 3],
        fraction: f32,
        passed: &[(DVec2, ElementId)],
        band: &mut Band,
    ) -> bool {
        self.split_at(t, 0, fraction, passed, band)
    }

    /// [`Tracer::split_exactly`] for a triangle of a beam from an element ([`Normals::Flat`]),
    /// whose rays all meet that element and part ways at a later one (the far side of a glass
    /// ball, the facets of a second interface): the triangle is clipped by the projection of
    /// each element its rays meet there, carried back along their common path onto the grid's
    /// plane (exact for flat elements, whose beams stay parallel). `false` (nothing added) where
    /// that does not apply, as for [`Tracer::split_exactly`], and where some ray's path ends
    /// before the elements the others meet.
    pub(super) fn split_later(&self, t: &[Corner; 3], fraction: f32, band: &mut Band) -> bool {
        if self.options.normals != Normals::Flat {
            return false;
        }
        // The first refractive hit at which the corners' paths differ.
        let hits =
            |e: &super::tracer::End| &band.arena[e.path.0 as usize..(e.path.0 + e.path.1) as usize];
        let (a, b, c) = (hits(&t[0].1), hits(&t[1].1), hits(&t[2].1));
        let same_hit = |x: &Hit, y: &Hit| x.object == y.object && x.element == y.element;
        let depth = (0..a.len().min(b.len()).min(c.len()))
            .find(|&k| !(same_hit(&a[k], &b[k]) && same_hit(&a[k], &c[k])))
            .unwrap_or(a.len().min(b.len()).min(c.len()));
        if depth == 0 {
            return false;
        }
        self.split_at(t, depth, fraction, &[], band)
    }

    /// The exact split of `t` at the `depth`-th refractive element of its rays' paths (counted
    /// from 0), probing for elements no corner met if need be: among them the elements `passed`
    /// (corners that agree but pass them between, beams from cells), a point in each.
    fn split_at(
        &self,
        t: &[Corner; 3],
        depth: usize,
        fraction: f32,
        passed: &[(DVec2, ElementId)],
        band: &mut Band,
    ) -> bool {
        let mut rays = Vec::with_capacity(3 + PROBES.len() + passed.len());
        rays.extend_from_slice(t);
        let known: Vec<ElementId> = passed.iter().map(|&(_, id)| id).collect();
        match self.pieces(t, &rays, depth, fraction, &known, band) {
            Some(true) => return true,
            Some(false) => {}
            None if passed.is_empty() => return false,
            None => {}
        }
        // The pieces leave part of the triangle to elements no corner met: probe it for them,
        // and try once more.
        let probes = PROBES
            .iter()
            .map(|&[a, b, c]| t[0].0 * a + t[1].0 * b + t[2].0 * c);
        for at in probes.chain(passed.iter().map(|(p, _)| p.as_vec2())) {
            band.rays += 1;
            rays.push(self.corner_in(at, band));
        }
        self.pieces(t, &rays, depth, fraction, &known, band) == Some(true)
    }

    /// The beams of triangle `t` clipped by the projections of the elements `rays` (its
    /// corners, and perhaps probes) meet at refractive hit `depth` of their paths (0: the first
    /// elements; later ones carried back along the path all the rays share before it):
    /// `Some(true)` with the beams added, `Some(false)` (nothing added) if the pieces leave part
    /// of the triangle uncovered while every ray met an element (and some element `known` to lie
    /// in the triangle was not met), `None` (nothing added) if the exact split does not apply.
    fn pieces(
        &self,
        t: &[Corner; 3],
        rays: &[Corner],
        depth: usize,
        fraction: f32,
        known: &[ElementId],
        band: &mut Band,
    ) -> Option<bool> {
        let tri = self.on_plane(t, band);
        let tri_area = twice_area(&tri).abs();
        if !(tri_area > 0.0) {
            return None;
        }
        let (elements, prefix) = self.shared_prefix(rays, depth, band)?;
        // Carried back onto the grid's plane along the shared path: the directions after each
        // of its hits, which the whole beam shares.
        let back = if depth == 0 {
            Vec::new()
        } else {
            self.directions(t[0].0.as_dvec2(), &prefix)?
        };
        let path = Shared {
            depth,
            prefix: &prefix,
            back: &back,
        };
        // Whether a ray met no refractive element: then the part the pieces leave is light that
        // misses them.
        let missed = elements.iter().any(Option::is_none);
        let mark = band.beams.len();
        // The pieces' fates, added to the band's once the split stands.
        let mut fates = Tally::default();
        let mut covered = 0.0;
        let mut any = false;
        for (i, (_, ray)) in rays.iter().enumerate() {
            let Some(at) = elements[i] else {
                continue;
            };
            if elements[..i].contains(&elements[i]) {
                continue; // that element's piece is done
            }
            any = true;
            // Every ray through the element must take the same path after it.
            let parted = rays[i + 1..]
                .iter()
                .zip(&elements[i + 1..])
                .any(|((_, e), m)| *m == elements[i] && e.key != ray.key);
            let Some(area) = (!parted)
                .then(|| self.element_piece(ray, at, &path, &tri, band))
                .flatten()
            else {
                band.beams.truncate(mark);
                return None;
            };
            if area == 0.0 {
                continue;
            }
            covered += area;
            let share = fraction * (area / tri_area) as f32;
            fates.add(ray, share);
            if ray.stored && !self.land(ray, area, share, band) {
                band.beams.truncate(mark);
                return None;
            }
        }
        // Pieces that overlap mean elements that overlap as the light sees them: one shadows
        // another, which the clipping does not know.
        if !any || covered > tri_area * (1.0 + 1e-9) {
            band.beams.truncate(mark);
            return None;
        }
        // What the pieces leave may hold elements no ray met (the far triangle of a quad the
        // cell lies over, an outline that bends between the rays): probed for, and where that
        // leaves more than a sliver, subdivided for rather than given up as missed.
        // Unless every element known to lie in the triangle was met: then nothing else is
        // there, and the rest is missed light.
        let complete = !known.is_empty() && known.iter().all(|id| elements.contains(&Some(*id)));
        if missed && !complete && covered < tri_area * (1.0 - SLIVER) {
            band.beams.truncate(mark);
            return Some(false);
        }
        if missed {
            // The rest is the light of the rays that met no refractive element.
            if let Some((_, ray)) = rays
                .iter()
                .zip(&elements)
                .find_map(|(r, e)| e.is_none().then_some(r))
            {
                fates.add(ray, fraction * (1.0 - covered / tri_area) as f32);
            }
            fates.into(band, 1.0);
            return Some(true);
        }
        settle(band, mark, fates, (covered, tri_area))
    }

    /// The triangle `t` on the grid's plane, whose pieces a split clips: a cell's corners on
    /// the grid's border were traced from just inside it, so its pieces are clipped from the
    /// whole cell ([`super::cells::on_border`]).
    fn on_plane(&self, t: &[Corner; 3], band: &Band) -> [glam::DVec2; 3] {
        if band.seed.is_none() {
            t.map(|(q, _)| super::cells::on_border(q, self.grid.dims()))
        } else {
            t.map(|(q, _)| q.as_dvec2())
        }
    }

    /// The element each of `rays` meets at refractive hit `depth` of its path (`None` where it
    /// meets none there), and the path they all share before it; `None` if a path parts from
    /// the others before `depth` or ends before it (light the pieces would not cover).
    fn shared_prefix(
        &self,
        rays: &[Corner],
        depth: usize,
        band: &Band,
    ) -> Option<(Vec<Option<ElementId>>, Vec<Hit>)> {
        let arena = &band.arena;
        let elements: Vec<Option<(ObjectId, u32)>> = rays
            .iter()
            .map(|(_, e)| element_at(e, depth, arena))
            .collect();
        if depth == 0 {
            return Some((elements, Vec::new()));
        }
        let p = rays[0].1.path;
        let prefix = arena[p.0 as usize..p.0 as usize + depth.min(p.1 as usize)].to_vec();
        let shared = rays.iter().all(|(_, e)| {
            e.path.1 as usize >= depth
                && arena[e.path.0 as usize..e.path.0 as usize + depth]
                    .iter()
                    .zip(&prefix)
                    .all(|(x, y)| x.object == y.object && x.element == y.element)
        });
        (shared && elements.iter().all(Option::is_some)).then_some((elements, prefix))
    }

    /// The piece of triangle `tri` (on the grid's plane) that element `at`, carried back along
    /// the shared `path`, covers, left in `band.piece`, and checked by a ray from its centroid
    /// that takes `ray`'s path: its twice area, 0 for no piece, `None` where the split does not
    /// apply (the element has no polygon on the grid's plane, or the centroid's ray goes
    /// elsewhere).
    fn element_piece(
        &self,
        ray: &End,
        (object, element): (ObjectId, u32),
        path: &Shared<'_>,
        tri: &[glam::DVec2; 3],
        band: &mut Band,
    ) -> Option<f64> {
        let o = &self.scene.objects()[object.index()];
        band.clip.clear();
        band.clip
            .extend(o.element_vertices(element as usize).iter().map(|&v| {
                let p = self.carried_back(o.positions()[v as usize], path.prefix, path.back);
                self.grid.grid_coordinates(p).as_dvec2()
            }));
        // An element reaching behind a point light has no polygon on the grid's plane.
        if !band.clip.iter().all(|c| c.is_finite())
            || !clip_convex(tri, &band.clip, &mut band.piece, &mut band.spare)
            || band.piece.len() > MAX_PIECE
        {
            return None;
        }
        let piece = &band.piece;
        let area = twice_area(piece).abs();
        if piece.len() < 3 || !(area > 0.0) {
            return Some(0.0);
        }
        let centroid = piece.iter().copied().sum::<glam::DVec2>() / piece.len() as f64;
        let c = centroid.as_vec2();
        band.rays += 1;
        let (_, check) = self.corner_in(c, band);
        let checked = element_at(&check, path.depth, &band.arena);
        (checked == Some((object, element)) && check.key == ray.key).then_some(area)
    }

    /// The beams of the piece in `band.piece` (of twice the area `area`, carrying `share` of a
    /// cell) whose light takes stored `ray`'s path: the piece carried onto the receiver, fanned
    /// into quadrilaterals (convex, as the piece) by their share of its area on the emission
    /// plane (the map is affine, so the shares are the same on the receiver). `false` (some
    /// beams perhaps pushed) where the footprint hangs over the receiver's element or folds.
    fn land(&self, ray: &End, area: f64, share: f32, band: &mut Band) -> bool {
        let piece = &band.piece;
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
                _ => return false,
            }
        }
        let power = ray.power * share * band.factor;
        let n = piece.len();
        // Interpolated normals bend the map: a quadrilateral could fold, a triangle cannot.
        let step = if self.options.normals == Normals::Flat {
            2
        } else {
            1
        };
        let mut k = 1;
        while k + 1 < n {
            let j = (k + step).min(n - 1);
            let part = twice_area(&[piece[0], piece[k], piece[k + 1], piece[j]]).abs() / area;
            let corners = [landed[0], landed[k], landed[k + 1], landed[j]];
            // A footprint folded by the path (or a sliver turned by rounding) is no beam.
            if !convex_polygon(&corners) {
                return false;
            }
            band.beams.push(Beam {
                object: ray.object,
                element: ray.element,
                corners,
                power: power * part as f32,
                direction: ray.direction,
                spread: ray.spread,
            });
            k += step;
        }
        true
    }
}

/// `true` if `p` is inside the convex or concave `polygon` or within rounding of its outline.
fn on_or_in(p: Vec2, polygon: &[Vec2]) -> bool {
    point_in_polygon(p, polygon) || near_outline(p, polygon)
}

/// The fates of the pieces of one exact split, kept apart from the band's until the split
/// stands (a split that does not apply leaves nothing).
#[derive(Default)]
struct Tally {
    pieces: Vec<(super::tracer::End, f32)>,
}

impl Tally {
    /// A piece of `fraction` of a cell whose light took `ray`'s path.
    fn add(&mut self, ray: &super::tracer::End, fraction: f32) {
        self.pieces.push((*ray, fraction));
    }

    /// Accounts for every piece in `band`, each scaled by `scale` (the share of a sliver no ray
    /// met, spread over the pieces as their beams' power is).
    fn into(self, band: &mut Band, scale: f32) {
        for (ray, fraction) in self.pieces {
            band.account(&[ray], fraction * scale);
        }
    }
}

/// An element of the scene: its object and its index there.
type ElementId = (ObjectId, u32);

/// The path the rays of a split share before the element they are split at: its depth, its
/// hits, and the directions after each.
struct Shared<'a> {
    depth: usize,
    prefix: &'a [Hit],
    back: &'a [Vec3],
}

/// The element `e` meets at refractive hit `depth` of its path (its first hit at depth 0, if
/// refractive), its hits in `arena`.
fn element_at(e: &End, depth: usize, arena: &[Hit]) -> Option<(ObjectId, u32)> {
    if depth == 0 {
        return e.first;
    }
    (e.path.1 as usize > depth).then(|| {
        let h = &arena[e.path.0 as usize + depth];
        (h.object, h.element)
    })
}

/// The end of an exact split whose pieces, from `band.beams[mark..]` on, cover `covered` of
/// the triangle's `tri_area` (twice areas; every ray met an element): `Some(false)` (the pieces taken back) if they leave
/// more than a sliver uncovered, else `Some(true)`, the sliver's flux (a corner of a neighbour
/// no ray met) going to the pieces in proportion, and the pieces' fates into the band's.
fn settle(
    band: &mut Band,
    mark: usize,
    fates: Tally,
    (covered, tri_area): (f64, f64),
) -> Option<bool> {
    if covered < tri_area * (1.0 - SLIVER) {
        band.beams.truncate(mark);
        return Some(false);
    }
    let scale = if covered < tri_area {
        let scale = (tri_area / covered) as f32;
        for beam in &mut band.beams[mark..] {
            beam.power *= scale;
        }
        scale
    } else {
        1.0
    };
    fates.into(band, scale);
    Some(true)
}
