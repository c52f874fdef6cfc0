//! The one accelerator interface: a closest-hit query as a value ([`Query`]), the element test
//! fixed at compile time by a [`Kernel`], and the dispatch from the run-time choice of test to a
//! kernel written once ([`Query::dispatch`]).
//!
//! Every structure that finds hits (brute force, the BVH, the two-level grids, a light's first-hit
//! grid, the second-hit shortcut) takes a [`Query`] and is generic over the kernel, so each
//! (structure, test) pair is compiled as its own loop, and none of them chooses the test itself.
//!
//! Above `intersect.rs` (rays, element tests, kernels) and `packed.rs` (the running closest hit);
//! every structure is above this file.

use glam::Vec3;

use super::intersect::{ElementTest, Hit, Kernel, Paper, Ray, RaySpace, Watertight};
use super::packed::Closest;
use crate::scene::{ObjectId, Scene};

/// One closest-hit query: the ray, what is precomputed from it, and what to skip.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Query<'a> {
    /// The scene whose elements the structures index.
    pub(crate) scene: &'a Scene,
    /// The ray, with its range and the object it leaves.
    pub(crate) ray: &'a Ray,
    /// The ray's watertight projection ([`RaySpace::new`] of `ray`, or the same bits).
    pub(crate) space: RaySpace,
    /// The reciprocal of the ray's direction, for box tests.
    pub(crate) inv: Vec3,
    /// The element the ray leaves, `(object, element)`: never a hit.
    pub(crate) skip: Option<(u32, u32)>,
    /// Which element test decides hits.
    pub(crate) test: ElementTest,
}

impl<'a> Query<'a> {
    /// The query of `ray` in `scene`, skipping element `skip`, by `test`.
    #[inline]
    pub(crate) fn new(
        scene: &'a Scene,
        ray: &'a Ray,
        skip: Option<(ObjectId, u32)>,
        test: ElementTest,
    ) -> Self {
        let prepared = (RaySpace::new(ray), ray.direction.recip());
        Self::prepared(scene, ray, prepared, skip, test)
    }

    /// [`Query::new`] with the ray space and reciprocal direction given: computed once for many
    /// rays of one direction (a directional light's).
    #[inline]
    pub(crate) fn prepared(
        scene: &'a Scene,
        ray: &'a Ray,
        (space, inv): (RaySpace, Vec3),
        skip: Option<(ObjectId, u32)>,
        test: ElementTest,
    ) -> Self {
        Self {
            scene,
            ray,
            space,
            inv,
            skip: skip.map(|(o, e)| (o.0, e)),
            test,
        }
    }

    /// The running closest hit of this query, none yet.
    #[inline(always)]
    pub(crate) fn closest(&self) -> Closest<'a> {
        Closest::new(self.ray, self.scene)
    }

    /// `visit` run with the kernel of this query's test: the one place the run-time choice of
    /// test (and, for the watertight test, of the ray's largest axis) becomes a type.
    #[inline(always)]
    pub(crate) fn dispatch<V: Visit>(&self, visit: V) -> V::Output {
        match (self.test, self.space.kz()) {
            (ElementTest::Paper, _) => visit.visit::<Paper>(self),
            (ElementTest::Watertight, 0) => visit.visit::<Watertight<0>>(self),
            (ElementTest::Watertight, 1) => visit.visit::<Watertight<1>>(self),
            (ElementTest::Watertight, _) => visit.visit::<Watertight<2>>(self),
        }
    }
}

/// Work on a query with its kernel known ([`Query::dispatch`]).
pub(crate) trait Visit {
    /// What the work gives.
    type Output;
    /// The work, by kernel `K`.
    fn visit<K: Kernel>(self, query: &Query<'_>) -> Self::Output;
}

/// A structure over a scene's elements that finds the hits of a query.
pub(crate) trait Accelerator: Send + Sync {
    /// Offers `best` every hit of `query` nearer than (or as near as) its current one, by
    /// kernel `K`.
    fn offer<K: Kernel>(&self, query: &Query<'_>, best: &mut Closest<'_>);

    /// [`Accelerator::offer`] for a ray that the caller knows does not hit object `excluded`:
    /// the same hits; a structure may skip that object's part. Unless overridden, `offer`.
    #[inline(always)]
    fn offer_excluding<K: Kernel>(&self, query: &Query<'_>, excluded: u32, best: &mut Closest<'_>) {
        let _ = excluded;
        self.offer::<K>(query, best);
    }

    /// The nearest hit of `query`, or `None`.
    #[inline]
    fn closest(&self, query: &Query<'_>) -> Option<Hit>
    where
        Self: Sized,
    {
        query.dispatch(Nearest {
            structure: self,
            excluded: None,
        })
    }

    /// The nearest hit of `query`, whose ray the caller knows does not hit object `excluded`.
    #[inline]
    fn closest_excluding(&self, query: &Query<'_>, excluded: u32) -> Option<Hit>
    where
        Self: Sized,
    {
        query.dispatch(Nearest {
            structure: self,
            excluded: Some(excluded),
        })
    }
}

/// [`Accelerator::closest`]'s work: one function per (structure, kernel), each with its own
/// registers.
struct Nearest<'s, A> {
    structure: &'s A,
    excluded: Option<u32>,
}

impl<A: Accelerator> Visit for Nearest<'_, A> {
    type Output = Option<Hit>;

    #[inline(never)]
    fn visit<K: Kernel>(self, query: &Query<'_>) -> Option<Hit> {
        let mut best = query.closest();
        match self.excluded {
            None => self.structure.offer::<K>(query, &mut best),
            Some(object) => self
                .structure
                .offer_excluding::<K>(query, object, &mut best),
        }
        best.hit(query.ray)
    }
}

/// Finds the nearest hit of a ray in a scene: every accelerator of the crate, as its tests and
/// benchmarks call them.
#[cfg(any(test, feature = "internals"))]
pub trait Intersector: Send + Sync {
    /// The nearest hit of `ray` among all elements by element test `test`, ignoring element `skip`
    /// (the one the ray leaves), or `None`.
    fn closest_hit_with(
        &self,
        scene: &Scene,
        ray: &Ray,
        skip: Option<(ObjectId, u32)>,
        test: ElementTest,
    ) -> Option<Hit>;

    /// The nearest hit by the paper's element test.
    fn closest_hit(&self, scene: &Scene, ray: &Ray, skip: Option<(ObjectId, u32)>) -> Option<Hit> {
        self.closest_hit_with(scene, ray, skip, ElementTest::Paper)
    }
}

#[cfg(any(test, feature = "internals"))]
impl<A: Accelerator> Intersector for A {
    fn closest_hit_with(
        &self,
        scene: &Scene,
        ray: &Ray,
        skip: Option<(ObjectId, u32)>,
        test: ElementTest,
    ) -> Option<Hit> {
        self.closest(&Query::new(scene, ray, skip, test))
    }
}
