//! What the photon estimates are worth: the default (`Estimator::Auto` on photons) unbiased for
//! uniform random photons, everywhere on the receiver including its border, and in flux on the
//! faceted pool; a chart's first texel row within noise of the rows inside it.

use std::sync::Arc;

use caustics::bake::{BakeOptions, Baker, Estimator, bake_texture};
use caustics::photon_map::PhotonMap;
use caustics::scene::{DirectionalLight, Material, ObjectId, Scene, UvMapping, surfaces};
use caustics::trace::{Normals, Photon, TraceOptions, trace_photons};
use caustics_examples as common;
use glam::{Vec2, Vec3};

/// SplitMix64: uniform numbers in `[0, 1)`.
struct Random(u64);

impl Random {
    fn next(&mut self) -> f32 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 40) as f32 / (1u64 << 24) as f32
    }
}

/// `n` photons of total power 1 W (1 W/m^2) at independent uniform random points of the unit
/// square floor `floor`, arriving straight down: a Poisson field, as far as `n` is fixed.
fn uniform_photons(floor: ObjectId, n: usize, seed: u64) -> Vec<Photon> {
    let mut random = Random(seed);
    (0..n)
        .map(|_| Photon {
            position: Vec3::new(random.next(), random.next(), 0.0),
            direction: Vec3::NEG_Z,
            power: Vec3::splat(1.0 / n as f32),
            object: floor,
            element: 0,
        })
        .collect()
}

/// The mean texel, in units of the exact one (`1 / pi` for 1 W/m^2 on a white floor), of the
/// texels of `texels` whose index `keep` takes.
fn mean(texels: &[f32], keep: impl Fn(usize) -> bool) -> (f64, usize) {
    let (mut sum, mut n) = (0.0, 0);
    for (i, t) in texels.chunks(3).enumerate() {
        if keep(i) {
            sum += f64::from(t[0]);
            n += 1;
        }
    }
    (sum / n as f64 * std::f64::consts::PI, n)
}

/// For `n` uniform random photons the `k`-th nearest's distance `r` has `lambda pi r^2`
/// distributed as Gamma(k, 1), so `E[k / (pi r^2)] = lambda k / (k - 1)`: the paper's estimate is
/// biased high by `k / (k - 1)`, the farthest at half weight by `(k - 1/2) / (k - 1)`, and `Auto`,
/// the farthest not counted, is unbiased. Each texel's estimate has a relative deviation of
/// `1 / sqrt(k - 2)` (`Auto`); at 16 photons per texel the discs of texels do not overlap, so the
/// mean of the 16,384 texels is within `4 / sqrt(14 * 16384)`, 0.27%, of its expectation: the
/// tolerance of 0.5% holds it apart from the bias of `1 / (k - 1)`, 6.7%, by far.
#[test]
fn the_default_is_unbiased_for_uniform_random_photons_up_to_the_border() {
    let mut scene = Scene::new();
    let floor = scene
        .add_object(surfaces::rectangle(Vec2::ZERO, Vec2::ONE, 0.0, Material::receiver()).unwrap());
    let side = 128u32;
    let map = PhotonMap::build(uniform_photons(floor, 16 * (side * side) as usize, 7)).unwrap();
    let k = 16usize;
    let bake = |e: Estimator| {
        let options = BakeOptions::default()
            .resolution(side, side)
            .neighbours(k)
            .estimator(e);
        bake_texture(&scene, floor, &map, &options).unwrap()
    };
    let w = side as usize;
    // Texels more than 2 from the floor's sides: no disc reaches past them.
    let inside = |i: usize| (2..w - 2).contains(&(i % w)) && (2..w - 2).contains(&(i / w));
    let auto = bake(Estimator::Auto);
    let (all, _) = mean(auto.image().as_raw(), |_| true);
    let (interior, _) = mean(auto.image().as_raw(), inside);
    let border = mean(auto.image().as_raw(), |i| !inside(i)).0;
    println!("Auto: all {all:.4}, interior {interior:.4}, border ring {border:.4}");
    assert!((interior - 1.0).abs() < 0.005, "interior {interior}");
    assert!((all - 1.0).abs() < 0.005, "all texels {all}");
    // The 2-texel ring on the border: 1,008 texels, within 4 / sqrt(14 * 1008), 3%.
    assert!((border - 1.0).abs() < 0.03, "border ring {border}");
    let kf = k as f64;
    for (e, bias) in [
        (Estimator::Paper, kf / (kf - 1.0)),
        (Estimator::BoundaryCorrected, (kf - 0.5) / (kf - 1.0)),
    ] {
        let (got, _) = mean(bake(e).image().as_raw(), inside);
        println!("{e:?}: interior {got:.4}, expected bias {bias:.4}");
        assert!(
            (got / bias - 1.0).abs() < 0.005,
            "{e:?}: {got} against {bias}"
        );
    }
}

/// A 1 m x 1 m floor laid out on `[0.03, 0.47]^2` of a 256 x 256 lightmap (its chart's edges
/// cut texels), `n` uniform random photons on it.
fn chart_floor(n: usize) -> (Scene, ObjectId, PhotonMap) {
    let floor = surfaces::rectangle(Vec2::ZERO, Vec2::ONE, 0.0, Material::receiver()).unwrap();
    let uvs: Vec<Vec2> = floor
        .positions()
        .iter()
        .map(|p| Vec2::splat(0.03) + 0.44 * p.truncate())
        .collect();
    let mapping = UvMapping::per_vertex(&floor, uvs).unwrap();
    let mut scene = Scene::new();
    let floor = scene.add_object(floor.with_mapping(Arc::new(mapping)));
    let map = PhotonMap::build(uniform_photons(floor, n, 3)).unwrap();
    (scene, floor, map)
}

/// Under uniform light a chart's first texel ring (the covered texels beside an uncovered one)
/// and its second are within noise of the texels inside: the k-NN disc of a texel by the chart's
/// edge reaches past the receiver, where no photon lands, and the default divides by the disc's
/// area on the surface only.
///
/// The chart is about 113 texels wide; 4 photons per texel put `k = 16` photons within about
/// 1.1 texels of a texel. A texel's relative deviation is `1 / sqrt(k - 2)` for `Auto` and
/// `1 / sqrt(4)` for the footprint (its own photons, Poisson); a ring of `m` texels averages
/// about `m / 2.3` independent discs for `Auto` (neighbours share photons within 2.3 texels)
/// and `m` for the footprint. The tolerance is 4 such deviations of the ring's mean.
#[test]
fn a_charts_first_texel_row_is_within_noise_of_the_rows_inside() {
    let (scene, floor, map) = chart_floor(4 * 113 * 113);
    for (estimator, sigma, span) in [
        (Estimator::Auto, 1.0 / 14f64.sqrt(), 2.3),
        (Estimator::Footprint, 0.5, 1.0),
    ] {
        let options = BakeOptions::default()
            .resolution(256, 256)
            .estimator(estimator);
        let baker = Baker::new(&scene, floor, &options).unwrap();
        let texture = baker.bake(&map).unwrap();
        let coverage = baker.coverage();
        let w = 256usize;
        let covered = |i: usize| coverage[i] > 0.0;
        let beside = |i: usize, set: &dyn Fn(usize) -> bool| {
            let (c, r) = (i % w, i / w);
            [(0, 1), (2, 1), (1, 0), (1, 2)].iter().any(|&(dc, dr)| {
                let (c, r) = ((c + dc).wrapping_sub(1), (r + dr).wrapping_sub(1));
                c >= w || r >= w || set(r * w + c)
            })
        };
        let first = |i: usize| covered(i) && beside(i, &|j| !covered(j));
        let second = |i: usize| covered(i) && !first(i) && beside(i, &first);
        let inner = |i: usize| covered(i) && !first(i) && !second(i);
        let texels = texture.image().as_raw();
        let (m_first, n_first) = mean(texels, first);
        let (m_second, _) = mean(texels, second);
        let (m_inner, n_inner) = mean(texels, inner);
        let tolerance = 4.0 * sigma / (n_first as f64 / span).sqrt();
        println!(
            "{estimator:?}: first ring {m_first:.4} ({n_first} texels), second {m_second:.4}, \
             inside {m_inner:.4} ({n_inner}), tolerance {tolerance:.4}"
        );
        assert!(n_first > 400 && n_inner > 10_000);
        for (ring, m) in [("first", m_first), ("second", m_second)] {
            assert!(
                (m / m_inner - 1.0).abs() < tolerance,
                "{estimator:?}: the {ring} ring {m} against {m_inner} inside"
            );
        }
        // And inside, the exact answer (1 W/m^2) within the same noise.
        assert!((m_inner - 1.0).abs() < 0.02, "{estimator:?}: {m_inner}");
    }
    // Over `pi r^2` the first ring is darker by far than that noise.
    let options = BakeOptions::default()
        .resolution(256, 256)
        .estimator(Estimator::BoundaryCorrected);
    let baker = Baker::new(&scene, floor, &options).unwrap();
    let texture = baker.bake(&map).unwrap();
    let coverage = baker.coverage();
    let edge = |i: usize| coverage[i] > 0.0 && coverage[i] < 1.0;
    let full = |i: usize| coverage[i] == 1.0;
    let (m_edge, _) = mean(texture.image().as_raw(), edge);
    let (m_full, _) = mean(texture.image().as_raw(), full);
    println!("BoundaryCorrected: the texels cut by the edge {m_edge:.4}, whole ones {m_full:.4}");
    assert!(m_edge < 0.8 * m_full, "{m_edge} against {m_full}");
}

/// The faceted pool (the examples' sea as 64 x 64 quads of flat triangles), light straight down,
/// 1M photons: the default's texture holds the power that landed on the floor, within 0.5% (by
/// its scale to the landed power). The paper's estimate is biased high in flux (its `k / (k - 1)`
/// and the blur at caustic edges).
#[test]
fn the_default_holds_the_landed_power_on_the_faceted_pool() {
    let mut scene = Scene::new();
    let half = Vec2::splat(common::HALF);
    let surface = common::regular_water()
        .mesh(
            64,
            64,
            -half,
            half,
            0.0,
            Material::refractive(1.33).unwrap(),
        )
        .unwrap();
    scene.add_object(surface);
    let floor =
        scene.add_object(surfaces::rectangle(-half, half, 0.0, Material::receiver()).unwrap());
    scene.add_light(DirectionalLight::new(Vec3::NEG_Z, Vec3::splat(1000.0)).unwrap());
    let options = TraceOptions::default()
        .photons(1_000_000)
        .normals(Normals::Flat);
    let (photons, stats) = trace_photons(&scene, &options).unwrap().into_parts();
    let map = PhotonMap::build(photons).unwrap();
    let landed = f64::from(stats.stored_power.x);
    let res = 256u32;
    let flux = |e: Estimator, conserve: Option<bool>| {
        let mut options = BakeOptions::default().resolution(res, res).estimator(e);
        if let Some(c) = conserve {
            options = options.conserve_energy(c);
        }
        let texture = bake_texture(&scene, floor, &map, &options).unwrap();
        let area = (2.0 * f64::from(common::HALF) / f64::from(res)).powi(2);
        // Radiance of a white floor times pi: irradiance, times each texel's area.
        texture
            .image()
            .as_raw()
            .chunks(3)
            .map(|t| f64::from(t[0]))
            .sum::<f64>()
            * std::f64::consts::PI
            * area
            / landed
    };
    let (auto, paper) = (flux(Estimator::Auto, None), flux(Estimator::Paper, None));
    let alone = flux(Estimator::Auto, Some(false));
    println!(
        "flux over landed power: Auto {auto:.5}, its estimate alone {alone:.5}, Paper {paper:.5}"
    );
    assert!((auto - 1.0).abs() < 0.005, "Auto: {auto}");
    assert!(paper > 1.02, "Paper: {paper}");
    // The estimate alone leaves out the farthest of 16: 15/16 of the paper's flux, but for
    // texels reach-limited or by the floor's border; the rest of its excess is the blur at the
    // caustics' edges, which the scale removes.
    assert!(
        (alone / paper / (15.0 / 16.0) - 1.0).abs() < 0.005,
        "{alone} against {paper}"
    );
    assert!(alone > 1.0, "{alone}");
}
