//! Times the prefilter of a synthetic map of the given size (default 2048 x 1024).
#![allow(missing_docs)]

use std::time::Instant;

use glam::Vec3;
use illum_lighting::environment::SpecularChain;
use illum_lighting::{Environment, RadianceMap};

fn main() {
    let args: Vec<u32> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let (w, h) = (
        args.first().copied().unwrap_or(2048),
        args.get(1).copied().unwrap_or(1024),
    );
    let map = RadianceMap::from_fn(w, h, |d| Vec3::new(1.0 + d.x, 1.0 + d.y, 1.0 + d.z)).unwrap();
    let start = Instant::now();
    let env = Environment::new(map);
    let t = start.elapsed();
    let sizes = env
        .specular_chain()
        .map(SpecularChain::sizes)
        .unwrap_or_default();
    println!(
        "{w}x{h}: prefilter {:.3} s, levels {sizes:?}",
        t.as_secs_f64()
    );
}
