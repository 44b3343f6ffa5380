//! Native single-thread time of the page's default frame (256 × 256, quad
//! light, n = 64, Chebyshev): the same `Renderer::render_frame` the page
//! runs as WebAssembly, for the ratio between the two.
//!
//! ```sh
//! cargo run --release -p arealight-web --example frame_time -- [FRAMES] [--json]
//! ```

use std::time::Instant;

use arealight_web::{Renderer, Settings};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut frames = 30usize;
    let mut json = false;
    for arg in std::env::args().skip(1) {
        match arg.as_str() {
            "--json" => json = true,
            n => {
                frames = n
                    .parse()
                    .map_err(|_| format!("expected a frame count or --json, got {n:?}"))?
            }
        }
    }
    if frames == 0 {
        return Err("the frame count must be at least 1".into());
    }
    let settings = Settings::default();
    let mut renderer = Renderer::new(settings.clone())?;
    renderer.render_frame(); // warm-up: caches, page faults
    let mut ms: Vec<f64> = (0..frames)
        .map(|_| {
            let start = Instant::now();
            renderer.render_frame();
            start.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    ms.sort_by(f64::total_cmp);
    let median = if frames % 2 == 1 {
        ms[frames / 2]
    } else {
        0.5 * (ms[frames / 2 - 1] + ms[frames / 2])
    };
    if json {
        println!(
            "{{\"frames\":{frames},\"median_ms\":{median},\"min_ms\":{},\"max_ms\":{}}}",
            ms[0],
            ms[frames - 1]
        );
    } else {
        println!(
            "native frame {}x{}, {}, n = {}: median {median:.2} ms over {frames} frames \
             (min {:.2}, max {:.2})",
            settings.width,
            settings.height,
            settings.method,
            settings.exponent,
            ms[0],
            ms[frames - 1]
        );
    }
    Ok(())
}
