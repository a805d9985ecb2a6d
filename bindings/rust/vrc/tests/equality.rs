//! The contract: composite(build(volume)) == render_direct(volume), bit for
//! bit, over procedural volumes, several views, TFs and build options.

mod common;

use common::*;
use vrc::{
    render_direct, BuildOptions, Cache, CompositeOptions, Encoding, Image, Mix, Rect, Shading, Storage,
    TransferFunction, Volume,
};

fn build_variants() -> Vec<(&'static str, BuildOptions)> {
    let lit = Shading { light_direction: [1.0, -2.0, 3.0], ambient: 0.1, diffuse: 0.6, specular: 0.5, shininess: 12.0 };
    vec![
        ("default", BuildOptions::default()),
        ("step 0.5", BuildOptions::default().step(0.5)),
        ("step 1.75", BuildOptions::default().step(1.75)),
        ("air 0.1", BuildOptions::default().air_threshold(0.1)),
        ("light", BuildOptions::default().shading(lit)),
        ("density only", BuildOptions::default().storage(Storage::DensityOnly)),
        ("density only step 0.5", BuildOptions::default().storage(Storage::DensityOnly).step(0.5)),
        ("one thread", BuildOptions::default().threads(1)),
    ]
}

fn composite_variants() -> Vec<(&'static str, CompositeOptions<'static>)> {
    vec![
        ("default", CompositeOptions::default()),
        (
            "termination 0.6 + background",
            CompositeOptions::default().termination(0.6).background([0.05, 0.1, 0.2, 1.0]),
        ),
        ("termination 1, 1 thread", CompositeOptions::default().termination(1.0).threads(1)),
    ]
}

#[test]
fn composite_equals_render_direct() {
    let tfs = tfs();
    let mut compared = 0usize;
    let mut lit_pixels = 0usize;
    for (vname, volume) in volumes() {
        for (cname, camera) in views(&volume) {
            for (bname, build) in build_variants() {
                let cache = Cache::build(&volume, &camera, &build)
                    .unwrap_or_else(|e| panic!("build {} / {} / {}: {}", vname, cname, bname, e));
                assert_eq!((cache.width(), cache.height()), (camera.width(), camera.height()));
                for (tname, tf) in &tfs {
                    for (oname, opts) in composite_variants() {
                        let what = format!("{} / {} / build {} / tf {} / {}", vname, cname, bname, tname, oname);
                        let from_cache = cache.composite_new(tf, &opts).unwrap_or_else(|e| panic!("{}: {}", what, e));
                        let mut direct = Image::new(camera.width(), camera.height()).unwrap();
                        render_direct(&mut direct, &volume, &camera, tf, &build, &opts)
                            .unwrap_or_else(|e| panic!("{}: {}", what, e));
                        assert_bit_equal(from_cache.data(), direct.data(), camera.width(), &what);
                        lit_pixels += nonzero_pixels(direct.data());
                        compared += 1;
                    }
                }
            }
        }
    }
    assert_eq!(compared, 3 * 5 * 8 * 5 * 3);
    // The images are not trivially empty.
    assert!(lit_pixels > compared * 50, "only {} lit pixels in {} images", lit_pixels, compared);
}

/// Every storage x encoding x lazy combination keeps the contract. The
/// library has no way to report a feature compiled out, so all of them are
/// always built in: "unsupported" from any of them is a failure.
#[test]
fn every_storage_and_encoding_keeps_the_contract() {
    let volume = sphere_u8();
    let (_, camera) = views(&volume).swap_remove(1);
    let tfs = tfs();
    let mut checked = 0;
    for storage in [Storage::Preshade, Storage::ReflectionCube, Storage::DensityOnly] {
        for encoding in [Encoding::Plain, Encoding::Packed] {
            for lazy in [false, true] {
                let build = BuildOptions::default().storage(storage).encoding(encoding).lazy_shading(lazy);
                let name = format!("{:?}/{:?}/lazy {}", storage, encoding, lazy);
                let mut direct = Image::new(camera.width(), camera.height()).unwrap();
                let cache = Cache::build(&volume, &camera, &build).unwrap_or_else(|e| panic!("{}: {}", name, e));
                let stats = cache.stats().unwrap();
                assert_eq!((stats.storage, stats.encoding, stats.lazy_shading), (storage, encoding, lazy), "{}", name);
                for (tname, tf) in &tfs {
                    let a = cache
                        .composite_new(tf, &CompositeOptions::default())
                        .unwrap_or_else(|e| panic!("{} / {}: composite: {}", name, tname, e));
                    render_direct(&mut direct, &volume, &camera, tf, &build, &CompositeOptions::default())
                        .unwrap_or_else(|e| panic!("{} / {}: render_direct: {}", name, tname, e));
                    assert_bit_equal(a.data(), direct.data(), camera.width(), &format!("{} / {}", name, tname));
                    checked += 1;
                }
            }
        }
    }
    assert_eq!(checked, 3 * 2 * 2 * tfs.len());
}

/// Two TFs: each mix mode keeps the contract (always built in, so
/// "unsupported" is a failure).
#[test]
fn mix_modes_keep_the_contract() {
    let volume = marschner_lobb_f32(20);
    let (_, camera) = views(&volume).swap_remove(0);
    let tfs = tfs();
    let (a, b) = (&tfs[0].1, &tfs[1].1);
    let cache = Cache::build(&volume, &camera, &BuildOptions::default()).unwrap();
    let plain = cache.composite_new(a, &CompositeOptions::default()).unwrap();
    let mixes = [Mix::Post { tf: b, weight: 0.3 }, Mix::IntermixSum(b), Mix::IntermixMax(b)];
    for mix in mixes {
        let opts = CompositeOptions::default().mix(mix);
        let mut direct = Image::new(camera.width(), camera.height()).unwrap();
        render_direct(&mut direct, &volume, &camera, a, &BuildOptions::default(), &opts)
            .unwrap_or_else(|e| panic!("{:?}: render_direct: {}", mix, e));
        let img = cache.composite_new(a, &opts).unwrap_or_else(|e| panic!("{:?}: composite: {}", mix, e));
        assert_bit_equal(img.data(), direct.data(), camera.width(), &format!("{:?}", mix));
        // a mix that ignored tf2 would give the single-TF image
        assert!(img.data() != plain.data(), "{:?}: the image of tf alone", mix);
    }
}

/// Thread counts and tiles give the same bits as one whole composite.
#[test]
fn threads_and_tiles_are_bit_identical() {
    let volume = marschner_lobb_f32(24);
    let (_, camera) = views(&volume).swap_remove(1);
    let cache = Cache::build(&volume, &camera, &BuildOptions::default()).unwrap();
    let tfs = tfs();
    let tf = &tfs[2].1;
    let whole = cache.composite_new(tf, &CompositeOptions::default().threads(1)).unwrap();
    assert!(nonzero_pixels(whole.data()) > 100);
    for threads in [2, 3, 8] {
        let img = cache.composite_new(tf, &CompositeOptions::default().threads(threads)).unwrap();
        assert_bit_equal(img.data(), whole.data(), camera.width(), &format!("{} threads", threads));
    }
    let (w, h) = (camera.width(), camera.height());
    let mut tiled = Image::new(w, h).unwrap();
    let tile = 7;
    for y in (0..h).step_by(tile) {
        for x in (0..w).step_by(tile) {
            let r = Rect { x, y, width: (tile as u32).min(w - x), height: (tile as u32).min(h - y) };
            cache.composite(&mut tiled, tf, &CompositeOptions::default().rect(r)).unwrap();
        }
    }
    assert_bit_equal(tiled.data(), whole.data(), w, "tiled");
}

/// A rect composite writes only its rectangle.
#[test]
fn rect_writes_only_its_rectangle() {
    let volume = sphere_u8();
    let (_, camera) = views(&volume).swap_remove(0);
    let cache = Cache::build(&volume, &camera, &BuildOptions::default()).unwrap();
    let tf = TransferFunction::from_points(&[], &[], 0).unwrap();
    let mut img = Image::new(cache.width(), cache.height()).unwrap();
    img.clear(Some([0.25, 0.5, 0.75, 1.0]));
    let r = Rect { x: 10, y: 8, width: 12, height: 9 };
    cache.composite(&mut img, &tf, &CompositeOptions::default().rect(r)).unwrap();
    let full = cache.composite_new(&tf, &CompositeOptions::default()).unwrap();
    for y in 0..cache.height() {
        for x in 0..cache.width() {
            let inside = x >= r.x && x < r.x + r.width && y >= r.y && y < r.y + r.height;
            if inside {
                assert_eq!(img.pixel(x, y), full.pixel(x, y));
            } else {
                assert_eq!(img.pixel(x, y), [0.25, 0.5, 0.75, 1.0]);
            }
        }
    }
}

/// The comparison is sensitive: a different step or TF changes the bits.
#[test]
fn different_settings_do_differ() {
    let volume = sphere_u8();
    let (_, camera) = views(&volume).swap_remove(1);
    let tfs = tfs();
    let cache = Cache::build(&volume, &camera, &BuildOptions::default()).unwrap();
    let a = cache.composite_new(&tfs[0].1, &CompositeOptions::default()).unwrap();
    let mut direct = Image::new(camera.width(), camera.height()).unwrap();
    render_direct(
        &mut direct,
        &volume,
        &camera,
        &tfs[0].1,
        &BuildOptions::default().step(0.5),
        &CompositeOptions::default(),
    )
    .unwrap();
    assert_ne!(a.to_vec(), direct.to_vec());
    let b = cache.composite_new(&tfs[1].1, &CompositeOptions::default()).unwrap();
    assert_ne!(a.to_vec(), b.to_vec());
}

/// The contract on a real volume of ../shared/data (skipped, and counted so
/// by ./run.sh test, when the folder is absent).
#[test]
fn real_volume_keeps_the_contract() {
    let path = match data_file("neghip_64x64x64_uint8.raw") {
        Some(p) => p,
        None => return,
    };
    let voxels = std::fs::read(&path).unwrap();
    assert_eq!(voxels.len(), 64 * 64 * 64, "{}", path.display());
    let volume = Volume::from_u8(&voxels, [64, 64, 64], [1.0, 1.0, 1.0]).unwrap();
    let (_, camera) = views(&volume).swap_remove(1);
    let tfs = tfs();
    for storage in [Storage::Preshade, Storage::ReflectionCube, Storage::DensityOnly] {
        let build = BuildOptions::default().storage(storage).encoding(Encoding::Packed);
        let cache = Cache::build(&volume, &camera, &build).unwrap();
        let a = cache.composite_new(&tfs[1].1, &CompositeOptions::default()).unwrap();
        let mut direct = Image::new(camera.width(), camera.height()).unwrap();
        render_direct(&mut direct, &volume, &camera, &tfs[1].1, &build, &CompositeOptions::default()).unwrap();
        assert_bit_equal(a.data(), direct.data(), camera.width(), &format!("neghip {:?}", storage));
    }
}
