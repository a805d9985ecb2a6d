//! Density depths: 8, 12 and 16 bits keep the contract for every storage x
//! encoding x lazy shading, read_ray gives the levels at the cache's depth,
//! and the stats carry the depth and window.

mod common;

use common::*;
use vrc::{render_direct, BuildOptions, Cache, CompositeOptions, Encoding, Image, Storage};

#[test]
fn every_depth_keeps_the_contract() {
    let volume = torus_u16();
    let (_, camera) = views(&volume).swap_remove(1);
    let tfs = tfs();
    let mut compared = 0usize;
    for bits in [8u32, 12, 16] {
        for storage in [Storage::Preshade, Storage::ReflectionCube, Storage::DensityOnly] {
            for encoding in [Encoding::Plain, Encoding::Packed] {
                for lazy in [false, true] {
                    let build = BuildOptions { lazy_shading: lazy, ..BuildOptions::default() }
                        .density_bits(bits)
                        .storage(storage)
                        .encoding(encoding);
                    let cache = Cache::build(&volume, &camera, &build).unwrap();
                    assert_eq!(cache.stats().unwrap().density_bits, bits);
                    let (_, tf) = &tfs[1];
                    let opts = CompositeOptions::default();
                    let a = cache.composite_new(tf, &opts).unwrap();
                    let mut b = Image::new(camera.width(), camera.height()).unwrap();
                    render_direct(&mut b, &volume, &camera, tf, &build, &opts).unwrap();
                    let what = format!("{} bits, {:?}, {:?}, lazy {}", bits, storage, encoding, lazy);
                    assert_bit_equal(a.data(), b.data(), camera.width(), &what);
                    assert!(nonzero_pixels(a.data()) > 50, "{}: nothing shows", what);
                    compared += 1;
                }
            }
        }
    }
    assert_eq!(compared, 36);
}

#[test]
fn read_ray_gives_levels_at_the_depth() {
    let volume = torus_u16();
    let (_, camera) = views(&volume).swap_remove(1);
    let mut widest = [0u16; 3];
    for (k, bits) in [8u32, 12, 16].iter().enumerate() {
        let cache = Cache::build(&volume, &camera, &BuildOptions::default().density_bits(*bits)).unwrap();
        let s = cache.stats().unwrap();
        assert_eq!(s.window, volume.window());
        for y in 0..camera.height() {
            for x in 0..camera.width() {
                let r = cache.read_ray(x, y).unwrap();
                assert_eq!(r.density.len(), r.index.len());
                for &d in &r.density {
                    assert!(u32::from(d) < 1 << bits);
                    widest[k] = widest[k].max(d);
                }
            }
        }
    }
    assert!(widest[0] <= 255 && widest[1] > 255 && widest[2] > 4095, "{:?}", widest);
}
