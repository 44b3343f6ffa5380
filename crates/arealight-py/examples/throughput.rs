//! The Rust kernel's own throughput on the job the Python benchmark
//! (`examples/python/throughput.py`) gives the module: 10⁶ shading points
//! on a 1000 × 1000 grid under a 1 × 1 quad light, n = 64, Chebyshev
//! (tolerance 1e-6), all cores (rayon), from f64 position, normal and view
//! arrays to D and S arrays; `ShadingPoint::new` (the normalisation) is
//! part of the work, as it is for the module.
//!
//! `cargo run --release -p arealight-py --example throughput -- [REPEATS]`
//! prints one line per repeat: `seconds S checksum C` (C the sequential sum
//! of D and S, to check that both sides did the same work).

use std::time::Instant;

use arealight::{DVec3, Kernel, Method, PolygonLight, ShadingPoint};
use rayon::prelude::*;

/// Points per side of the grid.
const GRID: usize = 1000;

/// Points per rayon task, as in the module, so that the two differ only in
/// what the module adds: conversion, batching for progress, the GIL.
const CHUNK: usize = 256;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let repeats: usize = match std::env::args().nth(1) {
        Some(text) => text.parse()?,
        None => 5,
    };
    let light = PolygonLight::new(vec![
        DVec3::new(-0.5, -0.5, 2.0),
        DVec3::new(-0.5, 0.5, 2.0),
        DVec3::new(0.5, 0.5, 2.0),
        DVec3::new(0.5, -0.5, 2.0),
    ])?;
    let kernel = Kernel::new(64.0, Method::default())?;
    // The same grid, to the bit, as the Python benchmark's.
    let coordinate = |i: usize| -2.0 + 4.0 * (i as f64 + 0.5) / GRID as f64;
    let eye = DVec3::new(0.7, -2.5, 1.5);
    let positions: Vec<DVec3> = (0..GRID * GRID)
        .map(|k| DVec3::new(coordinate(k / GRID), coordinate(k % GRID), 0.0))
        .collect();
    let normals = vec![DVec3::Z; positions.len()];
    let views: Vec<DVec3> = positions.iter().map(|&p| eye - p).collect();
    for _ in 0..repeats {
        let mut d = vec![0.0; positions.len()];
        let mut s = vec![0.0; positions.len()];
        let started = Instant::now();
        d.par_chunks_mut(CHUNK)
            .zip(s.par_chunks_mut(CHUNK))
            .enumerate()
            .try_for_each(|(c, (d, s))| {
                for (j, (d, s)) in d.iter_mut().zip(s.iter_mut()).enumerate() {
                    let i = c * CHUNK + j;
                    let point = ShadingPoint::new(positions[i], normals[i], views[i])?;
                    let shading = kernel.shade(&light, &point);
                    (*d, *s) = (shading.diffuse, shading.specular);
                }
                Ok::<(), arealight::Error>(())
            })?;
        let seconds = started.elapsed().as_secs_f64();
        let checksum = d.iter().sum::<f64>() + s.iter().sum::<f64>();
        println!("seconds {seconds:.6} checksum {checksum:?}");
    }
    Ok(())
}
