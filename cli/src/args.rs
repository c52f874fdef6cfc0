//! The flags (`Args`, through clap's derive), their values parsed into the crate's types (a bad
//! value is a usage error naming its flag), and how they override a config.

use std::path::PathBuf;

use caustics::bake::Estimator;
use caustics::scene::{DirectionalLight, Light, PointLight, SpotLight};
use clap::{ArgGroup, Parser};

use crate::config::{Config, Format, Up};
use crate::failure::Failure;

/// Bakes the caustics of a glTF or OBJ scene into one lightmap per receiver.
///
/// The lights are the file's (glTF `KHR_lights_punctual`) and those of the flags, in the world
/// of `--up` (the crate's Z-up by default), in the crate's units: irradiance in W/m^2,
/// intensity in W/sr. A texel holds the caustic light a receiver reflects, as radiance
/// W/(m^2 sr) of a white Lambertian (of its albedo with --keep-albedo). Flags override a
/// --config file.
#[derive(Debug, Parser)]
#[command(name = "caustics-bake", version)]
#[command(group(ArgGroup::new("sun").args(["sun_direction", "sun_azimuth"])))]
pub struct Args {
    /// The scene file: .gltf (with its buffers), .glb or .obj (with its MTL).
    pub scene: Option<PathBuf>,
    /// A JSON config (the record --print-config writes); flags override it.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Writes the effective config as JSON to stdout, and bakes nothing.
    #[arg(long)]
    pub print_config: bool,
    /// A receiver to bake, by mesh name (repeatable); every receiver without it.
    #[arg(long = "receiver", value_name = "NAME")]
    pub receivers: Vec<String>,
    /// The world up axis: z turns the file's Y-up axes into the crate's Z-up world, y keeps them.
    #[arg(long, value_enum, value_name = "AXIS")]
    pub up: Option<Up>,
    /// Leaves out the file's own lights.
    #[arg(long)]
    pub no_file_lights: bool,
    /// The luminous efficacy (lm/W) that turns the file's lights (candela, lux) into W/sr and
    /// W/m^2; default 683.
    #[arg(long, value_name = "LM/W")]
    pub lumens_per_watt: Option<f32>,
    /// A sun travelling along this direction.
    #[arg(long, value_name = "X,Y,Z", value_parser = vector, conflicts_with = "sun_azimuth", allow_hyphen_values = true)]
    pub sun_direction: Option<[f32; 3]>,
    /// A sun at this azimuth, degrees counter-clockwise from +x seen from above.
    #[arg(
        long,
        value_name = "DEG",
        requires = "sun_elevation",
        allow_hyphen_values = true
    )]
    pub sun_azimuth: Option<f32>,
    /// The sun's elevation above the horizon, degrees (a negative one as `--sun-elevation=-5`).
    #[arg(long, value_name = "DEG", requires = "sun_azimuth")]
    pub sun_elevation: Option<f32>,
    /// The sun's irradiance, W/m^2 (one value, or R,G,B); default 1000.
    #[arg(long, value_name = "E|R,G,B", value_parser = colour, requires = "sun")]
    pub sun_irradiance: Option<[f32; 3]>,
    /// The sun's angular diameter, degrees (0.53 for the sun); default 0, parallel rays.
    #[arg(long, value_name = "DEG", requires = "sun")]
    pub sun_disc: Option<f32>,
    /// A point light: position and intensity, W/sr (one value, or R,G,B); repeatable.
    #[arg(long = "point", value_name = "X,Y,Z:I", value_parser = point, allow_hyphen_values = true)]
    pub points: Vec<PointLight>,
    /// A spot light: position, direction, intensity (W/sr, one value or R,G,B), inner and outer
    /// angles from the axis (degrees); repeatable.
    #[arg(long = "spot", value_name = "X,Y,Z:DX,DY,DZ:I:INNER:OUTER", value_parser = spot, allow_hyphen_values = true)]
    pub spots: Vec<SpotLight>,
    /// The density estimator, as the crate's `Estimator` names it (Auto, Paper,
    /// BoundaryCorrected, Splat, Footprint, Beams, ...).
    #[arg(long, value_name = "NAME", value_parser = estimator)]
    pub estimator: Option<Estimator>,
    /// The photons traced in all, shared between the lights.
    #[arg(long, value_name = "N")]
    pub photons: Option<usize>,
    /// Traces beams of this many cells in all instead of photons (the Auto estimator bakes them).
    #[arg(long, value_name = "N")]
    pub cells: Option<usize>,
    /// Every lightmap's size in texels: N (square) or WxH.
    #[arg(long, value_name = "N|WxH", value_parser = size)]
    pub size: Option<(u32, u32)>,
    /// The glTF texture coordinate set of the lightmaps (TEXCOORD_N).
    #[arg(long, value_name = "N")]
    pub texcoord_set: Option<u32>,
    /// Receivers keep the file's albedo (texels albedo x E / pi) instead of baking light only.
    #[arg(long)]
    pub keep_albedo: bool,
    /// The files' format: exr (linear float), hdr (linear), png (8-bit sRGB).
    #[arg(long, value_enum)]
    pub format: Option<Format>,
    /// The PNG output's exposure (a texel of 1/exposure is white); automatic without it.
    #[arg(long, value_name = "X")]
    pub exposure: Option<f32>,
    /// The folder to write the lightmaps to, one file per receiver named after it.
    #[arg(long, value_name = "FOLDER")]
    pub out: Option<PathBuf>,
    /// Prints nothing but errors.
    #[arg(long, short)]
    pub quiet: bool,
}

impl Args {
    /// `config` with every flag given put in its place. Lights given by flags replace the
    /// config's `lights`.
    pub fn apply(&self, config: &mut Config) -> Result<(), Failure> {
        if let Some(scene) = &self.scene {
            config.scene = Some(scene.clone());
        }
        if !self.receivers.is_empty() {
            config.receivers.clone_from(&self.receivers);
        }
        if let Some(up) = self.up {
            config.up = up;
        }
        config.file_lights &= !self.no_file_lights;
        config.keep_albedo |= self.keep_albedo;
        config.texcoord_set = self.texcoord_set.or(config.texcoord_set);
        config.lumens_per_watt = self.lumens_per_watt.or(config.lumens_per_watt);
        config.format = self.format.unwrap_or(config.format);
        config.exposure = self.exposure.or(config.exposure);
        if let Some(out) = &self.out {
            config.out = out.clone();
        }
        self.apply_options(config);
        let lights = self.lights(config.up)?;
        if !lights.is_empty() {
            config.lights = lights;
        }
        Ok(())
    }

    /// The trace's and the bake's flags put into `config`'s options.
    fn apply_options(&self, config: &mut Config) {
        if let Some(photons) = self.photons {
            config.trace = config.trace.photons(photons);
        }
        if let Some(cells) = self.cells {
            config.beams = Some(config.beams.unwrap_or_default().cells(cells));
        }
        if let Some((width, height)) = self.size {
            config.bake = config.bake.resolution(width, height);
        }
        if let Some(estimator) = self.estimator {
            config.bake = config.bake.estimator(estimator);
        }
    }

    /// The lights of the flags: the sun, the points, the spots.
    fn lights(&self, up: Up) -> Result<Vec<Light>, Failure> {
        let mut lights: Vec<Light> = self.sun(up)?.into_iter().map(Light::from).collect();
        lights.extend(self.points.iter().copied().map(Light::from));
        lights.extend(self.spots.iter().copied().map(Light::from));
        Ok(lights)
    }

    /// The sun of `--sun-direction` or `--sun-azimuth` and `--sun-elevation`, if given.
    fn sun(&self, up: Up) -> Result<Option<DirectionalLight>, Failure> {
        let (direction, flag) = match (self.sun_direction, self.sun_azimuth, self.sun_elevation) {
            (Some(d), _, _) => (d, "--sun-direction"),
            (None, Some(azimuth), Some(elevation)) => {
                let (a, e) = (azimuth.to_radians(), elevation.to_radians());
                // Towards the sun in a Z-up world; the light travels the other way.
                let towards = [e.cos() * a.cos(), e.cos() * a.sin(), e.sin()];
                let z_up = towards.map(|c| -c);
                (up.axis().from_z_up(z_up).to_array(), "--sun-azimuth")
            }
            _ => return Ok(None),
        };
        let irradiance = self.sun_irradiance.unwrap_or([1000.0; 3]);
        let usage = |flag: &str, e: caustics::Error| Failure::Usage(format!("{flag}: {e}"));
        let sun = DirectionalLight::new(direction, irradiance).map_err(|e| {
            let culprit = match e {
                caustics::Error::InvalidLightDirection { .. } => flag,
                _ => "--sun-irradiance",
            };
            usage(culprit, e)
        })?;
        match self.sun_disc {
            Some(degrees) => sun
                .with_angular_diameter(degrees.to_radians())
                .map(Some)
                .map_err(|e| usage("--sun-disc", e)),
            None => Ok(Some(sun)),
        }
    }
}

/// Parses `N` numbers separated by commas.
fn numbers<const N: usize>(text: &str) -> Result<[f32; N], String> {
    let parsed: Vec<f32> = text
        .split(',')
        .map(|t| t.trim().parse::<f32>().map_err(|e| format!("`{t}`: {e}")))
        .collect::<Result<_, _>>()?;
    parsed.try_into().map_err(|got: Vec<f32>| {
        format!(
            "{N} numbers separated by commas expected, {} given",
            got.len()
        )
    })
}

/// `X,Y,Z`.
fn vector(text: &str) -> Result<[f32; 3], String> {
    numbers::<3>(text)
}

/// One value for all three channels, or `R,G,B`.
fn colour(text: &str) -> Result<[f32; 3], String> {
    match text.contains(',') {
        true => numbers::<3>(text),
        false => numbers::<1>(text).map(|[v]| [v; 3]),
    }
}

/// The `:`-separated parts of a light's value, `n` of them.
fn parts(text: &str, n: usize, shape: &str) -> Result<Vec<String>, String> {
    let parts: Vec<String> = text.split(':').map(str::to_owned).collect();
    if parts.len() == n {
        Ok(parts)
    } else {
        Err(format!(
            "{shape} expected ({n} parts separated by `:`), {} given",
            parts.len()
        ))
    }
}

/// `X,Y,Z:I`.
fn point(text: &str) -> Result<PointLight, String> {
    let p = parts(text, 2, "X,Y,Z:I")?;
    PointLight::new(vector(&p[0])?, colour(&p[1])?).map_err(|e| e.to_string())
}

/// `X,Y,Z:DX,DY,DZ:I:INNER:OUTER`, the angles in degrees.
fn spot(text: &str) -> Result<SpotLight, String> {
    let p = parts(text, 5, "X,Y,Z:DX,DY,DZ:I:INNER:OUTER")?;
    let [inner] = numbers::<1>(&p[3])?;
    let [outer] = numbers::<1>(&p[4])?;
    let (position, direction, intensity) = (vector(&p[0])?, vector(&p[1])?, colour(&p[2])?);
    SpotLight::new(
        position,
        direction,
        intensity,
        inner.to_radians(),
        outer.to_radians(),
    )
    .map_err(|e| format!("inner {inner} and outer {outer} degrees: {e}"))
}

/// An `Estimator` by the name the crate gives it, read through its serde so that every
/// estimator the crate has is taken.
fn estimator(text: &str) -> Result<Estimator, String> {
    serde_json::from_value(serde_json::Value::String(text.to_owned())).map_err(|e| e.to_string())
}

/// `N` or `WxH`.
fn size(text: &str) -> Result<(u32, u32), String> {
    let side = |t: &str| t.trim().parse::<u32>().map_err(|e| format!("`{t}`: {e}"));
    match text.split_once(['x', 'X']) {
        Some((w, h)) => Ok((side(w)?, side(h)?)),
        None => side(text).map(|n| (n, n)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use caustics::scene::UpAxis;

    #[test]
    fn values_parse_into_the_crate_types() {
        assert_eq!(vector("1, -2,3.5"), Ok([1.0, -2.0, 3.5]));
        assert_eq!(colour("5"), Ok([5.0; 3]));
        assert!(vector("1,2").unwrap_err().contains("3 numbers"));
        assert_eq!(size("64"), Ok((64, 64)));
        assert_eq!(size("64x32"), Ok((64, 32)));
        assert_eq!(estimator("Beams"), Ok(Estimator::Beams));
        assert!(estimator("beam").unwrap_err().contains("BoundaryCorrected"));
        let p = point("0,0,2:10,20,30").unwrap();
        assert_eq!(p.intensity().to_array(), [10.0, 20.0, 30.0]);
        let s = spot("0,0,3:0,0,-1:50:20:30").unwrap();
        assert_eq!(s.angles(), (20f32.to_radians(), 30f32.to_radians()));
        assert!(spot("0,0,3:0,0,-1:50:30:20").unwrap_err().contains("angle"));
        assert!(point("0,0,2").unwrap_err().contains("X,Y,Z:I"));
    }

    #[test]
    fn the_suns_azimuth_and_elevation_point_it_down_from_that_side() {
        let args = Args::parse_from(["bake", "--sun-azimuth", "90", "--sun-elevation", "30"]);
        let z = args.sun(Up::Z).unwrap().unwrap().direction();
        assert!(
            (z - glam_like([0.0, -0.866_025_4, -0.5]))
                .abs()
                .max_element()
                < 1e-6,
            "{z}"
        );
        let y = args.sun(Up::Y).unwrap().unwrap().direction();
        assert!(
            (y - UpAxis::Y.from_z_up(z)).abs().max_element() < 1e-6,
            "{y}"
        );
    }

    #[test]
    fn flag_lights_replace_the_configs_and_flags_override_it() {
        let mut config = Config {
            lights: vec![PointLight::new([0.0, 0.0, 5.0], [1.0; 3]).unwrap().into()],
            ..Config::default()
        };
        let args = Args::parse_from([
            "bake",
            "s.glb",
            "--spot",
            "0,0,3:0,0,-1:50:20:30",
            "--size",
            "8",
        ]);
        args.apply(&mut config).unwrap();
        assert_eq!(config.lights.len(), 1);
        assert!(matches!(config.lights[0], Light::Spot(_)));
        assert_eq!(config.bake.dimensions(), (8, 8));
        assert_eq!(config.scene, Some(PathBuf::from("s.glb")));
    }

    fn glam_like(v: [f32; 3]) -> caustics::Rgb {
        caustics::Rgb::from_array(v)
    }
}
