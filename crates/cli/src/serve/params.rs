//! The page's parameters: the table of query keys with their ranges, their parsing and
//! validation, and how a set of them changes a [`Scene`].
//!
//! Every key is optional; a missing key keeps the scene's value. The same table drives the
//! validation of `/api/render` and `/api/probe` and the sliders of the page (served as JSON by
//! `/api/scene`), so the two cannot disagree.

use glam::Vec3;
use illum_lighting::{Attenuation, Material};
use illum_scene::{
    Builtin, Interpolation, LightSpec, MeshSource, Overrides, Scene, ShadingMode, SpecularModel,
    default_material,
};
use percent_encoding::percent_decode_str;

/// What values a key takes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Kind {
    /// A finite number in `min..=max`; `step` is the slider's.
    Number {
        /// Smallest accepted value.
        min: f64,
        /// Largest accepted value.
        max: f64,
        /// The slider's step.
        step: f64,
    },
    /// An integer in `min..=max`.
    Integer {
        /// Smallest accepted value.
        min: u32,
        /// Largest accepted value.
        max: u32,
    },
    /// An sRGB colour `rrggbb` (6 hex digits, an optional leading `#`), decoded to linear RGB.
    Colour,
    /// One of a list of words.
    Choice(&'static [&'static str]),
}

/// One query key.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Key {
    /// The query key.
    pub name: &'static str,
    /// The symbol the lecture uses (the slider's label).
    pub symbol: &'static str,
    /// What it is, in a few words.
    pub label: &'static str,
    /// The page's group of controls.
    pub group: &'static str,
    /// Its values.
    pub kind: Kind,
}

const fn number(
    name: &'static str,
    symbol: &'static str,
    label: &'static str,
    group: &'static str,
    (min, max, step): (f64, f64, f64),
) -> Key {
    Key {
        name,
        symbol,
        label,
        group,
        kind: Kind::Number { min, max, step },
    }
}

const fn colour(name: &'static str, symbol: &'static str, group: &'static str) -> Key {
    Key {
        name,
        symbol,
        label: "colour (multiplies the scalar per channel)",
        group,
        kind: Kind::Colour,
    }
}

const fn choice(
    name: &'static str,
    label: &'static str,
    group: &'static str,
    words: &'static [&'static str],
) -> Key {
    Key {
        name,
        symbol: label,
        label,
        group,
        kind: Kind::Choice(words),
    }
}

const fn integer(
    name: &'static str,
    symbol: &'static str,
    label: &'static str,
    group: &'static str,
    (min, max): (u32, u32),
) -> Key {
    Key {
        name,
        symbol,
        label,
        group,
        kind: Kind::Integer { min, max },
    }
}

/// The largest image side `/api/render` accepts.
pub const MAX_SIDE: u32 = 2048;
/// The largest supersampling per axis `/api/render` accepts.
pub const MAX_SAMPLES: u32 = 4;

/// Every key of `/api/render` (and of `/api/probe`, which adds [`PROBE_KEYS`]).
pub const KEYS: &[Key] = &[
    number(
        "ka",
        "Ka",
        "ambient reflection",
        "material",
        (0.0, 1.0, 0.01),
    ),
    colour("ka_color", "Ka", "material"),
    number(
        "kd",
        "Kd",
        "diffuse reflection",
        "material",
        (0.0, 1.0, 0.01),
    ),
    colour("kd_color", "Kd", "material"),
    number(
        "ks",
        "Ks",
        "specular reflection",
        "material",
        (0.0, 1.0, 0.01),
    ),
    colour("ks_color", "Ks", "material"),
    number("n", "n", "specular exponent", "material", (0.0, 500.0, 1.0)),
    number("ia", "Ia", "ambient intensity", "light", (0.0, 2.0, 0.01)),
    colour("ia_color", "Ia", "light"),
    number("il", "Il", "light intensity", "light", (0.0, 4.0, 0.01)),
    colour("il_color", "Il", "light"),
    number("p", "p", "attenuation exponent", "light", (0.0, 4.0, 0.05)),
    number("k", "K", "attenuation constant", "light", (0.0, 10.0, 0.05)),
    number("lx", "x", "light position x", "light", (-20.0, 20.0, 0.1)),
    number("ly", "y", "light position y", "light", (-20.0, 20.0, 0.1)),
    number("lz", "z", "light position z", "light", (-20.0, 20.0, 0.1)),
    choice(
        "shading",
        "shading",
        "shading",
        &["flat", "gouraud", "phong"],
    ),
    choice("specular", "specular", "shading", &["phong", "blinn"]),
    choice(
        "interpolation",
        "interpolation",
        "shading",
        &["screen", "perspective"],
    ),
    choice(
        "terms",
        "terms",
        "shading",
        &["all", "ambient", "diffuse", "specular"],
    ),
    integer(
        "segments",
        "segments",
        "polygons of builtin shapes",
        "shading",
        (4, 512),
    ),
    integer("width", "width", "image width", "image", (16, MAX_SIDE)),
    integer("height", "height", "image height", "image", (16, MAX_SIDE)),
    integer(
        "samples",
        "samples",
        "samples per axis",
        "image",
        (1, MAX_SAMPLES),
    ),
];

/// The keys `/api/probe` adds: the pixel (bounded by the image size when applied).
pub const PROBE_KEYS: &[Key] = &[
    integer("x", "x", "pixel column", "probe", (0, MAX_SIDE - 1)),
    integer("y", "y", "pixel row", "probe", (0, MAX_SIDE - 1)),
];

/// A parsed value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Value {
    /// A number (read as `f64` and rounded to `f32`, as the scene format reads TOML numbers).
    Number(f32),
    /// An integer.
    Integer(u32),
    /// Linear RGB.
    Colour(Vec3),
    /// One of the key's words.
    Word(&'static str),
}

/// A bad query: HTTP 400 with the key (where one is at fault) and a message.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ParamError {
    /// The key at fault.
    pub key: Option<String>,
    /// What is wrong, one sentence.
    pub message: String,
}

impl ParamError {
    fn at(key: &str, message: impl Into<String>) -> Self {
        Self {
            key: Some(key.to_owned()),
            message: message.into(),
        }
    }
}

/// A validated query.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Params {
    values: Vec<(&'static str, Value)>,
}

/// What part of the model is drawn (`terms`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Terms {
    All,
    Ambient,
    Diffuse,
    Specular,
}

impl Params {
    /// Parses a query string (`a=1&b=2`, percent-encoded, no `?`) against `KEYS` and `extra`:
    /// unknown keys, repeated keys, values out of range, NaN and infinities are errors.
    pub fn parse(query: &str, extra: &[Key]) -> Result<Self, ParamError> {
        let mut values: Vec<(&'static str, Value)> = Vec::new();
        // Each key at most once, so a query holds at most one pair per key of the table.
        for pair in query.split('&').filter(|p| !p.is_empty()) {
            let (raw_key, raw_value) = pair.split_once('=').unwrap_or((pair, ""));
            let name = decode(raw_key, raw_key)?;
            let text = decode(&name, raw_value)?;
            let Some(key) = KEYS.iter().chain(extra).find(|k| k.name == name) else {
                return Err(ParamError::at(&name, format!("unknown parameter {name:?}")));
            };
            if values.iter().any(|(k, _)| *k == key.name) {
                return Err(ParamError::at(key.name, "given twice"));
            }
            values.push((key.name, parse_value(key, &text)?));
        }
        Ok(Self { values })
    }

    /// The value of `key`, if given.
    #[must_use]
    pub fn get(&self, key: &str) -> Option<Value> {
        self.values.iter().find(|(k, _)| *k == key).map(|(_, v)| *v)
    }

    fn number(&self, key: &str) -> Option<f32> {
        match self.get(key) {
            Some(Value::Number(v)) => Some(v),
            _ => None,
        }
    }

    /// The integer `key`, if given.
    #[must_use]
    pub fn integer(&self, key: &str) -> Option<u32> {
        match self.get(key) {
            Some(Value::Integer(v)) => Some(v),
            _ => None,
        }
    }

    fn colour(&self, key: &str) -> Option<Vec3> {
        match self.get(key) {
            Some(Value::Colour(v)) => Some(v),
            _ => None,
        }
    }

    fn word(&self, key: &str) -> Option<&'static str> {
        match self.get(key) {
            Some(Value::Word(v)) => Some(v),
            _ => None,
        }
    }

    fn any(&self, keys: &[&str]) -> bool {
        keys.iter().any(|k| self.get(k).is_some())
    }

    /// Changes `scene` as the parameters say (see the module documentation); errors name the key
    /// that the scene cannot take (a segment count under a shape's minimum, a position for a
    /// directional light).
    pub fn apply(&self, scene: &mut Scene) -> Result<(), ParamError> {
        scene.apply(&Overrides {
            width: self.integer("width"),
            height: self.integer("height"),
            samples: self.integer("samples"),
            shading: self.word("shading").map(|w| match w {
                "flat" => ShadingMode::Flat,
                "gouraud" => ShadingMode::Gouraud,
                _ => ShadingMode::Phong,
            }),
            specular: self.word("specular").map(|w| match w {
                "blinn" => SpecularModel::Blinn,
                _ => SpecularModel::Phong,
            }),
            interpolation: self.word("interpolation").map(|w| match w {
                "screen" => Interpolation::Screen,
                _ => Interpolation::Perspective,
            }),
            ..Overrides::default()
        });
        self.apply_segments(scene)?;
        self.apply_material(scene);
        if let Some(ia) = self.number("ia") {
            scene.ambient = Vec3::splat(ia);
        }
        if let Some(c) = self.colour("ia_color") {
            scene.ambient *= c;
        }
        self.apply_light(scene)
    }

    fn apply_segments(&self, scene: &mut Scene) -> Result<(), ParamError> {
        let Some(segments) = self.integer("segments") else {
            return Ok(());
        };
        let mut any = false;
        for object in &mut scene.objects {
            if let MeshSource::Builtin(b) = object.mesh {
                // The teapot's 32 patches take segments^2 quads each: 64 gives 262,144
                // triangles, as many as the 512 of the other shapes.
                let most = if b == Builtin::Teapot { 64 } else { 512 };
                if segments > most {
                    return Err(ParamError::at(
                        "segments",
                        format!(
                            "a {} takes at most {most} segments, got {segments}",
                            b.name()
                        ),
                    ));
                }
                if segments < b.min_segments() {
                    return Err(ParamError::at(
                        "segments",
                        format!(
                            "a {} needs at least {} segments, got {segments}",
                            b.name(),
                            b.min_segments()
                        ),
                    ));
                }
                object.segments = segments;
                any = true;
            }
        }
        if any {
            Ok(())
        } else {
            Err(ParamError::at("segments", "the scene has no builtin shape"))
        }
    }

    /// `Kx = splat(kx) * kx_color` for each coefficient given (the scene's `Kx` where only the
    /// colour is), then `terms` zeroes the coefficients of the terms left out.
    fn apply_material(&self, scene: &mut Scene) {
        let terms = match self.word("terms") {
            Some("ambient") => Terms::Ambient,
            Some("diffuse") => Terms::Diffuse,
            Some("specular") => Terms::Specular,
            _ => Terms::All,
        };
        let keys = ["ka", "kd", "ks", "n", "ka_color", "kd_color", "ks_color"];
        if !self.any(&keys) && terms == Terms::All {
            return;
        }
        for object in &mut scene.objects {
            let mut m = object.material.unwrap_or_else(default_material);
            let coefficient = |scalar: Option<f32>, colour: Option<Vec3>, own: Vec3| {
                scalar.map_or(own, Vec3::splat) * colour.unwrap_or(Vec3::ONE)
            };
            m.ka = coefficient(self.number("ka"), self.colour("ka_color"), m.ka);
            m.kd = coefficient(self.number("kd"), self.colour("kd_color"), m.kd);
            m.ks = coefficient(self.number("ks"), self.colour("ks_color"), m.ks);
            if let Some(n) = self.number("n") {
                m.n = n;
            }
            let zero = Vec3::ZERO;
            m = match terms {
                Terms::All => m,
                Terms::Ambient => Material {
                    kd: zero,
                    ks: zero,
                    ..m
                },
                Terms::Diffuse => Material {
                    ka: zero,
                    ks: zero,
                    ..m
                },
                Terms::Specular => Material {
                    ka: zero,
                    kd: zero,
                    ..m
                },
            };
            object.material = Some(m);
        }
    }

    /// The first light takes `il`, `il_color`, `p`, `k` and the position; a scene without
    /// lights (a model lit by its rig) gets the default point light first.
    fn apply_light(&self, scene: &mut Scene) -> Result<(), ParamError> {
        let keys = ["il", "il_color", "p", "k", "lx", "ly", "lz"];
        if !self.any(&keys) {
            return Ok(());
        }
        if scene.lights.is_empty() {
            scene.lights.push(LightSpec::DEFAULT);
        }
        let scale = |own: Vec3| {
            self.number("il").map_or(own, Vec3::splat)
                * self.colour("il_color").unwrap_or(Vec3::ONE)
        };
        let place = |own: Vec3| {
            Vec3::new(
                self.number("lx").unwrap_or(own.x),
                self.number("ly").unwrap_or(own.y),
                self.number("lz").unwrap_or(own.z),
            )
        };
        let attenuate = |own: Attenuation| Attenuation {
            p: self.number("p").unwrap_or(own.p),
            k: self.number("k").unwrap_or(own.k),
        };
        match &mut scene.lights[0] {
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
            } => {
                *position = place(*position);
                *intensity = scale(*intensity);
                *attenuation = attenuate(*attenuation);
            }
            LightSpec::Directional { intensity, .. } => {
                if let Some(key) = ["lx", "ly", "lz", "p", "k"]
                    .into_iter()
                    .find(|k| self.get(k).is_some())
                {
                    return Err(ParamError::at(
                        key,
                        "the scene's first light is directional: it has no position and no attenuation",
                    ));
                }
                *intensity = scale(*intensity);
            }
        }
        Ok(())
    }
}

/// Percent-decodes one key or value; `key` names the parameter in the error.
fn decode(key: &str, raw: &str) -> Result<String, ParamError> {
    percent_decode_str(raw)
        .decode_utf8()
        .map(std::borrow::Cow::into_owned)
        .map_err(|_| ParamError::at(key, "not UTF-8 after percent-decoding"))
}

fn parse_value(key: &Key, text: &str) -> Result<Value, ParamError> {
    let name = key.name;
    match key.kind {
        Kind::Number { min, max, .. } => {
            // f64 then f32, as the scene format reads TOML numbers: the same text gives the
            // same f32 in a scene file and in a query.
            let v: f64 = text
                .trim()
                .parse()
                .map_err(|_| ParamError::at(name, format!("{text:?} is not a number")))?;
            if !v.is_finite() {
                return Err(ParamError::at(
                    name,
                    format!("{text:?} is not a finite number"),
                ));
            }
            if !(min..=max).contains(&v) {
                return Err(ParamError::at(
                    name,
                    format!("{v} is outside {min}..={max}"),
                ));
            }
            Ok(Value::Number(v as f32))
        }
        Kind::Integer { min, max } => {
            let v: u64 = text
                .trim()
                .parse()
                .map_err(|_| ParamError::at(name, format!("{text:?} is not a whole number")))?;
            if v < u64::from(min) || v > u64::from(max) {
                return Err(ParamError::at(
                    name,
                    format!("{v} is outside {min}..={max}"),
                ));
            }
            Ok(Value::Integer(v as u32))
        }
        Kind::Colour => {
            let hex = text.strip_prefix('#').unwrap_or(text);
            let bad = || ParamError::at(name, format!("{text:?} is not a colour rrggbb"));
            if hex.len() != 6 || !hex.bytes().all(|b| b.is_ascii_hexdigit()) {
                return Err(bad());
            }
            let channel = |i: usize| {
                u8::from_str_radix(&hex[i..i + 2], 16)
                    .map(|c| illum_image::srgb_decode(f32::from(c) / 255.0))
                    .map_err(|_| bad())
            };
            Ok(Value::Colour(Vec3::new(
                channel(0)?,
                channel(2)?,
                channel(4)?,
            )))
        }
        Kind::Choice(words) => words
            .iter()
            .find(|w| **w == text)
            .map(|w| Value::Word(w))
            .ok_or_else(|| {
                ParamError::at(name, format!("{text:?} is not one of {}", words.join(", ")))
            }),
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;

    fn lecture() -> Scene {
        Scene::from_toml_str(
            "[[light]]\nposition = [-4.0, 4.0, 6.0]\n[[object]]\nmesh = \"sphere\"\nmaterial = { ka = 0.7, kd = 0.5, ks = 0.6, n = 20.0 }\n",
            Path::new("t.toml"),
        )
        .unwrap()
    }

    #[test]
    fn numbers_round_like_the_scene_format() {
        let p = Params::parse("ks=0.45&n=37", &[]).unwrap();
        let mut s = lecture();
        p.apply(&mut s).unwrap();
        let from_toml = Scene::from_toml_str(
            "[[light]]\nposition = [-4.0, 4.0, 6.0]\n[[object]]\nmesh = \"sphere\"\nmaterial = { ka = 0.7, kd = 0.5, ks = 0.45, n = 37.0 }\n",
            Path::new("t.toml"),
        )
        .unwrap();
        assert_eq!(s, from_toml);
    }

    #[test]
    fn colours_and_terms() {
        let p = Params::parse("kd=0.5&kd_color=%23ff0000&terms=diffuse", &[]).unwrap();
        let mut s = lecture();
        p.apply(&mut s).unwrap();
        let m = s.objects[0].material.unwrap();
        assert_eq!(m.kd, Vec3::new(0.5, 0.0, 0.0));
        assert_eq!((m.ka, m.ks), (Vec3::ZERO, Vec3::ZERO));
        // sRGB 0x80 is linear 0.2158605 (IEC 61966-2-1).
        let p = Params::parse("ia=1&ia_color=808080", &[]).unwrap();
        p.apply(&mut s).unwrap();
        assert!((s.ambient.x - 0.215_860_5).abs() < 1e-6, "{}", s.ambient);
    }

    #[test]
    fn light_keys_move_the_first_light() {
        let p = Params::parse("lx=1.5&il=2&p=1&k=0.5", &[]).unwrap();
        let mut s = lecture();
        p.apply(&mut s).unwrap();
        assert_eq!(
            s.lights[0],
            LightSpec::Point {
                position: Vec3::new(1.5, 4.0, 6.0),
                intensity: Vec3::splat(2.0),
                attenuation: Attenuation { p: 1.0, k: 0.5 },
            }
        );
        let mut d = Scene::from_toml_str(
            "[[light]]\nkind = \"directional\"\ndirection = [0.0, 0.0, -1.0]\n",
            Path::new("d.toml"),
        )
        .unwrap();
        let e = Params::parse("ly=1", &[])
            .unwrap()
            .apply(&mut d)
            .unwrap_err();
        assert_eq!(e.key.as_deref(), Some("ly"));
    }

    #[test]
    fn bad_values_name_their_key() {
        let cases = [
            ("ks=2", "ks", "outside"),
            ("ks=nan", "ks", "finite"),
            ("n=inf", "n", "finite"),
            ("ks=abc", "ks", "not a number"),
            ("bogus=1", "bogus", "unknown"),
            ("ks=0.1&ks=0.2", "ks", "twice"),
            ("width=100000", "width", "outside"),
            ("width=-1", "width", "whole"),
            ("samples=0", "samples", "outside"),
            ("shading=gourad", "shading", "not one of"),
            ("kd_color=ff00", "kd_color", "colour"),
            ("kd_color=gg0000", "kd_color", "colour"),
            ("x=3", "x", "unknown"),
        ];
        for (query, key, text) in cases {
            let e = Params::parse(query, &[]).unwrap_err();
            assert_eq!(e.key.as_deref(), Some(key), "{query}");
            assert!(e.message.contains(text), "{query}: {}", e.message);
        }
        assert!(Params::parse("x=3&y=4", PROBE_KEYS).is_ok());
        let e = Params::parse("segments=5", &[])
            .unwrap()
            .apply(
                &mut Scene::from_toml_str("[[object]]\nmesh = \"torus\"\n", Path::new("t.toml"))
                    .unwrap(),
            )
            .unwrap_err();
        assert_eq!(e.key.as_deref(), Some("segments"));
        let teapot = "[[object]]\nmesh = \"teapot\"\nsegments = 8\n";
        let mut t = Scene::from_toml_str(teapot, Path::new("t.toml")).unwrap();
        let e = Params::parse("segments=65", &[])
            .unwrap()
            .apply(&mut t)
            .unwrap_err();
        assert!(e.message.contains("at most 64"), "{}", e.message);
        Params::parse("segments=64", &[])
            .unwrap()
            .apply(&mut t)
            .unwrap();
        assert_eq!(t.objects[0].segments, 64);
    }
}
