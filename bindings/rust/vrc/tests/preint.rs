//! Pre-integrated classification and jittered sampling: the contract
//! (composite == render_direct) with both at every depth, storage and
//! encoding; the seed kept by the cache; the refusal with a second TF.

mod common;

use common::*;
use vrc::{jitter_fraction, render_direct, BuildOptions, Cache, CompositeOptions, Encoding, ErrorCode, Image, Mix, Storage};

#[test]
fn pre_integrated_and_jitter_keep_the_contract() {
    let volume = torus_u16();
    let (_, camera) = views(&volume).swap_remove(1);
    let tfs = tfs();
    let (_, tf) = &tfs[1];
    for bits in [8u32, 12, 16] {
        for storage in [Storage::Preshade, Storage::ReflectionCube, Storage::DensityOnly] {
            for encoding in [Encoding::Plain, Encoding::Packed] {
                let build = BuildOptions::default().density_bits(bits).storage(storage).encoding(encoding).jitter(9);
                let cache = Cache::build(&volume, &camera, &build).unwrap();
                assert_eq!(cache.jitter_seed().unwrap(), Some(9));
                let opts = CompositeOptions::default().pre_integrated(true);
                let a = cache.composite_new(tf, &opts).unwrap();
                let mut b = Image::new(camera.width(), camera.height()).unwrap();
                render_direct(&mut b, &volume, &camera, tf, &build, &opts).unwrap();
                let what = format!("{} bits, {:?}, {:?}", bits, storage, encoding);
                assert_bit_equal(a.data(), b.data(), camera.width(), &what);
                assert!(nonzero_pixels(a.data()) > 50, "{}: nothing shows", what);
                let plain = cache.composite_new(tf, &CompositeOptions::default()).unwrap();
                assert!(plain.data() != a.data(), "{}: pre-integration changes nothing", what);
            }
        }
    }
}

#[test]
fn jitter_seed_fraction_and_refusal() {
    let volume = torus_u16();
    let (_, camera) = views(&volume).swap_remove(1);
    let cache = Cache::build(&volume, &camera, &BuildOptions::default()).unwrap();
    assert_eq!(cache.jitter_seed().unwrap(), None);
    let u: Vec<f64> = (0..256).map(|i| jitter_fraction(3, i % 16, i / 16)).collect();
    assert!(u.iter().all(|&f| (0.0..1.0).contains(&f)));
    let mean = u.iter().sum::<f64>() / u.len() as f64;
    assert!(mean > 0.35 && mean < 0.65, "mean {}", mean);
    let tfs = tfs();
    let opts = CompositeOptions::default().pre_integrated(true).mix(Mix::IntermixSum(&tfs[0].1));
    let err = cache.composite_new(&tfs[1].1, &opts).unwrap_err();
    assert_eq!(err.code(), ErrorCode::Unsupported);
}
