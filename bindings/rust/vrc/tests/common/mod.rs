//! Procedural volumes, views and transfer functions shared by the tests.
#![allow(dead_code)]

use vrc::{Camera, CameraOptions, TransferFunction, Volume, VolumeOptions};

/// A soft ball with a denser shell, on a non-cubic grid with anisotropic
/// spacing (u8).
pub fn sphere_u8() -> Volume<'static> {
    let dims = [24usize, 20, 16];
    let spacing = [1.0, 1.2, 1.5];
    let mut v = vec![0u8; dims[0] * dims[1] * dims[2]];
    for z in 0..dims[2] {
        for y in 0..dims[1] {
            for x in 0..dims[0] {
                let p = [
                    (x as f64 - (dims[0] - 1) as f64 / 2.0) * spacing[0],
                    (y as f64 - (dims[1] - 1) as f64 / 2.0) * spacing[1],
                    (z as f64 - (dims[2] - 1) as f64 / 2.0) * spacing[2],
                ];
                let r = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt() / 11.0;
                let d = if r < 1.0 { 0.6 * (1.0 - r) + if (r - 0.7).abs() < 0.1 { 0.4 } else { 0.0 } } else { 0.0 };
                v[x + dims[0] * (y + dims[1] * z)] = (d * 255.0).round().min(255.0) as u8;
            }
        }
    }
    Volume::new(&v, dims, &VolumeOptions::default().spacing(spacing)).expect("sphere volume")
}

/// Marschner-Lobb's test signal (f_M = 6, alpha = 0.25) over [-1, 1]^3,
/// as float voxels.
pub fn marschner_lobb_f32(n: usize) -> Volume<'static> {
    let (fm, alpha) = (6.0f64, 0.25f64);
    let pi = std::f64::consts::PI;
    let mut v = vec![0f32; n * n * n];
    for z in 0..n {
        for y in 0..n {
            for x in 0..n {
                let c = |i: usize| -1.0 + 2.0 * i as f64 / (n - 1) as f64;
                let (px, py, pz) = (c(x), c(y), c(z));
                let r = (px * px + py * py).sqrt();
                let rho_r = (2.0 * pi * fm * (pi * r / 2.0).cos()).cos();
                let value = (1.0 - (pi * pz / 2.0).sin() + alpha * (1.0 + rho_r)) / (2.0 * (1.0 + alpha));
                v[x + n * (y + n * z)] = value as f32;
            }
        }
    }
    Volume::from_f32(&v, [n, n, n], [1.0, 1.0, 1.0]).expect("Marschner-Lobb volume")
}

/// A torus around +z (u16) with an explicit window.
pub fn torus_u16() -> Volume<'static> {
    let dims = [20usize, 22, 12];
    let mut v = vec![0u16; dims[0] * dims[1] * dims[2]];
    for z in 0..dims[2] {
        for y in 0..dims[1] {
            for x in 0..dims[0] {
                let px = x as f64 - (dims[0] - 1) as f64 / 2.0;
                let py = y as f64 - (dims[1] - 1) as f64 / 2.0;
                let pz = z as f64 - (dims[2] - 1) as f64 / 2.0;
                let ring = ((px * px + py * py).sqrt() - 6.0).hypot(pz);
                let d = (1.0 - ring / 4.0).max(0.0);
                v[x + dims[0] * (y + dims[1] * z)] = (d * 4000.0) as u16;
            }
        }
    }
    Volume::new(&v, dims, &VolumeOptions::default().window(0.0, 4000.0)).expect("torus volume")
}

pub fn volumes() -> Vec<(&'static str, Volume<'static>)> {
    vec![("sphere_u8", sphere_u8()), ("marschner_lobb_f32", marschner_lobb_f32(24)), ("torus_u16", torus_u16())]
}

/// Small views: perspective and orthographic, non-square images.
pub fn views(volume: &Volume<'_>) -> Vec<(String, Camera)> {
    let persp = CameraOptions::default().size(40, 32);
    let ortho = CameraOptions::default().size(36, 36).orthographic(0.0);
    let mut v = Vec::new();
    for (az, el, zoom, opts, name) in [
        (0.0, 0.0, 1.0, persp, "persp"),
        (35.0, 25.0, 1.4, persp, "persp"),
        (200.0, -60.0, 0.9, ortho, "ortho"),
        (90.0, 89.0, 1.0, ortho, "ortho"),
    ] {
        let cam = Camera::orbit(volume, az, el, zoom, &opts).expect("orbit camera");
        v.push((format!("{} az {} el {} zoom {}", name, az, el, zoom), cam));
    }
    let cam =
        Camera::look_at([30.0, -20.0, 12.0], [1.0, 0.5, 0.0], [0.0, 0.0, 1.0], &CameraOptions::default().size(24, 40))
            .expect("look-at camera");
    v.push(("look_at".to_string(), cam));
    v
}

/// A deterministic pseudo-random sequence in [0, 1).
pub struct Lcg(pub u64);
impl Lcg {
    pub fn next(&mut self) -> f32 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((self.0 >> 40) as f32) / (1u64 << 24) as f32
    }
}

pub fn tfs() -> Vec<(&'static str, TransferFunction)> {
    let mut v = Vec::new();
    v.push(("ramp", TransferFunction::from_points(&[], &[[0.0, 0.0], [1.0, 0.6]], 0).unwrap()));
    v.push((
        "colour_peak",
        TransferFunction::from_points(
            &[[0.0, 0.1, 0.2, 0.9], [0.5, 0.9, 0.4, 0.1], [1.0, 1.0, 1.0, 0.8]],
            &[[0.2, 0.0], [0.35, 0.9], [0.4, 0.0], [0.7, 0.0], [0.75, 1.0]],
            0,
        )
        .unwrap(),
    ));
    let mut rng = Lcg(7);
    let table: Vec<[f32; 4]> = (0..256).map(|_| [rng.next(), rng.next(), rng.next(), rng.next() * 0.5]).collect();
    v.push(("random_256", TransferFunction::from_table(&table).unwrap()));
    let table: Vec<[f32; 4]> =
        (0..17).map(|i| [i as f32 / 16.0, 0.5, 1.0 - i as f32 / 16.0, (i as f32 / 16.0).powi(2)]).collect();
    v.push(("table_17", TransferFunction::from_table(&table).unwrap()));
    v.push(("opaque", TransferFunction::from_points(&[[0.0, 1.0, 0.8, 0.6]], &[], 64).unwrap()));
    v
}

/// Bit-for-bit comparison with a useful message.
pub fn assert_bit_equal(a: &[f32], b: &[f32], width: u32, what: &str) {
    assert_eq!(a.len(), b.len(), "{}: lengths", what);
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        if x.to_bits() != y.to_bits() {
            let px = i / 4;
            panic!(
                "{}: first difference at pixel ({}, {}) channel {}: {} vs {}",
                what,
                px % width as usize,
                px / width as usize,
                i % 4,
                x,
                y
            );
        }
    }
}

pub fn nonzero_pixels(a: &[f32]) -> usize {
    a.chunks(4).filter(|p| p[3] > 0.0).count()
}

/// The folder of real volumes (`VRC_DATA_DIR`, else ../shared/data beside
/// the checkout) holding `file`, or None after printing the skip marker
/// that `./run.sh test` counts as skipped (cargo has no skip of its own):
/// a test calls this and returns on None.
pub fn data_file(file: &str) -> Option<std::path::PathBuf> {
    let dir = std::env::var_os("VRC_DATA_DIR")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../../shared/data"));
    let path = dir.join(file);
    if path.is_file() {
        Some(path)
    } else {
        println!("vrc-test SKIPPED (no data): {} not found", path.display());
        None
    }
}
