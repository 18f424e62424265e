//! What a file's materials add to the lecture's coefficients: the diffuse texture, the alpha
//! mode (cutoff or blend opacity) and double-sidedness, and the decoding of the texture images (once per image).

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

/// Decoded textures shared by every object of a scene, keyed by image and wrap modes.
#[derive(Default)]
pub(crate) struct TextureCache {
    map: HashMap<(Key, WrapMode, WrapMode), Arc<Texture>>,
}

/// Decodes one image (PNG or JPEG, sRGB to linear) into a texture with its mip chain.
fn decode(src: &ImageSource, s: WrapMode, t: WrapMode) -> Result<Texture, String> {
    let image = match src {
        ImageSource::Path(p) => illum_image::read_ldr(p),
        ImageSource::Bytes { data, .. } => illum_image::decode_ldr(data),
    }
    .map_err(|e| e.to_string())?;
    Texture::from_linear(image.width(), image.height(), image.pixels(), s, t)
        .map_err(|e| e.to_string())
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
        let refs: Vec<Option<(ImageSource, WrapMode, WrapMode)>> = materials
            .iter()
            .map(|m| {
                let (r, name): (Option<TextureRef>, String) = match m {
                    ModelMaterial::Gltf(g) => (
                        g.base_color_texture.clone(),
                        g.name.clone().unwrap_or_else(|| "unnamed".to_owned()),
                    ),
                    ModelMaterial::Mtl(m) => (
                        m.map_kd.as_ref().map(|p| TextureRef {
                            image: ImageSource::Path(p.clone()),
                            tex_coord: 0,
                            wrap_s: Wrap::Repeat,
                            wrap_t: Wrap::Repeat,
                        }),
                        m.name.clone(),
                    ),
                };
                let r = r?;
                if r.tex_coord != 0 {
                    notes.push(format!(
                        "material {name}: base colour texture uses TEXCOORD_{}, only set 0 is loaded; drawn untextured",
                        r.tex_coord
                    ));
                    return None;
                }
                if !has_uvs {
                    notes.push(format!(
                        "material {name}: textured, but the mesh has no texture coordinates; drawn untextured"
                    ));
                    return None;
                }
                Some((r.image, wrap(r.wrap_s), wrap(r.wrap_t)))
            })
            .collect();
        // Decode the images not yet cached, in parallel, each once.
        let mut todo: Vec<((Key, WrapMode, WrapMode), &ImageSource)> = Vec::new();
        for (src, s, t) in refs.iter().flatten() {
            let k = (key(src), *s, *t);
            if !self.map.contains_key(&k) && !todo.iter().any(|(q, _)| *q == k) {
                todo.push((k, src));
            }
        }
        let decoded: Vec<_> = todo
            .par_iter()
            .map(|(k, src)| (k.clone(), *src, decode(src, k.1, k.2)))
            .collect();
        for (k, src, r) in decoded {
            match r {
                Ok(t) => {
                    self.map.insert(k, Arc::new(t));
                }
                Err(e) => notes.push(format!("texture {}: {e}; drawn untextured", describe(src))),
            }
        }
        let textures = refs
            .iter()
            .map(|r| {
                r.as_ref()
                    .and_then(|(src, s, t)| self.map.get(&(key(src), *s, *t)).cloned())
            })
            .collect::<Vec<_>>();
        let mut extras = Extras {
            textures,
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
