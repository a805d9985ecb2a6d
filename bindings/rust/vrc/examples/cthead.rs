//! Render the CT head of ../shared/data with two transfer functions from one
//! cache, and both at once; print each composite's time.
//!
//!     cargo run --release --example cthead -- ../../../shared/data/cthead_256x256x99_uint8.raw OUTDIR
use std::time::Instant;

fn main() -> vrc::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let path = args.get(1).map(String::as_str).unwrap_or("../../../shared/data/cthead_256x256x99_uint8.raw");
    let out = args.get(2).map(String::as_str).unwrap_or(".");
    let voxels = std::fs::read(path).unwrap_or_else(|e| panic!("cannot read {path}: {e}"));

    let head = vrc::Volume::from_u8(&voxels, [256, 256, 99], [1.0, 1.0, 2.0])?;
    let view = vrc::CameraOptions::default().size(512, 512).roll(180.0); // slices run from the crown down
    let camera = vrc::Camera::orbit(&head, 30.0, 15.0, 1.1, &view)?;
    let cache = vrc::Cache::build(&head, &camera, &vrc::BuildOptions::default())?;
    let skin = vrc::TransferFunction::from_points(&[[0.0, 0.9, 0.6, 0.5]], &[[0.15, 0.0], [0.3, 0.1], [0.4, 0.0]], 0)?;
    let bone = vrc::TransferFunction::from_points(&[[0.0, 1.0, 1.0, 0.9]], &[[0.42, 0.0], [0.6, 0.9]], 0)?;
    for (name, tf) in [("skin", &skin), ("bone", &bone)] {
        let t = Instant::now();
        let image = cache.composite_new(tf, &vrc::CompositeOptions::default())?;
        println!("{name}: composite {:.2} ms", t.elapsed().as_secs_f64() * 1e3);
        image.write_png(format!("{out}/cthead-{name}.png"), Some([0.0, 0.0, 0.0]))?;
    }
    // both at once: skin and bone intermixed per sample
    let both = vrc::CompositeOptions::default().mix(vrc::Mix::IntermixSum(&bone));
    cache.composite_new(&skin, &both)?.write_png(format!("{out}/cthead-skin+bone.png"), Some([0.0, 0.0, 0.0]))?;
    Ok(())
}
