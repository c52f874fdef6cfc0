//! An object's vertex attributes set after it is built: normals and colours, one per vertex.

use glam::Vec3;

use super::element::normalize_robust;
use super::object::{Object, exact_len};
use crate::Rgb;
use crate::error::{Error, Result, check_colour, check_finite3};

impl Object {
    /// Replaces the vertex normals (one per vertex, any non-zero length: they are normalised).
    ///
    /// # Errors
    /// [`Error::AttributeCount`], [`Error::NonFiniteVertex`] or [`Error::ZeroNormal`] (inside an
    /// [`Error::InObject`] for a named object).
    pub fn with_normals(
        mut self,
        normals: impl IntoIterator<Item = impl Into<Vec3>>,
    ) -> Result<Self> {
        let normals = self
            .collect_attribute("normals", normals)
            .and_then(|n| self.unit_normals(&n))
            .map_err(|e| self.error(e))?;
        self.normals = normals;
        Ok(self)
    }

    fn unit_normals(&self, normals: &[Vec3]) -> Result<Vec<Vec3>> {
        for (index, n) in normals.iter().enumerate() {
            check_finite3(*n, || Error::NonFiniteVertex {
                what: "normal",
                index,
                value: n.to_array(),
            })?;
        }
        normals
            .iter()
            .enumerate()
            .map(|(index, n)| normalize_robust(*n).ok_or(Error::ZeroNormal { index }))
            .collect()
    }

    /// Replaces the vertex colours (linear RGB, one per vertex). They are carried for renderers
    /// (the object's base colour), not used by the caustic estimate.
    ///
    /// # Errors
    /// [`Error::AttributeCount`] or [`Error::InvalidColour`] (inside an [`Error::InObject`] for
    /// a named object).
    pub fn with_colours(
        mut self,
        colours: impl IntoIterator<Item = impl Into<Rgb>>,
    ) -> Result<Self> {
        let colours = self
            .collect_attribute("colours", colours)
            .and_then(|colours| {
                colours
                    .iter()
                    .try_for_each(|c| check_colour("vertex colour", *c))
                    .map(|()| colours)
            })
            .map_err(|e| self.error(e))?;
        self.colours = Some(colours);
        Ok(self)
    }

    /// One value per vertex from `values`, converted to glam's `Vec3`; at most one past the
    /// vertex count is taken, so a list that never ends is an error too.
    pub(super) fn collect_attribute(
        &self,
        what: &'static str,
        values: impl IntoIterator<Item = impl Into<Vec3>>,
    ) -> Result<Vec<Vec3>> {
        let expected = self.positions.len();
        let values = values.into_iter();
        let announced = exact_len(&values);
        let values: Vec<Vec3> = values.take(expected + 1).map(Into::into).collect();
        if values.len() == expected {
            Ok(values)
        } else {
            Err(Error::AttributeCount {
                what,
                got: announced.unwrap_or(values.len()),
                expected,
            })
        }
    }
}
