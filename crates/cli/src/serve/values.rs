//! The scene's value of each query key, as the page's controls start (`/api/scene`).

use glam::Vec3;
use illum_scene::{
    Interpolation, LightSpec, MeshSource, Scene, ShadingMode, SpecularModel, default_material,
};
use serde_json::json;

use super::params::{MAX_SAMPLES, MAX_SIDE};
use super::probe::short;

/// The scene's value of each key, as the page's sliders start: the first object's material (the
/// default material where it has none), `Ia`, the first light, the frame's settings. Colours are
/// the coefficient over its largest channel, with that channel as the scalar.
#[must_use]
pub fn scene_values(scene: &Scene) -> Vec<(&'static str, serde_json::Value)> {
    let num = short;
    let m = scene
        .objects
        .first()
        .and_then(|o| o.material)
        .unwrap_or_else(default_material);
    let split = |v: Vec3| {
        let s = v.max_element();
        let c = if s > 0.0 { v / s } else { Vec3::ONE };
        let [r, g, b] = c.to_array().map(illum_image::linear_to_srgb8);
        let hex = format!("{r:02x}{g:02x}{b:02x}");
        (num(s), json!(hex))
    };
    let mut out = Vec::new();
    for (name, v) in [
        ("ka", m.ka),
        ("kd", m.kd),
        ("ks", m.ks),
        ("ia", scene.ambient),
    ] {
        let (s, c) = split(v);
        out.push((name, s));
        out.push((colour_key(name), c));
    }
    out.push(("n", num(m.n)));
    let light = scene.lights.first().copied().unwrap_or(LightSpec::DEFAULT);
    let (position, intensity, attenuation) = match light {
        LightSpec::Point {
            position,
            intensity,
            attenuation,
        }
        | LightSpec::Spot {
            position,
            intensity,
            attenuation,
            ..
        } => (Some(position), intensity, Some(attenuation)),
        LightSpec::Directional { intensity, .. } => (None, intensity, None),
    };
    let (s, c) = split(intensity);
    out.push(("il", s));
    out.push(("il_color", c));
    if let Some(a) = attenuation {
        out.push(("p", num(a.p)));
        out.push(("k", num(a.k)));
    }
    if let Some(p) = position {
        out.push(("lx", num(p.x)));
        out.push(("ly", num(p.y)));
        out.push(("lz", num(p.z)));
    }
    let s = &scene.shading;
    out.push((
        "shading",
        json!(match s.mode {
            ShadingMode::Flat => "flat",
            ShadingMode::Gouraud => "gouraud",
            ShadingMode::Phong => "phong",
        }),
    ));
    out.push((
        "specular",
        json!(match s.specular {
            SpecularModel::Phong => "phong",
            SpecularModel::Blinn => "blinn",
        }),
    ));
    out.push((
        "interpolation",
        json!(match s.interpolation {
            Interpolation::Screen => "screen",
            Interpolation::Perspective => "perspective",
        }),
    ));
    out.push(("terms", json!("all")));
    if let Some(o) = scene
        .objects
        .iter()
        .find(|o| matches!(o.mesh, MeshSource::Builtin(_)))
    {
        out.push(("segments", json!(o.segments)));
    }
    out.push(("width", json!(scene.image.width.min(MAX_SIDE))));
    out.push(("height", json!(scene.image.height.min(MAX_SIDE))));
    out.push(("samples", json!(scene.image.samples.min(MAX_SAMPLES))));
    out
}

fn colour_key(name: &str) -> &'static str {
    match name {
        "ka" => "ka_color",
        "kd" => "kd_color",
        "ks" => "ks_color",
        _ => "ia_color",
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::super::params::Params;
    use super::*;

    fn lecture() -> Scene {
        Scene::from_toml_str(
            "[[light]]\nposition = [-4.0, 4.0, 6.0]\n[[object]]\nmesh = \"sphere\"\nmaterial = { ka = 0.7, kd = 0.5, ks = 0.6, n = 20.0 }\n",
            Path::new("t.toml"),
        )
        .unwrap()
    }

    #[test]
    fn scene_values_round_trip_through_the_table() {
        let s = lecture();
        let values = scene_values(&s);
        let query: Vec<String> = values
            .iter()
            .map(|(k, v)| {
                format!(
                    "{k}={}",
                    v.as_str().map_or_else(|| v.to_string(), str::to_owned)
                )
            })
            .collect();
        let p = Params::parse(&query.join("&"), &[]).unwrap();
        let mut applied = s.clone();
        p.apply(&mut applied).unwrap();
        // Every value the page starts from describes the scene itself.
        assert_eq!(applied.objects[0].material, s.objects[0].material);
        assert_eq!(applied.lights, s.lights);
        assert_eq!(applied.ambient, s.ambient);
        assert_eq!(applied.shading, s.shading);
    }
}
