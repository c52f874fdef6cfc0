//! A small software z-buffer renderer, standing in for the game engine or GPU that applies baked
//! caustic textures: perspective projection, a depth buffer, perspective-correct texture mapping,
//! bilinear filtering, alpha blending, and 3D lines.

use glam::{Vec2, Vec3};
use image::{Rgb, Rgb32FImage};

/// A perspective camera looking from `eye` at a target, z up.
pub struct Camera {
    eye: Vec3,
    right: Vec3,
    up: Vec3,
    forward: Vec3,
    /// `1 / tan(fov_y / 2)`.
    focal: f32,
    aspect: f32,
}

impl Camera {
    pub fn look_at(eye: Vec3, target: Vec3, fov_y_degrees: f32, aspect: f32) -> Self {
        let forward = (target - eye).normalize();
        let right = forward.cross(Vec3::Z).normalize();
        let up = right.cross(forward);
        let focal = 1.0 / (0.5 * fov_y_degrees.to_radians()).tan();
        Self {
            eye,
            right,
            up,
            forward,
            focal,
            aspect,
        }
    }

    /// Normalised device coordinates (x, y in [-1, 1] on screen), the depth key `-1 / z_view`
    /// (affine in screen space, smaller is nearer) and `1 / z_view`; `None` behind the near plane.
    fn project(&self, p: Vec3) -> Option<(Vec3, f32)> {
        let d = p - self.eye;
        let z = d.dot(self.forward);
        if z <= 0.05 {
            return None;
        }
        let x = d.dot(self.right) * self.focal / (self.aspect * z);
        let y = d.dot(self.up) * self.focal / z;
        Some((Vec3::new(x, y, -1.0 / z), 1.0 / z))
    }
}

/// A vertex: world position, texture coordinates (this crate's convention: `v` up, row 0 at
/// `v = 1`) and a colour used where no texture is bound.
#[derive(Clone, Copy)]
pub struct Vertex {
    pub position: Vec3,
    pub uv: Vec2,
    pub colour: Vec3,
}

/// How a triangle is drawn.
pub struct Material<'a> {
    /// Texture multiplied by the vertex colour, if any.
    pub texture: Option<&'a Rgb32FImage>,
    /// Opacity: 1 for opaque; below 1 blends over what is drawn and does not write depth.
    pub alpha: f32,
}

/// A colour buffer (linear RGB) with a depth buffer.
pub struct Target {
    pub width: u32,
    pub height: u32,
    colour: Vec<Vec3>,
    depth: Vec<f32>,
}

impl Target {
    pub fn new(width: u32, height: u32, background: Vec3) -> Self {
        let n = (width * height) as usize;
        Self {
            width,
            height,
            colour: vec![background; n],
            depth: vec![f32::INFINITY; n],
        }
    }

    fn to_screen(&self, cam: &Camera, p: Vec3) -> Option<(Vec3, f32)> {
        // Triangles crossing the near plane are not clipped: the scenes here never have them.
        let (ndc, inv_w) = cam.project(p)?;
        let x = (ndc.x * 0.5 + 0.5) * self.width as f32;
        let y = (0.5 - ndc.y * 0.5) * self.height as f32;
        Some((Vec3::new(x, y, ndc.z), inv_w))
    }

    /// Draws triangles with a depth test, interpolating texture coordinates and colours
    /// perspective-correctly (attributes over w, then divided by the interpolated 1/w).
    pub fn draw(
        &mut self,
        cam: &Camera,
        vertices: &[Vertex],
        triangles: &[[u32; 3]],
        material: &Material<'_>,
    ) {
        let projected: Vec<Option<(Vec3, f32)>> = vertices
            .iter()
            .map(|v| self.to_screen(cam, v.position))
            .collect();
        for tri in triangles {
            let idx = tri.map(|i| i as usize);
            let (Some(a), Some(b), Some(c)) =
                (projected[idx[0]], projected[idx[1]], projected[idx[2]])
            else {
                continue;
            };
            let s = [a.0, b.0, c.0];
            let area =
                (s[1].x - s[0].x) * (s[2].y - s[0].y) - (s[1].y - s[0].y) * (s[2].x - s[0].x);
            if area.abs() < 1e-12 {
                continue;
            }
            let lo = s[0].min(s[1]).min(s[2]).max(Vec3::ZERO);
            let hi = s[0].max(s[1]).max(s[2]).min(Vec3::new(
                self.width as f32 - 1.0,
                self.height as f32 - 1.0,
                0.0,
            ));
            let inv_w = [a.1, b.1, c.1];
            let v = idx.map(|i| vertices[i]);
            for py in lo.y.floor() as u32..=hi.y.ceil().max(0.0) as u32 {
                for px in lo.x.floor() as u32..=hi.x.ceil().max(0.0) as u32 {
                    if px >= self.width || py >= self.height {
                        continue;
                    }
                    let p = Vec2::new(px as f32 + 0.5, py as f32 + 0.5);
                    let edge = |i: usize, j: usize| {
                        (s[j].x - s[i].x) * (p.y - s[i].y) - (s[j].y - s[i].y) * (p.x - s[i].x)
                    };
                    let w = [edge(1, 2) / area, edge(2, 0) / area, edge(0, 1) / area];
                    if w.iter().any(|&x| x < 0.0) {
                        continue;
                    }
                    let z = w[0] * s[0].z + w[1] * s[1].z + w[2] * s[2].z;
                    let slot = (py * self.width + px) as usize;
                    if z >= self.depth[slot] {
                        continue;
                    }
                    // Perspective-correct weights.
                    let pw = [w[0] * inv_w[0], w[1] * inv_w[1], w[2] * inv_w[2]];
                    let sum = pw[0] + pw[1] + pw[2];
                    let pc = pw.map(|x| x / sum);
                    let uv = v[0].uv * pc[0] + v[1].uv * pc[1] + v[2].uv * pc[2];
                    let mut colour =
                        v[0].colour * pc[0] + v[1].colour * pc[1] + v[2].colour * pc[2];
                    if let Some(tex) = material.texture {
                        colour *= sample(tex, uv);
                    }
                    if material.alpha >= 1.0 {
                        self.colour[slot] = colour;
                        self.depth[slot] = z;
                    } else {
                        self.colour[slot] =
                            colour * material.alpha + self.colour[slot] * (1.0 - material.alpha);
                    }
                }
            }
        }
    }

    /// Draws a 3D line segment, depth-tested against what is drawn, blended with `alpha`.
    pub fn line(&mut self, cam: &Camera, a: Vec3, b: Vec3, colour: Vec3, alpha: f32) {
        let (Some((sa, _)), Some((sb, _))) = (self.to_screen(cam, a), self.to_screen(cam, b))
        else {
            return;
        };
        let steps = (sb - sa).truncate().length().ceil().max(1.0) as u32;
        for i in 0..=steps {
            let t = i as f32 / steps as f32;
            let s = sa + (sb - sa) * t;
            let (px, py) = (s.x as i64, s.y as i64);
            if px < 0 || py < 0 || px >= i64::from(self.width) || py >= i64::from(self.height) {
                continue;
            }
            let slot = (py as u32 * self.width + px as u32) as usize;
            if s.z <= self.depth[slot] + 1e-4 {
                self.colour[slot] = colour * alpha + self.colour[slot] * (1.0 - alpha);
            }
        }
    }

    /// The colour buffer as a linear float image.
    pub fn image(&self) -> Rgb32FImage {
        Rgb32FImage::from_fn(self.width, self.height, |x, y| {
            Rgb(self.colour[(y * self.width + x) as usize].to_array())
        })
    }
}

/// Bilinear sample of `tex` at `uv` (clamped), with row 0 at `v = 1`.
pub fn sample(tex: &Rgb32FImage, uv: Vec2) -> Vec3 {
    let (w, h) = (tex.width() as f32, tex.height() as f32);
    let x = (uv.x * w - 0.5).clamp(0.0, w - 1.0);
    let y = ((1.0 - uv.y) * h - 0.5).clamp(0.0, h - 1.0);
    let (x0, y0) = (x.floor() as u32, y.floor() as u32);
    let (x1, y1) = (
        (x0 + 1).min(tex.width() - 1),
        (y0 + 1).min(tex.height() - 1),
    );
    let (fx, fy) = (x - x0 as f32, y - y0 as f32);
    let px = |x, y| Vec3::from_array(tex.get_pixel(x, y).0);
    let top = px(x0, y0) * (1.0 - fx) + px(x1, y0) * fx;
    let bottom = px(x0, y1) * (1.0 - fx) + px(x1, y1) * fx;
    top * (1.0 - fy) + bottom * fy
}
