//! The crate's hierarchies and the `obvhs` crate's on the same scenes and the same rays, shared
//! by `benches/report` (its per-ray rows) and `benches/obvhs.rs` (criterion).
//!
//! - ours: [`Bvh`] (binned SAH, traversed as 8-wide nodes) and [`TwoLevel`] (the default: a 2D grid per
//!   height-field object, an SAH BVH over the rest);
//! - obvhs 0.4: its compressed 8-wide `CwBvh` and its binary `Bvh2`, both built by PLOC with
//!   reinsertion (`BvhBuildParams::medium_build`, its preset of about Embree's build time), single
//!   threaded (without its `parallel` feature; ours build on one thread too). Their leaves call
//!   [`intersect_element_watertight`] through the public API, so their element test reads the
//!   object's element, index and position lists, where ours read a packed per-element copy.
//!
//! Every structure decides hits by the crate's watertight element test (the default,
//! [`ElementTest::Watertight`]) with the crate's tie rule, so all give the same hits, which
//! [`Setup::disagreements`] checks. Rays: the light's emission grid onto the refractive object
//! (the first rays of the photons), and those rays refracted at their first hit on it (leaving
//! the element they start on).

use std::time::Duration;

use caustics::scene::{DirectionalLight, Material, Object, ObjectId, Scene, surfaces};
use caustics_examples::shapes;
use glam::{Vec2, Vec3, Vec3A};
use obvhs::BvhBuildParams;
use obvhs::aabb::Aabb as OAabb;
use obvhs::bvh2::Bvh2;
use obvhs::cwbvh::CwBvh;
use obvhs::ray::{Ray as ORay, RayHit};

// The crate's internals these comparisons use (the `internals` feature), in one place.
pub use caustics::internals::{
    Bvh, Intersector, Ray, RaySpace, Refraction, TwoLevel, emission_grid,
    intersect_element_watertight, refract,
};
pub use caustics::trace::ElementTest;

pub const TEST: ElementTest = ElementTest::Watertight;

/// A glass icosphere (an icosahedron subdivided `subdivisions` times: `20 * 4^subdivisions`
/// triangles, closed) of radius 1 resting above a 6 m x 6 m floor, lit obliquely; with its
/// objects (sphere, floor).
pub fn icosphere(subdivisions: u32) -> (Scene, Vec<ObjectId>) {
    let glass = Material::refractive(1.5).unwrap();
    glass_over_floor(shapes::icosphere(
        subdivisions,
        Vec3::new(0.0, 0.0, 1.5),
        1.0,
        glass,
    ))
}

/// A soup of `count` random glass shards (triangles with sides up to 0.3 m, random
/// orientations) in a 4 m x 4 m x 2 m box above a floor, lit obliquely: no object is a height
/// field, so `TwoLevel` is one BVH. With its objects (shards, floor).
pub fn shards(count: usize) -> (Scene, Vec<ObjectId>) {
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut uniform = move || {
        // splitmix64
        state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 40) as f32 / (1u64 << 24) as f32
    };
    let mut positions = Vec::new();
    let mut faces = Vec::new();
    while faces.len() < count {
        let c = Vec3::new(
            4.0 * uniform() - 2.0,
            4.0 * uniform() - 2.0,
            0.5 + 2.0 * uniform(),
        );
        let mut corner = || c + 0.15 * Vec3::new(uniform(), uniform(), uniform()) * 2.0 - 0.15;
        let (a, b, d) = (corner(), corner(), corner());
        // Keep well-shaped triangles only (no slivers, which the scene would reject as degenerate).
        if (b - a).cross(d - a).length() < 0.004 {
            continue;
        }
        let i = positions.len() as u32;
        positions.extend([a, b, d]);
        faces.push([i, i + 1, i + 2]);
    }
    glass_over_floor(Object::new(positions, faces, Material::refractive(1.5).unwrap()).unwrap())
}

/// `glass` over a 6 m x 6 m receiver floor at height 0, lit obliquely by one directional light.
fn glass_over_floor(glass: Object) -> (Scene, Vec<ObjectId>) {
    let mut scene = Scene::new();
    let half = Vec2::splat(3.0);
    let ids = vec![
        scene.add_object(glass),
        scene.add_object(surfaces::rectangle(-half, half, 0.0, Material::receiver()).unwrap()),
    ];
    scene.add_light(DirectionalLight::new(Vec3::new(0.3, 0.2, -1.0), Vec3::splat(1000.0)).unwrap());
    (scene, ids)
}

/// A ray with the element it leaves.
pub type Query = (Ray, Option<(ObjectId, u32)>);

/// The light's emission grid onto the refractive object (at most `count` rays, jittered, seed 0),
/// and those rays refracted at their first hit on it (index 1 outside, `ior` inside).
pub fn rays(scene: &Scene, bvh: &Bvh, ior: f32, count: usize) -> (Vec<Query>, Vec<Query>) {
    let grid = emission_grid(
        &scene.lights()[0],
        scene.refractive_bounds(),
        scene.bounds(),
        count,
    )
    .unwrap();
    let first: Vec<Query> = (0..grid.len())
        .map(|i| {
            let (o, d) = grid.ray(i, Some(0));
            (Ray::new(o, d), None)
        })
        .collect();
    let mut refracted = Vec::new();
    for (ray, _) in &first {
        let Some(hit) = bvh.closest_hit_with(scene, ray, None, TEST) else {
            continue;
        };
        let object = &scene.objects()[hit.object.index()];
        if object.material().is_receiver() {
            continue;
        }
        let normal = object.elements()[hit.element as usize].normal();
        if let Refraction::Transmitted { direction, .. } = refract(ray.direction, normal, 1.0, ior)
        {
            refracted.push((
                Ray::new(hit.position, direction),
                Some((hit.object, hit.element)),
            ));
        }
    }
    (first, refracted)
}

/// Every (object, element) of the scene (`ids` its objects), in order: the primitives of the
/// obvhs hierarchies.
pub fn elements(scene: &Scene, ids: &[ObjectId]) -> Vec<(ObjectId, u32)> {
    ids.iter()
        .flat_map(|&o| (0..scene.objects()[o.index()].elements().len() as u32).map(move |e| (o, e)))
        .collect()
}

/// The elements' boxes for obvhs, grown against rounding: obvhs's box tests have no pad, so
/// each box is grown by the pad `Bvh` applies to its box tests for these rays
/// (32 epsilon (largest origin coordinate + scene scale)).
fn boxes(scene: &Scene, elements: &[(ObjectId, u32)], origin_scale: f32) -> Vec<OAabb> {
    let b = scene.bounds();
    let scale = b.min.abs().max(b.max.abs()).max_element();
    let pad = Vec3A::splat(32.0 * f32::EPSILON * (origin_scale + scale));
    elements
        .iter()
        .map(|&(o, e)| {
            let object = &scene.objects()[o.index()];
            let mut min = Vec3A::INFINITY;
            let mut max = Vec3A::NEG_INFINITY;
            for &v in object.element_vertices(e as usize) {
                let p = Vec3A::from(object.positions()[v as usize]);
                min = min.min(p);
                max = max.max(p);
            }
            OAabb::new(min - pad, max + pad)
        })
        .collect()
}

/// The running nearest hit with the crate's tie rule (of equal `t`, the lowest (object,
/// element)), so that hits do not depend on the order the leaves are visited in.
struct Best {
    t: f32,
    id: Option<(ObjectId, u32)>,
    bound: f32,
}

impl Best {
    fn new(ray: &Ray) -> Self {
        Self {
            t: ray.t_max,
            id: None,
            bound: ray.t_max,
        }
    }

    /// Tests element `id`; returns the bound obvhs should cull beyond (just above the nearest
    /// hit, so that a tie is still visited), or infinity for no new hit.
    #[inline(always)]
    fn test(
        &mut self,
        scene: &Scene,
        ray: &Ray,
        space: &RaySpace,
        id: (ObjectId, u32),
        skip: Option<(ObjectId, u32)>,
    ) -> f32 {
        if skip == Some(id) {
            return f32::INFINITY;
        }
        let r = Ray::with_range(ray.origin, ray.direction, ray.t_min, self.bound);
        let object = &scene.objects()[id.0.index()];
        let Some(t) = intersect_element_watertight(&r, space, object, id.1 as usize) else {
            return f32::INFINITY;
        };
        let better = match self.id {
            None => true,
            Some(best) => t < self.t || (t == self.t && id < best),
        };
        if better {
            self.t = t;
            self.id = Some(id);
            self.bound = t.next_up();
        }
        self.bound
    }
}

fn oray(ray: &Ray) -> ORay {
    ORay::new(
        ray.origin.into(),
        ray.direction.into(),
        ray.t_min,
        ray.t_max,
    )
}

/// A hit: (object, element, t).
pub type HitId = (ObjectId, u32, f32);

/// What the nearest-hit search needs of an obvhs hierarchy: both have the same traversal, but
/// no trait of obvhs's names it.
pub trait Obvhs {
    /// The primitive of leaf slot `i`.
    fn primitive(&self, i: usize) -> usize;
    /// obvhs's closest-hit traversal, `test` deciding each primitive and returning the bound to
    /// cull beyond.
    fn traverse(&self, ray: ORay, hit: &mut RayHit, test: impl FnMut(&ORay, usize) -> f32);
}

// Both hierarchies name their leaf slots' primitives and their traversal alike.
macro_rules! impl_obvhs {
    ($($t:ty),*) => {$(
        impl Obvhs for $t {
            #[inline(always)]
            fn primitive(&self, i: usize) -> usize {
                self.primitive_indices[i] as usize
            }
            #[inline(always)]
            fn traverse(&self, ray: ORay, hit: &mut RayHit, test: impl FnMut(&ORay, usize) -> f32) {
                self.ray_traverse(ray, hit, test);
            }
        }
    )*};
}

impl_obvhs!(CwBvh, Bvh2);

/// The nearest hit in an obvhs hierarchy (`elements` its primitives).
pub fn obvhs_hit(
    bvh: &impl Obvhs,
    elements: &[(ObjectId, u32)],
    scene: &Scene,
    (ray, skip): &Query,
) -> Option<HitId> {
    let space = RaySpace::new(ray);
    let mut best = Best::new(ray);
    let mut hit = RayHit::none();
    bvh.traverse(oray(ray), &mut hit, |_, i| {
        let id = elements[bvh.primitive(i)];
        best.test(scene, ray, &space, id, *skip)
    });
    best.id.map(|(o, e)| (o, e, best.t))
}

/// The nearest hit by one of the crate's intersectors.
pub fn our_hit(acc: &impl Intersector, scene: &Scene, (ray, skip): &Query) -> Option<HitId> {
    acc.closest_hit_with(scene, ray, *skip, TEST)
        .map(|h| (h.object, h.element, h.t))
}

/// The number of `rays` that hit something.
#[inline(always)]
pub fn count(rays: &[Query], hit: impl Fn(&Query) -> Option<HitId>) -> usize {
    rays.iter().filter(|q| hit(q).is_some()).count()
}

const PARAMS: BvhBuildParams = BvhBuildParams::medium_build();

#[inline(never)]
pub fn build_cw(scene: &Scene, elements: &[(ObjectId, u32)], origin_scale: f32) -> CwBvh {
    let boxes = boxes(scene, elements, origin_scale);
    obvhs::cwbvh::builder::build_cwbvh(&boxes, PARAMS, &mut Duration::default())
}

#[inline(never)]
pub fn build_bvh2(scene: &Scene, elements: &[(ObjectId, u32)], origin_scale: f32) -> Bvh2 {
    let boxes = boxes(scene, elements, origin_scale);
    obvhs::bvh2::builder::build_bvh2(&boxes, PARAMS, &mut Duration::default())
}

/// How many of `rays` give a hit other than `reference`'s (another element, or another `t`
/// bit pattern, or a hit against a miss); the first few printed.
pub fn disagreements(
    name: &str,
    rays: &[Query],
    reference: &[Option<HitId>],
    hit: impl Fn(&Query) -> Option<HitId>,
) -> usize {
    let mut n = 0;
    for (q, r) in rays.iter().zip(reference) {
        let h = hit(q);
        let same = match (h, *r) {
            (None, None) => true,
            (Some(a), Some(b)) => a.0 == b.0 && a.1 == b.1 && a.2.to_bits() == b.2.to_bits(),
            _ => false,
        };
        if !same {
            if n < 3 {
                println!("  {name}: {q:?}: {h:?} against Bvh's {r:?}");
            }
            n += 1;
        }
    }
    n
}

/// One scene with every structure built and both ray sets.
pub struct Setup {
    pub scene: Scene,
    pub elements: Vec<(ObjectId, u32)>,
    pub bvh: Bvh,
    pub two: TwoLevel,
    pub cw: CwBvh,
    pub b2: Bvh2,
    /// The largest coordinate of any ray's origin (the obvhs boxes' pad depends on it).
    pub origin_scale: f32,
    pub first: Vec<Query>,
    pub refracted: Vec<Query>,
}

impl Setup {
    /// `scene` (`ids` its objects, `ior` its refractive object's index) with at most `count`
    /// rays in each set.
    pub fn new(scene: Scene, ids: &[ObjectId], ior: f32, count: usize) -> Self {
        let elements = elements(&scene, ids);
        let bvh = Bvh::build(&scene);
        let two = TwoLevel::build(&scene);
        let (first, refracted) = rays(&scene, &bvh, ior, count);
        let origin_scale = first
            .iter()
            .chain(&refracted)
            .map(|(r, _)| r.origin.abs().max_element())
            .fold(0.0, f32::max);
        let cw = build_cw(&scene, &elements, origin_scale);
        let b2 = build_bvh2(&scene, &elements, origin_scale);
        Self {
            scene,
            elements,
            bvh,
            two,
            cw,
            b2,
            origin_scale,
            first,
            refracted,
        }
    }

    /// The two ray sets by name.
    pub fn sets(&self) -> [(&'static str, &[Query]); 2] {
        [("first", &self.first), ("refracted", &self.refracted)]
    }

    /// For `rays`: the hits by `Bvh`, and how many of `TwoLevel`'s, obvhs `CwBvh`'s and `Bvh2`'s
    /// differ from them (the first few printed, prefixed with `name`).
    pub fn disagreements(&self, name: &str, rays: &[Query]) -> (Vec<Option<HitId>>, [usize; 3]) {
        let s = &self.scene;
        let reference: Vec<_> = rays.iter().map(|q| our_hit(&self.bvh, s, q)).collect();
        let two = disagreements(&format!("{name} TwoLevel"), rays, &reference, |q| {
            our_hit(&self.two, s, q)
        });
        let cw = disagreements(&format!("{name} CwBvh"), rays, &reference, |q| {
            obvhs_hit(&self.cw, &self.elements, s, q)
        });
        let b2 = disagreements(&format!("{name} Bvh2"), rays, &reference, |q| {
            obvhs_hit(&self.b2, &self.elements, s, q)
        });
        (reference, [two, cw, b2])
    }
}
