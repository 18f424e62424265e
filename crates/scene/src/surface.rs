//! What a file's materials add to the lecture's coefficients: the diffuse, emissive and
//! metallic-roughness textures, the emission, the alpha mode (cutoff or blend opacity) and
//! double-sidedness, and the decoding of the texture images (once per image).

use std::collections::HashMap;
use std::hash::{DefaultHasher, Hash, Hasher};
use std::path::PathBuf;
use std::sync::Arc;

use illum_mesh::{AlphaMode, ImageSource, ModelMaterial, TextureRef, Wrap};
use illum_raster::{Texture, WrapMode};
use rayon::prelude::*;

/// The per-material extras of one object, beside its [`illum_lighting::Material`]s.
#[derive(Clone, Debug, Default)]
pub(crate) struct Extras {
    /// The diffuse texture of each material, if any.
    pub textures: Vec<Option<Arc<Texture>>>,
    /// The emissive texture (sRGB colour) of each material, if any.
    pub emissive_textures: Vec<Option<Arc<Texture>>>,
    /// The metallic-roughness texture (linear data) of each material, if any.
    pub metal_rough: Vec<Option<Arc<Texture>>>,
    /// Texture alpha below which a sample is discarded (`cutoff / base alpha`), per material;
    /// 0 for opaque materials (nothing is discarded).
    pub alpha_cutoff: Vec<f32>,
    /// Per material: drawn from both sides, back faces lit with the flipped normal.
    pub double_sided: Vec<bool>,
    /// Per material: no sample survives (MASK with a constant alpha below the cutoff).
    pub invisible: Vec<bool>,
    /// Per material: `Some(a)` when it is blended with constant opacity `a` (glTF BLEND with
    /// the base colour alpha, MTL `d` below 1).
    pub opacity: Vec<Option<f32>>,
}

/// Where a texture's pixels come from, as a cache key: a path, or the hash and length of
/// embedded bytes.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
enum Key {
    Path(PathBuf),
    Bytes(u64, usize),
}

fn key(src: &ImageSource) -> Key {
    match src {
        ImageSource::Path(p) => Key::Path(p.clone()),
        ImageSource::Bytes { data, .. } => {
            let mut h = DefaultHasher::new();
            data.hash(&mut h);
            Key::Bytes(h.finish(), data.len())
        }
    }
}

fn wrap(w: Wrap) -> WrapMode {
    match w {
        Wrap::Repeat => WrapMode::Repeat,
        Wrap::ClampToEdge => WrapMode::ClampToEdge,
        Wrap::MirroredRepeat => WrapMode::MirroredRepeat,
    }
}

/// A texture as the cache knows it: image, wrap modes, and whether it holds data (linear
/// channels) rather than colours (sRGB).
type CacheKey = (Key, WrapMode, WrapMode, bool);

/// Decoded textures shared by every object of a scene, keyed by image, wrap modes and kind.
#[derive(Default)]
pub(crate) struct TextureCache {
    map: HashMap<CacheKey, Arc<Texture>>,
}

/// Decodes one image (PNG or JPEG) into a texture with its mip chain, from the bytes the file
/// stores: a colour texture (sRGB bytes), or with `data` a data texture whose bytes are the
/// numbers `b / 255`.
fn decode(src: &ImageSource, s: WrapMode, t: WrapMode, data: bool) -> Result<Texture, String> {
    let image = match src {
        ImageSource::Path(p) => illum_image::read_rgba8(p),
        ImageSource::Bytes { data, .. } => illum_image::decode_rgba8(data),
    }
    .map_err(|e| e.to_string())?;
    let (w, h) = (image.width, image.height);
    if data {
        Texture::from_data8(w, h, image.pixels, s, t)
    } else {
        Texture::from_srgb8(w, h, image.pixels, s, t)
    }
    .map_err(|e| e.to_string())
}

/// Which of a material's textures.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Slot {
    Base,
    Emissive,
    MetalRough,
}

impl Slot {
    fn name(self) -> &'static str {
        match self {
            Slot::Base => "base colour",
            Slot::Emissive => "emissive",
            Slot::MetalRough => "metallic-roughness",
        }
    }
}

fn describe(src: &ImageSource) -> String {
    match src {
        ImageSource::Path(p) => p.display().to_string(),
        ImageSource::Bytes { data, mime } => format!(
            "embedded {} image of {} bytes",
            mime.as_deref().unwrap_or("unknown"),
            data.len()
        ),
    }
}

impl TextureCache {
    /// The extras of `materials`: textures decoded in parallel (each image once per cache),
    /// alpha modes and sides. A texture that cannot be used leaves its material untextured and
    /// adds a note.
    pub fn extras(
        &mut self,
        materials: &[ModelMaterial],
        has_uvs: bool,
        notes: &mut Vec<String>,
    ) -> Extras {
        let name = |m: &ModelMaterial| match m {
            ModelMaterial::Gltf(g) => g.name.clone().unwrap_or_else(|| "unnamed".to_owned()),
            ModelMaterial::Mtl(m) => m.name.clone(),
        };
        let slots = [Slot::Base, Slot::Emissive, Slot::MetalRough];
        // Where each image's pixels are (the first reference met), for decoding.
        let mut sources: HashMap<Key, ImageSource> = HashMap::new();
        // Per slot, per material: the texture to use, if it can be used.
        let refs: Vec<Vec<Option<CacheKey>>> = slots
            .iter()
            .map(|&slot| {
                materials
                    .iter()
                    .map(|m| {
                        let r = match (m, slot) {
                            (ModelMaterial::Gltf(g), Slot::Base) => g.base_color_texture.clone(),
                            (ModelMaterial::Gltf(g), Slot::Emissive) => g.emissive_texture.clone(),
                            (ModelMaterial::Gltf(g), Slot::MetalRough) => {
                                g.metallic_roughness_texture.clone()
                            }
                            (ModelMaterial::Mtl(m), Slot::Base) => {
                                m.map_kd.as_ref().map(|p| TextureRef {
                                    image: ImageSource::Path(p.clone()),
                                    tex_coord: 0,
                                    wrap_s: Wrap::Repeat,
                                    wrap_t: Wrap::Repeat,
                                })
                            }
                            (ModelMaterial::Mtl(_), _) => None,
                        }?;
                        let what = slot.name();
                        if r.tex_coord != 0 {
                            notes.push(format!(
                                "material {}: {what} texture uses TEXCOORD_{}, only set 0 is loaded; not used",
                                name(m),
                                r.tex_coord
                            ));
                            return None;
                        }
                        if !has_uvs {
                            notes.push(format!(
                                "material {}: {what} texture, but the mesh has no texture coordinates; not used",
                                name(m)
                            ));
                            return None;
                        }
                        Some((
                            key(&r.image),
                            wrap(r.wrap_s),
                            wrap(r.wrap_t),
                            slot == Slot::MetalRough,
                        ))
                        .map(|k| (k, r.image))
                    })
                    .map(|o| {
                        o.map(|(k, image)| {
                            sources.entry(k.0.clone()).or_insert(image);
                            k
                        })
                    })
                    .collect()
            })
            .collect();
        // Decode the textures not yet cached, in parallel, each once.
        let mut todo: Vec<CacheKey> = Vec::new();
        for k in refs.iter().flatten().flatten() {
            if !self.map.contains_key(k) && !todo.contains(k) {
                todo.push(k.clone());
            }
        }
        let decoded: Vec<_> = todo
            .par_iter()
            .map(|k| {
                let src = &sources[&k.0];
                (k.clone(), decode(src, k.1, k.2, k.3))
            })
            .collect();
        for (k, r) in decoded {
            match r {
                Ok(t) => {
                    self.map.insert(k, Arc::new(t));
                }
                Err(e) => notes.push(format!(
                    "texture {}: {e}; not used",
                    describe(&sources[&k.0])
                )),
            }
        }
        let mut lookup = refs.iter().map(|r| {
            r.iter()
                .map(|k| k.as_ref().and_then(|k| self.map.get(k).cloned()))
                .collect::<Vec<_>>()
        });
        let textures = lookup.next().unwrap_or_default();
        let emissive_textures = lookup.next().unwrap_or_default();
        let metal_rough = lookup.next().unwrap_or_default();
        let mut extras = Extras {
            textures,
            emissive_textures,
            metal_rough,
            ..Extras::default()
        };
        for (m, tex) in materials.iter().zip(&extras.textures) {
            let (cutoff, double_sided, invisible, opacity) = match m {
                ModelMaterial::Gltf(g) => {
                    let a = g.base_color[3];
                    let a = if a.is_finite() {
                        a.clamp(0.0, 1.0)
                    } else {
                        1.0
                    };
                    let c = if g.alpha_cutoff.is_finite() {
                        g.alpha_cutoff.max(0.0)
                    } else {
                        0.5
                    };
                    match g.alpha_mode {
                        // alpha = a T_a >= c  <=>  T_a >= c / a.
                        AlphaMode::Mask if tex.is_some() && a > 0.0 => {
                            (c / a, g.double_sided, false, None)
                        }
                        AlphaMode::Mask => (0.0, g.double_sided, a < c, None),
                        AlphaMode::Opaque => (0.0, g.double_sided, false, None),
                        AlphaMode::Blend => (0.0, g.double_sided, false, Some(a)),
                    }
                }
                // MTL `d` (dissolve, the loader's reading of `Tr = 1 - d` too): below 1, blended.
                ModelMaterial::Mtl(m) => {
                    let d = m.d.filter(|d| d.is_finite() && *d < 1.0);
                    (0.0, false, false, d.map(|d| d.max(0.0)))
                }
            };
            extras.alpha_cutoff.push(cutoff);
            extras.double_sided.push(double_sided);
            extras.invisible.push(invisible);
            extras.opacity.push(opacity);
        }
        extras
    }
}
