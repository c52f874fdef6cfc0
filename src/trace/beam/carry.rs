//! Rays carried along a known path plane by plane, with no search: each hit of the path is
//! met on its element's plane and redirected there as the path loop redirects it
//! (`interface::redirect`: Snell, the branch of a partial reflection the pass takes, the media).
//! The exact split (`split.rs`) carries its pieces' rays so, and a sun disc's image
//! (`disc.rs`) its rim directions.

use glam::Vec3;

use super::tracer::Tracer;
use crate::scene::ObjectId;
use crate::trace::Hit;
use crate::trace::interface::{Meeting, redirect};
use crate::trace::medium::Media;
use crate::trace::path::on_axis_plane;
use crate::trace::query::Accelerator;

impl<I: Accelerator> Tracer<'_, I> {
    /// The directions of travel after each hit of `path` of the ray from grid coordinates `q`,
    /// as [`Tracer::carry`] finds them; `None` if a plane is parallel to it.
    pub(super) fn directions(&self, q: glam::DVec2, path: &[Hit]) -> Option<Vec<Vec3>> {
        let mut out = Vec::with_capacity(path.len());
        let start = self.grid.ray_at(q.x as f32, q.y as f32);
        self.follow_planes(start, path, |d| out.push(d))?;
        Some(out)
    }

    /// `p` carried back along `path` (whose directions of travel after each hit are `back`):
    /// from the plane of each hit to the one before, against the direction the beam travelled
    /// between them, ending on the first hit's plane; `p` itself for an empty path. A point of
    /// the grid's rays seen from there is where its ray starts.
    pub(super) fn carried_back(&self, p: Vec3, path: &[Hit], back: &[Vec3]) -> Vec3 {
        let mut x = p;
        for (hit, d) in path.iter().zip(back).rev() {
            let e = &self.scene.objects()[hit.object.index()].elements()[hit.element as usize];
            let n = e.normal();
            let s = (n.dot(x) + e.offset()) / n.dot(*d);
            x -= *d * s;
        }
        x
    }

    /// The ray from grid coordinates `q` carried along `path` (the refractive hits of a ray
    /// near it) plane by plane, onto the plane of the receiver's `element`: where it lands, or
    /// `None` if a plane is parallel to it. Its direction is the path loop's at each plane (the
    /// media it is inside kept as the loop keeps them); its power is the ray's near it, not
    /// computed here.
    pub(super) fn carry(
        &self,
        q: glam::DVec2,
        path: &[Hit],
        object: ObjectId,
        element: u32,
    ) -> Option<Vec3> {
        let start = self.grid.ray_at(q.x as f32, q.y as f32);
        let landed = self.land_along(start, path, object, element)?;
        let e = &self.scene.objects()[object.index()].elements()[element as usize];
        Some(on_axis_plane(landed, e))
    }

    /// The ray `start` (its origin and direction) carried along `path` plane by plane onto the
    /// plane of the receiver's `element`, as [`Tracer::follow_planes`] carries it: where it
    /// meets that plane, or `None` if a plane is parallel to it.
    pub(super) fn land_along(
        &self,
        start: (Vec3, Vec3),
        path: &[Hit],
        object: ObjectId,
        element: u32,
    ) -> Option<Vec3> {
        let (origin, direction) = self.follow_planes(start, path, |_| {})?;
        let e = &self.scene.objects()[object.index()].elements()[element as usize];
        Some(e.plane_crossing(origin, direction)?.1)
    }

    /// The ray `start` (its origin and direction) redirected at the plane of each hit of
    /// `path` in turn, as the path loop redirects it (the media it is inside kept as the loop
    /// keeps them), each new direction handed to `each`: where it leaves the last plane and its
    /// direction then, or `None` if a plane is parallel to it.
    fn follow_planes(
        &self,
        (mut origin, mut direction): (Vec3, Vec3),
        path: &[Hit],
        mut each: impl FnMut(Vec3),
    ) -> Option<(Vec3, Vec3)> {
        let mut media = Media::air();
        let mut partial = 0;
        for hit in path {
            let o = &self.scene.objects()[hit.object.index()];
            let (t, position) =
                o.elements()[hit.element as usize].plane_crossing(origin, direction)?;
            let at = Hit {
                t,
                position,
                object: hit.object,
                element: hit.element,
            };
            let meeting = Meeting {
                object: o,
                hit: at,
                incident: direction,
                wavelength: self.grid.wavelength(),
                options: self.options,
                media: &media,
            };
            (direction, media) = redirect(&meeting, self.code, &mut partial)?;
            each(direction);
            origin = position;
        }
        Some((origin, direction))
    }
}
