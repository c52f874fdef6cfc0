//! The name of the object an error is about: [`Error::InObject`] around the error of an
//! element or vertex of a named object, said once however many layers of loading and building
//! add it.

use super::Error;

impl Error {
    /// The name of the object this error is about, if the object has one ([`Error::InObject`]).
    ///
    /// ```
    /// use caustics::{Error, scene::{Material, Object}};
    /// use glam::Vec3;
    /// let flat = vec![Vec3::ZERO, Vec3::X, Vec3::new(2.0, 0.0, 0.0)];
    /// let e = Object::named("Cup", flat, [[0u32, 1, 2]], Material::receiver()).unwrap_err();
    /// assert_eq!(e.object_name(), Some("Cup"));
    /// assert!(matches!(e.without_object(), Error::DegeneratePolygon { element: 0 }));
    /// assert!(e.to_string().starts_with("object \"Cup\": element 0 "));
    /// ```
    #[must_use]
    pub fn object_name(&self) -> Option<&str> {
        match self {
            Self::InObject { object, .. } => Some(object),
            _ => None,
        }
    }

    /// The error without the object's name around it: the source of an [`Error::InObject`], and
    /// any other error itself.
    #[must_use]
    pub fn without_object(&self) -> &Error {
        match self {
            Self::InObject { error, .. } => error.without_object(),
            other => other,
        }
    }

    /// `error` about the object named `name`, or `error` itself for an object without a name
    /// or an error that names it already.
    pub(crate) fn in_object(name: Option<&str>, error: Error) -> Error {
        match name {
            Some(name) if error.object_name() == Some(name) => error,
            Some(name) => Error::InObject {
                object: name.to_owned(),
                error: Box::new(error),
            },
            None => error,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Error;

    /// An error that names its object already is not wrapped in the name again, and its chain
    /// of sources, printed, holds the inner message once.
    #[test]
    fn an_object_s_name_is_said_once() {
        let inner = Error::DegeneratePolygon { element: 3 };
        let once = Error::in_object(Some("TableTop"), inner);
        let twice = Error::in_object(Some("TableTop"), once);
        assert_eq!(
            twice.to_string(),
            format!(
                "object \"TableTop\": {}",
                Error::DegeneratePolygon { element: 3 }
            )
        );
        let mut printed = twice.to_string();
        let mut source = std::error::Error::source(&twice);
        while let Some(s) = source {
            printed += &format!(": {s}");
            source = s.source();
        }
        assert_eq!(printed.matches("element 3").count(), 1, "{printed}");
        // Another object's name wraps it: the error is about a part of that object.
        let other = Error::in_object(Some("Table"), twice);
        assert_eq!(other.object_name(), Some("Table"));
        assert!(matches!(
            other.without_object(),
            Error::DegeneratePolygon { element: 3 }
        ));
    }
}
