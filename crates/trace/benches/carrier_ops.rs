//! Does `wide::f32x8` pay for the sharp carrier? The carrier's inner work per bounce is
//! `radiance += beta * albedo * light * w; beta *= albedo`; this compares the fixed-size array
//! loops of `Sharp<8>` (left to the auto-vectoriser) with the same work written in f32x8.

use criterion::{Criterion, criterion_group, criterion_main};
use sharp_trace::carrier::Sharp;
use std::hint::black_box;
use wide::f32x8;

fn bounce_arrays(n: usize, albedo: &[Sharp<8>], light: Sharp<8>) -> Sharp<8> {
    let mut radiance = Sharp([0.0; 8]);
    let mut beta = Sharp([1.0; 8]);
    for i in 0..n {
        let a = albedo[i % albedo.len()];
        // Paths are at most a few bounces long: restart so beta never becomes denormal.
        if i % 6 == 0 {
            beta = Sharp([1.0; 8]);
        }
        radiance = radiance + beta * a * light * 0.7;
        beta = beta * a;
    }
    radiance
}

fn bounce_wide(n: usize, albedo: &[f32x8], light: f32x8) -> f32x8 {
    let mut radiance = f32x8::ZERO;
    let mut beta = f32x8::ONE;
    for i in 0..n {
        let a = albedo[i % albedo.len()];
        if i % 6 == 0 {
            beta = f32x8::ONE;
        }
        radiance += beta * a * light * f32x8::splat(0.7);
        beta *= a;
    }
    radiance
}

fn carrier_ops(c: &mut Criterion) {
    let albedo: Vec<Sharp<8>> = (0..64)
        .map(|k| {
            Sharp(std::array::from_fn(|j| {
                0.5 + 0.004 * (k * 8 + j) as f32 % 0.4
            }))
        })
        .collect();
    let albedo_w: Vec<f32x8> = albedo.iter().map(|s| f32x8::from(s.0)).collect();
    let light = Sharp([1.0; 8]);
    c.bench_function("sharp8 arrays, 1000 bounces", |b| {
        b.iter(|| bounce_arrays(black_box(1000), black_box(&albedo), light))
    });
    c.bench_function("sharp8 wide::f32x8, 1000 bounces", |b| {
        b.iter(|| bounce_wide(black_box(1000), black_box(&albedo_w), f32x8::ONE))
    });
}

criterion_group!(benches, carrier_ops);
criterion_main!(benches);
