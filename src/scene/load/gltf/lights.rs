//! glTF's `KHR_lights_punctual` lights made the crate's: photometric units (candela, lux) to
//! radiometric ones (W/sr, W/m^2) per RGB channel, and the node's transform to a position and
//! a direction in the world of [`LoadOptions::up_axis`].

use std::path::Path;

use ::gltf::khr_lights_punctual::Kind;
use glam::{Mat4, Vec3};

use crate::error::{Error, Result};
use crate::scene::load::{LoadOptions, LoadedLight, load_error};
use crate::scene::{DirectionalLight, Light, PointLight, SpotLight};

/// A light used by a node: the light, the node's world transform and the name it loads under.
pub(super) type LightInstance<'a> = (::gltf::khr_lights_punctual::Light<'a>, Mat4, String);

/// The name a light used by `node` loads under: the light's, else the node's, else `light N`
/// (`N` its index among the file's lights).
pub(super) fn light_name(
    light: &::gltf::khr_lights_punctual::Light<'_>,
    node: &::gltf::Node<'_>,
) -> String {
    light
        .name()
        .or(node.name())
        .map_or_else(|| format!("light {}", light.index()), str::to_owned)
}

/// The error for a file declaring more than [`LoadOptions::MAX_LIGHTS`] lights, or using them
/// in more nodes than that.
pub(super) fn too_many_lights(path: &Path, what: &str, count: usize) -> Error {
    load_error(
        path,
        format!(
            "{what} {count} lights, more than the {} a load takes (LoadOptions::MAX_LIGHTS)",
            LoadOptions::MAX_LIGHTS
        ),
    )
}

/// Every light instance made the crate's, in order.
///
/// # Errors
/// [`Error::InvalidOption`] for a [`LoadOptions::lumens_per_watt`] not finite and positive;
/// [`Error::Load`] naming the light for one the crate cannot take.
pub(super) fn loaded_lights(
    path: &Path,
    instances: &[LightInstance<'_>],
    options: &LoadOptions,
) -> Result<Vec<LoadedLight>> {
    if instances.is_empty() {
        return Ok(Vec::new());
    }
    let efficacy = options.lumens_per_watt;
    if !(efficacy.is_finite() && efficacy > 0.0) {
        return Err(Error::InvalidOption {
            name: "lumens_per_watt",
            value: f64::from(efficacy),
            reason: "it must be finite and > 0",
        });
    }
    instances
        .iter()
        .map(|(light, world, name)| {
            let named = |reason: String| load_error(path, format!("light \"{name}\": {reason}"));
            let light = crate_light(light, *world, options).map_err(named)?;
            Ok(LoadedLight {
                name: name.clone(),
                light,
            })
        })
        .collect()
}

/// The crate's light for `light` at a node of world transform `world`, or why the crate cannot
/// take it.
fn crate_light(
    light: &::gltf::khr_lights_punctual::Light<'_>,
    world: Mat4,
    options: &LoadOptions,
) -> Result<Light, String> {
    let colour = Vec3::from_array(light.color());
    let intensity = light.intensity();
    if !(colour.is_finite() && colour.min_element() >= 0.0) {
        return Err(format!(
            "its color {:?} is invalid: each channel must be finite and >= 0",
            colour.to_array()
        ));
    }
    if !(intensity.is_finite() && intensity >= 0.0) {
        return Err(format!(
            "its intensity {intensity} is invalid: it must be finite and >= 0"
        ));
    }
    // Per channel: the colour scales the photometric intensity, the efficacy makes it watts.
    let radiant = colour * (intensity / options.lumens_per_watt);
    let up = options.up_axis;
    let position = up.from_y_up(world.transform_point3(Vec3::ZERO));
    // glTF's lights shine along their node's -Z axis, carried by its whole transform.
    let axis = world.transform_vector3(Vec3::NEG_Z);
    let direction = || {
        if axis.is_finite() && axis.abs().max_element() > 0.0 {
            Ok(up.from_y_up(axis))
        } else {
            Err(format!(
                "its node's transform takes the light's -Z axis to {:?}, which has no direction \
                 (a scale of zero)",
                axis.to_array()
            ))
        }
    };
    let crate_error = |e: Error| e.to_string();
    Ok(match light.kind() {
        Kind::Point => PointLight::new(position, radiant)
            .map_err(crate_error)?
            .into(),
        Kind::Spot {
            inner_cone_angle,
            outer_cone_angle,
        } => SpotLight::new(
            position,
            direction()?,
            radiant,
            inner_cone_angle,
            outer_cone_angle,
        )
        .map_err(crate_error)?
        .into(),
        Kind::Directional => DirectionalLight::new(direction()?, radiant)
            .map_err(crate_error)?
            .into(),
    })
}
