//! Bounding volume hierarchy over the scene's triangles: a top-down build with the binned
//! surface area heuristic (Wald 2007, "On fast Construction of SAH-based Bounding Volume
//! Hierarchies", §3: 16 bins per axis over the centroid bounds, all three axes evaluated),
//! flattened into 32-byte nodes. The GPU reads them repacked, each interior node with its
//! children's bounds quantised to 16 bits and references that carry a leaf's triangle range
//! (`crates/gpu/src/pathtrace/bvh_pack.rs`), in the same order without the leaves.
//!
//! ## Node layout
//! ```text
//! struct BvhNode { min: vec3<f32>, left_or_first: u32, max: vec3<f32>, count: u32 }  // 32 B
//! ```
//! - `count == 0`: interior node; its children are `left_or_first` and `left_or_first + 1`
//!   (siblings are adjacent).
//! - `count > 0`: leaf holding triangles `left_or_first .. left_or_first + count` of the scene's
//!   triangle arrays, which the build reorders into leaf order.
//! - Node 0 is the root. A BVH over no triangles has no nodes: check the triangle count before
//!   traversing (a GPU buffer cannot be empty, so upload one zeroed node and skip traversal).
//!
//! SAH cost model: C = C_trav + Σ_child A_child/A_parent · N_child · C_isect with C_trav = 1,
//! C_isect = 1. A node becomes a leaf when splitting does not lower the cost and it holds at most
//! [`MAX_LEAF_SIZE`] triangles; larger nodes are always split (by object median when all
//! centroids coincide).

use bytemuck::{Pod, Zeroable};
use glam::Vec3;
use std::time::{Duration, Instant};

/// Number of SAH bins per axis.
pub const BINS: usize = 16;
/// Largest leaf; nodes above this are always split. At most 8: the GPU's leaf references
/// hold the count in 3 bits (`crates/gpu/src/pathtrace/bvh_pack.rs` asserts it).
pub const MAX_LEAF_SIZE: usize = 8;
/// Cost of one traversal step relative to one triangle test.
pub const TRAVERSAL_COST: f32 = 1.0;

/// A flattened BVH node (32 bytes, `#[repr(C)]`, see the module docs).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct BvhNode {
    pub min: [f32; 3],
    /// Left child index (interior) or first triangle index (leaf).
    pub left_or_first: u32,
    pub max: [f32; 3],
    /// Triangle count; 0 marks an interior node.
    pub count: u32,
}

impl BvhNode {
    /// Is this a leaf?
    pub fn is_leaf(&self) -> bool {
        self.count > 0
    }
}

/// Figures of one build.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BvhStats {
    pub build_time: Duration,
    pub triangles: usize,
    pub nodes: usize,
    pub leaves: usize,
    pub max_depth: usize,
    pub max_leaf_size: usize,
    /// SAH cost of the tree (C_trav = C_isect = 1), normalized by the root's surface area.
    pub sah_cost: f32,
}

impl std::fmt::Display for BvhStats {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} triangles, {} nodes ({} leaves, max depth {}, max leaf {}), SAH cost {:.2}, built in {:.1} ms",
            self.triangles,
            self.nodes,
            self.leaves,
            self.max_depth,
            self.max_leaf_size,
            self.sah_cost,
            self.build_time.as_secs_f64() * 1e3
        )
    }
}

/// The hierarchy: flattened nodes and the build figures.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Bvh {
    pub nodes: Vec<BvhNode>,
    pub stats: BvhStats,
}

#[derive(Clone, Copy)]
struct Aabb {
    min: Vec3,
    max: Vec3,
}

impl Aabb {
    const EMPTY: Self = Self {
        min: Vec3::splat(f32::MAX),
        max: Vec3::splat(-f32::MAX),
    };

    fn grow(&mut self, p: Vec3) {
        self.min = self.min.min(p);
        self.max = self.max.max(p);
    }

    fn union(&mut self, o: &Aabb) {
        self.min = self.min.min(o.min);
        self.max = self.max.max(o.max);
    }

    /// Half the surface area (the factor 2 cancels in every SAH ratio).
    fn half_area(&self) -> f32 {
        let e = (self.max - self.min).max(Vec3::ZERO);
        e.x * e.y + e.y * e.z + e.z * e.x
    }
}

#[derive(Clone, Copy)]
struct Bin {
    bounds: Aabb,
    count: u32,
}

/// A ray–triangle hit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Ray parameter of the hit.
    pub t: f32,
    /// Triangle index (in the reordered arrays).
    pub triangle: u32,
    /// Barycentrics of vertices 1 and 2.
    pub b1: f32,
    pub b2: f32,
}

/// Möller–Trumbore ray–triangle intersection (Möller & Trumbore 1997), two-sided.
pub fn intersect_triangle(
    o: Vec3,
    d: Vec3,
    p0: Vec3,
    p1: Vec3,
    p2: Vec3,
    t_max: f32,
) -> Option<(f32, f32, f32)> {
    let e1 = p1 - p0;
    let e2 = p2 - p0;
    let pv = d.cross(e2);
    let det = e1.dot(pv);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let inv = 1.0 / det;
    let tv = o - p0;
    let b1 = tv.dot(pv) * inv;
    if !(0.0..=1.0).contains(&b1) {
        return None;
    }
    let qv = tv.cross(e1);
    let b2 = d.dot(qv) * inv;
    if b2 < 0.0 || b1 + b2 > 1.0 {
        return None;
    }
    let t = e2.dot(qv) * inv;
    (t > 0.0 && t < t_max).then_some((t, b1, b2))
}

impl Bvh {
    /// Builds the BVH over `indices` (triangles into `positions`). Returns the tree and the
    /// permutation `order` such that leaf triangle `i` is input triangle `order[i]`; the caller
    /// reorders its per-triangle arrays with it. Indices must be in range (the loader checks).
    pub fn build(positions: &[[f32; 3]], indices: &[[u32; 3]]) -> (Bvh, Vec<u32>) {
        let start = Instant::now();
        let n = indices.len();
        let mut order: Vec<u32> = (0..n as u32).collect();
        if n == 0 {
            let stats = BvhStats {
                build_time: start.elapsed(),
                ..Default::default()
            };
            return (
                Bvh {
                    nodes: Vec::new(),
                    stats,
                },
                order,
            );
        }
        let mut bounds: Vec<Aabb> = Vec::with_capacity(n);
        let mut centroids: Vec<Vec3> = Vec::with_capacity(n);
        for tri in indices {
            let mut b = Aabb::EMPTY;
            for &v in tri {
                b.grow(Vec3::from_array(positions[v as usize]));
            }
            centroids.push((b.min + b.max) * 0.5);
            bounds.push(b);
        }
        let mut nodes: Vec<BvhNode> = Vec::with_capacity(2 * n.div_ceil(2).max(1));
        nodes.push(BvhNode::default());
        let mut stats = BvhStats {
            triangles: n,
            ..Default::default()
        };
        let mut stack: Vec<(usize, usize, usize, usize)> = vec![(0, 0, n, 0)];
        let mut cost = 0.0f64;
        let mut root_area = 1.0f64;
        while let Some((node, first, count, depth)) = stack.pop() {
            let mut nb = Aabb::EMPTY;
            let mut cb = Aabb::EMPTY;
            for &i in &order[first..first + count] {
                nb.union(&bounds[i as usize]);
                cb.grow(centroids[i as usize]);
            }
            if node == 0 {
                root_area = f64::from(nb.half_area()).max(f64::MIN_POSITIVE);
            }
            nodes[node].min = nb.min.to_array();
            nodes[node].max = nb.max.to_array();
            stats.max_depth = stats.max_depth.max(depth);
            let split = if count > 1 {
                find_split(
                    &order[first..first + count],
                    &bounds,
                    &centroids,
                    &cb,
                    nb.half_area(),
                )
            } else {
                None
            };
            let leaf_cost = count as f32;
            let mid = match split {
                Some((axis, k, c)) if c < leaf_cost || count > MAX_LEAF_SIZE => {
                    let (lo, scale) = bin_params(&cb, axis);
                    let slice = &mut order[first..first + count];
                    let left = partition(slice, |i| {
                        bin_of(centroids[i as usize][axis], lo, scale) < k
                    });
                    if left == 0 || left == count {
                        count / 2
                    } else {
                        left
                    }
                }
                None if count > MAX_LEAF_SIZE => {
                    let axis = largest_axis(cb.max - cb.min);
                    let slice = &mut order[first..first + count];
                    slice.select_nth_unstable_by(count / 2, |&a, &b| {
                        centroids[a as usize][axis].total_cmp(&centroids[b as usize][axis])
                    });
                    count / 2
                }
                _ => 0,
            };
            if mid == 0 {
                nodes[node].left_or_first = first as u32;
                nodes[node].count = count as u32;
                stats.leaves += 1;
                stats.max_leaf_size = stats.max_leaf_size.max(count);
                cost += f64::from(nb.half_area()) * count as f64;
                continue;
            }
            cost += f64::from(nb.half_area()) * f64::from(TRAVERSAL_COST);
            let left = nodes.len();
            nodes.push(BvhNode::default());
            nodes.push(BvhNode::default());
            nodes[node].left_or_first = left as u32;
            nodes[node].count = 0;
            stack.push((left + 1, first + mid, count - mid, depth + 1));
            stack.push((left, first, mid, depth + 1));
        }
        stats.nodes = nodes.len();
        stats.sah_cost = (cost / root_area) as f32;
        nodes.shrink_to_fit();
        stats.build_time = start.elapsed();
        (Bvh { nodes, stats }, order)
    }

    /// Checks the invariants: every triangle in exactly one leaf, children inside their
    /// parent's bounds, triangle bounds inside their leaf's, every node reachable once.
    pub fn validate(&self, positions: &[[f32; 3]], indices: &[[u32; 3]]) -> Result<(), String> {
        let n = indices.len();
        let mut seen = vec![false; n];
        let mut visited = vec![false; self.nodes.len()];
        if n == 0 {
            return if self.nodes.is_empty() {
                Ok(())
            } else {
                Err("a BVH over no triangles must have no nodes".into())
            };
        }
        if self.nodes.is_empty() {
            return Err("no root node".into());
        }
        let inside = |inner_min: [f32; 3], inner_max: [f32; 3], outer: &BvhNode| {
            (0..3).all(|k| inner_min[k] >= outer.min[k] && inner_max[k] <= outer.max[k])
        };
        let mut stack = vec![0usize];
        while let Some(i) = stack.pop() {
            let node = self
                .nodes
                .get(i)
                .ok_or_else(|| format!("node index {i} out of range"))?;
            if std::mem::replace(&mut visited[i], true) {
                return Err(format!("node {i} reached twice"));
            }
            if node.is_leaf() {
                let first = node.left_or_first as usize;
                let end = first.checked_add(node.count as usize).filter(|&e| e <= n);
                let end = end
                    .ok_or_else(|| format!("leaf {i} range {first}+{} out of range", node.count))?;
                for (t, tri) in indices.iter().enumerate().take(end).skip(first) {
                    if std::mem::replace(&mut seen[t], true) {
                        return Err(format!("triangle {t} in two leaves"));
                    }
                    let mut b = Aabb::EMPTY;
                    for &v in tri {
                        b.grow(Vec3::from_array(positions[v as usize]));
                    }
                    if !inside(b.min.to_array(), b.max.to_array(), node) {
                        return Err(format!("triangle {t} outside leaf {i}"));
                    }
                }
            } else {
                let l = node.left_or_first as usize;
                for c in [l, l + 1] {
                    let child = self
                        .nodes
                        .get(c)
                        .ok_or_else(|| format!("node {i}: child {c} out of range"))?;
                    if c <= i {
                        return Err(format!("node {i}: child {c} precedes its parent"));
                    }
                    if !inside(child.min, child.max, node) {
                        return Err(format!("node {c} not inside parent {i}"));
                    }
                    stack.push(c);
                }
            }
        }
        if let Some(t) = seen.iter().position(|s| !s) {
            return Err(format!("triangle {t} in no leaf"));
        }
        if let Some(i) = visited.iter().position(|v| !v) {
            return Err(format!("node {i} unreachable"));
        }
        Ok(())
    }

    /// Closest hit along `o + t d`, `0 < t < t_max` (stack traversal, nearer child first).
    pub fn intersect(
        &self,
        positions: &[[f32; 3]],
        indices: &[[u32; 3]],
        o: Vec3,
        d: Vec3,
        t_max: f32,
    ) -> Option<Hit> {
        let inv = d.recip();
        let mut best: Option<Hit> = None;
        let mut t_best = t_max;
        let mut stack: Vec<u32> = Vec::with_capacity(64);
        if self
            .nodes
            .first()
            .is_some_and(|r| slab(r, o, inv, t_best).is_some())
        {
            stack.push(0);
        }
        while let Some(i) = stack.pop() {
            let node = &self.nodes[i as usize];
            if slab(node, o, inv, t_best).is_none() {
                continue;
            }
            if node.is_leaf() {
                let first = node.left_or_first;
                for t in first..first + node.count {
                    let [a, b, c] =
                        indices[t as usize].map(|v| Vec3::from_array(positions[v as usize]));
                    if let Some((th, b1, b2)) = intersect_triangle(o, d, a, b, c, t_best) {
                        t_best = th;
                        best = Some(Hit {
                            t: th,
                            triangle: t,
                            b1,
                            b2,
                        });
                    }
                }
            } else {
                let l = node.left_or_first;
                let tl = slab(&self.nodes[l as usize], o, inv, t_best);
                let tr = slab(&self.nodes[l as usize + 1], o, inv, t_best);
                match (tl, tr) {
                    (Some(a), Some(b)) if a <= b => stack.extend([l + 1, l]),
                    (Some(_), Some(_)) => stack.extend([l, l + 1]),
                    (Some(_), None) => stack.push(l),
                    (None, Some(_)) => stack.push(l + 1),
                    (None, None) => {}
                }
            }
        }
        best
    }
}

/// Ray–box slab test; returns the entry distance.
fn slab(n: &BvhNode, o: Vec3, inv: Vec3, t_max: f32) -> Option<f32> {
    let t0 = (Vec3::from_array(n.min) - o) * inv;
    let t1 = (Vec3::from_array(n.max) - o) * inv;
    let tn = t0.min(t1).max_element().max(0.0);
    let tf = t0.max(t1).min_element().min(t_max);
    (tn <= tf).then_some(tn)
}

fn largest_axis(e: Vec3) -> usize {
    if e.x >= e.y && e.x >= e.z {
        0
    } else if e.y >= e.z {
        1
    } else {
        2
    }
}

/// Bin origin and scale of `axis` over the centroid bounds `cb` (Wald 2007, eq. 2).
fn bin_params(cb: &Aabb, axis: usize) -> (f32, f32) {
    let extent = cb.max[axis] - cb.min[axis];
    (cb.min[axis], BINS as f32 / extent)
}

/// Bin of centroid coordinate `c`.
fn bin_of(c: f32, lo: f32, scale: f32) -> usize {
    (((c - lo) * scale).max(0.0) as usize).min(BINS - 1)
}

#[expect(
    clippy::needless_range_loop,
    reason = "the axis indexes several vectors"
)]
/// Best binned SAH split of `prims`: (axis, first bin of the right side, cost in units of
/// C_isect).
fn find_split(
    prims: &[u32],
    bounds: &[Aabb],
    centroids: &[Vec3],
    cb: &Aabb,
    parent_area: f32,
) -> Option<(usize, usize, f32)> {
    let mut best: Option<(usize, usize, f32)> = None;
    for axis in 0..3 {
        let extent = cb.max[axis] - cb.min[axis];
        if !(extent > 0.0 && extent.is_finite()) {
            continue;
        }
        let (lo, scale) = bin_params(cb, axis);
        let mut bins = [Bin {
            bounds: Aabb::EMPTY,
            count: 0,
        }; BINS];
        for &i in prims {
            let b = bin_of(centroids[i as usize][axis], lo, scale);
            bins[b].count += 1;
            bins[b].bounds.union(&bounds[i as usize]);
        }
        let mut right_area = [0.0f32; BINS];
        let mut right_count = [0u32; BINS];
        let mut acc = Aabb::EMPTY;
        let mut cnt = 0;
        for k in (1..BINS).rev() {
            acc.union(&bins[k].bounds);
            cnt += bins[k].count;
            right_area[k] = acc.half_area();
            right_count[k] = cnt;
        }
        let mut acc = Aabb::EMPTY;
        let mut cnt = 0;
        for k in 1..BINS {
            acc.union(&bins[k - 1].bounds);
            cnt += bins[k - 1].count;
            if cnt == 0 || right_count[k] == 0 {
                continue;
            }
            let c = TRAVERSAL_COST
                + (acc.half_area() * cnt as f32 + right_area[k] * right_count[k] as f32)
                    / parent_area.max(f32::MIN_POSITIVE);
            if best.is_none_or(|b| c < b.2) {
                best = Some((axis, k, c));
            }
        }
    }
    best
}

/// In-place partition; returns the number of elements for which `pred` holds (placed first).
fn partition(v: &mut [u32], pred: impl Fn(u32) -> bool) -> usize {
    let mut i = 0;
    for j in 0..v.len() {
        if pred(v[j]) {
            v.swap(i, j);
            i += 1;
        }
    }
    i
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn node_is_32_bytes() {
        assert_eq!(std::mem::size_of::<BvhNode>(), 32);
    }

    #[test]
    fn small_builds_are_valid_and_hit_like_brute_force() {
        let mut positions = Vec::new();
        let mut indices = Vec::new();
        let mut s = 12345u32;
        let mut rnd = || {
            s = s.wrapping_mul(1664525).wrapping_add(1013904223);
            (s >> 8) as f32 / (1u32 << 24) as f32
        };
        for t in 0..300u32 {
            let c = Vec3::new(rnd(), rnd(), rnd()) * 10.0;
            for _ in 0..3 {
                positions.push((c + Vec3::new(rnd(), rnd(), rnd()) - 0.5).to_array());
            }
            indices.push([3 * t, 3 * t + 1, 3 * t + 2]);
        }
        let (bvh, order) = Bvh::build(&positions, &indices);
        let indices: Vec<[u32; 3]> = order.iter().map(|&i| indices[i as usize]).collect();
        bvh.validate(&positions, &indices).unwrap();
        for _ in 0..200 {
            let o = Vec3::new(rnd(), rnd(), rnd()) * 10.0;
            let d = (Vec3::new(rnd(), rnd(), rnd()) - 0.5).normalize();
            let brute = indices
                .iter()
                .enumerate()
                .filter_map(|(i, t)| {
                    let [a, b, c] = t.map(|v| Vec3::from_array(positions[v as usize]));
                    intersect_triangle(o, d, a, b, c, f32::MAX).map(|h| (h.0, i))
                })
                .min_by(|a, b| a.0.total_cmp(&b.0));
            let hit = bvh.intersect(&positions, &indices, o, d, f32::MAX);
            assert_eq!(hit.map(|h| h.triangle as usize), brute.map(|b| b.1));
        }
    }

    #[test]
    fn coincident_centroids_still_split() {
        let positions = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let indices = vec![[0, 1, 2]; 40];
        let (bvh, order) = Bvh::build(&positions, &indices);
        assert!(bvh.stats.max_leaf_size <= MAX_LEAF_SIZE);
        let indices: Vec<[u32; 3]> = order.iter().map(|&i| indices[i as usize]).collect();
        bvh.validate(&positions, &indices).unwrap();
    }

    #[test]
    fn empty_bvh_misses() {
        let (bvh, _) = Bvh::build(&[], &[]);
        bvh.validate(&[], &[]).unwrap();
        assert!(
            bvh.intersect(&[], &[], Vec3::ZERO, Vec3::X, f32::MAX)
                .is_none()
        );
    }
}
