//! Bad input comes back as the right ErrorCode with a non-empty message.

mod common;

use common::*;
use vrc::{
    render_direct, BuildOptions, Cache, CameraOptions, CompositeOptions, Error, ErrorCode, Image, Rect,
    TransferFunction, Volume, VolumeLoadOptions, VolumeOptions,
};

fn expect_err<T: std::fmt::Debug>(r: vrc::Result<T>, code: ErrorCode, needle: &str) -> Error {
    let e = r.expect_err("the call should fail");
    assert_eq!(e.code(), code, "{}", e);
    assert!(!e.message().is_empty(), "empty message for {:?}", code);
    assert!(
        e.message().to_lowercase().contains(&needle.to_lowercase()),
        "message {:?} should mention {:?}",
        e.message(),
        needle
    );
    assert!(e.to_string().contains(e.message()));
    e
}

#[test]
fn bad_dims() {
    let v = vec![0u8; 8];
    expect_err(Volume::from_u8(&v[..4], [1, 2, 2], [1.0; 3]), ErrorCode::InvalidArgument, "dims");
    expect_err(Volume::from_u8(&v, [2, 2, 0], [1.0; 3]), ErrorCode::InvalidArgument, "dims");
    expect_err(Volume::from_u8(&v, [usize::MAX, 2, 2], [1.0; 3]), ErrorCode::Limit, "dims[0]");
}

#[test]
fn size_mismatch() {
    let v = vec![0u8; 27];
    expect_err(Volume::from_u8(&v, [3, 3, 2], [1.0; 3]), ErrorCode::InvalidArgument, "size");
    let v = vec![0u16; 8];
    expect_err(Volume::from_u16(&v, [2, 2, 3], [1.0; 3]), ErrorCode::InvalidArgument, "size");
    let v = [0f32; 8];
    expect_err(Volume::borrowed(&v[..], [3, 2, 2], &VolumeOptions::default()), ErrorCode::InvalidArgument, "size");
}

#[test]
fn bad_volume_values() {
    let v = vec![0u8; 8];
    expect_err(Volume::from_u8(&v, [2, 2, 2], [-1.0, 1.0, 1.0]), ErrorCode::InvalidArgument, "spacing");
    expect_err(Volume::from_u8(&v, [2, 2, 2], [f64::NAN, 1.0, 1.0]), ErrorCode::InvalidArgument, "spacing");
    expect_err(
        Volume::new(&v, [2, 2, 2], &VolumeOptions::default().window(5.0, 5.0)),
        ErrorCode::InvalidArgument,
        "window",
    );
    let f = [0.0, 1.0, f32::INFINITY, 0.0, 0.0, 0.0, 0.0, 0.0];
    expect_err(Volume::from_f32(&f, [2, 2, 2], [1.0; 3]), ErrorCode::InvalidArgument, "finite");
}

#[test]
fn bad_build_options() {
    let volume = sphere_u8();
    let (_, camera) = views(&volume).swap_remove(0);
    expect_err(
        Cache::build(&volume, &camera, &BuildOptions::default().step(1.0 / 128.0)),
        ErrorCode::InvalidArgument,
        "step",
    );
    expect_err(Cache::build(&volume, &camera, &BuildOptions::default().step(0.0)), ErrorCode::InvalidArgument, "step");
    expect_err(
        Cache::build(&volume, &camera, &BuildOptions::default().air_threshold(1.5)),
        ErrorCode::InvalidArgument,
        "air_threshold",
    );
    let o = BuildOptions { density_bits: 13, ..Default::default() };
    expect_err(Cache::build(&volume, &camera, &o), ErrorCode::Unsupported, "density_bits");
    expect_err(Cache::build(&volume, &camera, &BuildOptions::default().max_bytes(64)), ErrorCode::Limit, "");
}

#[test]
fn bad_composite_options() {
    let volume = sphere_u8();
    let (_, camera) = views(&volume).swap_remove(0);
    let cache = Cache::build(&volume, &camera, &BuildOptions::default()).unwrap();
    let tf = TransferFunction::from_points(&[], &[], 0).unwrap();
    expect_err(
        // above 1 is fine: no early termination (vrc/distributed.h's partial images)
        cache.composite_new(&tf, &CompositeOptions::default().termination(-0.5)),
        ErrorCode::InvalidArgument,
        "termination",
    );
    expect_err(
        cache.composite_new(&tf, &CompositeOptions::default().termination(0.0)),
        ErrorCode::InvalidArgument,
        "termination",
    );
    let r = Rect { x: 30, y: 0, width: 20, height: 5 };
    expect_err(cache.composite_new(&tf, &CompositeOptions::default().rect(r)), ErrorCode::InvalidArgument, "rect");
    let mut img = Image::new(cache.width(), cache.height()).unwrap();
    expect_err(
        render_direct(
            &mut img,
            &volume,
            &camera,
            &tf,
            &BuildOptions::default(),
            &CompositeOptions::default().termination(f64::NAN),
        ),
        ErrorCode::InvalidArgument,
        "termination",
    );
}

#[test]
fn image_size_mismatch() {
    let volume = sphere_u8();
    let (_, camera) = views(&volume).swap_remove(0);
    let cache = Cache::build(&volume, &camera, &BuildOptions::default()).unwrap();
    let tf = TransferFunction::from_points(&[], &[], 0).unwrap();
    let mut img = Image::new(cache.width() + 1, cache.height()).unwrap();
    expect_err(cache.composite(&mut img, &tf, &CompositeOptions::default()), ErrorCode::Mismatch, "");
    expect_err(
        render_direct(&mut img, &volume, &camera, &tf, &BuildOptions::default(), &CompositeOptions::default()),
        ErrorCode::Mismatch,
        "",
    );
}

#[test]
fn bad_images_and_buffers() {
    expect_err(Image::new(0, 4), ErrorCode::InvalidArgument, "size");
    expect_err(Image::new(20000, 4), ErrorCode::Limit, "");
    let img = Image::new(4, 3).unwrap();
    let mut small = vec![0u8; 4 * 3 * 4 - 1];
    expect_err(img.to_rgba8_into(&mut small, None), ErrorCode::BufferTooSmall, "");
    assert_eq!(img.to_rgba8(None).unwrap().len(), 48);
    let e = img.write_png("/nonexistent-folder-vrc/x.png", None).expect_err("no such folder");
    assert!(matches!(e.code(), ErrorCode::Io | ErrorCode::Unsupported), "{}", e);
    if e.code() == ErrorCode::Io {
        assert!(e.message().contains("nonexistent-folder-vrc"), "{}", e.message());
    }
}

#[test]
fn bad_cameras() {
    let volume = sphere_u8();
    expect_err(
        vrc::Camera::look_at([1.0; 3], [1.0; 3], [0.0, 0.0, 1.0], &CameraOptions::default()),
        ErrorCode::InvalidArgument,
        "",
    );
    expect_err(
        vrc::Camera::look_at([0.0, 0.0, 5.0], [0.0; 3], [0.0, 0.0, 1.0], &CameraOptions::default()),
        ErrorCode::InvalidArgument,
        "",
    );
    expect_err(
        vrc::Camera::orbit(&volume, 0.0, 0.0, 0.0, &CameraOptions::default()),
        ErrorCode::InvalidArgument,
        "zoom",
    );
    expect_err(
        vrc::Camera::orbit(&volume, 0.0, 0.0, 1.0, &CameraOptions::default().size(20000, 10)),
        ErrorCode::Limit,
        "",
    );
    expect_err(
        vrc::Camera::orbit(&volume, 0.0, 0.0, 1.0, &CameraOptions::default().size(0, 10)),
        ErrorCode::InvalidArgument,
        "size",
    );
    expect_err(
        vrc::Camera::orbit(&volume, 0.0, 0.0, 1.0, &CameraOptions::default().perspective(180.0)),
        ErrorCode::InvalidArgument,
        "fovy",
    );
}

#[test]
fn bad_transfer_functions() {
    expect_err(TransferFunction::from_table(&[[0.0; 4]]), ErrorCode::InvalidArgument, "");
    expect_err(TransferFunction::from_table(&[[0.0; 4], [0.0, 2.0, 0.0, 0.0]]), ErrorCode::InvalidArgument, "");
    expect_err(
        TransferFunction::from_points(&[[0.5, 0.0, 0.0, 0.0], [0.2, 0.0, 0.0, 0.0]], &[], 0),
        ErrorCode::InvalidArgument,
        "",
    );
    let tf = TransferFunction::from_points(&[], &[], 16).unwrap();
    expect_err(tf.lookup(16, 1.0), ErrorCode::InvalidArgument, "");
    expect_err(tf.lookup(0, 0.0), ErrorCode::InvalidArgument, "");
    expect_err(TransferFunction::preset("no-such-preset"), ErrorCode::InvalidArgument, "");
}

#[test]
fn bad_files() {
    let e = expect_err(Volume::load("/nonexistent-vrc/volume.nrrd", &VolumeLoadOptions::default()), ErrorCode::Io, "");
    assert!(e.message().contains("/nonexistent-vrc/volume.nrrd"), "{}", e.message());
    expect_err(
        Volume::load_memory(b"NRRD0004\ntype: banana\n\n", &VolumeLoadOptions::default()),
        ErrorCode::Format,
        "",
    );
    expect_err(vrc::Cache::load_memory(b"not a cache", &Default::default()), ErrorCode::Format, "");
    expect_err(Volume::load("bad\0path", &VolumeLoadOptions::default()), ErrorCode::InvalidArgument, "NUL");
}

#[test]
fn progress_cancel_and_panic() {
    let volume = sphere_u8();
    let (_, camera) = views(&volume).swap_remove(0);
    // Progress is reported, increasing, within [0, 1].
    let mut seen = Vec::new();
    let cache = Cache::build_with_progress(&volume, &camera, &BuildOptions::default(), |f| {
        seen.push(f);
        true
    })
    .unwrap();
    assert!(cache.width() > 0);
    assert!(!seen.is_empty());
    assert!(seen.windows(2).all(|w| w[0] <= w[1]), "{:?}", seen);
    assert!(seen.iter().all(|f| (0.0..=1.0).contains(f)));
    // false cancels.
    expect_err(
        Cache::build_with_progress(&volume, &camera, &BuildOptions::default(), |_| false),
        ErrorCode::Cancelled,
        "",
    );
    // A panic cancels and comes back as an error, not an unwind into C.
    let e = expect_err(
        Cache::build_with_progress(&volume, &camera, &BuildOptions::default(), |_| panic!("boom from the callback")),
        ErrorCode::Cancelled,
        "boom from the callback",
    );
    assert!(e.message().contains("panicked"));
}

#[test]
fn error_codes_round_trip() {
    for code in [
        ErrorCode::InvalidArgument,
        ErrorCode::OutOfMemory,
        ErrorCode::Limit,
        ErrorCode::Io,
        ErrorCode::Format,
        ErrorCode::Unsupported,
        ErrorCode::Version,
        ErrorCode::Cancelled,
        ErrorCode::BufferTooSmall,
        ErrorCode::Mismatch,
        ErrorCode::Internal,
        ErrorCode::Other(-99),
    ] {
        assert_eq!(ErrorCode::from_raw(code.raw()), code);
        assert!(!code.name().is_empty());
    }
    assert!(ErrorCode::InvalidArgument.name().contains("VRC_EINVAL"));
    assert_eq!(ErrorCode::Other(-99).name(), "unknown status");
}

/// Issue 9, finding 1: a raw header_bytes near 2^64 once wrapped the size
/// check (header + voxel bytes == buffer size modulo 2^64) and read past
/// the buffer; both entry points must refuse it with a clear message.
#[test]
fn raw_header_bytes_near_2_pow_64_refused() {
    let data = [0u8; 4];
    for header_bytes in [u64::MAX - 3, u64::MAX, u64::MAX - 7 + 4] {
        let opts = VolumeLoadOptions {
            raw: Some(vrc::RawLayout {
                voxel_type: vrc::FileVoxelType::U8,
                endian: vrc::Endian::Little,
                dims: [2, 2, 2],
                header_bytes,
            }),
            ..Default::default()
        };
        expect_err(Volume::load_memory(&data, &opts), ErrorCode::Limit, "raw_header_bytes");
        let dir = std::env::temp_dir().join(format!("vrc-rust-header-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("four.raw");
        std::fs::write(&path, data).unwrap();
        expect_err(Volume::load(&path, &opts), ErrorCode::Limit, "raw_header_bytes");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
