//! One rasterized frame of a prepared scene: its objects as draw calls, their materials' maps
//! as the rasterizer's surfaces, the shadow rays when asked for.

use illum_raster::{DrawMesh, Framebuffer, MetalRough, Renderer, Surface, Texture, Visibility};
use illum_trace::ShadowTester;

use super::Prepared;
use super::object::Object;
use super::tracer::Shadows;
use crate::SceneError;

impl Prepared {
    /// Rasterizes one frame, whatever the scene's `[render] method`, and lends `renderer`'s
    /// framebuffer: linear RGB with alpha = coverage, row 0 on top. Nothing is copied, so a
    /// caller that renders many frames (a benchmark, a preview loop) pays for the frame only.
    pub fn raster_frame<'r>(
        &self,
        renderer: &'r mut Renderer,
    ) -> Result<&'r Framebuffer, SceneError> {
        let meshes: Vec<DrawMesh<'_>> = self.objects.iter().map(Object::draw).collect();
        let bvh = self.tracer.bvh();
        // Per object, the textures of its materials (references into the shared cache).
        let textures: Vec<Vec<Option<&Texture>>> = self
            .objects
            .iter()
            .map(|o| o.materials.textures.iter().map(|t| t.as_deref()).collect())
            .collect();
        let emissive_textures: Vec<Vec<Option<&Texture>>> = self
            .objects
            .iter()
            .map(|o| {
                o.materials
                    .emissive_textures
                    .iter()
                    .map(|t| t.as_deref())
                    .collect()
            })
            .collect();
        let metal_rough: Vec<Vec<Option<MetalRough<'_>>>> = self
            .objects
            .iter()
            .map(|o| {
                o.materials
                    .metal_rough
                    .iter()
                    .map(|m| {
                        m.as_ref().map(|(t, c, metallic, roughness)| MetalRough {
                            texture: t,
                            base_color: *c,
                            metallic: *metallic,
                            roughness: *roughness,
                        })
                    })
                    .collect()
            })
            .collect();
        let surfaces: Vec<Option<Surface<'_>>> = self
            .objects
            .iter()
            .zip(&textures)
            .zip(emissive_textures.iter().zip(&metal_rough))
            .map(|((o, t), (et, mr))| {
                let blended = o.materials.blended();
                (o.uvs.is_some() || blended || !o.materials.emissive.is_empty()).then(|| Surface {
                    uvs: o.uvs.as_deref().unwrap_or(&[]),
                    textures: t,
                    alpha_cutoff: &o.materials.alpha_cutoff,
                    opacity: &o.materials.opacity,
                    vertex_alpha: o.vertex_alpha.as_deref(),
                    emissive: &o.materials.emissive,
                    emissive_textures: et,
                    metal_rough: mr,
                })
            })
            .collect();
        let shadows = bvh
            .filter(|_| self.shadows)
            .map(|bvh| Shadows(ShadowTester::new(bvh)));
        let frame = renderer
            .render_textured(
                &self.camera,
                &self.lighting,
                &meshes,
                &surfaces,
                &self.settings,
                shadows.as_ref().map(|s| s as &dyn Visibility),
            )
            .map_err(|source| SceneError::Raster {
                file: self.origin.clone(),
                source,
            })?;
        Ok(frame)
    }
}
