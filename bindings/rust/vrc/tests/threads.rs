//! Thread safety as the C library guarantees it: one Cache composited from
//! several threads at once, handles moved and shared across threads.

mod common;

use common::*;
use std::sync::Arc;
use vrc::{
    BuildOptions, Cache, Camera, CameraOptions, CompositeOptions, CompositeState, Image, ThreadPool, TransferFunction,
    Volume,
};

fn assert_send_sync<T: Send + Sync>() {}

/// Each TF's composite on one thread: what every other way must give.
fn one_thread_images(cache: &Cache<'_>, tfs: &[(&'static str, TransferFunction)]) -> Vec<Vec<f32>> {
    tfs.iter()
        .map(|(_, tf)| cache.composite_new(tf, &CompositeOptions::default().threads(1)).unwrap().to_vec())
        .collect()
}
fn assert_send<T: Send>() {}

#[test]
fn marker_traits() {
    assert_send_sync::<Volume<'static>>();
    assert_send_sync::<Volume<'_>>();
    assert_send_sync::<Camera>();
    assert_send_sync::<TransferFunction>();
    assert_send_sync::<Cache<'static>>();
    assert_send::<Image>();
    assert_send_sync::<ThreadPool>();
    assert_send::<CompositeState<'static>>();
    // Image is not Sync: see the compile_fail doc test on vrc::Image.
}

/// Scoped threads (std::thread::scope, Rust 1.63) composite one cache
/// with different TFs at once, each with its own image; the results equal
/// the single-threaded composites bit for bit.
#[test]
fn scoped_threads_composite_one_cache() {
    let voxels: Vec<u8> = {
        let n = 28usize;
        let mut v = vec![0u8; n * n * n];
        let mut rng = Lcg(3);
        for (i, x) in v.iter_mut().enumerate() {
            let (px, py, pz) = ((i % n) as f32, ((i / n) % n) as f32, (i / (n * n)) as f32);
            let r = ((px - 13.5).powi(2) + (py - 13.5).powi(2) + (pz - 13.5).powi(2)).sqrt();
            *x = ((1.0 - r / 14.0).max(0.0) * 200.0 + rng.next() * 40.0) as u8;
        }
        v
    };
    // A borrowed volume: the scope keeps `voxels` alive for all threads.
    let volume = Volume::borrowed(&voxels[..], [28, 28, 28], &Default::default()).unwrap();
    let camera = Camera::orbit(&volume, 20.0, 30.0, 1.2, &CameraOptions::default().size(48, 40)).unwrap();
    let cache = Cache::build(&volume, &camera, &BuildOptions::default()).unwrap();
    let tfs = tfs();
    let expected = one_thread_images(&cache, &tfs);
    let results: Vec<Vec<Vec<f32>>> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..4)
            .map(|t| {
                let (cache, tfs) = (&cache, &tfs);
                s.spawn(move || {
                    let mut out = Vec::new();
                    for round in 0..3 {
                        for (_, tf) in tfs.iter() {
                            let threads = 1 + ((t + round) % 3) as u32;
                            out.push(
                                cache
                                    .composite_new(tf, &CompositeOptions::default().threads(threads))
                                    .unwrap()
                                    .to_vec(),
                            );
                        }
                    }
                    out
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (t, per_thread) in results.iter().enumerate() {
        assert_eq!(per_thread.len(), 3 * tfs.len());
        for (k, img) in per_thread.iter().enumerate() {
            assert_bit_equal(img, &expected[k % tfs.len()], 48, &format!("thread {} composite {}", t, k));
        }
    }
}

/// 'static handles behind an Arc move into spawned threads; images are
/// made in one thread and sent back to another.
#[test]
fn arc_shared_handles_and_sent_images() {
    let volume = Arc::new(marschner_lobb_f32(20));
    let camera = Arc::new(Camera::orbit(&volume, 45.0, 10.0, 1.0, &CameraOptions::default().size(32, 32)).unwrap());
    let cache = Arc::new(Cache::build(&volume, &camera, &BuildOptions::default()).unwrap());
    let tf = Arc::new(tfs().remove(1).1);
    let expected = cache.composite_new(&tf, &CompositeOptions::default()).unwrap().to_vec();
    let handles: Vec<_> = (0..3)
        .map(|_| {
            let (cache, tf, volume, camera) = (cache.clone(), tf.clone(), volume.clone(), camera.clone());
            std::thread::spawn(move || {
                let img = cache.composite_new(&tf, &CompositeOptions::default()).unwrap();
                let mut direct = Image::new(camera.width(), camera.height()).unwrap();
                vrc::render_direct(
                    &mut direct,
                    &volume,
                    &camera,
                    &tf,
                    &BuildOptions::default(),
                    &CompositeOptions::default(),
                )
                .unwrap();
                (img, direct)
            })
        })
        .collect();
    for h in handles {
        let (img, direct) = h.join().unwrap();
        assert_bit_equal(img.data(), &expected, 32, "arc composite");
        assert_bit_equal(direct.data(), &expected, 32, "arc direct");
    }
}

/// Errors are per thread: a failure on one thread leaves another's
/// message alone.
#[test]
fn error_messages_are_per_thread() {
    let e1 = std::thread::spawn(|| Volume::from_u8(&[0u8; 4], [1, 2, 2], [1.0; 3]).unwrap_err()).join().unwrap();
    let e2 = std::thread::spawn(|| Image::new(0, 1).unwrap_err()).join().unwrap();
    assert_ne!(e1.message(), e2.message());
    assert!(e1.message().contains("dims"), "{}", e1);
    assert!(e2.message().contains("image"), "{}", e2);
}

/// A pool's threads, kept between calls, give the same bits as threads
/// started by each call: composites, a coarse pass and its refinement, a
/// composite state; two threads may use one pool at once.
#[test]
fn thread_pool_composites() {
    let volume = marschner_lobb_f32(24);
    let camera = Camera::orbit(&volume, 30.0, 20.0, 1.0, &CameraOptions::default().size(40, 36)).unwrap();
    let cache = Cache::build(&volume, &camera, &BuildOptions::default()).unwrap();
    let tfs = tfs();
    let expected = one_thread_images(&cache, &tfs);
    assert_eq!(ThreadPool::new(0).unwrap().threads() as i32, vrc::default_threads());
    assert!(ThreadPool::new(300).is_err());
    let pool = ThreadPool::new(3).unwrap();
    assert_eq!(pool.threads(), 3);
    let opts = CompositeOptions::default().pool(&pool);
    for round in 0..4 {
        for (k, (_, tf)) in tfs.iter().enumerate() {
            let img = cache.composite_new(tf, &opts).unwrap();
            assert_bit_equal(img.data(), &expected[k], 40, &format!("pool round {} tf {}", round, k));
        }
    }
    let mut img = Image::new(40, 36).unwrap();
    cache.composite_coarse(&mut img, &tfs[1].1, 4, &opts).unwrap();
    cache.composite_refine(&mut img, &tfs[1].1, 4, &opts).unwrap();
    assert_bit_equal(img.data(), &expected[1], 40, "pool coarse + refine");
    // a state made here runs its updates on another thread
    let mut state = CompositeState::new(&cache, &opts).unwrap();
    std::thread::scope(|s| {
        s.spawn(|| {
            for (k, (_, tf)) in tfs.iter().enumerate() {
                state.update(&mut img, tf).unwrap();
                assert_bit_equal(img.data(), &expected[k], 40, &format!("pool state tf {}", k));
            }
        });
    });
    drop(state);
    std::thread::scope(|s| {
        for t in 0..2 {
            let (cache, tfs, expected, pool) = (&cache, &tfs, &expected, &pool);
            s.spawn(move || {
                for i in 0..10 {
                    let k = (i + t) % tfs.len();
                    let img = cache.composite_new(&tfs[k].1, &CompositeOptions::default().pool(pool)).unwrap();
                    assert_bit_equal(img.data(), &expected[k], 40, &format!("thread {} composite {}", t, i));
                }
            });
        }
    });
}
