//! A bounding volume hierarchy over every element of a scene (the paper's future work).

use glam::Vec3;

use super::intersect::{ElementTest, Hit, Intersector, Ray, RaySpace, test_element};
use crate::scene::{Aabb, ObjectId, Scene};

/// Elements per leaf, at most.
const LEAF_SIZE: usize = 4;

#[derive(Clone, Copy, Debug)]
struct Node {
    bounds: Aabb,
    /// Interior: index of the left child (the right one follows it). Leaf: first item.
    first: u32,
    /// 0 for an interior node, else the number of items in the leaf.
    count: u32,
}

/// A binary BVH over the elements of a [`Scene`], built by median splits along the longest axis
/// of the element centroids. Leaves keep the element tests
/// ([`intersect_element`](super::intersect_element) or its watertight variant), so hits
/// are those of [`BruteForce`](super::BruteForce).
#[derive(Clone, Debug)]
pub struct Bvh {
    nodes: Vec<Node>,
    /// (object, element) per leaf slot.
    items: Vec<(u32, u32)>,
}

impl Bvh {
    /// Builds the hierarchy over every element of `scene`.
    #[must_use]
    pub fn build(scene: &Scene) -> Self {
        let mut items = Vec::new();
        let mut boxes = Vec::new();
        for (oi, object) in scene.objects().iter().enumerate() {
            for ei in 0..object.elements().len() {
                let b = Aabb::from_points(
                    object
                        .element_vertices(ei)
                        .iter()
                        .map(|&v| object.positions()[v as usize]),
                );
                items.push((oi as u32, ei as u32));
                boxes.push(b);
            }
        }
        let mut order: Vec<u32> = (0..items.len() as u32).collect();
        let centroids: Vec<Vec3> = boxes.iter().map(Aabb::center).collect();
        let mut nodes = Vec::with_capacity(2 * items.len() / LEAF_SIZE + 1);
        nodes.push(Node {
            bounds: Aabb::EMPTY,
            first: 0,
            count: 0,
        });
        // (node index, range in `order`)
        let mut stack = vec![(0usize, 0usize, order.len())];
        while let Some((node, lo, hi)) = stack.pop() {
            let slice = &mut order[lo..hi];
            let bounds = slice
                .iter()
                .fold(Aabb::EMPTY, |b, &i| b.union(boxes[i as usize]));
            nodes[node].bounds = bounds;
            if slice.len() <= LEAF_SIZE {
                nodes[node].first = lo as u32;
                nodes[node].count = slice.len() as u32;
                continue;
            }
            let cb = Aabb::from_points(slice.iter().map(|&i| centroids[i as usize]));
            let size = cb.size();
            let axis = if size.x >= size.y && size.x >= size.z {
                0
            } else if size.y >= size.z {
                1
            } else {
                2
            };
            let mid = slice.len() / 2;
            slice.select_nth_unstable_by(mid, |&a, &b| {
                centroids[a as usize][axis]
                    .total_cmp(&centroids[b as usize][axis])
                    .then(a.cmp(&b))
            });
            let left = nodes.len();
            nodes.push(Node {
                bounds: Aabb::EMPTY,
                first: 0,
                count: 0,
            });
            nodes.push(Node {
                bounds: Aabb::EMPTY,
                first: 0,
                count: 0,
            });
            nodes[node].first = left as u32;
            stack.push((left, lo, lo + mid));
            stack.push((left + 1, lo + mid, hi));
        }
        let items = order.iter().map(|&i| items[i as usize]).collect();
        Self { nodes, items }
    }
}

impl Intersector for Bvh {
    fn closest_hit_with(
        &self,
        scene: &Scene,
        ray: &Ray,
        skip: Option<(ObjectId, u32)>,
        test: ElementTest,
    ) -> Option<Hit> {
        if self.items.is_empty() {
            return None;
        }
        let space = RaySpace::new(ray);
        let inv = ray.direction.recip();
        let objects = scene.objects();
        let mut best: Option<(f32, u32, u32)> = None;
        let mut t_max = ray.t_max;
        // Nodes still to visit, with the ray's entry parameter into their box.
        let mut stack = [(0u32, 0f32); 64];
        let mut top = 0usize;
        let mut node = 0u32;
        loop {
            let n = &self.nodes[node as usize];
            if n.count > 0 {
                for &(o, e) in &self.items[n.first as usize..(n.first + n.count) as usize] {
                    if skip == Some((ObjectId(o), e)) {
                        continue;
                    }
                    let r = Ray { t_max, ..*ray };
                    if let Some(t) =
                        test_element(test, &r, &space, &objects[o as usize], e as usize)
                    {
                        t_max = t;
                        best = Some((t, o, e));
                    }
                }
            } else {
                let (a, b) = (n.first, n.first + 1);
                let ta = self.nodes[a as usize]
                    .bounds
                    .ray_interval(ray.origin, inv, ray.t_min, t_max);
                let tb = self.nodes[b as usize]
                    .bounds
                    .ray_interval(ray.origin, inv, ray.t_min, t_max);
                match (ta, tb) {
                    (Some((ta, _)), Some((tb, _))) => {
                        let (near, far, t_far) = if ta <= tb { (a, b, tb) } else { (b, a, ta) };
                        stack[top] = (far, t_far);
                        top += 1;
                        node = near;
                        continue;
                    }
                    (Some(_), None) => {
                        node = a;
                        continue;
                    }
                    (None, Some(_)) => {
                        node = b;
                        continue;
                    }
                    (None, None) => {}
                }
            }
            // Pop the next node still worth visiting: one the ray enters before the nearest hit.
            let mut next = None;
            while top > 0 {
                top -= 1;
                let (n, t_enter) = stack[top];
                if t_enter <= t_max {
                    next = Some(n);
                    break;
                }
            }
            match next {
                Some(n) => node = n,
                None => break,
            }
        }
        best.map(|(t, o, e)| Hit {
            t,
            position: ray.at(t),
            object: ObjectId(o),
            element: e,
        })
    }
}
