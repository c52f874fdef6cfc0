//! Objects' names: the object an error is about, named in the error.

use std::sync::Arc;

use glam::Vec3;

use super::{Material, Object};
use crate::error::{Error, Result};

impl Object {
    /// Builds an object as [`Object::new`] does, named `name`: every error of its construction,
    /// and of the methods that change it later, is an [`Error::InObject`] naming it around the
    /// error itself (`object "Cup": element 3 has zero or vanishing area ...`), so that a scene of
    /// many objects says which one was wrong. The scene-file loaders name their objects so.
    ///
    /// ```
    /// use caustics::{Error, scene::{Material, Object}};
    /// use glam::Vec3;
    /// let quad = vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y];
    /// let cup = Object::named("Cup", quad.clone(), [[0u32, 1, 2, 3]], Material::receiver())?;
    /// assert_eq!(cup.name(), Some("Cup"));
    /// let e = Object::named("Cup", quad, [[0u32, 1, 9]], Material::receiver()).unwrap_err();
    /// assert!(matches!(
    ///     e.without_object(),
    ///     Error::VertexIndexOutOfRange { element: 0, index: 9, .. }
    /// ));
    /// # Ok::<(), caustics::Error>(())
    /// ```
    ///
    /// # Errors
    /// Those of [`Object::new`], each inside an [`Error::InObject`] with `name`.
    pub fn named<P: AsRef<[u32]>>(
        name: impl Into<String>,
        positions: impl IntoIterator<Item = impl Into<Vec3>>,
        polygons: impl IntoIterator<Item = P>,
        material: Material,
    ) -> Result<Self> {
        let name: Arc<str> = Arc::from(name.into());
        match Self::new(positions, polygons, material) {
            Ok(mut object) => {
                object.name = Some(name);
                Ok(object)
            }
            Err(error) => Err(Error::in_object(Some(&name), error)),
        }
    }

    /// Names the object: the errors of the methods that change it from here on
    /// ([`Object::with_normals`], [`Object::with_colours`], [`Object::with_element_ior`]) are
    /// [`Error::InObject`]s naming it. Use [`Object::named`] to have its construction's errors
    /// named too.
    #[must_use]
    pub fn with_name(mut self, name: impl Into<String>) -> Self {
        self.name = Some(Arc::from(name.into()));
        self
    }

    /// The object's name, if it has one ([`Object::named`], [`Object::with_name`]).
    #[must_use]
    pub fn name(&self) -> Option<&str> {
        self.name.as_deref()
    }

    /// `error` about this object: inside an [`Error::InObject`] if the object has a name.
    pub(super) fn error(&self, error: Error) -> Error {
        Error::in_object(self.name(), error)
    }
}
