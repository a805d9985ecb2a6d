//! The accessors and the smaller calls, checked against the conventions.

mod common;

use common::*;
use vrc::{
    BuildOptions, Cache, CacheLoadOptions, Encoding, Camera, CameraOptions, CompositeOptions, ErrorCode, Image, Phantom, Projection,
    Shading, Storage, TfDomain, TfFormat, TfLoadOptions, TransferFunction, Volume, VolumeOptions, VoxelType,
};

#[test]
fn version() {
    let (a, b, c) = vrc::version();
    assert_eq!(vrc::version_string(), format!("{}.{}.{}", a, b, c));
    assert_eq!((a, b, c), (vrc::sys::VRC_VERSION_MAJOR, vrc::sys::VRC_VERSION_MINOR, vrc::sys::VRC_VERSION_PATCH));
}

#[test]
fn volume_accessors() {
    let voxels: Vec<u16> = (0..3 * 4 * 5).map(|i| (i * 100) as u16).collect();
    let v = Volume::new(&voxels, [3, 4, 5], &VolumeOptions::default().spacing([0.5, 1.0, 2.0]).window(0.0, 1000.0))
        .unwrap();
    assert_eq!(v.dims(), [3, 4, 5]);
    assert_eq!(v.spacing(), [0.5, 1.0, 2.0]);
    assert_eq!(v.window(), [0.0, 1000.0]);
    assert_eq!(v.voxel_type(), VoxelType::U16);
    assert_eq!(v.voxels::<u16>().unwrap(), &voxels[..]);
    assert!(v.voxels::<u8>().is_none());
    // Copied: the volume keeps its own voxels.
    assert_ne!(v.voxels::<u16>().unwrap().as_ptr(), voxels.as_ptr());
    // Voxel (0,0,0) is at (-(X-1)/2*sx, ...) = (-0.5, -1.5, -4): value 0.
    assert_eq!(v.sample([-0.5, -1.5, -4.0]), 0.0);
    // Voxel (1,0,0): value 100 -> density 0.1.
    assert!((v.sample([0.0, -1.5, -4.0]) - 0.1).abs() < 1e-6);
    // Halfway between voxel (0,0,0) and (1,0,0).
    assert!((v.sample([-0.25, -1.5, -4.0]) - 0.05).abs() < 1e-6);

    // Borrowed: the same memory.
    let b = Volume::borrowed(&voxels[..], [3, 4, 5], &VolumeOptions::default()).unwrap();
    assert_eq!(b.voxels::<u16>().unwrap().as_ptr(), voxels.as_ptr());
    assert_eq!(b.window(), [0.0, 65535.0]);

    let f = Volume::from_f32(&[2.0, 4.0, 6.0, 8.0, 2.0, 2.0, 2.0, 2.0], [2, 2, 2], [1.0; 3]).unwrap();
    assert_eq!(f.window(), [2.0, 8.0]);
    assert!(format!("{:?}", f).contains("F32"));
}

#[test]
fn phantoms() {
    let p = Volume::phantom(Phantom::MarschnerLobb, 16, VoxelType::U8).unwrap();
    assert_eq!(p.dims(), [16, 16, 16]);
    assert_eq!(p.voxel_type(), VoxelType::U8);
    let q = Volume::phantom(Phantom::MarschnerLobb, 16, VoxelType::U8).unwrap();
    assert_eq!(p.voxels::<u8>(), q.voxels::<u8>());
    for ph in [Phantom::SheppLogan, Phantom::Tissue] {
        let v = Volume::phantom(ph, 12, VoxelType::F32).unwrap();
        assert_eq!(v.voxel_type(), VoxelType::F32);
    }
    assert_eq!(
        Volume::phantom(Phantom::SheppLogan, 1, VoxelType::U8).unwrap_err().code(),
        vrc::ErrorCode::InvalidArgument
    );
}

#[test]
fn camera_accessors() {
    let volume = sphere_u8();
    let cam = Camera::orbit(&volume, 0.0, 0.0, 1.0, &CameraOptions::default().size(64, 48)).unwrap();
    assert_eq!((cam.width(), cam.height(), cam.projection()), (64, 48, Projection::Perspective));
    let (eye, fwd) = cam.eye();
    // Azimuth 0, elevation 0: the eye on -y looking along +y.
    assert!(eye[1] < 0.0 && eye[0].abs() < 1e-9 && eye[2].abs() < 1e-9, "{:?}", eye);
    assert!((fwd[1] - 1.0).abs() < 1e-12, "{:?}", fwd);
    let (o, d) = cam.ray(32.0, 24.0);
    assert_eq!(o, eye);
    assert!((d[1] - 1.0).abs() < 1e-12);
    let m = cam.view_matrix();
    assert!((m[15] - 1.0).abs() < 1e-12);
    let p = cam.projection_matrix(0.1, 100.0);
    assert!((p[11] + 1.0).abs() < 1e-12, "perspective w row: {:?}", p);
    let ortho =
        Camera::look_at([0.0, -10.0, 0.0], [0.0; 3], [0.0, 0.0, 1.0], &CameraOptions::default().orthographic(4.0))
            .unwrap();
    assert_eq!(ortho.projection(), Projection::Orthographic);
    let (o1, d1) = ortho.ray(0.0, 0.0);
    let (o2, d2) = ortho.ray(512.0, 512.0);
    assert_eq!(d1, d2);
    assert!((o1[2] - 2.0).abs() < 1e-9 && (o2[2] + 2.0).abs() < 1e-9, "{:?} {:?}", o1, o2);
}

#[test]
fn tf_accessors() {
    let tf = TransferFunction::from_points(&[[0.0, 1.0, 0.0, 0.0], [1.0, 0.0, 0.0, 1.0]], &[[0.0, 0.0], [1.0, 0.5]], 5)
        .unwrap();
    assert_eq!(tf.entries(), 5);
    let t = tf.table();
    assert_eq!(t.len(), 5);
    assert_eq!(t[0], [1.0, 0.0, 0.0, 0.0]);
    assert_eq!(t[4], [0.0, 0.0, 1.0, 0.5]);
    assert_eq!(t[2], [0.5, 0.0, 0.5, 0.25]);
    let l = tf.lookup(4, 2.0).unwrap();
    assert!((l[3] - 0.75).abs() < 1e-6, "1 - (1 - 0.5)^2: {:?}", l);
    let table = [[0.0, 0.0, 0.0, 0.0], [1.0, 1.0, 1.0, 1.0]];
    assert_eq!(TransferFunction::from_table(&table).unwrap().table(), &table[..]);
}

#[test]
fn tf_presets_and_text() {
    let names = TransferFunction::preset_names();
    assert!(names.contains(&"grayscale"), "{:?}", names);
    for n in &names {
        assert_eq!(TransferFunction::preset(n).unwrap().entries(), 256, "{}", n);
    }
    let text = unsafe { std::ffi::CStr::from_ptr(vrc::sys::vrc_tf_preset_text(0)) }.to_str().unwrap().to_string();
    let parsed = TransferFunction::parse(&text, TfFormat::Text, &TfLoadOptions::default()).unwrap();
    assert_eq!(parsed.table(), TransferFunction::preset(names[0]).unwrap().table());
}

#[test]
fn tf_domains_and_names() {
    // a Slicer .vp is in voxel values; a preset is relative until placed
    let vp = "1 1 0.9 0.1 0.2 10\n4 -1000 0 700 1\n0\n8 -1000 0 0 0 700 1 1 1\n";
    let tf = TransferFunction::parse(vp, TfFormat::Auto, &TfLoadOptions::default()).unwrap();
    assert_eq!(tf.domain(), TfDomain::Voxel([-1000.0, 700.0]));
    let bone = TransferFunction::preset("bone").unwrap();
    assert_eq!(bone.domain(), TfDomain::Relative);
    let placed = bone.with_domain(TfDomain::Voxel([-1024.0, 3071.0])).unwrap();
    assert_eq!(placed.domain(), TfDomain::Voxel([-1024.0, 3071.0]));
    assert_eq!(placed.table(), bone.table());
    assert_eq!(placed.with_domain(TfDomain::Relative).unwrap().domain(), TfDomain::Relative);
    let e = bone.with_domain(TfDomain::Voxel([5.0, 5.0])).unwrap_err();
    assert_eq!(e.code(), ErrorCode::InvalidArgument);
    // a preset by name from Slicer's presets.xml; a missing name lists the names
    let xml = "<MRML><VolumeProperty name=\"A\" scalarOpacity=\"2 0 1\"/>\
               <VolumeProperty name=\"B\" scalarOpacity=\"4 100 0 200 1\"/></MRML>";
    let opts = TfLoadOptions { preset: Some("B".into()), ..TfLoadOptions::default() };
    let b = TransferFunction::parse(xml, TfFormat::SlicerPresets, &opts).unwrap();
    assert_eq!(b.domain(), TfDomain::Voxel([100.0, 200.0]));
    let opts = TfLoadOptions { preset: Some("C".into()), ..TfLoadOptions::default() };
    let e = TransferFunction::parse(xml, TfFormat::Auto, &opts).unwrap_err();
    assert_eq!(e.code(), ErrorCode::InvalidArgument);
    assert!(e.message().contains("\"A\", \"B\""), "{}", e.message());
}

#[test]
fn image_calls() {
    let mut img = Image::new(3, 2).unwrap();
    assert_eq!(img.data(), &[0.0; 24][..]);
    img.clear(Some([0.5, 0.25, 0.0, 0.5]));
    assert_eq!(img.pixel(2, 1), [0.5, 0.25, 0.0, 0.5]);
    img.data_mut()[0] = 1.0;
    assert_eq!(img.to_vec()[0], 1.0);
    let c = img.clone();
    assert_eq!(c.to_vec(), img.to_vec());
    // Un-premultiplied without a background: (0.5, 0.25, 0) / 0.5.
    let rgba = img.to_rgba8(None).unwrap();
    assert_eq!(&rgba[4..8], &[255, 128, 0, 128]);
    // Over black: premultiplied colour, opaque.
    let rgba = img.to_rgba8(Some([0.0, 0.0, 0.0])).unwrap();
    assert_eq!(&rgba[4..8], &[128, 64, 0, 255]);
    img.clear(None);
    assert_eq!(img.pixel(0, 0), [0.0; 4]);
}

/// A thread count of 0 stands for the CPUs this thread may run on: at
/// least what the standard library counts (which also weighs a cgroup's
/// quota), at most 256.
#[test]
fn default_threads_counts_the_allowed_cpus() {
    let n = vrc::default_threads();
    assert!((1..=256).contains(&n), "{}", n);
    if let Ok(std_n) = std::thread::available_parallelism() {
        assert!(n as usize >= std_n.get().min(256), "{} < {}", n, std_n);
    }
}

/// VRC_SCALAR (read at each composite) forces the scalar step, and
/// VRC_NO_AVX2 the loops' SSE2 build on an AVX2 CPU: the same bits as the
/// default loop, and composite_path says which runs.
#[test]
fn scalar_path_same_pixels() {
    let volume = sphere_u8();
    let (_, camera) = views(&volume).swap_remove(1);
    std::env::remove_var("VRC_SCALAR");
    std::env::remove_var("VRC_NO_AVX2");
    let path = vrc::composite_path();
    assert!(path == "avx2" || path == "sse2" || path == "scalar", "{}", path);
    if cfg!(target_arch = "x86_64") {
        assert!(path == "avx2" || path == "sse2", "{}", path);
    }
    for encoding in [Encoding::Plain, Encoding::Packed] {
        let cache = Cache::build(&volume, &camera, &BuildOptions::default().encoding(encoding)).unwrap();
        for (name, tf) in tfs() {
            std::env::remove_var("VRC_SCALAR");
            let simd = cache.composite_new(&tf, &CompositeOptions::default()).unwrap();
            std::env::set_var("VRC_NO_AVX2", "1");
            assert_eq!(vrc::composite_path(), if path == "avx2" { "sse2" } else { path });
            let sse2 = cache.composite_new(&tf, &CompositeOptions::default()).unwrap();
            assert_bit_equal(simd.data(), sse2.data(), simd.width(), name);
            std::env::remove_var("VRC_NO_AVX2");
            std::env::set_var("VRC_SCALAR", "1");
            assert_eq!(vrc::composite_path(), "scalar");
            let scalar = cache.composite_new(&tf, &CompositeOptions::default()).unwrap();
            assert_bit_equal(simd.data(), scalar.data(), simd.width(), name);
        }
    }
    std::env::remove_var("VRC_SCALAR");
}

#[test]
fn png_written_through_the_library() {
    let volume = sphere_u8();
    let (_, camera) = views(&volume).swap_remove(1);
    let cache = Cache::build(&volume, &camera, &BuildOptions::default()).unwrap();
    let img = cache.composite_new(&tfs()[1].1, &CompositeOptions::default()).unwrap();
    let dir = std::env::temp_dir().join(format!("vrc-rust-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("sphere.png");
    match img.write_png(&path, Some([0.0, 0.0, 0.0])) {
        Ok(()) => {
            let bytes = std::fs::read(&path).unwrap();
            assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        }
        Err(e) => assert_eq!(e.code(), vrc::ErrorCode::Unsupported, "{}", e),
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// In memory, the default preset gives the file writer's bytes (one
/// encoder); the fast preset is another valid PNG; bad levels are refused.
#[test]
fn png_encoded_in_memory() {
    let volume = sphere_u8();
    let (_, camera) = views(&volume).swap_remove(1);
    let cache = Cache::build(&volume, &camera, &BuildOptions::default()).unwrap();
    let img = cache.composite_new(&tfs()[1].1, &CompositeOptions::default()).unwrap();
    let bg = Some([0.0, 0.0, 0.0]);
    let mem = match img.encode_png(bg, vrc::PngPreset::Default, 0) {
        Ok(m) => m,
        Err(e) => return assert_eq!(e.code(), vrc::ErrorCode::Unsupported, "{}", e),
    };
    let dir = std::env::temp_dir().join(format!("vrc-rust-encode-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("sphere.png");
    img.write_png(&path, bg).unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), mem);
    std::fs::remove_dir_all(&dir).unwrap();
    let fast = img.encode_png(bg, vrc::PngPreset::Fast, 0).unwrap();
    assert_eq!(&fast[..8], b"\x89PNG\r\n\x1a\n");
    assert_ne!(fast, mem);
    let e = img.encode_png(bg, vrc::PngPreset::Small, 10).unwrap_err();
    assert_eq!(e.code(), vrc::ErrorCode::InvalidArgument);
}

#[test]
fn stats_and_stream_bytes() {
    let volume = sphere_u8();
    let (_, camera) = views(&volume).swap_remove(0);
    let cache = Cache::build(&volume, &camera, &BuildOptions::default().step(0.5)).unwrap();
    let s = cache.stats().unwrap();
    assert_eq!((s.width, s.height), (40, 32));
    assert_eq!(s.rays, 40 * 32);
    assert_eq!(s.storage, Storage::Preshade);
    assert_eq!(s.step, 0.5);
    assert!(s.samples > 0 && s.runs > 0 && s.runs <= s.samples && s.bytes > 0);
    assert_eq!(s.density_bits, 8);
    let tf = TransferFunction::from_points(&[], &[[0.0, 0.0], [1.0, 0.1]], 0).unwrap();
    let read = cache.count_samples(&tf, &CompositeOptions::default()).unwrap();
    assert!(read > 0 && read <= s.samples);
    let opaque = TransferFunction::from_points(&[], &[], 0).unwrap();
    assert!(cache.count_samples(&opaque, &CompositeOptions::default()).unwrap() < read, "early termination reads less");
    let bytes = cache.count_bytes(&tf, &CompositeOptions::default()).unwrap();
    // offsets of every ray, plus at least a density per sample visited
    assert!(bytes >= 16 * s.rays as u64 + read, "{} bytes for {} samples", bytes, read);
    assert!(cache.count_bytes(&opaque, &CompositeOptions::default()).unwrap() < bytes);
    let (per_sample, per_ray) = cache.stream_bytes();
    assert!(per_sample >= 1.0 && per_ray > 0.0);
}

#[test]
fn cache_save_and_load() {
    let volume = marschner_lobb_f32(20);
    let (_, camera) = views(&volume).swap_remove(2);
    let cache = Cache::build(&volume, &camera, &BuildOptions::default()).unwrap();
    let tf = &tfs()[2].1;
    let expected = cache.composite_new(tf, &CompositeOptions::default()).unwrap();
    let path = std::env::temp_dir().join(format!("vrc-rust-cache-{}.vrcc", std::process::id()));
    cache.save(&path).unwrap();
    for opts in [CacheLoadOptions::default(), CacheLoadOptions { no_mmap: true, ..Default::default() }] {
        let loaded = Cache::load(&path, &opts).unwrap();
        let img = loaded.composite_new(tf, &CompositeOptions::default()).unwrap();
        assert_bit_equal(img.data(), expected.data(), expected.width(), "loaded cache");
    }
    let bytes = std::fs::read(&path).unwrap();
    let from_memory = Cache::load_memory(&bytes, &CacheLoadOptions::default()).unwrap();
    assert_eq!(from_memory.stats().unwrap().samples, cache.stats().unwrap().samples);
    // A flipped byte in the payload is caught.
    let mut bad = bytes.clone();
    let i = bad.len() / 2;
    bad[i] ^= 0x40;
    assert_eq!(Cache::load_memory(&bad, &CacheLoadOptions::default()).unwrap_err().code(), vrc::ErrorCode::Format);
    std::fs::remove_file(&path).unwrap();
}

/// A format 1 file kept no window: its stats say [0, 0] (unknown), and a TF
/// in voxel values is refused on it.
#[test]
fn format1_cache_has_no_window() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../tests/data/cache-v1.vrcc");
    let cache = Cache::load(&path, &CacheLoadOptions::default()).unwrap();
    assert_eq!(cache.stats().unwrap().window, [0.0, 0.0]);
    let tf = TransferFunction::from_points(&[], &[], 0).unwrap().with_domain(TfDomain::Voxel([0.0, 255.0])).unwrap();
    let e = cache.composite_new(&tf, &CompositeOptions::default()).unwrap_err();
    assert_eq!(e.code(), ErrorCode::Mismatch, "{}", e);
}

#[test]
fn shading_default_is_the_documented_one() {
    let s = Shading::default();
    assert_eq!((s.light_direction, s.ambient, s.diffuse, s.specular, s.shininess), ([0.0; 3], 0.25, 0.75, 0.35, 24.0));
}

#[test]
fn volume_from_raw_memory() {
    let voxels: Vec<u8> = (0..4 * 3 * 2).map(|i| i as u8 * 10).collect();
    let mut file = vec![0xAAu8; 16];
    file.extend_from_slice(&voxels);
    let opts = vrc::VolumeLoadOptions {
        format: Some(vrc::VolumeFormat::Raw),
        raw: Some(vrc::RawLayout {
            voxel_type: vrc::FileVoxelType::U8,
            endian: vrc::Endian::Little,
            dims: [4, 3, 2],
            header_bytes: 16,
        }),
        ..Default::default()
    };
    let v = Volume::load_memory(&file, &opts).unwrap();
    assert_eq!(v.dims(), [4, 3, 2]);
    assert_eq!(v.voxels::<u8>().unwrap(), &voxels[..]);
}

#[test]
fn read_ray_matches_the_stats() {
    let volume = sphere_u8();
    let (_, camera) = views(&volume).swap_remove(0);
    for storage in [Storage::Preshade, Storage::DensityOnly] {
        let cache = Cache::build(&volume, &camera, &BuildOptions::default().storage(storage)).unwrap();
        let s = cache.stats().unwrap();
        let mut total = 0u64;
        for y in 0..cache.height() {
            for x in 0..cache.width() {
                let r = cache.read_ray(x, y).unwrap();
                assert_eq!(r.density.len(), r.index.len());
                assert_eq!(r.record.len(), r.index.len() * r.record_bytes);
                assert!(r.index.windows(2).all(|w| w[0] < w[1]), "front to back");
                assert!(r.density.iter().all(|&d| d > 0), "air is not stored");
                total += r.index.len() as u64;
            }
        }
        assert_eq!(total, s.samples, "{:?}", storage);
        assert_eq!(cache.record_bytes(), if storage == Storage::DensityOnly { 0 } else { 2 });
        assert_eq!(cache.read_ray(cache.width(), 0).unwrap_err().code(), vrc::ErrorCode::InvalidArgument);
    }
}

/// Orientation: a geometry set and read back, the volume's centre, and a
/// named view that looks at the front of a RAS volume from +y.
#[test]
fn geometry_and_named_views() {
    let voxels: Vec<u8> = (0..4 * 3 * 2).map(|i| i as u8 * 10).collect();
    let mut v = Volume::new(&voxels, [4, 3, 2], &vrc::VolumeOptions::default()).unwrap();
    let g0 = v.geometry();
    assert_eq!(g0.space, vrc::Space::Unknown);
    assert_eq!(g0.directions, [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
    assert_eq!(g0.origin, [-1.5, -1.0, -0.5]);
    let g = vrc::Geometry {
        space: vrc::Space::Ras,
        directions: [[0.0, 2.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 0.5]],
        origin: [10.0, 20.0, 30.0],
    };
    v.set_geometry(&g).unwrap();
    assert_eq!(v.geometry(), g);
    assert_eq!(v.spacing(), [2.0, 1.0, 0.5]);
    let c = v.center();
    assert!((c[0] - 9.0).abs() < 1e-12 && (c[1] - 23.0).abs() < 1e-12 && (c[2] - 30.25).abs() < 1e-12);
    let singular = vrc::Geometry { directions: [[1.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 0.0, 1.0]], ..g };
    assert!(v.set_geometry(&singular).is_err());
    let cam = vrc::Camera::view(&v, vrc::View::Anterior, 1.0, &vrc::CameraOptions::default()).unwrap();
    // a lazily shaded cache holds the volume (no borrow): placing it is refused until the cache goes
    let lazy = Cache::build(&v, &cam, &BuildOptions::default().lazy_shading(true)).unwrap();
    let e = v.set_geometry(&g).unwrap_err();
    assert!(e.code() == ErrorCode::InvalidArgument && e.message().contains("lazily shaded"), "{}", e);
    assert!(v.set_model_matrix(None).is_err());
    drop(lazy);
    v.set_geometry(&g).unwrap();
    let (eye, forward) = cam.eye();
    assert!(eye[1] > c[1] && forward[1] < -0.999, "anterior looks from +y: {:?} {:?}", eye, forward);
    let p = v.percentiles(&[0.0, 0.5, 1.0]).unwrap();
    assert_eq!(p, vec![0.0, 110.0, 230.0]);
    assert_eq!(vrc::volume_load_warning(), "");
}

/// A zlib stream of stored (uncompressed) deflate blocks, so the test needs
/// no compressor.
fn zlib_stored(data: &[u8]) -> Vec<u8> {
    let mut out = vec![0x78, 0x01];
    let chunks: Vec<&[u8]> = data.chunks(65535).collect();
    for (i, c) in chunks.iter().enumerate() {
        out.push(if i + 1 == chunks.len() { 1 } else { 0 });
        let n = c.len() as u16;
        out.extend_from_slice(&n.to_le_bytes());
        out.extend_from_slice(&(!n).to_le_bytes());
        out.extend_from_slice(c);
    }
    let (mut a, mut b) = (1u32, 0u32);
    for &x in data {
        a = (a + x as u32) % 65521;
        b = (b + a) % 65521;
    }
    out.extend_from_slice(&((b << 16) | a).to_be_bytes());
    out
}

/// A MetaImage whose CompressedDataSize is stale loads, with a warning; the
/// window can come from the percentiles.
#[test]
fn stale_compressed_size_warns_and_auto_window() {
    let voxels: Vec<u8> = (0..5 * 4 * 3).map(|i| (i * 4) as u8).collect();
    let mut file = b"ObjectType = Image\nNDims = 3\nDimSize = 5 4 3\nElementType = MET_UCHAR\n\
CompressedData = True\nCompressedDataSize = 7\nElementDataFile = LOCAL\n"
        .to_vec();
    let z = zlib_stored(&voxels);
    file.extend_from_slice(&z);
    let opts = vrc::VolumeLoadOptions { auto_window: true, ..Default::default() };
    match Volume::load_memory(&file, &opts) {
        Ok(v) => {
            assert!(vrc::volume_load_warning().contains("CompressedDataSize"), "{}", vrc::volume_load_warning());
            assert_eq!(v.voxels::<u8>().unwrap(), &voxels[..]);
            assert_eq!(v.geometry().space, vrc::Space::Lps);
            // 60 voxels 0, 4, ..., 236: the 1st percentile is 0, the 99th 236
            assert_eq!(v.window(), [0.0, 236.0]);
        }
        // a build without zlib says so
        Err(e) => assert!(e.to_string().contains("zlib"), "{}", e),
    }
}
