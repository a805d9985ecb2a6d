//! vrc/gradient.h from Rust: gradient opacity and 2D TFs composite as the
//! direct raycaster renders, bit for bit, in every storage and encoding.

mod common;

use common::*;
use vrc::{
    render_direct, render_direct_tf2d, BuildOptions, Cache, CompositeOptions, Encoding, Image, Storage, Tf2d, Tf2dAxes,
    Tf2dKind, Tf2dWidget, TfDomain, TransferFunction,
};

fn tf() -> TransferFunction {
    TransferFunction::from_points(&[[0.0, 1.0, 0.6, 0.4], [1.0, 1.0, 1.0, 1.0]], &[[0.1, 0.0], [0.3, 0.2], [1.0, 0.6]], 0)
        .expect("tf")
}

#[test]
fn gradient_opacity_and_tf2d_equal_render_direct() {
    let vol = sphere_u8();
    let (_, cam) = views(&vol).into_iter().next().expect("a view");
    let gop = tf().with_gradient_opacity(&[[0.0, 0.0], [0.0625, 1.0]]).expect("gradient opacity");
    assert_eq!(gop.gradient_opacity(), vec![[0.0, 0.0], [0.0625, 1.0]]);
    let axes = Tf2dAxes { domain: TfDomain::Relative, density_bins: 0, magnitude_bins: 0, magnitude_max: 0.1 };
    let w = Tf2dWidget {
        kind: Tf2dKind::Triangle,
        density: [0.4, 0.3],
        magnitude: [0.005, 0.1],
        rgba: [1.0, 0.8, 0.5, 0.6],
        falloff: 0.5,
    };
    let t2 = Tf2d::from_widgets(&axes, &[w]).expect("2D TF");
    let (ax, table) = t2.table();
    assert_eq!((ax.density_bins, ax.magnitude_bins, table.len()), (256, 64, 256 * 64));
    assert!(format!("{:?}", t2).contains("magnitude_bins: 64"), "{:?}", t2);
    let opts = CompositeOptions::default();
    for storage in [Storage::Preshade, Storage::ReflectionCube, Storage::DensityOnly] {
        for encoding in [Encoding::Plain, Encoding::Packed] {
            let b = BuildOptions::default().storage(storage).encoding(encoding).gradient_magnitude(true);
            let cache = Cache::build(&vol, &cam, &b).expect("build");
            assert!(cache.gradient_max().expect("magnitudes") > 0.0);
            let mut a = Image::new(cache.width(), cache.height()).expect("image");
            let mut d = Image::new(cache.width(), cache.height()).expect("image");
            cache.composite(&mut a, &gop, &opts).expect("composite");
            render_direct(&mut d, &vol, &cam, &gop, &b, &opts).expect("direct");
            assert_bit_equal(a.data(), d.data(), cache.width() as u32, "gradient opacity");
            assert!(nonzero_pixels(a.data()) > 0);
            cache.composite_tf2d(&mut a, &t2, &opts).expect("composite 2D");
            render_direct_tf2d(&mut d, &vol, &cam, &t2, &b, &opts).expect("direct 2D");
            assert_bit_equal(a.data(), d.data(), cache.width() as u32, "2D TF");
            assert!(nonzero_pixels(a.data()) > 0);
        }
    }
    let plain = Cache::build(&vol, &cam, &BuildOptions::default()).expect("build");
    assert!(plain.gradient_max().is_none());
    assert!(Tf2d::parse("{\"vrc_tf2d\": 1, \"widgets\": []}").is_err());
}
