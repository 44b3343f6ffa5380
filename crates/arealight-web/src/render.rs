//! Frames of the page: every pixel a ray cast into the room and, where it
//! meets the floor or the wall, the kernel's D and S there.
//!
//! A frame is one view, or three side by side when a second method is
//! set: the first method, the second, and the difference of their
//! luminance. Frames are rendered a few pixels at a time ([`Renderer::step`])
//! so that the page stays responsive whatever the method costs; a slow
//! method can first run a coarse pass (one pixel in 4 × 4, filling its
//! block) so that something is on screen early.

use arealight::{DVec3, Kernel, Method, Shading, ShadingPoint};
use serde::Serialize;

use crate::colour::{luminance, srgb_encode_u8};
use crate::error::SettingsError;
use crate::scene::{clamp_centre, hit_room, Camera, Face, LightGeometry, Surface};
use crate::settings::Settings;

/// Pixels per side of a block of the coarse pass.
pub const COARSE_BLOCK: u32 = 4;

/// Kernels kept for exponents and methods, so that moving a slider back and
/// forth does not rebuild Chebyshev tables.
const CACHED_KERNELS: usize = 8;

/// Radiance seen where a ray leaves the room.
const BACKGROUND: [f64; 3] = [0.015, 0.015, 0.02];
/// Radiance of the light's back face (it emits from its front only).
const LIGHT_BACK: [f64; 3] = [0.05, 0.05, 0.05];

/// Smallest and largest light size reachable by dragging, metres.
const SIZE_RANGE: [f64; 2] = [0.03, 1.5];
/// Degrees of turn per pixel of mouse motion.
const TURN_PER_PIXEL: f64 = 0.5;
/// Metres the light moves toward the wall per pixel of a push.
const PUSH_PER_PIXEL: f64 = 0.01;

/// What a drag on the canvas does to the light.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DragMode {
    /// Follow the cursor, in the plane through the light's centre facing
    /// the camera.
    Move,
    /// Toward (up) or away from (down) the back wall, along the floor.
    Push,
    /// Horizontal motion turns it about the vertical (yaw), vertical
    /// motion tilts it (pitch).
    Turn,
    /// Scale it by the ratio of the cursor's distances from its centre on
    /// screen.
    Resize,
}

/// How far the current frame is.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Progress {
    /// The whole frame is rendered at full resolution.
    pub done: bool,
    /// The coarse pass is running (the image is blocky).
    pub coarse: bool,
    /// Pixels finished in the current pass (blocks, in the coarse pass).
    pub pixels_done: u32,
    /// Pixels (blocks) of the current pass.
    pub pixels_total: u32,
    /// Pixels (blocks) that ran the kernel in the last [`Renderer::step`].
    pub shaded: u32,
    /// Largest |D₂ − D₁| over the pixels rendered so far (0 with one
    /// method).
    pub max_diffuse_difference: f64,
    /// Largest |S₂ − S₁| over the pixels rendered so far.
    pub max_specular_difference: f64,
}

/// A kernel with what it was built for.
#[derive(Debug, Clone)]
struct CachedKernel {
    exponent: f64,
    method: Method,
    kernel: Kernel,
}

/// The current pass of a frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Pass {
    Coarse,
    Full,
}

/// Renders frames of the page at the current [`Settings`].
#[derive(Debug)]
pub struct Renderer {
    settings: Settings,
    camera: Camera,
    light: LightGeometry,
    /// The first method's kernel.
    first: Kernel,
    /// The second method's, when comparing.
    second: Option<Kernel>,
    /// Kernels built so far, most recent first, at most [`CACHED_KERNELS`].
    cache: Vec<CachedKernel>,
    rgba: Vec<u8>,
    pass: Pass,
    /// The next pixel (block) of the pass, row by row.
    next: u32,
    max_difference: Shading,
}

impl Renderer {
    /// A renderer at `settings`, its first frame not started.
    pub fn new(settings: Settings) -> Result<Self, SettingsError> {
        settings.validate()?;
        let mut cache = Vec::new();
        let (first, second) = kernels_for(&mut cache, &settings)?;
        let mut renderer = Self {
            light: LightGeometry::new(&settings.light)?,
            settings: settings.clone(),
            camera: Camera::default(),
            first,
            second,
            cache,
            rgba: Vec::new(),
            pass: Pass::Full,
            next: 0,
            max_difference: Shading::default(),
        };
        renderer.configure(settings)?;
        Ok(renderer)
    }

    /// Switches to `settings` and restarts the frame; on error nothing
    /// changes.
    pub fn configure(&mut self, settings: Settings) -> Result<(), SettingsError> {
        settings.validate()?;
        let light = LightGeometry::new(&settings.light)?;
        let (first, second) = kernels_for(&mut self.cache, &settings)?;
        let size = (settings.width * settings.panes() * settings.height * 4) as usize;
        if self.rgba.len() != size {
            self.rgba = vec![0; size];
        }
        self.first = first;
        self.second = second;
        self.settings = settings;
        self.light = light;
        self.restart(false);
        Ok(())
    }

    /// The current settings.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// Width of the whole frame in pixels (all views).
    pub fn width(&self) -> u32 {
        self.settings.width * self.settings.panes()
    }

    /// Height of the frame in pixels.
    pub fn height(&self) -> u32 {
        self.settings.height
    }

    /// The frame as 8-bit sRGB RGBA, rows top to bottom.
    pub fn rgba(&self) -> &[u8] {
        &self.rgba
    }

    /// The camera.
    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    /// Starts the frame over, with a coarse pass first if `coarse`.
    pub fn restart(&mut self, coarse: bool) {
        self.pass = if coarse { Pass::Coarse } else { Pass::Full };
        self.next = 0;
        self.max_difference = Shading::default();
    }

    /// Renders more pixels of the current pass (blocks, in the coarse
    /// pass), until `shaded` of them have run the kernel or the frame is
    /// done, and says how far the frame is. The unit is a shaded pixel, not
    /// a row: the kernel's cost is what a caller budgets, it varies across
    /// the image (the background and the light itself cost nearly nothing)
    /// and one pixel of a slow method can take a millisecond.
    pub fn step(&mut self, shaded: u32) -> Progress {
        let w = self.settings.width;
        let mut count = 0;
        while count < shaded.max(1) {
            if self.next >= self.units_in(self.pass) {
                match self.pass {
                    Pass::Coarse => {
                        self.pass = Pass::Full;
                        self.next = 0;
                        self.max_difference = Shading::default();
                    }
                    Pass::Full => break,
                }
            }
            let ran_kernel = match self.pass {
                Pass::Coarse => {
                    let blocks = w.div_ceil(COARSE_BLOCK);
                    self.render_block(self.next % blocks, self.next / blocks)
                }
                Pass::Full => self.render_pixel(self.next % w, self.next / w),
            };
            count += ran_kernel as u32;
            self.next += 1;
        }
        Progress {
            shaded: count,
            ..self.progress()
        }
    }

    /// Renders the whole frame at full resolution.
    pub fn render_frame(&mut self) -> Progress {
        self.restart(false);
        self.step(u32::MAX)
    }

    /// How far the current frame is.
    pub fn progress(&self) -> Progress {
        let total = self.units_in(self.pass);
        Progress {
            done: self.pass == Pass::Full && self.next >= total,
            coarse: self.pass == Pass::Coarse,
            pixels_done: self.next.min(total),
            pixels_total: total,
            shaded: 0,
            max_diffuse_difference: self.max_difference.diffuse,
            max_specular_difference: self.max_difference.specular,
        }
    }

    /// Pixels (blocks) in a pass of the current frame.
    fn units_in(&self, pass: Pass) -> u32 {
        let (w, h) = (self.settings.width, self.settings.height);
        match pass {
            Pass::Coarse => w.div_ceil(COARSE_BLOCK) * h.div_ceil(COARSE_BLOCK),
            Pass::Full => w * h,
        }
    }

    /// One pixel at full resolution; true if it ran the kernel.
    fn render_pixel(&mut self, x: u32, y: u32) -> bool {
        let pixel = self.shade_pixel(x as f64 + 0.5, y as f64 + 0.5);
        self.put(x, y, 1, 1, &pixel);
        pixel.shaded
    }

    /// Block (i, j) of the coarse pass, shaded at its centre; true if it
    /// ran the kernel.
    fn render_block(&mut self, i: u32, j: u32) -> bool {
        let (w, h) = (self.settings.width, self.settings.height);
        let (x, y) = (i * COARSE_BLOCK, j * COARSE_BLOCK);
        let (bw, bh) = (COARSE_BLOCK.min(w - x), COARSE_BLOCK.min(h - y));
        let pixel = self.shade_pixel(x as f64 + 0.5 * bw as f64, y as f64 + 0.5 * bh as f64);
        self.put(x, y, bw, bh, &pixel);
        pixel.shaded
    }

    /// Writes the views of one pixel over a `bw` × `bh` block at (x, y) of
    /// every view.
    fn put(&mut self, x: u32, y: u32, bw: u32, bh: u32, pixel: &Pixel) {
        let gain = self.settings.exposure.exp2();
        let mut views = [encode(pixel.first, gain); 3];
        let count = match pixel.second {
            Some(second) => {
                views[1] = encode(second, gain);
                let delta = self.settings.difference_gain
                    * gain
                    * (luminance(second) - luminance(pixel.first));
                views[2] = encode([delta.max(0.0), 0.0, (-delta).max(0.0)], 1.0);
                3
            }
            None => 1,
        };
        let (w, stride) = (self.settings.width, self.width());
        for (view, rgba) in views[..count].iter().enumerate() {
            for yy in y..y + bh {
                for xx in x..x + bw {
                    let i = ((yy * stride + view as u32 * w + xx) * 4) as usize;
                    self.rgba[i..i + 4].copy_from_slice(rgba);
                }
            }
        }
    }

    /// The radiance of both views at pixel coordinates (x, y) of a view.
    fn shade_pixel(&mut self, x: f64, y: f64) -> Pixel {
        let s = &self.settings;
        let ray = self.camera.ray(x, y, s.width as f64, s.height as f64);
        let surface = hit_room(&ray);
        if let Some((t, face)) = self.light.hit(&ray) {
            if surface.is_none_or(|hit| t < hit.t) {
                let colour = match face {
                    Face::Front => s.light_colour,
                    Face::Back => LIGHT_BACK,
                };
                return Pixel::same(colour, s.compare.is_some());
            }
        }
        let Some(hit) = surface else {
            return Pixel::same(BACKGROUND, s.compare.is_some());
        };
        let Ok(point) = ShadingPoint::new(hit.point, hit.normal, self.camera.eye - hit.point)
        else {
            // The eye is off both surfaces, so the view vector is never
            // zero; were it, the pixel shows the background.
            return Pixel::same(BACKGROUND, s.compare.is_some());
        };
        let albedo = match hit.surface {
            Surface::Floor => s.floor_colour,
            Surface::Wall => s.wall_colour,
        };
        let first = self.first.shade(&self.light.polygon, &point);
        let second = self
            .second
            .as_ref()
            .map(|k| k.shade(&self.light.polygon, &point));
        let colour = |f: Shading| reflected(s, albedo, f);
        if let Some(b) = second {
            let m = &mut self.max_difference;
            m.diffuse = m.diffuse.max((b.diffuse - first.diffuse).abs());
            m.specular = m.specular.max((b.specular - first.specular).abs());
        }
        Pixel {
            shaded: true,
            first: colour(first),
            second: second.map(colour),
        }
    }

    /// Changes the light as a drag from pixel `from` to pixel `to` (view
    /// coordinates) in `mode` would, and restarts the frame. False (and
    /// nothing changed) when the motion does not apply, e.g. a ray parallel
    /// to the drag plane.
    pub fn drag(&mut self, mode: DragMode, from: [f64; 2], to: [f64; 2]) -> bool {
        let mut light = self.settings.light.clone();
        let centre = DVec3::from(light.centre);
        let (w, h) = (self.settings.width as f64, self.settings.height as f64);
        match mode {
            DragMode::Move => {
                let normal = self.camera.forward();
                let r0 = self.camera.ray(from[0], from[1], w, h);
                let r1 = self.camera.ray(to[0], to[1], w, h);
                let (Some(t0), Some(t1)) = (r0.plane(centre, normal), r1.plane(centre, normal))
                else {
                    return false;
                };
                light.centre = clamp_centre(centre + r1.at(t1) - r0.at(t0)).to_array();
            }
            DragMode::Push => {
                let f = self.camera.forward();
                let along = DVec3::new(f.x, f.y, 0.0).normalize_or_zero();
                let offset = (from[1] - to[1]) * PUSH_PER_PIXEL * along;
                light.centre = clamp_centre(centre + offset).to_array();
            }
            DragMode::Turn => {
                light.yaw = wrap_degrees(light.yaw + TURN_PER_PIXEL * (to[0] - from[0]));
                light.pitch = (light.pitch + TURN_PER_PIXEL * (to[1] - from[1])).clamp(-90.0, 90.0);
            }
            DragMode::Resize => {
                let Some(c) = self.camera.project(centre, w, h) else {
                    return false;
                };
                let distance = |p: [f64; 2]| (p[0] - c[0]).hypot(p[1] - c[1]).max(2.0);
                return self.scale_light(distance(to) / distance(from));
            }
        }
        self.set_light(light)
    }

    /// Scales the light by `factor` (within the reachable sizes).
    pub fn scale_light(&mut self, factor: f64) -> bool {
        if !(factor.is_finite() && factor > 0.0) {
            return false;
        }
        let mut light = self.settings.light.clone();
        light.size = (light.size * factor).clamp(SIZE_RANGE[0], SIZE_RANGE[1]);
        self.set_light(light)
    }

    fn set_light(&mut self, light: crate::settings::LightSettings) -> bool {
        let Ok(geometry) = LightGeometry::new(&light) else {
            return false;
        };
        self.settings.light = light;
        self.light = geometry;
        self.restart(false);
        true
    }

    /// Where the light's centre is in a view, in pixel coordinates.
    pub fn light_on_screen(&self) -> Option<[f64; 2]> {
        let s = &self.settings;
        self.camera
            .project(self.light.centre, s.width as f64, s.height as f64)
    }
}

/// The radiance of one pixel in each view.
#[derive(Debug, Clone, Copy)]
struct Pixel {
    /// The kernel ran for it.
    shaded: bool,
    first: [f64; 3],
    second: Option<[f64; 3]>,
}

impl Pixel {
    fn same(colour: [f64; 3], compare: bool) -> Self {
        Self {
            shaded: false,
            first: colour,
            second: compare.then_some(colour),
        }
    }
}

/// `L ⊙ (k_d R_d D + k_s R_s S)` with k_d = 1 − k_s (Tanaka–Takahashi
/// 1991, eq. (9)–(11), the normalised model; README conventions).
fn reflected(s: &Settings, albedo: [f64; 3], f: Shading) -> [f64; 3] {
    let (ks, kd) = (s.specular_share, 1.0 - s.specular_share);
    std::array::from_fn(|c| {
        s.light_colour[c] * (kd * albedo[c] * f.diffuse + ks * s.specular_colour[c] * f.specular)
    })
}

fn encode(linear: [f64; 3], gain: f64) -> [u8; 4] {
    let [r, g, b] = linear.map(|v| srgb_encode_u8(v * gain));
    [r, g, b, 255]
}

/// The kernels of both methods of `settings`, from `cache` or built (and
/// then remembered). On error `cache` may have gained kernels, never lost
/// one it needs.
fn kernels_for(
    cache: &mut Vec<CachedKernel>,
    settings: &Settings,
) -> Result<(Kernel, Option<Kernel>), SettingsError> {
    let first = parse_method("method", &settings.method)?;
    let second = match &settings.compare {
        Some(name) => Some(parse_method("compare", name)?),
        None => None,
    };
    let first = cached_kernel(cache, settings.exponent, first, "method")?;
    let second = match second {
        Some(method) => Some(cached_kernel(cache, settings.exponent, method, "compare")?),
        None => None,
    };
    Ok((first, second))
}

/// The kernel for `exponent` and `method`, moved to the front of `cache`
/// (built and added if missing; the oldest beyond [`CACHED_KERNELS`]
/// dropped).
fn cached_kernel(
    cache: &mut Vec<CachedKernel>,
    exponent: f64,
    method: Method,
    field: &'static str,
) -> Result<Kernel, SettingsError> {
    let found = cache
        .iter()
        .position(|k| k.exponent.to_bits() == exponent.to_bits() && k.method == method);
    let entry = match found {
        Some(i) => cache.remove(i),
        None => CachedKernel {
            exponent,
            method,
            kernel: Kernel::new(exponent, method).map_err(|source| SettingsError::Kernel {
                // The exponent's own range, else the method's parameters
                // (or its need of an integer exponent).
                field: if matches!(source, arealight::Error::InvalidExponent { .. }) {
                    "exponent"
                } else {
                    field
                },
                source,
            })?,
        },
    };
    let kernel = entry.kernel.clone();
    cache.insert(0, entry);
    cache.truncate(CACHED_KERNELS);
    Ok(kernel)
}

fn parse_method(field: &'static str, name: &str) -> Result<Method, SettingsError> {
    name.parse()
        .map_err(|source| SettingsError::Kernel { field, source })
}

/// `degrees` in (−180, 180].
fn wrap_degrees(degrees: f64) -> f64 {
    let d = degrees.rem_euclid(360.0);
    if d > 180.0 {
        d - 360.0
    } else {
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coarse_pass_then_full_pass_finish_the_frame() {
        let settings = Settings {
            width: 20,
            height: 18,
            ..Settings::default()
        };
        let mut r = Renderer::new(settings).unwrap();
        r.restart(true);
        let p = r.step(1);
        assert!(p.coarse && !p.done && p.pixels_total == 5 * 5 && p.shaded == 1);
        let p = r.step(u32::MAX);
        assert!(p.done && !p.coarse && p.pixels_done == 20 * 18);
        assert!(
            p.shaded > 20 * 18 / 2,
            "most pixels see the floor or the wall"
        );
        let progressive = r.rgba().to_vec();
        r.render_frame();
        assert_eq!(
            r.rgba(),
            &progressive[..],
            "the full pass overwrites every pixel"
        );
    }

    #[test]
    fn wrap_degrees_stays_in_half_open_range() {
        assert_eq!(wrap_degrees(190.0), -170.0);
        assert_eq!(wrap_degrees(-180.0), 180.0);
        assert_eq!(wrap_degrees(45.0), 45.0);
    }
}
