//! Which world axis points up: the crate's Z-up, or the Y-up of glTF, OBJ and most engines.

use glam::{Vec2, Vec3};

use super::{Material, Object, surfaces};
use crate::error::Result;

/// The axis that points up in a world: the crate's own examples, lights and [`surfaces`] helpers
/// are Z-up (`UpAxis::Z`); glTF files, OBJ files by convention, and most engines (bevy, Unity,
/// three.js) are Y-up (`UpAxis::Y`).
///
/// The two worlds are one rotation apart, a proper one (it keeps windings, facing and
/// handedness): a Y-up point `(x, y, z)` is the Z-up point `(x, -z, y)` ([`UpAxis::from_y_up`]),
/// and a Z-up point `(x, y, z)` the Y-up point `(x, z, -y)` ([`UpAxis::from_z_up`]). Seen from
/// above, a Y-up world has `x` to the right and `-z` ahead, as a Z-up world has `x` and `y`.
///
/// The scene loaders (`scene::load`, behind the `obj` and `gltf` features) take it as the world to load into, and the
/// methods [`UpAxis::rectangle`], [`UpAxis::height_field`] and [`UpAxis::grid`] build the
/// [`surfaces`] helpers' objects facing this axis:
///
/// ```
/// use caustics::scene::{Material, UpAxis};
/// use glam::{Vec2, Vec3};
/// # fn main() -> caustics::Result<()> {
/// // A Y-up floor over x in [0, 2], z in [0, 1], at height y = 0.5.
/// let floor = UpAxis::Y.rectangle(Vec2::ZERO, Vec2::new(2.0, 1.0), 0.5, Material::receiver())?;
/// assert_eq!(floor.elements()[0].normal(), Vec3::Y);
/// assert_eq!(UpAxis::Z.from_y_up(Vec3::Y), Vec3::Z);
/// # Ok(()) }
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum UpAxis {
    /// `+y` up (glTF, OBJ by convention, most engines).
    Y,
    /// `+z` up: the crate's own world (its examples, the lights' usual directions, [`surfaces`]).
    #[default]
    Z,
}

impl UpAxis {
    /// The unit vector that points up.
    #[must_use]
    pub fn up(self) -> Vec3 {
        match self {
            Self::Y => Vec3::Y,
            Self::Z => Vec3::Z,
        }
    }

    /// A point or direction of a Y-up world in this world: `(x, y, z)` becomes `(x, -z, y)` in a
    /// Z-up world, and stays itself in a Y-up one.
    #[must_use]
    pub fn from_y_up(self, v: impl Into<Vec3>) -> Vec3 {
        let v = v.into();
        match self {
            Self::Y => v,
            Self::Z => Vec3::new(v.x, -v.z, v.y),
        }
    }

    /// A point or direction of a Z-up world in this world: `(x, y, z)` becomes `(x, z, -y)` in a
    /// Y-up world, and stays itself in a Z-up one. The inverse of [`UpAxis::from_y_up`] for the
    /// other axis.
    #[must_use]
    pub fn from_z_up(self, v: impl Into<Vec3>) -> Vec3 {
        let v = v.into();
        match self {
            Self::Y => Vec3::new(v.x, v.z, -v.y),
            Self::Z => v,
        }
    }

    /// The ground extents `[min, max]` of this world (x and y for Z-up, x and z for Y-up) as the
    /// x and y extents of the Z-up surface that [`UpAxis::from_z_up`] turns into it: the Y-up
    /// `z` is the Z-up `-y`.
    fn z_up_extents(self, min: Vec2, max: Vec2) -> (Vec2, Vec2) {
        match self {
            Self::Y => (Vec2::new(min.x, -max.y), Vec2::new(max.x, -min.y)),
            Self::Z => (min, max),
        }
    }

    /// A flat rectangle facing up, one quad element: [`surfaces::rectangle`] for `UpAxis::Z`
    /// (extents in x and y, at `z = height`); for `UpAxis::Y`, extents `min`, `max` in x and z at
    /// `y = height`, facing `+y`: the Z-up rectangle over x in `[min.x, max.x]` and y in
    /// `[-max.y, -min.y]` turned by [`UpAxis::from_z_up`], vertex for vertex.
    ///
    /// # Errors
    /// As [`surfaces::rectangle`].
    pub fn rectangle(
        self,
        min: impl Into<Vec2>,
        max: impl Into<Vec2>,
        height: f32,
        material: Material,
    ) -> Result<Object> {
        let (min, max) = (min.into(), max.into());
        let (lo, hi) = self.z_up_extents(min, max);
        let z_up = surfaces::rectangle(lo, hi, height, material)?;
        match self {
            Self::Z => Ok(z_up),
            Self::Y => Object::new(
                z_up.positions().iter().map(|&p| self.from_z_up(p)),
                [z_up.element_vertices(0)],
                z_up.material().clone(),
            ),
        }
    }

    /// A height field facing up: [`surfaces::height_field`] for `UpAxis::Z` (`z = height(x, y)`
    /// over x and y); for `UpAxis::Y`, `y = height(x, z)` over `[min, max]` in x and z, facing
    /// `+y`: the Z-up height field `z = height(x, -y)` over x in `[min.x, max.x]` and y in
    /// `[-max.y, -min.y]` turned by [`UpAxis::from_z_up`], with the same vertices and elements.
    ///
    /// ```
    /// use caustics::scene::{Material, UpAxis};
    /// use glam::Vec2;
    /// # fn main() -> caustics::Result<()> {
    /// let water = UpAxis::Y.height_field(8, 8, Vec2::ZERO, Vec2::ONE, |x, z| 1.0 + 0.01 * (6.0 * x).sin() * z, Material::refractive(1.33)?)?;
    /// assert!(water.elements().iter().all(|e| e.normal().y > 0.99));
    /// # Ok(()) }
    /// ```
    ///
    /// # Errors
    /// As [`surfaces::height_field`].
    pub fn height_field(
        self,
        nx: u32,
        ny: u32,
        min: impl Into<Vec2>,
        max: impl Into<Vec2>,
        height: impl Fn(f32, f32) -> f32,
        material: Material,
    ) -> Result<Object> {
        match self {
            Self::Z => surfaces::height_field(nx, ny, min, max, height, material),
            Self::Y => {
                let (min, max) = (min.into(), max.into());
                let object = self.grid(
                    nx,
                    ny,
                    min,
                    max,
                    |g| Vec3::new(g.x, height(g.x, g.y), g.y),
                    material,
                )?;
                let (lo, hi) = self.z_up_extents(min, max);
                surfaces::with_height_normals(
                    object,
                    // The rest point of a vertex `(x, height, z)`: `(x, -z)`, as the grid
                    // placed it.
                    |p| Vec2::new(p.x, -p.z),
                    (nx, ny),
                    (lo, hi),
                    |x, y| height(x, -y),
                    |n| self.from_z_up(n),
                )
            }
        }
    }

    /// A displaced grid facing up: [`surfaces::grid`] for `UpAxis::Z`; for `UpAxis::Y`, the rest
    /// points `(x, z)` of a regular grid over `[min, max]` in x and z, placed in the Y-up world by
    /// `place`, each cell split into two triangles counter-clockwise as seen from `+y` for an
    /// undisplaced grid (`|g| Vec3::new(g.x, 0.0, g.y)`): the Z-up grid over x in
    /// `[min.x, max.x]` and y in `[-max.y, -min.y]` whose rest point `(x, y)` is placed at
    /// `place((x, -y))`, so its rows run along `-z`.
    ///
    /// # Errors
    /// As [`surfaces::grid`].
    pub fn grid<P: Into<Vec3>>(
        self,
        nx: u32,
        ny: u32,
        min: impl Into<Vec2>,
        max: impl Into<Vec2>,
        mut place: impl FnMut(Vec2) -> P,
        material: Material,
    ) -> Result<Object> {
        let (min, max) = (min.into(), max.into());
        let (lo, hi) = self.z_up_extents(min, max);
        match self {
            Self::Z => surfaces::grid(nx, ny, min, max, place, material),
            Self::Y => surfaces::grid(nx, ny, lo, hi, |p| place(Vec2::new(p.x, -p.y)), material),
        }
    }
}
