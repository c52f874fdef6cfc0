//! Fuzz inputs shared by the targets: raw objects as a user would hand them over.

use arbitrary::Arbitrary;
use caustics::scene::{Material, Object};
use glam::Vec3;

#[derive(Arbitrary, Debug)]
pub struct RawObject {
    pub positions: Vec<[f32; 3]>,
    pub polygons: Vec<Vec<u32>>,
    pub normals: Option<Vec<[f32; 3]>>,
    pub colours: Option<Vec<[f32; 3]>>,
    pub ior: f32,
    pub element_ior: Option<(usize, f32)>,
    pub receiver: bool,
}

impl RawObject {
    /// The object, if the crate accepts it; bounded in size so that runs stay fast.
    pub fn build(&self) -> Option<Object> {
        if self.positions.len() > 256 || self.polygons.len() > 256 || self.polygons.iter().any(|p| p.len() > 16) {
            return None;
        }
        let material = if self.receiver { Material::receiver() } else { Material::refractive(self.ior).ok()? };
        let positions: Vec<_> = self.positions.iter().map(|p| Vec3::from_array(*p)).collect();
        let mut object = Object::new(positions, self.polygons.clone(), material).ok()?;
        if let Some(n) = &self.normals {
            object = object.with_normals(n.iter().map(|p| Vec3::from_array(*p))).ok()?;
        }
        if let Some(c) = &self.colours {
            object = object.with_colours(c.iter().map(|p| Vec3::from_array(*p))).ok()?;
        }
        if let Some((e, ior)) = self.element_ior {
            object = object.with_element_ior(e, ior).ok()?;
        }
        Some(object)
    }
}

/// Checks the invariants every accepted object keeps.
#[allow(dead_code)] // the scene target uses it, the trace target does not
pub fn check_object(o: &Object) {
    assert!(o.positions().iter().all(|p| p.is_finite()));
    assert!(o.normals().iter().all(|n| n.is_finite()));
    for (i, e) in o.elements().iter().enumerate() {
        assert!(e.normal().is_finite() && (e.normal().length() - 1.0).abs() < 1e-3);
        assert!(e.offset().is_finite() && e.area() > 0.0);
        assert!(o.element_vertices(i).len() >= 3);
    }
}
