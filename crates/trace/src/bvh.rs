//! A bounding volume hierarchy over triangles, built with the surface area heuristic (binned,
//! 12 bins per axis) and traversed front to back with an explicit stack.

use crate::math::{Ray, Vec3};
use crate::mesh::{TriHit, Triangle};

const BINS: usize = 12;
const MAX_LEAF: usize = 4;
/// Relative cost of a node traversal step against one triangle test.
const TRAVERSAL_COST: f32 = 1.0;

/// Axis-aligned box.
#[derive(Clone, Copy, Debug)]
struct Aabb {
    lo: Vec3,
    hi: Vec3,
}

impl Aabb {
    fn empty() -> Self {
        Self {
            lo: Vec3::splat(f32::INFINITY),
            hi: Vec3::splat(f32::NEG_INFINITY),
        }
    }
    fn grow(&mut self, p: Vec3) {
        self.lo = self.lo.min(p);
        self.hi = self.hi.max(p);
    }
    fn merge(&mut self, o: &Aabb) {
        self.lo = self.lo.min(o.lo);
        self.hi = self.hi.max(o.hi);
    }
    fn area(&self) -> f32 {
        let d = self.hi - self.lo;
        if d.x < 0.0 {
            0.0
        } else {
            2.0 * (d.x * d.y + d.y * d.z + d.z * d.x)
        }
    }
    /// Slab test; returns the entry distance if the ray overlaps [t_min, t_max]. Uses plain
    /// comparisons instead of `f32::min`/`max` (which handle NaN and compile to several
    /// instructions): this test is the innermost loop of the tracer.
    #[inline(always)]
    fn hit(&self, origin: Vec3, inv_dir: Vec3, t_min: f32, t_max: f32) -> Option<f32> {
        #[inline(always)]
        fn mn(a: f32, b: f32) -> f32 {
            if a < b { a } else { b }
        }
        #[inline(always)]
        fn mx(a: f32, b: f32) -> f32 {
            if a > b { a } else { b }
        }
        let (tx0, tx1) = (
            (self.lo.x - origin.x) * inv_dir.x,
            (self.hi.x - origin.x) * inv_dir.x,
        );
        let (ty0, ty1) = (
            (self.lo.y - origin.y) * inv_dir.y,
            (self.hi.y - origin.y) * inv_dir.y,
        );
        let (tz0, tz1) = (
            (self.lo.z - origin.z) * inv_dir.z,
            (self.hi.z - origin.z) * inv_dir.z,
        );
        let enter = mx(mx(mn(tx0, tx1), mn(ty0, ty1)), mx(mn(tz0, tz1), t_min));
        let exit = mn(mn(mx(tx0, tx1), mx(ty0, ty1)), mn(mx(tz0, tz1), t_max));
        if enter <= exit { Some(enter) } else { None }
    }
}

/// A node: an inner node's children are `first` and `first + 1`... stored as (left index,
/// right = left + 1); a leaf holds `count` triangles from `first`.
#[derive(Clone, Copy, Debug)]
struct Node {
    bounds: Aabb,
    first: u32,
    count: u32,
    axis: u8,
}

/// The closest hit of a ray: triangle index and intersection.
#[derive(Clone, Copy, Debug)]
pub struct Hit {
    /// Index into `Bvh::triangles`.
    pub triangle: u32,
    /// Distance and barycentrics.
    pub tri: TriHit,
}

/// A SAH bounding volume hierarchy owning its (reordered) triangles.
pub struct Bvh {
    /// Triangles in leaf order.
    pub triangles: Vec<Triangle>,
    nodes: Vec<Node>,
}

impl Bvh {
    /// Builds the hierarchy; triangle order changes (leaves are contiguous).
    pub fn build(triangles: Vec<Triangle>) -> Self {
        let n = triangles.len();
        let bounds: Vec<Aabb> = triangles
            .iter()
            .map(|t| {
                let mut b = Aabb::empty();
                for v in t.vertices() {
                    b.grow(v);
                }
                b
            })
            .collect();
        let centroids: Vec<Vec3> = triangles.iter().map(|t| t.centroid()).collect();
        let mut order: Vec<u32> = (0..n as u32).collect();
        let mut nodes = Vec::with_capacity(2 * n.max(1));
        nodes.push(Node {
            bounds: Aabb::empty(),
            first: 0,
            count: n as u32,
            axis: 0,
        });
        if n > 0 {
            build_node(0, &mut nodes, &mut order, 0, n, &bounds, &centroids);
        }
        let triangles = order.iter().map(|&i| triangles[i as usize]).collect();
        Self { triangles, nodes }
    }

    /// Closest hit with t in (t_min, t_max).
    pub fn intersect(&self, ray: &Ray, t_min: f32, mut t_max: f32) -> Option<Hit> {
        if self.triangles.is_empty() {
            return None;
        }
        let inv = ray.dir.recip();
        let neg = [inv.x < 0.0, inv.y < 0.0, inv.z < 0.0];
        let mut stack = [0u32; 64];
        let mut sp = 0usize;
        let mut node = 0u32;
        let mut best: Option<Hit> = None;
        self.nodes[0].bounds.hit(ray.origin, inv, t_min, t_max)?;
        loop {
            let nd = &self.nodes[node as usize];
            if nd.count > 0 {
                for i in nd.first..nd.first + nd.count {
                    if let Some(h) = self.triangles[i as usize].intersect(ray, t_min, t_max) {
                        t_max = h.t;
                        best = Some(Hit {
                            triangle: i,
                            tri: h,
                        });
                    }
                }
            } else {
                let (near, far) = if neg[nd.axis as usize] {
                    (nd.first + 1, nd.first)
                } else {
                    (nd.first, nd.first + 1)
                };
                let hn = self.nodes[near as usize]
                    .bounds
                    .hit(ray.origin, inv, t_min, t_max);
                let hf = self.nodes[far as usize]
                    .bounds
                    .hit(ray.origin, inv, t_min, t_max);
                match (hn, hf) {
                    (Some(a), Some(b)) => {
                        // Visit the child the ray enters first; the other may then be culled.
                        let (first, second) = if b < a { (far, near) } else { (near, far) };
                        stack[sp] = second;
                        sp += 1;
                        node = first;
                        continue;
                    }
                    (Some(_), None) => {
                        node = near;
                        continue;
                    }
                    (None, Some(_)) => {
                        node = far;
                        continue;
                    }
                    (None, None) => {}
                }
            }
            if sp == 0 {
                break;
            }
            sp -= 1;
            node = stack[sp];
        }
        best
    }

    /// True if anything blocks the ray for t in (t_min, t_max).
    pub fn occluded(&self, ray: &Ray, t_min: f32, t_max: f32) -> bool {
        if self.triangles.is_empty() {
            return false;
        }
        let inv = ray.dir.recip();
        let mut stack = [0u32; 64];
        let mut sp = 0usize;
        stack[sp] = 0;
        sp += 1;
        while sp > 0 {
            sp -= 1;
            let nd = &self.nodes[stack[sp] as usize];
            if nd.bounds.hit(ray.origin, inv, t_min, t_max).is_none() {
                continue;
            }
            if nd.count > 0 {
                for i in nd.first..nd.first + nd.count {
                    if self.triangles[i as usize]
                        .intersect(ray, t_min, t_max)
                        .is_some()
                    {
                        return true;
                    }
                }
            } else {
                stack[sp] = nd.first;
                stack[sp + 1] = nd.first + 1;
                sp += 2;
            }
        }
        false
    }

    /// Closest hit by testing every triangle (the reference for tests).
    pub fn intersect_brute_force(&self, ray: &Ray, t_min: f32, mut t_max: f32) -> Option<Hit> {
        let mut best = None;
        for (i, t) in self.triangles.iter().enumerate() {
            if let Some(h) = t.intersect(ray, t_min, t_max) {
                t_max = h.t;
                best = Some(Hit {
                    triangle: i as u32,
                    tri: h,
                });
            }
        }
        best
    }

    /// Depth of the tree (for diagnostics and the stack-size check).
    pub fn depth(&self) -> usize {
        fn d(nodes: &[Node], i: usize) -> usize {
            let n = &nodes[i];
            if n.count > 0 {
                1
            } else {
                1 + d(nodes, n.first as usize).max(d(nodes, n.first as usize + 1))
            }
        }
        if self.triangles.is_empty() {
            0
        } else {
            d(&self.nodes, 0)
        }
    }
}

fn build_node(
    index: usize,
    nodes: &mut Vec<Node>,
    order: &mut [u32],
    start: usize,
    end: usize,
    bounds: &[Aabb],
    centroids: &[Vec3],
) {
    let mut bb = Aabb::empty();
    let mut cb = Aabb::empty();
    for &i in &order[start..end] {
        bb.merge(&bounds[i as usize]);
        cb.grow(centroids[i as usize]);
    }
    nodes[index].bounds = bb;
    let count = end - start;
    let leaf = |nodes: &mut Vec<Node>| {
        nodes[index].first = start as u32;
        nodes[index].count = count as u32;
    };
    if count <= 1 {
        return leaf(nodes);
    }
    // Best split over all axes by binned SAH.
    let mut best: Option<(f32, usize, usize)> = None; // (cost, axis, bin boundary)
    for axis in 0..3 {
        let lo = cb.lo[axis];
        let extent = cb.hi[axis] - lo;
        if extent <= 0.0 {
            continue;
        }
        let mut bin_box = [Aabb::empty(); BINS];
        let mut bin_n = [0usize; BINS];
        for &i in &order[start..end] {
            let b = (((centroids[i as usize][axis] - lo) / extent * BINS as f32) as usize)
                .min(BINS - 1);
            bin_n[b] += 1;
            bin_box[b].merge(&bounds[i as usize]);
        }
        let mut right_area = [0.0f32; BINS];
        let mut right_n = [0usize; BINS];
        let mut acc = Aabb::empty();
        let mut n = 0;
        for b in (1..BINS).rev() {
            acc.merge(&bin_box[b]);
            n += bin_n[b];
            right_area[b] = acc.area();
            right_n[b] = n;
        }
        let mut acc = Aabb::empty();
        let mut n = 0;
        for b in 1..BINS {
            acc.merge(&bin_box[b - 1]);
            n += bin_n[b - 1];
            if n == 0 || right_n[b] == 0 {
                continue;
            }
            let cost = acc.area() * n as f32 + right_area[b] * right_n[b] as f32;
            if best.is_none_or(|(c, _, _)| cost < c) {
                best = Some((cost, axis, b));
            }
        }
    }
    let parent_area = bb.area().max(1e-30);
    let split = match best {
        Some((cost, axis, b))
            if count > MAX_LEAF || TRAVERSAL_COST + cost / parent_area < count as f32 =>
        {
            Some((axis, b))
        }
        _ => None,
    };
    let mid = match split {
        Some((axis, b)) => {
            let lo = cb.lo[axis];
            let extent = cb.hi[axis] - lo;
            let slice = &mut order[start..end];
            let mut left = 0;
            for k in 0..slice.len() {
                let c = centroids[slice[k] as usize][axis];
                let bin = (((c - lo) / extent * BINS as f32) as usize).min(BINS - 1);
                if bin < b {
                    slice.swap(k, left);
                    left += 1;
                }
            }
            start + left
        }
        None if count > MAX_LEAF => {
            // Coincident centroids: split by count so leaves stay small.
            start + count / 2
        }
        None => return leaf(nodes),
    };
    let axis = split.map(|(a, _)| a).unwrap_or(0);
    let left = nodes.len();
    nodes.push(Node {
        bounds: Aabb::empty(),
        first: 0,
        count: 0,
        axis: 0,
    });
    nodes.push(Node {
        bounds: Aabb::empty(),
        first: 0,
        count: 0,
        axis: 0,
    });
    nodes[index].first = left as u32;
    nodes[index].count = 0;
    nodes[index].axis = axis as u8;
    build_node(left, nodes, order, start, mid, bounds, centroids);
    build_node(left + 1, nodes, order, mid, end, bounds, centroids);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::PathRng;

    fn random_soup(n: usize, rng: &mut PathRng) -> Vec<Triangle> {
        let mut v = || Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 10.0;
        (0..n)
            .map(|i| {
                let a = v();
                let b = a + (v() - Vec3::splat(5.0)) * 0.3;
                let c = a + (v() - Vec3::splat(5.0)) * 0.3;
                Triangle::new(a, b, c, i as u32, [[0.0; 2]; 3])
            })
            .collect()
    }

    #[test]
    fn bvh_matches_brute_force_on_random_rays() {
        let mut rng = PathRng::new(42, 0, 0);
        let bvh = Bvh::build(random_soup(2000, &mut rng));
        assert!(bvh.depth() < 64);
        let mut hits = 0;
        for _ in 0..20_000 {
            let o =
                Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 14.0 - Vec3::splat(2.0);
            let d = (Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) - Vec3::splat(0.5))
                .normalized();
            let ray = Ray { origin: o, dir: d };
            let a = bvh.intersect(&ray, 1e-4, f32::INFINITY);
            let b = bvh.intersect_brute_force(&ray, 1e-4, f32::INFINITY);
            match (a, b) {
                (Some(a), Some(b)) => {
                    hits += 1;
                    assert_eq!(a.triangle, b.triangle);
                    assert_eq!(a.tri.t, b.tri.t);
                }
                (None, None) => {}
                (a, b) => panic!("bvh {a:?} vs brute force {b:?}"),
            }
            assert_eq!(bvh.occluded(&ray, 1e-4, f32::INFINITY), b.is_some());
        }
        // The test must exercise hits, not only misses.
        assert!(hits > 2000, "only {hits} hits");
    }
}
