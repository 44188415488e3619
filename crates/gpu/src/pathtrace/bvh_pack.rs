//! The GPU form of the scene's BVH: each node record carries its two children's bounds,
//! quantised to 16 bits per coordinate in the scene's bounding frame, so the traversal tests
//! both children of a popped node from the node's own 32 bytes (one level of dependent loads,
//! eight words) instead of loading the two child nodes (two levels, fourteen words).
//! `shaders/scene/bvh.wgsl` reads it; `records_match_naga_layout` checks [`GpuBvhNode`]'s
//! offsets against `shaders/scene/records.wgsl`.
//!
//! ## Layout (32 B per *interior* node, in the depth-first order of [`specula_scene::Bvh`])
//! ```text
//! struct GpuBvhNode { head: vec4<u32>, tail: vec4<u32> }
//! head = (left ref, right ref, A[0], A[1]),  tail = (A[2], B[0], B[1], B[2])
//! A, B = left and right child box: [min.x | min.y << 16, min.z | max.x << 16, max.y | max.z << 16]
//! ref  = interior node index (< 2³¹), or for a leaf
//!        LEAF_REF | (count − 1) << 28 | first triangle   (count 1 … 8, first < 2²⁸)
//! ```
//! Leaves have no record: the reference in their parent says which triangles they hold, so
//! visiting a leaf costs no node load (on lavapipe a divergent load is a loop over the
//! invocations, about as costly as the leaf's triangle test). The root's reference is
//! `SceneInfo::bvh_root`, its box the frame itself.
//!
//! ## Quantisation (conservative: a decoded box contains the exact one)
//! A coordinate q ∈ [0, 65535] decodes as `lo + f32(q) · step` per axis (f32 multiply, then add;
//! [`BvhFrame::decode`] is that arithmetic). The frame covers the root box with a margin of
//! 2⁻¹² of its extent plus 2⁻²⁰ of its largest magnitude on every side, so q = 0 and q = 65535
//! lie outside every node. A minimum is encoded one step below the floor of its exact position
//! and a maximum one step above its ceiling, then moved further out while [`BvhFrame::decode`] of it is
//! not outside the exact bound — the extra step keeps the bound conservative whether the device
//! rounds the decode's multiply-add once (fused) or twice. Boxes grow by at most two steps
//! (2 · extent / 65535) per side, which only adds traversal steps, never removes a hit.
//! The technique: Mahovsky & Wyvill 2006, "Memory-Conserving Bounding Volume Hierarchies with
//! Coherent Raytracing"; Ylitie, Karras & Laine 2017 quantise wide-BVH children alike.

use bytemuck::{Pod, Zeroable};
use specula_scene::{Bvh, BvhNode};

/// Largest quantised coordinate.
const Q_MAX: u32 = 65535;

/// A GPU BVH node (32 B, see the module docs).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Pod, Zeroable)]
pub struct GpuBvhNode {
    pub head: [u32; 4],
    pub tail: [u32; 4],
}

/// The quantisation frame: a coordinate q decodes as `lo + q · step` per axis.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BvhFrame {
    pub lo: [f32; 3],
    pub step: [f32; 3],
}

impl BvhFrame {
    /// The frame around a root box (see the module docs for the margin); `None` when it
    /// does not fit in f32 (coordinates near ±f32::MAX).
    pub fn around(min: [f32; 3], max: [f32; 3]) -> Option<Self> {
        let mut lo = [0.0f32; 3];
        let mut step = [0.0f32; 3];
        for k in 0..3 {
            let (a, b) = (f64::from(min[k]), f64::from(max[k]));
            let extent = (b - a).max(0.0);
            let margin = extent * 2f64.powi(-12) + a.abs().max(b.abs()) * 2f64.powi(-20) + 1e-30;
            lo[k] = (a - margin) as f32;
            // The step rounded up, so that lo + Q_MAX · step reaches past b + margin.
            let s = ((b + margin - f64::from(lo[k])) / f64::from(Q_MAX)) as f32;
            step[k] = f32::from_bits(s.to_bits() + 1);
        }
        let frame = Self { lo, step };
        let finite = (0..3).all(|k| {
            frame.decode(k, 0).is_finite() && frame.decode(k, Q_MAX).is_finite() && step[k] > 0.0
        });
        finite.then_some(frame)
    }

    /// The decoded position of q on axis k: the kernel's arithmetic.
    pub fn decode(&self, k: usize, q: u32) -> f32 {
        self.lo[k] + q as f32 * self.step[k]
    }

    /// The largest q whose decoded position is at most x, one step further down (0 at least).
    fn encode_min(&self, k: usize, x: f32) -> u32 {
        let exact = (f64::from(x) - f64::from(self.lo[k])) / f64::from(self.step[k]);
        let mut q = (exact.floor().clamp(0.0, f64::from(Q_MAX)) as u32).saturating_sub(1);
        while q > 0 && self.decode(k, q) >= x {
            q -= 1;
        }
        q
    }

    /// The smallest q whose decoded position is at least x, one step further up (Q_MAX at most).
    fn encode_max(&self, k: usize, x: f32) -> u32 {
        let exact = (f64::from(x) - f64::from(self.lo[k])) / f64::from(self.step[k]);
        let mut q = (exact.ceil().clamp(0.0, f64::from(Q_MAX)) as u32 + 1).min(Q_MAX);
        while q < Q_MAX && self.decode(k, q) <= x {
            q += 1;
        }
        q
    }

    /// A node's box as three words (module docs).
    fn encode_box(&self, n: &BvhNode) -> [u32; 3] {
        let lo: [u32; 3] = std::array::from_fn(|k| self.encode_min(k, n.min[k]));
        let hi: [u32; 3] = std::array::from_fn(|k| self.encode_max(k, n.max[k]));
        [
            lo[0] | lo[1] << 16,
            lo[2] | hi[0] << 16,
            hi[1] | hi[2] << 16,
        ]
    }

    /// The box of three words, decoded: (min, max).
    pub fn decode_box(&self, w: [u32; 3]) -> ([f32; 3], [f32; 3]) {
        let q = quantised(w);
        (
            std::array::from_fn(|k| self.decode(k, q[k])),
            std::array::from_fn(|k| self.decode(k, q[3 + k])),
        )
    }
}

/// The six 16-bit coordinates of a box's three words: min xyz, then max xyz.
fn quantised(w: [u32; 3]) -> [u32; 6] {
    [
        w[0] & 0xffff,
        w[0] >> 16,
        w[1] & 0xffff,
        w[1] >> 16,
        w[2] & 0xffff,
        w[2] >> 16,
    ]
}

/// A leaf reference's flag bit (see the module docs).
pub const LEAF_REF: u32 = 1 << 31;
/// Bits of a leaf reference's first-triangle field.
pub const FIRST_BITS: u32 = 28;
/// Most triangles a leaf reference can hold (3 bits of count − 1).
pub const MAX_LEAF_REF_COUNT: u32 = 8;
// Every leaf the scene's builder makes fits a reference.
const _: () = assert!(specula_scene::bvh::MAX_LEAF_SIZE as u32 <= MAX_LEAF_REF_COUNT);

/// The packed BVH: interior nodes, quantisation frame, the root's reference.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PackedBvh {
    pub nodes: Vec<GpuBvhNode>,
    pub frame: BvhFrame,
    pub root: u32,
}

/// Why a BVH does not fit the GPU layout.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum PackError {
    #[error("the scene's bounds exceed the BVH frame's f32 range (coordinates near ±3.4e38)")]
    FrameRange,
    #[error("a BVH leaf holds {count} triangles; the GPU layout allows 1 to {MAX_LEAF_REF_COUNT}")]
    LeafSize { count: u32 },
    #[error("triangle index {first} exceeds the GPU BVH layout's 2^28 triangles")]
    TriangleIndex { first: u32 },
    #[error(
        "BVH node {node} refers to child {child}: children must follow their parent within the {len} nodes"
    )]
    Child {
        node: usize,
        child: usize,
        len: usize,
    },
}

/// The reference to scene node `i`: its interior index, or its leaf encoding.
fn node_ref(bvh: &Bvh, interior: &[u32], i: usize) -> Result<u32, PackError> {
    let n = &bvh.nodes[i];
    if !n.is_leaf() {
        return Ok(interior[i]);
    }
    if n.count > MAX_LEAF_REF_COUNT {
        return Err(PackError::LeafSize { count: n.count });
    }
    if n.left_or_first >= 1 << FIRST_BITS {
        return Err(PackError::TriangleIndex {
            first: n.left_or_first,
        });
    }
    Ok(LEAF_REF | (n.count - 1) << FIRST_BITS | n.left_or_first)
}

/// The (first triangle, count) of a leaf reference, `None` for an interior one.
pub fn leaf_of(r: u32) -> Option<(u32, u32)> {
    let count = ((r >> FIRST_BITS) & (MAX_LEAF_REF_COUNT - 1)) + 1;
    (r & LEAF_REF != 0).then_some((r & ((1 << FIRST_BITS) - 1), count))
}

/// The GPU form of `bvh`. A BVH without interior nodes gives one zeroed node (a binding
/// cannot be empty); without any node, root 0 and an empty frame (the kernel skips traversal
/// when there are no triangles).
pub fn pack_bvh(bvh: &Bvh) -> Result<PackedBvh, PackError> {
    let Some(root) = bvh.nodes.first() else {
        return Ok(PackedBvh {
            nodes: vec![GpuBvhNode::default()],
            ..PackedBvh::default()
        });
    };
    let frame = BvhFrame::around(root.min, root.max).ok_or(PackError::FrameRange)?;
    let len = bvh.nodes.len();
    let mut interior = vec![0u32; len];
    let mut count = 0u32;
    for (i, n) in bvh.nodes.iter().enumerate() {
        if !n.is_leaf() {
            // Children after their parent: no reference leads back, so the traversal's loop
            // ends by construction (`pipeline::SHADER_CHECKS`).
            let child = n.left_or_first as usize;
            if child <= i || child + 1 >= len {
                return Err(PackError::Child {
                    node: i,
                    child,
                    len,
                });
            }
            interior[i] = count;
            count += 1;
        }
    }
    let mut nodes = Vec::with_capacity(count.max(1) as usize);
    for n in bvh.nodes.iter().filter(|n| !n.is_leaf()) {
        let l = n.left_or_first as usize;
        let a = frame.encode_box(&bvh.nodes[l]);
        let b = frame.encode_box(&bvh.nodes[l + 1]);
        nodes.push(GpuBvhNode {
            head: [
                node_ref(bvh, &interior, l)?,
                node_ref(bvh, &interior, l + 1)?,
                a[0],
                a[1],
            ],
            tail: [a[2], b[0], b[1], b[2]],
        });
    }
    if nodes.is_empty() {
        nodes.push(GpuBvhNode::default());
    }
    Ok(PackedBvh {
        nodes,
        frame,
        root: node_ref(bvh, &interior, 0)?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn contains(frame: &BvhFrame, w: [u32; 3], n: &BvhNode) -> bool {
        let (lo, hi) = frame.decode_box(w);
        (0..3).all(|k| lo[k] <= n.min[k] && hi[k] >= n.max[k])
    }

    /// Walks the packed tree beside the scene's from the root: every leaf reference names the
    /// scene leaf's triangles, and every child box of a real build decodes to a box that
    /// contains it, also with the decode's multiply-add fused (f64 product, one rounding), and
    /// stays within two steps plus a rounding of the exact one (the bound of the module docs).
    #[test]
    fn packed_tree_matches_the_scene_tree() {
        let scene = specula_scene::Scene::load(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../assets/cornell.gltf"
        ))
        .expect("cornell box");
        let packed = pack_bvh(&scene.bvh).expect("packs");
        let (nodes, frame) = (&packed.nodes, &packed.frame);
        let interior = scene.bvh.nodes.iter().filter(|n| !n.is_leaf()).count();
        assert_eq!(nodes.len(), interior);
        let (mut boxes, mut leaves, mut triangles) = (0, 0, 0);
        let mut todo = vec![(0usize, packed.root)];
        while let Some((s, r)) = todo.pop() {
            let n = &scene.bvh.nodes[s];
            if let Some((first, count)) = leaf_of(r) {
                assert!(
                    n.is_leaf(),
                    "scene node {s} is interior, its reference a leaf"
                );
                assert_eq!((first, count), (n.left_or_first, n.count));
                leaves += 1;
                triangles += count as usize;
                continue;
            }
            assert!(
                !n.is_leaf(),
                "scene node {s} is a leaf, its reference interior"
            );
            let g = nodes[r as usize];
            let l = n.left_or_first as usize;
            for (w, c) in [
                ([g.head[2], g.head[3], g.tail[0]], &scene.bvh.nodes[l]),
                ([g.tail[1], g.tail[2], g.tail[3]], &scene.bvh.nodes[l + 1]),
            ] {
                assert!(contains(frame, w, c), "child {l} box not contained");
                let (lo, hi) = frame.decode_box(w);
                let q = quantised(w);
                for k in 0..3 {
                    let fused = |q: u32| {
                        (f64::from(frame.lo[k]) + f64::from(q) * f64::from(frame.step[k])) as f32
                    };
                    assert!(fused(q[k]) <= c.min[k] && fused(q[3 + k]) >= c.max[k]);
                    let slack = 2.0 * frame.step[k] * (1.0 + 1e-5) + 1e-6 * frame.lo[k].abs();
                    assert!(c.min[k] - lo[k] <= slack && hi[k] - c.max[k] <= slack);
                }
                boxes += 1;
            }
            todo.push((l, g.head[0]));
            todo.push((l + 1, g.head[1]));
        }
        assert_eq!(boxes, 2 * interior, "every interior node reached once");
        assert_eq!(
            leaves,
            interior + 1,
            "a binary tree has one leaf more than interior nodes"
        );
        assert_eq!(triangles, scene.indices.len(), "every triangle in one leaf");
    }

    /// A leaf the layout cannot encode is a typed error, not a wrong tree; a root leaf is the
    /// root's reference, with one zeroed node record.
    #[test]
    fn leaf_references_refuse_what_they_cannot_encode() {
        let leaf = |first, count| BvhNode {
            min: [0.0; 3],
            max: [1.0; 3],
            left_or_first: first,
            count,
        };
        let tree = |l: BvhNode, r: BvhNode| Bvh {
            nodes: vec![leaf(1, 0), l, r],
            stats: Default::default(),
        };
        let ok = pack_bvh(&tree(leaf(0, 8), leaf(8, 1))).expect("packs");
        assert_eq!(ok.root, 0);
        assert_eq!(leaf_of(ok.nodes[0].head[0]), Some((0, 8)));
        assert_eq!(leaf_of(ok.nodes[0].head[1]), Some((8, 1)));
        assert_eq!(
            pack_bvh(&tree(leaf(0, 9), leaf(9, 1))),
            Err(PackError::LeafSize { count: 9 })
        );
        assert_eq!(
            pack_bvh(&tree(leaf(0, 1), leaf(1 << 28, 1))),
            Err(PackError::TriangleIndex { first: 1 << 28 })
        );
        let bad = Bvh {
            nodes: vec![leaf(5, 0), leaf(0, 1)],
            stats: Default::default(),
        };
        assert!(matches!(pack_bvh(&bad), Err(PackError::Child { .. })));
        // A child at or before its parent would let the traversal loop forever.
        let cycle = Bvh {
            nodes: vec![leaf(1, 0), leaf(0, 0), leaf(0, 1)],
            stats: Default::default(),
        };
        assert_eq!(
            pack_bvh(&cycle),
            Err(PackError::Child {
                node: 1,
                child: 0,
                len: 3
            })
        );
        let single = Bvh {
            nodes: vec![leaf(0, 3)],
            stats: Default::default(),
        };
        let p = pack_bvh(&single).expect("packs");
        assert_eq!(leaf_of(p.root), Some((0, 3)));
        assert_eq!(p.nodes, vec![GpuBvhNode::default()]);
    }

    /// Degenerate and extreme frames: a flat box (zero extent on an axis), a point, huge
    /// coordinates, boxes touching the root's faces — every decoded box contains its exact one.
    #[test]
    fn extreme_frames_stay_conservative() {
        let cases: [([f32; 3], [f32; 3]); 5] = [
            ([-1.0, 0.0, 2.0], [1.0, 0.0, 2.0]),
            ([3.0, 3.0, 3.0], [3.0, 3.0, 3.0]),
            ([-1.0e30, 1.0e20, -5.0], [1.0e30, 1.0e21, 5.0]),
            (
                [1.0e6, 1.0e6, 1.0e6],
                [1.0e6 + 1.0, 1.0e6 + 0.25, 1.0e6 + 1.0e-3],
            ),
            ([0.0, 0.0, 0.0], [1.0e-30, 1.0e-20, 1.0]),
        ];
        for (min, max) in cases {
            let frame = BvhFrame::around(min, max).expect("finite frame");
            for k in 0..3 {
                assert!(frame.decode(k, 0) <= min[k] && frame.decode(k, Q_MAX) >= max[k]);
            }
            let mid: [f32; 3] = std::array::from_fn(|k| min[k] + 0.5 * (max[k] - min[k]));
            for (a, b) in [(min, max), (min, mid), (mid, max), (mid, mid), (max, max)] {
                let n = BvhNode {
                    min: a,
                    max: b,
                    ..Default::default()
                };
                assert!(
                    contains(&frame, frame.encode_box(&n), &n),
                    "{a:?} {b:?} in {frame:?}"
                );
            }
        }
        assert_eq!(BvhFrame::around([-f32::MAX; 3], [f32::MAX; 3]), None);
    }
}
