//! Lightmaps through a mesh's own texture coordinates: uniform light bakes uniform on flat,
//! cylindrical and spherical receivers with seams; the texture integrates to the landed power;
//! gutters hold their neighbours' values; a seam shows no step.

use std::f32::consts::{PI, TAU};
use std::sync::Arc;

use caustics::bake::{BakeOptions, Baker, CausticTexture, Estimator, texel_coverage};
use caustics::photon_map::PhotonMap;
use caustics::scene::{
    DirectionalLight, Material, Object, ObjectId, Scene, SurfaceMapping, UvMapping, surfaces,
};
use caustics::trace::{Beam, BeamOptions, TraceOptions, trace_beams, trace_photons};
use glam::{Vec2, Vec3};

/// An object of triangles, each with its own corners' texture coordinates, mapped through them.
fn uv_object(positions: Vec<Vec3>, triangles: Vec<[u32; 3]>, uvs: Vec<Vec2>) -> Object {
    let object = Object::new(positions, triangles, Material::receiver()).unwrap();
    let mapping = UvMapping::per_corner(&object, uvs.iter().copied()).unwrap();
    object.with_mapping(Arc::new(mapping))
}

/// A cylinder wall about the z axis from `z0` to `z1`, facing out, unwrapped onto
/// `[u0, u1] x [v0, v1]` with its seam at angle 0.
fn cylinder(segments: u32, rings: u32, radius: f32, (z0, z1): (f32, f32), uv: [f32; 4]) -> Object {
    let [u0, u1, v0, v1] = uv;
    let mut positions = Vec::new();
    for j in 0..=rings {
        for i in 0..segments {
            let phi = TAU * i as f32 / segments as f32;
            let z = z0 + (z1 - z0) * j as f32 / rings as f32;
            positions.push(Vec3::new(radius * phi.cos(), radius * phi.sin(), z));
        }
    }
    let (mut triangles, mut uvs) = (Vec::new(), Vec::new());
    let at = |i: u32, j: u32| j * segments + i % segments;
    let uv_of = |i: u32, j: u32| {
        Vec2::new(
            u0 + (u1 - u0) * i as f32 / segments as f32,
            v0 + (v1 - v0) * j as f32 / rings as f32,
        )
    };
    for j in 0..rings {
        for i in 0..segments {
            let (a, b, c, d) = ((i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1));
            for tri in [[a, b, c], [a, c, d]] {
                triangles.push(tri.map(|(i, j)| at(i, j)));
                uvs.extend(tri.map(|(i, j)| uv_of(i, j)));
            }
        }
    }
    uv_object(positions, triangles, uvs)
}

/// A sphere of `radius` about the origin, facing out: its northern hemisphere unwrapped
/// (longitude, colatitude) onto the left half of the texture and its southern onto the right
/// half, a gutter between them.
fn sphere(segments: u32, rings: u32, radius: f32) -> Object {
    let point = |i: u32, j: u32| {
        let (phi, theta) = (
            TAU * i as f32 / segments as f32,
            PI * j as f32 / rings as f32,
        );
        radius
            * Vec3::new(
                theta.sin() * phi.cos(),
                theta.sin() * phi.sin(),
                theta.cos(),
            )
    };
    let half = rings / 2;
    let uv_of = |i: u32, j: u32| {
        let u = i as f32 / segments as f32;
        if j <= half && j * 2 <= rings {
            let v = j as f32 / half as f32;
            Vec2::new(0.02 + 0.46 * u, 0.98 - 0.96 * v)
        } else {
            let v = (j - half) as f32 / half as f32;
            Vec2::new(0.52 + 0.46 * u, 0.98 - 0.96 * v)
        }
    };
    let (mut positions, mut triangles, mut uvs) = (Vec::new(), Vec::new(), Vec::new());
    for j in 0..rings {
        for i in 0..segments {
            let (a, b, c, d) = ((i, j), (i, j + 1), (i + 1, j + 1), (i + 1, j));
            // Rows below the equator take their corners' coordinates in the southern chart.
            let south = j >= half;
            let uv = |(i, j): (u32, u32)| {
                if south && j == half {
                    let u = i as f32 / segments as f32;
                    Vec2::new(0.52 + 0.46 * u, 0.98)
                } else {
                    uv_of(i, j)
                }
            };
            for tri in [[a, b, c], [a, c, d]] {
                let p = tri.map(|(i, j)| point(i, j));
                if (p[1] - p[0]).cross(p[2] - p[0]).length() < 1e-6 {
                    continue; // the fan's sliver at a pole
                }
                let base = positions.len() as u32;
                positions.extend(p);
                triangles.push([base, base + 1, base + 2]);
                uvs.extend(tri.map(uv));
            }
        }
    }
    uv_object(positions, triangles, uvs)
}

/// A flat 2 x 1 floor of 8 x 4 cells, its left half's triangles laid out upright in the bottom
/// left of the texture and its right half's turned a quarter and mirrored in the top right.
fn floor_in_two_charts() -> Object {
    let floor = surfaces::height_field(
        8,
        4,
        Vec2::ZERO,
        Vec2::new(2.0, 1.0),
        |_, _| 0.0,
        Material::receiver(),
    )
    .unwrap();
    let mut uvs = Vec::new();
    for e in 0..floor.elements().len() {
        let vertices = floor.element_vertices(e);
        let centre: Vec3 = vertices
            .iter()
            .map(|&v| floor.positions()[v as usize])
            .sum::<Vec3>()
            / 3.0;
        for &v in vertices {
            let p = floor.positions()[v as usize];
            uvs.push(if centre.x < 1.0 {
                Vec2::new(0.05 + 0.4 * p.x, 0.05 + 0.4 * p.y)
            } else {
                Vec2::new(0.55 + 0.4 * p.y, 0.5 + 0.4 * (p.x - 1.0))
            });
        }
    }
    let mapping = UvMapping::per_corner(&floor, uvs).unwrap();
    floor.with_mapping(Arc::new(mapping))
}

/// Every element of `object` lit uniformly: a beam over each with the power of `irradiance`.
fn uniform_beams(id: ObjectId, object: &Object, irradiance: f32) -> Vec<Beam> {
    (0..object.elements().len())
        .map(|e| {
            let v = object.element_vertices(e);
            let p = |k: usize| object.positions()[v[k] as usize];
            let element = &object.elements()[e];
            // A triangle repeats its third corner; a quad takes its four.
            let last = if v.len() > 3 { p(3) } else { p(2) };
            Beam {
                object: id,
                element: e as u32,
                corners: [p(0), p(1), p(2), last],
                power: Vec3::splat(irradiance * element.area()),
                direction: -element.normal(),
                spread: [Vec3::ZERO; 2],
            }
        })
        .collect()
}

/// The texture's integral over the surface (each covered texel's radiance times its area, times
/// pi: the irradiance of a white Lambertian receiver), per channel, in f64.
fn integral(texture: &CausticTexture, mapping: &dyn SurfaceMapping) -> f64 {
    let (w, h) = (texture.width(), texture.height());
    let coverage = texel_coverage(mapping, w, h).unwrap();
    coverage
        .iter()
        .enumerate()
        .filter_map(|(t, c)| {
            let c = c.as_ref()?;
            let (x, y) = (t as u32 % w, t as u32 / w);
            Some(f64::from(texture.texel(x, y).x) * f64::from(c.area) * std::f64::consts::PI)
        })
        .sum()
}

/// Checks a bake of uniform irradiance `e`: every covered texel within 1% of `e / pi`, gutter
/// texels (uncovered, next to covered ones) the mean of their covered neighbours, texels beyond
/// the gutter zero, and the integral the landed power within 1e-4.
fn check_uniform(
    name: &str,
    baker: &Baker,
    texture: &CausticTexture,
    object: &Object,
    e: f32,
    landed: f64,
) {
    check_uniform_within(name, baker, texture, object, e, landed, &|_| true, true);
}

/// [`check_uniform`] for the covered texels whose surface points `keep` accepts.
#[allow(clippy::too_many_arguments)] // the bake, what it should hold, and which texels to check
fn check_uniform_within(
    name: &str,
    baker: &Baker,
    texture: &CausticTexture,
    object: &Object,
    e: f32,
    landed: f64,
    keep: &dyn Fn(Vec3) -> bool,
    require_partial: bool,
) {
    let points = texel_coverage(
        object.surface_mapping().unwrap(),
        texture.width(),
        texture.height(),
    )
    .unwrap();
    let (w, h) = (texture.width(), texture.height());
    let want = e / PI;
    let coverage = baker.coverage();
    let (mut covered, mut partial, mut gutter) = (0, 0, 0);
    for y in 0..h {
        for x in 0..w {
            let t = (y * w + x) as usize;
            let v = texture.texel(x, y).x;
            if coverage[t] > 0.0 {
                if !keep(points[t].unwrap().point.position) {
                    continue;
                }
                covered += 1;
                partial += usize::from(coverage[t] < 1.0);
                assert!(
                    (v - want).abs() <= 0.01 * want,
                    "{name}: texel ({x}, {y}) of coverage {}: {v} against {want}",
                    coverage[t]
                );
            } else {
                let neighbours: Vec<f32> = (-1i32..=1)
                    .flat_map(|dy| (-1i32..=1).map(move |dx| (dx, dy)))
                    .filter_map(|(dx, dy)| {
                        let (nx, ny) = (x as i32 + dx, y as i32 + dy);
                        (nx >= 0
                            && ny >= 0
                            && nx < w as i32
                            && ny < h as i32
                            && coverage[(ny as u32 * w + nx as u32) as usize] > 0.0)
                            .then(|| texture.texel(nx as u32, ny as u32).x)
                    })
                    .collect();
                if !neighbours.is_empty() {
                    gutter += 1;
                    let mean = neighbours.iter().map(|&n| f64::from(n)).sum::<f64>()
                        / neighbours.len() as f64;
                    assert!(
                        (f64::from(v) - mean).abs() <= 1e-5 * mean,
                        "{name}: gutter texel ({x}, {y}): {v} against {mean}"
                    );
                }
            }
        }
    }
    assert!(
        covered > 0 && gutter > 0,
        "{name}: {covered} covered, {gutter} gutter"
    );
    // Texels cut by a chart's edge are checked too, where `keep` takes them.
    if require_partial {
        assert!(partial > 0, "{name}: no texel cut by a chart's edge");
    }
    let got = integral(texture, object.surface_mapping().unwrap());
    assert!(
        (got - landed).abs() <= 1e-4 * landed,
        "{name}: integral {got} against landed {landed}"
    );
}

#[test]
fn uniform_light_bakes_uniform_on_flat_cylindrical_and_spherical_charts() {
    let e = 250.0;
    let receivers = [
        ("floor", floor_in_two_charts(), (64, 64)),
        (
            "cylinder",
            cylinder(96, 6, 0.7, (0.0, 1.5), [0.03, 0.97, 0.2, 0.8]),
            (128, 48),
        ),
        ("sphere", sphere(48, 24, 1.0), (128, 64)),
    ];
    for (name, object, (w, h)) in receivers {
        let mut scene = Scene::new();
        let id = scene.add_object(object.clone());
        let beams = uniform_beams(id, &object, e);
        let landed: f64 = beams.iter().map(|b| f64::from(b.power.x)).sum();
        let map = PhotonMap::default().with_beams(beams).unwrap();
        let options = BakeOptions::default()
            .resolution(w, h)
            .estimator(Estimator::Beams);
        let baker = Baker::new(&scene, id, &options).unwrap();
        let texture = baker.bake(&map).unwrap();
        check_uniform(name, &baker, &texture, &object, e, landed);
        // Beyond the gutter, zero.
        let far = BakeOptions::default()
            .resolution(w, h)
            .estimator(Estimator::Beams)
            .gutter(1);
        let baker = Baker::new(&scene, id, &far).unwrap();
        let texture = baker.bake(&map).unwrap();
        let zeros = baker
            .coverage()
            .iter()
            .enumerate()
            .filter(|&(t, &c)| c == 0.0 && texture.texel(t as u32 % w, t as u32 / w).x == 0.0);
        assert!(
            zeros.count() > 0,
            "{name}: no texel beyond a 1-texel gutter is zero"
        );
    }
}

/// A flat slab of water over a receiver, lit by a directional light `tilt` from the vertical.
fn under_water(receiver: Object, tilt: f32) -> (Scene, ObjectId) {
    let mut scene = Scene::new();
    let water = surfaces::rectangle(
        Vec2::splat(-4.0),
        Vec2::splat(4.0),
        3.0,
        Material::refractive(1.33).unwrap(),
    )
    .unwrap();
    scene.add_object(water);
    let id = scene.add_object(receiver);
    let d = Vec3::new(-tilt.sin(), 0.0, -tilt.cos());
    scene.add_light(DirectionalLight::new(d, Vec3::splat(1000.0)).unwrap());
    (scene, id)
}

#[test]
fn traced_beams_through_water_bake_a_two_chart_floor_uniform() {
    let (scene, id) = under_water(floor_in_two_charts(), 0.5);
    let traced = trace_beams(
        &scene,
        &TraceOptions::default(),
        &BeamOptions::default().cells(80_000),
    )
    .unwrap();
    let map = PhotonMap::build_beams(traced).unwrap();
    let landed: f64 = map
        .beams_on(id)
        .iter()
        .map(|b| f64::from(b.power.x))
        .sum::<f64>()
        + map
            .photons_on(id)
            .iter()
            .map(|p| f64::from(p.power.x))
            .sum::<f64>();
    // The irradiance below flat water: the light's, refracted, on the floor.
    let floor_area = 2.0;
    let e = (landed / floor_area) as f32;
    let options = BakeOptions::default()
        .resolution(64, 64)
        .estimator(Estimator::Beams);
    let baker = Baker::new(&scene, id, &options).unwrap();
    let texture = baker.bake(&map).unwrap();
    let object = scene.object(id).unwrap().clone();
    // Cells that part over an edge of the floor's triangles (its rim, the cells' sides and
    // diagonals, the seam between the charts) end as photons at the subdivision limit, each
    // put whole in one texel: the texels within one of an edge hold their noise, the rest are
    // the beams' exact deposits.
    let inner = |p: Vec3| {
        let cell = 0.25;
        let margin = 0.04;
        let (fx, fy) = (p.x / cell, p.y / cell);
        let to_line = |f: f32| (f - f.round()).abs() * cell;
        let to_diagonal = ((fx - fy) - (fx - fy).round()).abs() * cell / std::f32::consts::SQRT_2;
        to_line(fx) > margin && to_line(fy) > margin && to_diagonal > margin
    };
    check_uniform_within(
        "floor under water",
        &baker,
        &texture,
        &object,
        e,
        landed,
        &inner,
        false,
    );
}

/// The mean over rows of texel column `x`, in f64.
fn column_mean(t: &CausticTexture, x: u32, rows: std::ops::Range<u32>) -> f64 {
    let n = rows.len() as f64;
    rows.map(|y| f64::from(t.texel(x, y).x)).sum::<f64>() / n
}

#[test]
fn a_cylinder_wall_shows_no_step_at_its_seam() {
    // Lit from +x through water: the irradiance peaks at angle 0, where the chart's two ends
    // meet, and is even about it, so the texels either side of the seam have equal means.
    let wall = cylinder(128, 4, 0.6, (0.0, 1.2), [0.0, 1.0, 0.1, 0.9]);
    let (scene, id) = under_water(wall, 0.7);
    let (w, h) = (128, 32);
    let rows = 8..24;
    // Beams: on a curved wall the cells parting between facets end as photons at the
    // subdivision limit, so enough cells that their noise is below the bound.
    let traced = trace_beams(
        &scene,
        &TraceOptions::default(),
        &BeamOptions::default().cells(640_000),
    )
    .unwrap();
    let map = PhotonMap::build_beams(traced).unwrap();
    let beams = Baker::new(
        &scene,
        id,
        &BakeOptions::default()
            .resolution(w, h)
            .estimator(Estimator::Beams),
    )
    .unwrap()
    .bake(&map)
    .unwrap();
    let (first, last) = (
        column_mean(&beams, 0, rows.clone()),
        column_mean(&beams, w - 1, rows.clone()),
    );
    assert!(
        first > 0.0 && (first - last).abs() <= 1e-3 * first,
        "beams: {first} against {last}"
    );
    // Photons, k nearest: the seam's step within the estimator's own noise, taken as the
    // steps between neighbouring columns on either side of it.
    let photons = trace_photons(&scene, &TraceOptions::default().photons(400_000))
        .unwrap()
        .photons;
    let map = PhotonMap::build(photons).unwrap();
    let knn = Baker::new(
        &scene,
        id,
        &BakeOptions::default().resolution(w, h).neighbours(64),
    )
    .unwrap()
    .bake(&map)
    .unwrap();
    let step = |a: u32, b: u32| {
        (column_mean(&knn, a, rows.clone()) - column_mean(&knn, b, rows.clone())).abs()
    };
    let seam = step(0, w - 1);
    let noise = (1..5)
        .map(|x| step(x, x + 1))
        .chain((w - 6..w - 2).map(|x| step(x, x + 1)))
        .fold(0.0, f64::max);
    let level = column_mean(&knn, 0, rows.clone());
    assert!(
        level > 0.0 && seam <= 1.5 * noise.max(1e-3 * level),
        "k nearest: step {seam} at the seam, {noise} elsewhere, level {level}"
    );
}

#[test]
fn beams_spanning_an_edge_between_charts_land_in_each_chart_with_their_share() {
    // Beams in a grid not aligned with the floor's triangles: many span triangle edges, and the
    // column at x = 1 spans the edge between the two charts.
    let object = floor_in_two_charts();
    let mut scene = Scene::new();
    let id = scene.add_object(object.clone());
    let e = 100.0;
    let (nx, ny) = (13, 6);
    let mut beams = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            let (x0, x1) = (2.0 * i as f32 / nx as f32, 2.0 * (i + 1) as f32 / nx as f32);
            let (y0, y1) = (j as f32 / ny as f32, (j + 1) as f32 / ny as f32);
            let (cx, cy) = ((x0 + x1) / 2.0 / 0.25, (y0 + y1) / 2.0 / 0.25);
            let (ci, cj) = (cx.floor() as u32, cy.floor() as u32);
            let below = cx - cx.floor() > cy - cy.floor();
            let element = 2 * (cj * 8 + ci) + u32::from(!below);
            beams.push(Beam {
                object: id,
                element,
                corners: [
                    Vec3::new(x0, y0, 0.0),
                    Vec3::new(x1, y0, 0.0),
                    Vec3::new(x1, y1, 0.0),
                    Vec3::new(x0, y1, 0.0),
                ],
                power: Vec3::splat(e * (x1 - x0) * (y1 - y0)),
                direction: Vec3::NEG_Z,
                spread: [Vec3::ZERO; 2],
            });
        }
    }
    let landed: f64 = beams.iter().map(|b| f64::from(b.power.x)).sum();
    let map = PhotonMap::default().with_beams(beams).unwrap();
    let options = BakeOptions::default()
        .resolution(64, 64)
        .estimator(Estimator::Beams);
    let baker = Baker::new(&scene, id, &options).unwrap();
    let texture = baker.bake(&map).unwrap();
    check_uniform("spanning beams", &baker, &texture, &object, e, landed);
}

#[test]
fn charts_of_two_planes_meeting_inside_a_texel_keep_each_ones_flux() {
    // A floor and a wall standing on its edge, the wall unfolded beside the floor in the atlas:
    // the charts meet at u = 0.45, inside texel column 7 of 16.
    let positions = vec![
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(1.0, 1.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
        Vec3::new(1.0, 0.0, 0.5),
        Vec3::new(1.0, 1.0, 0.5),
    ];
    let quads = vec![[0u32, 1, 2, 3], [1, 4, 5, 2]];
    let uv = |p: Vec3| {
        if p.x < 1.0 || p.z == 0.0 {
            Vec2::new(0.1 + 0.35 * p.x, 0.1 + 0.35 * p.y)
        } else {
            Vec2::new(0.45 + 0.35 * p.z, 0.1 + 0.35 * p.y)
        }
    };
    let corner_uvs: Vec<Vec2> = quads
        .iter()
        .flatten()
        .map(|&v| uv(positions[v as usize]))
        .collect();
    let object = Object::new(positions, quads, Material::receiver()).unwrap();
    assert_eq!(object.elements()[1].normal(), Vec3::NEG_X);
    let mapping = UvMapping::per_corner(&object, corner_uvs).unwrap();
    let object = object.with_mapping(Arc::new(mapping));
    let mut scene = Scene::new();
    let id = scene.add_object(object.clone());
    let e = 40.0;
    let mut beams = uniform_beams(id, &object, e);
    // Each lit from its front: down onto the floor, along +x onto the wall.
    beams[0].direction = Vec3::NEG_Z;
    beams[1].direction = Vec3::X;
    let landed: f64 = beams.iter().map(|b| f64::from(b.power.x)).sum();
    let map = PhotonMap::default().with_beams(beams).unwrap();
    let options = BakeOptions::default()
        .resolution(16, 16)
        .estimator(Estimator::Beams);
    let baker = Baker::new(&scene, id, &options).unwrap();
    let texture = baker.bake(&map).unwrap();
    check_uniform("floor and wall", &baker, &texture, &object, e, landed);
}

/// A chart too small to bake (its texture coordinates within a subnormal square, which
/// a bake keeping the energy once turned black without a word) is refused with an error naming the element; a
/// small chart above `UvMapping::MIN_TRIANGLE_AREA` is fine.
#[test]
fn a_chart_too_small_to_bake_is_refused() {
    let floor = surfaces::rectangle(Vec2::ZERO, Vec2::ONE, 0.0, Material::receiver()).unwrap();
    let scaled = |s: f32| -> Vec<Vec2> {
        floor
            .positions()
            .iter()
            .map(|p| Vec2::new(p.x, p.y) * s)
            .collect()
    };
    for s in [1e-40f32, 1e-20, 1e-9] {
        let e = UvMapping::per_vertex(&floor, scaled(s)).unwrap_err();
        assert!(
            matches!(e, caustics::Error::InvalidUvs { element: 0, reason } if reason.contains("MIN_TRIANGLE_AREA")),
            "{s}: {e:?}"
        );
    }
    let small = UvMapping::per_vertex(&floor, scaled(1e-3)).unwrap();
    let point = small.surface_point(Vec2::splat(0.5e-3)).unwrap();
    assert!((point.position - Vec3::new(0.5, 0.5, 0.0)).length() < 1e-4);
    assert!(0.5 * 1e-3f64 * 1e-3 > f64::from(UvMapping::MIN_TRIANGLE_AREA));
}
