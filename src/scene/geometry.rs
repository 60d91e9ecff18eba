//! Rays, the pinhole camera, sphere and plane intersection, and the per-pixel shading pass
//! that produces the diffuse image and the list of specular samples the unit must evaluate.

use super::format::{Camera, Light, Lobe, Object, Rgb, Scene};
use super::vec3::{Vec3, add, cross, dot, length, normalize, scale, sub};
use rayon::prelude::*;

/// Offset along the normal for shadow rays, against self-intersection.
const EPSILON: f64 = 1e-7;

/// One specular evaluation the scene needs: pixel `pixel` lit by light `light` through a
/// surface of material `material`, with the continuous cosine `c` and the radiance weight
/// `weight` (specular colour · light colour · irradiance · N·L) the lobe value multiplies.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Row-major pixel index.
    pub pixel: u32,
    /// Material index.
    pub material: u32,
    /// The cosine the unit sees (R·V or N·H), in (0, 1].
    pub c: f64,
    /// Radiance per unit of lobe value.
    pub weight: Rgb,
}

/// The geometric pass: everything except the specular lobe.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Linear radiance without the specular term (background, ambient, diffuse).
    pub base: Vec<Rgb>,
    /// Pixels whose primary ray hits a front face.
    pub hit_pixels: u64,
    /// Every (pixel, light) pair that is hit, front-facing, lit and has c > 0, in pixel order.
    pub samples: Vec<Sample>,
}

struct View {
    origin: Vec3,
    forward: Vec3,
    right: Vec3,
    up: Vec3,
    half_height: f64,
}

impl View {
    fn new(camera: &Camera) -> Self {
        let forward = normalize(sub(camera.look_at, camera.position));
        let right = normalize(cross(forward, camera.up));
        let up = cross(right, forward);
        View {
            origin: camera.position,
            forward,
            right,
            up,
            half_height: (camera.fov_deg.to_radians() * 0.5).tan(),
        }
    }

    /// Primary ray through the centre of pixel (x, y); y grows downwards.
    fn ray(&self, x: u32, y: u32, width: u32, height: u32) -> Vec3 {
        let aspect = width as f64 / height as f64;
        let px = ((x as f64 + 0.5) / width as f64 * 2.0 - 1.0) * self.half_height * aspect;
        let py = (1.0 - (y as f64 + 0.5) / height as f64 * 2.0) * self.half_height;
        normalize(add(
            self.forward,
            add(scale(self.right, px), scale(self.up, py)),
        ))
    }
}

/// Nearest positive hit distance of a ray with an object, and the geometric normal there.
fn intersect(object: &Object, origin: Vec3, dir: Vec3) -> Option<(f64, Vec3)> {
    match object {
        Object::Sphere { center, radius, .. } => {
            let oc = sub(origin, *center);
            let b = dot(oc, dir);
            let c = dot(oc, oc) - radius * radius;
            let disc = b * b - c;
            if disc < 0.0 {
                return None;
            }
            let root = disc.sqrt();
            let t = if -b - root > EPSILON {
                -b - root
            } else {
                -b + root
            };
            if t <= EPSILON {
                return None;
            }
            let p = add(origin, scale(dir, t));
            Some((t, normalize(sub(p, *center))))
        }
        Object::Plane { point, normal, .. } => {
            let nrm = normalize(*normal);
            let denom = dot(nrm, dir);
            if denom.abs() < 1e-12 {
                return None;
            }
            let t = dot(sub(*point, origin), nrm) / denom;
            (t > EPSILON).then_some((t, nrm))
        }
    }
}

fn nearest(scene: &Scene, origin: Vec3, dir: Vec3) -> Option<(usize, f64, Vec3)> {
    scene
        .objects
        .iter()
        .enumerate()
        .filter_map(|(i, o)| intersect(o, origin, dir).map(|(t, nrm)| (i, t, nrm)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

fn occluded(scene: &Scene, origin: Vec3, dir: Vec3, max_t: f64) -> bool {
    scene
        .objects
        .iter()
        .any(|o| intersect(o, origin, dir).is_some_and(|(t, _)| t < max_t))
}

/// Direction to the light, irradiance scale and distance (∞ for directional).
fn toward_light(light: &Light, p: Vec3) -> (Vec3, Rgb, f64) {
    match light {
        Light::Directional {
            direction,
            colour,
            intensity,
        } => (
            normalize(scale(*direction, -1.0)),
            scale(*colour, *intensity),
            f64::INFINITY,
        ),
        Light::Point {
            position,
            colour,
            intensity,
        } => {
            let to = sub(*position, p);
            let d2 = dot(to, to);
            (normalize(to), scale(*colour, intensity / d2), d2.sqrt())
        }
    }
}

/// The unit's cosine for a lobe placement.
fn cosine(lobe: Lobe, nrm: Vec3, l: Vec3, v: Vec3, n_dot_l: f64) -> f64 {
    match lobe {
        Lobe::Phong => {
            let r = sub(scale(nrm, 2.0 * n_dot_l), l);
            dot(r, v)
        }
        Lobe::Blinn => dot(nrm, normalize(add(l, v))),
    }
    .min(1.0)
}

/// Traces every pixel once (through its centre): the base image and the specular samples.
pub fn trace(scene: &Scene) -> Frame {
    let (width, height) = (scene.image.width, scene.image.height);
    let view = View::new(&scene.camera);
    let rows: Vec<(Vec<Rgb>, u64, Vec<Sample>)> = (0..height)
        .into_par_iter()
        .map(|y| {
            let mut base = Vec::with_capacity(width as usize);
            let mut hits = 0;
            let mut samples = Vec::new();
            for x in 0..width {
                let pixel = y * width + x;
                let dir = view.ray(x, y, width, height);
                let Some((object, t, nrm)) = nearest(scene, view.origin, dir) else {
                    base.push(scene.image.background);
                    continue;
                };
                let v = scale(dir, -1.0);
                if dot(nrm, v) <= 0.0 {
                    // Back face: unlit.
                    base.push([0.0; 3]);
                    continue;
                }
                hits += 1;
                let m = scene.object_material[object];
                let mat = &scene.materials[m];
                let p = add(view.origin, scale(dir, t));
                let lift = add(p, scale(nrm, 1e-6 * (1.0 + length(p))));
                let mut radiance: Rgb =
                    std::array::from_fn(|k| scene.image.ambient[k] * mat.diffuse[k]);
                for light in &scene.lights {
                    let (l, irradiance, dist) = toward_light(light, p);
                    let n_dot_l = dot(nrm, l);
                    if n_dot_l <= 0.0 || irradiance.iter().all(|&e| e <= 0.0) {
                        continue;
                    }
                    if occluded(scene, lift, l, dist) {
                        continue;
                    }
                    if scene.effects.diffuse {
                        for (k, r) in radiance.iter_mut().enumerate() {
                            *r += mat.diffuse[k] / std::f64::consts::PI * irradiance[k] * n_dot_l;
                        }
                    }
                    if scene.effects.specular {
                        let c = cosine(mat.lobe, nrm, l, v, n_dot_l);
                        if c > 0.0 {
                            let weight: Rgb =
                                std::array::from_fn(|k| mat.specular[k] * irradiance[k] * n_dot_l);
                            samples.push(Sample {
                                pixel,
                                material: m as u32,
                                c,
                                weight,
                            });
                        }
                    }
                }
                base.push(radiance);
            }
            (base, hits, samples)
        })
        .collect();
    let mut frame = Frame {
        width,
        height,
        base: Vec::with_capacity((width * height) as usize),
        hit_pixels: 0,
        samples: Vec::new(),
    };
    for (base, hits, samples) in rows {
        frame.base.extend(base);
        frame.hit_pixels += hits;
        frame.samples.extend(samples);
    }
    frame
}
