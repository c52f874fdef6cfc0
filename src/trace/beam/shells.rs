//! The closed shells of an object's elements, and which of their sides face away from a
//! parallel light: those sides are behind the shell's others, so no beam starts from them and
//! nothing they would hide needs them.

use crate::scene::Scene;

/// [`hidden_sides`] of each specular object of `scene`, none for the others.
pub(super) fn hidden_sides_of(scene: &Scene) -> Vec<Vec<Option<f32>>> {
    scene
        .objects()
        .iter()
        .map(|o| {
            if o.material().is_specular() {
                hidden_sides(o)
            } else {
                Vec::new()
            }
        })
        .collect()
}

/// For each element of `object`, if the shell of elements it belongs to (those joined to it by
/// shared vertices) is closed (every edge met once each way by its elements), the sign `s` such
/// that the element faces away from light travelling along `d` where `s (n . d) > 0` (`1` for a
/// shell wound outwards, by the sign of its volume, `-1` for one wound inwards): a ray from
/// outside meets one of the shell's elements facing the light first. `None` for an element of an
/// open shell, which may be met from either side.
fn hidden_sides(object: &crate::scene::Object) -> Vec<Option<f32>> {
    let elements = object.elements().len();
    let p = object.positions();
    // The shells: vertices joined by the elements, by union-find.
    let mut parent: Vec<u32> = (0..p.len() as u32).collect();
    fn root(parent: &mut [u32], mut v: u32) -> u32 {
        while parent[v as usize] != v {
            let up = parent[parent[v as usize] as usize];
            parent[v as usize] = up;
            v = up;
        }
        v
    }
    for e in 0..elements {
        let c = object.element_vertices(e);
        for k in 1..c.len() {
            let (a, b) = (root(&mut parent, c[0]), root(&mut parent, c[k]));
            if a != b {
                parent[a.max(b) as usize] = a.min(b);
            }
        }
    }
    let shell: Vec<u32> = (0..elements)
        .map(|e| root(&mut parent, object.element_vertices(e)[0]))
        .collect();
    let mut edges = Vec::with_capacity(elements * 3);
    let mut volume = vec![0.0f64; p.len()];
    for e in 0..elements {
        let c = object.element_vertices(e);
        for k in 0..c.len() {
            edges.push((u64::from(c[k]) << 32) | u64::from(c[(k + 1) % c.len()]));
        }
        let a = p[c[0] as usize].as_dvec3();
        for k in 1..c.len() - 1 {
            let (b, d) = (p[c[k] as usize].as_dvec3(), p[c[k + 1] as usize].as_dvec3());
            volume[shell[e] as usize] += a.dot(b.cross(d));
        }
    }
    let mut sorted = edges;
    sorted.sort_unstable();
    let mut closed = vec![true; p.len()];
    for (i, &k) in sorted.iter().enumerate() {
        let once = sorted.get(i + 1) != Some(&k) && (i == 0 || sorted[i - 1] != k);
        let reversed = sorted.binary_search(&k.rotate_right(32)).is_ok();
        if !(once && reversed) {
            let v = (k >> 32) as u32;
            closed[root(&mut parent, v) as usize] = false;
        }
    }
    shell
        .iter()
        .map(|&s| {
            let v = volume[s as usize];
            (closed[s as usize] && v != 0.0).then_some(if v > 0.0 { 1.0 } else { -1.0 })
        })
        .collect()
}
