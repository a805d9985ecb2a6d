//! vrc/host.h through the safe crate: cameras from matrices, depth in and
//! out, picking, the model matrix and compositing into the caller's pixels.
mod common;

use vrc::{
    BuildOptions, Cache, Camera, CompositeOptions, DepthConvention, DepthRange, HostBuffer, Image, TransferFunction,
};

/// A view along +z from (0, 0, ez), up +y, column-major.
fn view_along_z(ez: f64) -> [f64; 16] {
    let mut m = [0.0; 16];
    m[0] = -1.0;
    m[5] = 1.0;
    m[10] = -1.0;
    m[14] = ez;
    m[15] = 1.0;
    m
}

/// glm::frustum with OpenGL's depth range, column-major.
fn frustum(l: f64, r: f64, b: f64, t: f64, n: f64, f: f64) -> [f64; 16] {
    let mut m = [0.0; 16];
    m[0] = 2.0 * n / (r - l);
    m[5] = 2.0 * n / (t - b);
    m[8] = (r + l) / (r - l);
    m[9] = (t + b) / (t - b);
    m[10] = -(f + n) / (f - n);
    m[11] = -1.0;
    m[14] = -2.0 * f * n / (f - n);
    m
}

fn tf() -> TransferFunction {
    let table: Vec<[f32; 4]> = (0..256).map(|i| [1.0, 0.8, 0.6, if i < 40 { 0.0 } else { 0.3 }]).collect();
    TransferFunction::from_table(&table).unwrap()
}

#[test]
fn depth_in_out_pick_and_buffers() {
    let mut vol = common::sphere_u8();
    let cam = Camera::from_matrices(
        &view_along_z(-60.0),
        &frustum(-0.2, 0.25, -0.2, 0.2, 1.0, 200.0),
        24,
        20,
        DepthRange::NegativeOneToOne,
    )
    .unwrap();
    assert!(cam.has_matrices());
    let tf = tf();
    let full = Cache::build(&vol, &cam, &BuildOptions::default()).unwrap();
    let mut img = Image::new(24, 20).unwrap();
    let mut dist = vec![0f32; 24 * 20];
    full.composite_with_depth(&mut img, &tf, &CompositeOptions::default(), &mut dist, DepthConvention::Distance, 0.5)
        .unwrap();
    let hits = dist.iter().filter(|d| d.is_finite()).count();
    assert!(hits > 0 && hits < dist.len(), "{} hits", hits);
    // a pick lies at or just behind the depth out
    let i = dist.iter().position(|d| d.is_finite()).unwrap();
    let p = full.pick(&tf, (i % 24) as u32, (i / 24) as u32, 0.5).unwrap().expect("a hit");
    assert!(p.distance >= dist[i] as f64 - 1e-4 && p.distance <= dist[i] as f64 + 1.0 + 1e-4);
    let j = dist.iter().position(|d| !d.is_finite()).unwrap();
    assert!(full.pick(&tf, (j % 24) as u32, (j / 24) as u32, 0.5).unwrap().is_none());
    // depth in: rays stop one unit in front of that depth; fewer samples, same as the direct raycaster
    let cut: Vec<f32> = dist.iter().map(|d| d - 1.0).collect();
    let limited =
        Cache::build_with_depth(&vol, &cam, &BuildOptions::default(), &cut, DepthConvention::Distance).unwrap();
    assert!(limited.stats().unwrap().samples < full.stats().unwrap().samples);
    // host buffers: floats equal the image, flipped rows
    let reference = full.composite_new(&tf, &CompositeOptions::default()).unwrap();
    let mut f = vec![0f32; 24 * 20 * 4];
    full.composite_to_f32(
        &mut f,
        &HostBuffer { flip_y: true, ..HostBuffer::default() },
        &tf,
        &CompositeOptions::default(),
    )
    .unwrap();
    for y in 0..20 {
        assert_eq!(&f[(19 - y) * 96..(20 - y) * 96], &reference.data()[y * 96..(y + 1) * 96]);
    }
    let mut small = vec![0u8; 10];
    assert!(full.composite_to_rgba8(&mut small, &HostBuffer::default(), &tf, &CompositeOptions::default()).is_err());
    // the model matrix moves the volume's centre
    drop(limited);
    drop(full);
    let mut m = [0.0; 16];
    m[0] = 1.0;
    m[5] = 1.0;
    m[10] = 1.0;
    m[15] = 1.0;
    m[12] = 4.0;
    vol.set_model_matrix(Some(&m)).unwrap();
    assert!((vol.center()[0] - 4.0).abs() < 1e-9);
    vol.set_model_matrix(None).unwrap();
    assert!(vol.center()[0].abs() < 1e-9);
}

#[test]
fn host_buffer_stride_that_overflows_is_refused() {
    // A stride whose rows wrap past usize::MAX must not pass the size check
    // (nor panic on overflow): C would write row 1 far outside the buffer.
    let vol = common::sphere_u8();
    let cam = Camera::orbit(&vol, 0.0, 0.0, 1.0, &vrc::CameraOptions::default().size(8, 3)).unwrap();
    let cache = Cache::build(&vol, &cam, &BuildOptions::default()).unwrap();
    let tf = tf();
    let wrap8 = HostBuffer { stride: (1usize << 63) + 32, ..HostBuffer::default() };
    let mut bytes = vec![0u8; 3 * 32];
    let e = cache.composite_to_rgba8(&mut bytes, &wrap8, &tf, &CompositeOptions::default()).unwrap_err();
    assert_eq!(e.code(), vrc::ErrorCode::InvalidArgument, "{}", e);
    let wrap32 = HostBuffer { stride: (1usize << 62) + 32, ..HostBuffer::default() };
    let mut floats = vec![0f32; 3 * 32];
    let e = cache.composite_to_f32(&mut floats, &wrap32, &tf, &CompositeOptions::default()).unwrap_err();
    assert_eq!(e.code(), vrc::ErrorCode::InvalidArgument, "{}", e);
}
