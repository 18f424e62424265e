//! The probe: the illumination model's vectors and terms at the surface under one pixel, each
//! computed by illum-lighting's own public functions, as JSON.

use glam::Vec3;
use illum_lighting::{
    Light, Lighting, Material, SpecularModel, ambient, blinn_specular, lambert, phong_specular,
    reflect,
};
use illum_raster::ShadingMode;
use illum_scene::{Pick, Picker, Prepared, Scene};
use serde_json::{Value, json};

/// An `f32` as the JSON number with the shortest decimal text that reads back as the same
/// `f32` (serde_json would widen it to `f64` first: 0.6 would become 0.6000000238418579).
pub fn short(x: f32) -> Value {
    format!("{x}")
        .parse::<f64>()
        .ok()
        .and_then(serde_json::Number::from_f64)
        .map_or(Value::Null, Value::Number)
}

fn v3(v: Vec3) -> Value {
    json!([short(v.x), short(v.y), short(v.z)])
}

/// Where the shading mode evaluates the model for this pixel: flat shading at the polygon's
/// centroid with its face normal, Gouraud and Phong at the interpolated position and normal
/// (Gouraud then interpolates the corners' intensities instead, reported apart).
fn shading_point(pick: &Pick, mode: ShadingMode) -> (Vec3, Vec3) {
    match mode {
        ShadingMode::Flat => (pick.centroid, pick.face_normal),
        ShadingMode::Gouraud | ShadingMode::Phong => (pick.position, pick.normal),
    }
}

/// One light's vectors and terms at `p` with normal `n` seen from `eye`:
/// `L`, `d`, `att = 1 / (d^p + K)` (1 for a directional light), the spot factor, `N.L`,
/// `R = 2 (N.L) N - L` and `R.V` (Phong) or `H = normalize(L + V)` and `N.H` (Blinn),
/// `diffuse = att spot Il Kd max(N.L, 0)` and `specular = att spot Il Ks spec`.
fn light_terms(
    light: &Light,
    model: SpecularModel,
    m: &Material,
    p: Vec3,
    n: Vec3,
    v: Vec3,
) -> Value {
    let Some(inc) = light.incidence(p) else {
        return json!({ "reaches": false });
    };
    let (attenuation, position) = match light {
        Light::Point {
            attenuation,
            position,
            ..
        }
        | Light::Spot {
            attenuation,
            position,
            ..
        } => (attenuation.factor(inc.distance), Some(*position)),
        Light::Directional { .. } => (1.0, None),
    };
    let il = light.intensity();
    let n_dot_l = n.dot(inc.l);
    let r = reflect(inc.l, n);
    let h = (inc.l + v).normalize_or_zero();
    let spec = match model {
        SpecularModel::Phong => phong_specular(n, inc.l, v, m.n),
        SpecularModel::Blinn => blinn_specular(n, inc.l, v, m.n),
    };
    let lit = n_dot_l > 0.0;
    let diffuse = if lit {
        inc.radiance * m.kd * lambert(n, inc.l)
    } else {
        Vec3::ZERO
    };
    let specular = if lit {
        inc.radiance * m.ks * spec
    } else {
        Vec3::ZERO
    };
    json!({
        "reaches": true,
        "position": position.map(v3),
        "L": v3(inc.l),
        "distance": if inc.distance.is_finite() { short(inc.distance) } else { Value::Null },
        "Il": v3(il),
        "attenuation": short(attenuation),
        // att * spot * Il over att * Il: Warn's factor (1 outside spot lights).
        "spot": if attenuation > 0.0 && il.max_element() > 0.0 {
            short((inc.radiance / (il * attenuation)).max_element())
        } else { json!(1.0) },
        "radiance": v3(inc.radiance),
        "NdotL": short(n_dot_l),
        "R": v3(r),
        "RdotV": short(r.dot(v)),
        "H": v3(h),
        "NdotH": short(n.dot(h)),
        "spec": short(spec),
        "diffuse": v3(diffuse),
        "specular": v3(specular),
    })
}

/// The model's terms at `p`, `n`: `Ka Ia`, each light's terms, and their sum
/// `I = Ka Ia + sum_l (diffuse_l + specular_l)` as [`Lighting::shade_terms`] adds them.
fn model_at(lighting: &Lighting, m: &Material, p: Vec3, n: Vec3, eye: Vec3) -> Value {
    let v = (eye - p).normalize_or_zero();
    let terms = lighting.shade_terms(m, p, n, eye);
    let lights: Vec<Value> = lighting
        .lights
        .iter()
        .map(|l| light_terms(l, lighting.specular, m, p, n, v))
        .collect();
    json!({
        "P": v3(p),
        "N": v3(n),
        "V": v3(v),
        "ambient": v3(ambient(m.ka, lighting.ambient)),
        "lights": lights,
        "terms": {
            "ambient": v3(terms.ambient),
            "diffuse": v3(terms.diffuse),
            "specular": v3(terms.specular),
        },
        "I": v3(terms.total()),
    })
}

/// The probe of pixel `(x, y)`: `{"hit": false}` where no surface is drawn, else the surface
/// point, the material, the model where the shading mode evaluates it, Gouraud's corner
/// intensities and their interpolation, and the polygon's and triangle's window corners (for the
/// page's scan-line construction).
pub fn probe(scene: &Scene, prepared: &Prepared, picker: &Picker, x: u32, y: u32) -> Value {
    let Some(pick) = picker.pick(x, y) else {
        return json!({ "hit": false, "x": x, "y": y });
    };
    let lighting = prepared.lighting();
    let eye = prepared.camera().eye;
    let mode = scene.shading.mode;
    let m = &pick.material;
    let (p, n) = shading_point(&pick, mode);
    let corner = |c: &illum_scene::Corner| {
        json!({
            "P": v3(c.position),
            "N": v3(c.normal),
            "window": [short(c.window.x), short(c.window.y)],
            "I": v3(lighting.shade(m, c.position, c.normal, eye)),
        })
    };
    let triangle: Vec<Value> = pick.triangle.iter().map(corner).collect();
    let gouraud = pick
        .triangle
        .iter()
        .zip(pick.weights)
        .map(|(c, w)| w * lighting.shade(m, c.position, c.normal, eye))
        .sum::<Vec3>();
    json!({
        "hit": true,
        "x": x,
        "y": y,
        "object": pick.object,
        "face": pick.face,
        "surface": v3(pick.hit),
        "eye": v3(eye),
        "shading": match mode {
            ShadingMode::Flat => "flat",
            ShadingMode::Gouraud => "gouraud",
            ShadingMode::Phong => "phong",
        },
        "specular_model": match lighting.specular {
            SpecularModel::Phong => "phong",
            SpecularModel::Blinn => "blinn",
        },
        "material": {
            "Ka": v3(m.ka),
            "Kd": v3(m.kd),
            "Ks": v3(m.ks),
            "n": short(m.n),
        },
        "Ia": v3(lighting.ambient),
        "weights": pick.weights.map(short),
        "model": model_at(lighting, m, p, n, eye),
        "gouraud": v3(gouraud),
        "triangle": triangle,
        "polygon": pick.polygon.iter().map(corner).collect::<Vec<_>>(),
    })
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;

    #[test]
    fn terms_add_up_to_the_lighting_crate_total() {
        let scene = Scene::from_toml_str(
            "[image]\nwidth = 80\nheight = 60\n[[light]]\nposition = [-3.0, 3.0, 5.0]\nattenuation = { p = 1.0, k = 0.5 }\n[[object]]\nmesh = \"sphere\"\nmaterial = { ka = 0.7, kd = 0.5, ks = 0.6, n = 20.0 }\n",
            Path::new("p.toml"),
        )
        .unwrap();
        let prepared = Prepared::new(&scene).unwrap();
        let picker = Picker::new(&scene, &prepared).unwrap();
        let v = probe(&scene, &prepared, &picker, 36, 26);
        assert_eq!(v["hit"], true);
        let model = &v["model"];
        let f = |v: &Value| v.as_f64().unwrap();
        let light = &model["lights"][0];
        // att = 1 / (d + 0.5) for p = 1, K = 0.5.
        assert!((f(&light["attenuation"]) - 1.0 / (f(&light["distance"]) + 0.5)).abs() < 1e-6);
        for c in 0..3 {
            let sum = f(&model["ambient"][c]) + f(&light["diffuse"][c]) + f(&light["specular"][c]);
            assert!(
                (sum - f(&model["I"][c])).abs() < 1e-6,
                "{sum} {}",
                model["I"]
            );
        }
        // Diffuse by hand: att Il Kd N.L.
        let by_hand = f(&light["attenuation"]) * 0.5 * f(&light["NdotL"]);
        assert!((by_hand - f(&light["diffuse"][0])).abs() < 1e-6);
        assert!(f(&light["NdotL"]) > 0.0 && f(&light["spec"]) > 0.0);
    }
}
