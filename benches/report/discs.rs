//! The flat pool under a sun of 0.53 and 5 degrees across: beams from the elements (one grid
//! along the disc's centre, each beam spread by the disc's image) against the exact texel mean
//! of the disc's light, the faceted water's exact answer summed over many directions of it.

use caustics::scene::DirectionalLight;
use caustics::trace::{BeamOptions, TraceOptions};
use caustics_examples::{self as common, exact};
use glam::Vec3;

use crate::beams::{BeamsRun, job, relative_rms};
use crate::sizes::Sizes;

/// Directions of the disc in its reference, and in the reference's check (half as many).
pub const DISC_REFERENCE_DIRECTIONS: usize = 256;

/// The suns' angular diameters, degrees.
const DIAMETERS: [f32; 2] = [0.53, 5.0];

/// The exact texel-mean radiance of the pool's floor under a disc of uniform radiance
/// `diameter` radians across about `d`, of irradiance `common::IRRADIANCE` across its axis:
/// [`exact::exact`] for `n` directions spread evenly in solid angle over the disc's cap (a
/// sunflower spiral), each of an equal share.
fn disc_exact(pool: &common::PoolScene, d: Vec3, diameter: f32, n: usize, texels: u32) -> Vec<f64> {
    let d = d.normalize().as_dvec3();
    let u = d.cross(glam::DVec3::X).normalize();
    let v = d.cross(u);
    let cos_rim = (0.5 * f64::from(diameter)).cos();
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let mut sum = vec![0.0; (texels * texels) as usize];
    let mut across = 0.0;
    for k in 0..n {
        let cos = 1.0 - (k as f64 + 0.5) / n as f64 * (1.0 - cos_rim);
        let sin = (1.0 - cos * cos).max(0.0).sqrt();
        let phi = k as f64 * golden;
        let dk = d * cos + (u * phi.cos() + v * phi.sin()) * sin;
        // `exact` gives each direction the irradiance across itself; the disc's share of it
        // is `1 / sum cos`, so that together they give the irradiance across the axis.
        across += cos;
        let one = exact::exact(
            &pool.scene,
            pool.water,
            pool.floor,
            dk.as_vec3(),
            1.33,
            texels,
        );
        for (s, x) in sum.iter_mut().zip(one) {
            *s += x;
        }
    }
    sum.iter().map(|s| s / across).collect()
}

/// The flat pool at [`Sizes::beam_cells`] under each sun of [`DIAMETERS`], beams from the
/// elements against [`disc_exact`] of [`DISC_REFERENCE_DIRECTIONS`] directions (and that
/// reference against half as many directions, in `run.disc_references`).
pub fn discs(
    s: &Sizes,
    reps: usize,
    water: &caustics::scene::water::Water,
    run: &mut BeamsRun,
) -> caustics::Result<()> {
    let cells = BeamOptions::default().cells(s.beam_cells);
    for degrees in DIAMETERS {
        let diameter = degrees.to_radians();
        let sun = DirectionalLight::new(common::LIGHT_DIRECTION, Vec3::splat(common::IRRADIANCE))?
            .with_angular_diameter(diameter)?;
        let pool = common::pool_lit(water, s.quads, 0.0, 4, sun)?;
        let reference = |n| disc_exact(&pool, common::LIGHT_DIRECTION, diameter, n, s.texels);
        let fine = reference(DISC_REFERENCE_DIRECTIONS);
        let check = relative_rms(&reference(DISC_REFERENCE_DIRECTIONS / 2), &fine);
        run.disc_references.push((degrees, check));
        let (mut row, v) = job(
            &pool.scene,
            pool.floor,
            TraceOptions::default(),
            Some(cells),
            s.texels,
            reps,
        )?;
        row.what = format!(
            "sun disc {degrees} degrees, beams from the elements ({} cells)",
            common::thousands(s.beam_cells)
        );
        row.size = format!(
            "{} triangles, flat normals, {t} x {t} texels",
            common::thousands(pool.triangles),
            t = s.texels
        );
        row.rms = Some(relative_rms(&v, &fine));
        row.against = "exact texel mean of the disc";
        run.rows.push(row);
    }
    Ok(())
}
