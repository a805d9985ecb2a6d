//! Builds a cache of a procedural volume (Marschner-Lobb, made here in
//! Rust) and writes PNGs of several transfer functions through the C
//! library (vrc_image_write_png): one build, many cheap composites.
//!
//!     cargo run --example render -- OUTPUT_DIR [SIZE]

use std::path::PathBuf;
use std::time::Instant;

use vrc::{BuildOptions, Cache, Camera, CameraOptions, CompositeOptions, TransferFunction, Volume};

fn marschner_lobb(n: usize) -> Vec<f32> {
    let (fm, alpha) = (6.0f64, 0.25f64);
    let pi = std::f64::consts::PI;
    let c = |i: usize| -1.0 + 2.0 * i as f64 / (n - 1) as f64;
    let mut v = Vec::with_capacity(n * n * n);
    for z in 0..n {
        for y in 0..n {
            for x in 0..n {
                let r = (c(x) * c(x) + c(y) * c(y)).sqrt();
                let rho_r = (2.0 * pi * fm * (pi * r / 2.0).cos()).cos();
                v.push(((1.0 - (pi * c(z) / 2.0).sin() + alpha * (1.0 + rho_r)) / (2.0 * (1.0 + alpha))) as f32);
            }
        }
    }
    v
}

fn main() {
    let mut args = std::env::args().skip(1);
    let out_dir = match args.next() {
        Some(d) => PathBuf::from(d),
        None => {
            eprintln!("usage: render OUTPUT_DIR [IMAGE_SIZE]");
            std::process::exit(2);
        }
    };
    let size: u32 = args.next().map(|s| s.parse().expect("IMAGE_SIZE must be a number")).unwrap_or(384);
    if let Err(e) = run(&out_dir, size) {
        eprintln!("render: {}", e);
        std::process::exit(1);
    }
}

fn run(out_dir: &std::path::Path, size: u32) -> Result<(), Box<dyn std::error::Error>> {
    std::fs::create_dir_all(out_dir)?;
    let n = 64;
    let voxels = marschner_lobb(n);
    // Borrowed: the volume reads `voxels` in place.
    let volume = Volume::borrowed(&voxels[..], [n, n, n], &Default::default())?;
    let camera = Camera::orbit(&volume, 30.0, 25.0, 1.1, &CameraOptions::default().size(size, size))?;

    let t = Instant::now();
    let mut shown = -1i32;
    let cache = Cache::build_with_progress(&volume, &camera, &BuildOptions::default().step(0.5), |f| {
        let percent = (f * 100.0) as i32;
        if percent / 10 != shown / 10 {
            shown = percent;
            eprint!("\rbuilding the cache: {:3}%", percent);
        }
        true
    })?;
    eprintln!();
    let stats = cache.stats()?;
    println!(
        "cache {}x{}: {} samples in {} runs, {:.1} MB ({:.2} bytes/sample), built in {:.0} ms ({:.0} ms wall)",
        stats.width,
        stats.height,
        stats.samples,
        stats.runs,
        stats.bytes as f64 / 1e6,
        stats.bytes_per_sample,
        stats.build_ms,
        t.elapsed().as_secs_f64() * 1e3
    );

    let tfs: Vec<(&str, TransferFunction)> = vec![
        ("ramp", TransferFunction::from_points(&[], &[[0.3, 0.0], [1.0, 0.4]], 0)?),
        (
            "iso",
            TransferFunction::from_points(
                &[[0.0, 0.9, 0.6, 0.3], [1.0, 0.9, 0.6, 0.3]],
                &[[0.45, 0.0], [0.5, 1.0], [0.55, 0.0]],
                0,
            )?,
        ),
        (
            "bands",
            TransferFunction::from_points(
                &[[0.0, 0.2, 0.3, 1.0], [0.5, 1.0, 1.0, 1.0], [1.0, 1.0, 0.3, 0.1]],
                &[[0.2, 0.0], [0.25, 0.6], [0.3, 0.0], [0.6, 0.0], [0.7, 0.8], [0.8, 0.0]],
                0,
            )?,
        ),
    ];
    let mut image = vrc::Image::new(cache.width(), cache.height())?;
    for (name, tf) in &tfs {
        let t = Instant::now();
        cache.composite(&mut image, tf, &CompositeOptions::default())?;
        let ms = t.elapsed().as_secs_f64() * 1e3;
        let path = out_dir.join(format!("marschner_lobb_{}.png", name));
        image.write_png(&path, Some([0.0, 0.0, 0.0]))?;
        println!("{}: composited in {:.1} ms -> {}", name, ms, path.display());
    }
    Ok(())
}
