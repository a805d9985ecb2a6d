//! The composite state and the progressive composites: updates after
//! narrow TF edits equal full composites bit for bit and recomposite fewer
//! rays; coarse + refine equals a full composite; the grid-only coarse pass
//! is the full composite at the grid rays; a coarse view fills each k x k
//! block from one ray.

mod common;

use common::*;
use vrc::{
    BuildOptions, Cache, CameraOptions, CompositeOptions, CompositeState, Encoding, ErrorCode, Image, Rect,
    TransferFunction,
};

fn table(rng: &mut Lcg) -> Vec<[f32; 4]> {
    (0..256)
        .map(|q| {
            let a = if q < 60 || (120..140).contains(&q) { 0.0 } else { 0.8 * rng.next() };
            [rng.next(), q as f32 / 255.0, rng.next(), a]
        })
        .collect()
}

#[test]
fn state_updates_equal_full_composites() {
    let vol = sphere_u8();
    let cam = vrc::Camera::orbit(&vol, 35.0, 25.0, 1.2, &CameraOptions::default().size(40, 32)).unwrap();
    for enc in [Encoding::Plain, Encoding::Packed] {
        let cache = Cache::build(&vol, &cam, &BuildOptions::default().encoding(enc).air_threshold(0.05)).unwrap();
        let opts = CompositeOptions::default();
        let mut state = CompositeState::new(&cache, &opts).unwrap();
        let mut img = Image::new(40, 32).unwrap();
        let mut rng = Lcg(11);
        let mut t = table(&mut rng);
        let tf = TransferFunction::from_table(&t).unwrap();
        assert_eq!(state.update(&mut img, &tf).unwrap(), 40 * 32);
        let mut fewer = 0;
        for _ in 0..15 {
            let a = (rng.next() * 250.0) as usize;
            for e in t.iter_mut().skip(a).take(6) {
                e[3] = 0.8 * rng.next();
            }
            let tf = TransferFunction::from_table(&t).unwrap();
            let changed = state.update(&mut img, &tf).unwrap();
            if changed < 40 * 32 {
                fewer += 1;
            }
            let full = cache.composite_new(&tf, &opts).unwrap();
            assert_bit_equal(img.data(), full.data(), 40, "state update");
        }
        assert!(fewer > 0);
        state.reset();
        assert_eq!(state.update(&mut img, &tf).unwrap(), 40 * 32);
    }
}

/// The sphere's 40 x 32 view, air below 0.05.
fn sphere_cache_40x32() -> Cache<'static> {
    let vol = sphere_u8();
    let cam = vrc::Camera::orbit(&vol, 35.0, 25.0, 1.2, &CameraOptions::default().size(40, 32)).unwrap();
    Cache::build(&vol, &cam, &BuildOptions::default().air_threshold(0.05)).unwrap()
}

/// A drag's coarse passes through a state equal the coarse pass, edits
/// after the first composite fewer rays, and the release (a full update)
/// equals the full composite.
#[test]
fn state_coarse_drag() {
    let cache = sphere_cache_40x32();
    let opts = CompositeOptions::default();
    let mut state = CompositeState::new(&cache, &opts).unwrap();
    let (mut img, mut coarse) = (Image::new(40, 32).unwrap(), Image::new(40, 32).unwrap());
    let mut rng = Lcg(5);
    let mut t = table(&mut rng);
    let grid = 10 * 8;
    assert_eq!(state.update_coarse(&mut img, &TransferFunction::from_table(&t).unwrap(), 4).unwrap(), grid);
    let mut fewer = 0;
    let mut tf = TransferFunction::from_table(&t).unwrap();
    for _ in 0..12 {
        for e in t.iter_mut().skip(90).take(7) {
            e[3] = 0.8 * rng.next();
        }
        tf = TransferFunction::from_table(&t).unwrap();
        if state.update_coarse(&mut img, &tf, 4).unwrap() < grid {
            fewer += 1;
        }
        cache.composite_coarse(&mut coarse, &tf, 4, &opts).unwrap();
        assert_bit_equal(img.data(), coarse.data(), 40, "state coarse pass");
    }
    assert!(fewer > 0);
    assert_eq!(state.update(&mut img, &tf).unwrap(), 40 * 32);
    assert_bit_equal(img.data(), cache.composite_new(&tf, &opts).unwrap().data(), 40, "release");
    assert_eq!(state.update_coarse(&mut img, &tf, 1).unwrap_err().code(), ErrorCode::InvalidArgument);
}

#[test]
fn coarse_refine_and_coarse_view() {
    let vol = sphere_u8();
    let cam = vrc::Camera::orbit(&vol, 35.0, 25.0, 1.2, &CameraOptions::default().size(40, 32)).unwrap();
    let cache = Cache::build(&vol, &cam, &BuildOptions::default()).unwrap();
    let tf = TransferFunction::from_table(&table(&mut Lcg(5))).unwrap();
    let opts = CompositeOptions::default();
    let full = cache.composite_new(&tf, &opts).unwrap();
    let mut img = Image::new(40, 32).unwrap();
    cache.composite_coarse(&mut img, &tf, 4, &opts).unwrap();
    assert_eq!(img.data()[..4], full.data()[..4]);
    cache.composite_refine(&mut img, &tf, 4, &opts).unwrap();
    assert_bit_equal(img.data(), full.data(), 40, "coarse + refine");
    assert!(cache.composite_coarse(&mut img, &tf, 1, &opts).is_err());

    let coarse = Cache::build_coarse(&vol, &cam, 4, &BuildOptions::default()).unwrap();
    assert_eq!((coarse.width(), coarse.height()), (10, 8));
    let small = coarse.composite_new(&tf, &opts).unwrap();
    coarse.composite_coarse_view(&mut img, &tf, 4, &opts).unwrap();
    for y in 0..32usize {
        for x in 0..40usize {
            let (a, b) = (4 * (y * 40 + x), 4 * ((y / 4) * 10 + x / 4));
            assert_eq!(img.data()[a..a + 4], small.data()[b..b + 4]);
        }
    }
}

#[test]
fn coarse_grid_equals_full_composite_at_the_grid_rays() {
    let vol = sphere_u8();
    let cam = vrc::Camera::orbit(&vol, 35.0, 25.0, 1.2, &CameraOptions::default().size(40, 32)).unwrap();
    let tf = TransferFunction::from_table(&table(&mut Lcg(9))).unwrap();
    for enc in [Encoding::Plain, Encoding::Packed] {
        let cache = Cache::build(&vol, &cam, &BuildOptions::default().encoding(enc)).unwrap();
        for threads in [1u32, 2] {
            let whole = CompositeOptions::default().threads(threads);
            let full = cache.composite_new(&tf, &whole).unwrap();
            let sub = Rect { x: 3, y: 5, width: 29, height: 22 };
            for (opts, (x0, y0, w, h)) in [(whole, (0, 0, 40, 32)), (whole.rect(sub), (3, 5, 29, 22))] {
                for k in [2u32, 3, 4, 16] {
                    let (gw, gh) = ((w + k - 1) / k, (h + k - 1) / k);
                    let mut grid = Image::new(gw, gh).unwrap();
                    cache.composite_coarse_grid(&mut grid, &tf, k, &opts).unwrap();
                    // the full composite's pixels at the grid rays
                    let mut want = Vec::with_capacity(4 * (gw * gh) as usize);
                    for j in 0..gh {
                        for i in 0..gw {
                            let b = 4 * ((y0 + j * k) * 40 + x0 + i * k) as usize;
                            want.extend_from_slice(&full.data()[b..b + 4]);
                        }
                    }
                    let what = format!("coarse grid k {} rect {:?} threads {}", k, (x0, y0, w, h), threads);
                    assert_bit_equal(grid.data(), &want, gw, &what);
                    let mut wrong = Image::new(gw + 1, gh).unwrap();
                    let e = cache.composite_coarse_grid(&mut wrong, &tf, k, &opts).unwrap_err();
                    assert_eq!(e.code(), ErrorCode::Mismatch);
                }
            }
        }
        let mut grid = Image::new(10, 8).unwrap();
        for k in [0u32, 1, 17, u32::MAX] {
            let e = cache.composite_coarse_grid(&mut grid, &tf, k, &CompositeOptions::default()).unwrap_err();
            assert_eq!(e.code(), ErrorCode::InvalidArgument, "k = {}", k);
        }
    }
}

/// An update into an image whose pixels changed since the state last wrote
/// it (written by other calls, or a new image at the freed one's address)
/// composites every ray, so it still equals the full composite.
#[test]
fn state_update_after_the_image_changed() {
    let cache = sphere_cache_40x32();
    let opts = CompositeOptions::default();
    let mut state = CompositeState::new(&cache, &opts).unwrap();
    let mut rng = Lcg(7);
    let mut t = table(&mut rng);
    let mut next_tf = |t: &mut Vec<[f32; 4]>| {
        for e in t.iter_mut().skip(200).take(4) {
            e[3] = 0.8 * rng.next();
        }
        TransferFunction::from_table(t).unwrap()
    };
    let check = |img: &Image, tf: &TransferFunction, what: &str| {
        assert_bit_equal(img.data(), cache.composite_new(tf, &opts).unwrap().data(), 40, what);
    };
    let mut img = Image::new(40, 32).unwrap();
    assert_eq!(format!("{:?}", state), "CompositeState { holds_an_image: false }");
    state.update(&mut img, &TransferFunction::from_table(&t).unwrap()).unwrap();
    assert_eq!(format!("{:?}", state), "CompositeState { holds_an_image: true }");
    img.data_mut()[0..4].copy_from_slice(&[1.0; 4]);
    let tf = next_tf(&mut t);
    assert_eq!(state.update(&mut img, &tf).unwrap(), 40 * 32, "after data_mut");
    check(&img, &tf, "update after data_mut");
    img.clear(Some([0.5; 4]));
    let tf = next_tf(&mut t);
    assert_eq!(state.update(&mut img, &tf).unwrap(), 40 * 32, "after clear");
    check(&img, &tf, "update after clear");
    cache.composite(&mut img, &next_tf(&mut t), &opts).unwrap();
    let tf = next_tf(&mut t);
    assert_eq!(state.update(&mut img, &tf).unwrap(), 40 * 32, "after a composite");
    check(&img, &tf, "update after a composite");
    // the allocator may hand the next image the freed one's memory
    drop(img);
    let mut fresh = Image::new(40, 32).unwrap();
    let tf = next_tf(&mut t);
    assert_eq!(state.update(&mut fresh, &tf).unwrap(), 40 * 32, "a new image");
    check(&fresh, &tf, "update of a new image");
}
