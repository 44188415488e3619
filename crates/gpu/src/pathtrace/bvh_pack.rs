//! The GPU form of the scene's BVH: each node record carries its two children's bounds,
//! quantised to 16 bits per coordinate in the scene's bounding frame, so the traversal tests
//! both children of a popped node from the node's own 32 bytes (one level of dependent loads,
//! eight words) instead of loading the two child nodes (two levels, fourteen words).
//! `shaders/scene/bvh.wgsl` reads it; `records_match_naga_layout` checks [`GpuBvhNode`]'s
//! offsets against `shaders/scene/records.wgsl`.
//!
//! ## Layout (32 B per node, the node order and indices of [`specula_scene::Bvh`])
//! ```text
//! struct GpuBvhNode { head: vec4<u32>, tail: vec4<u32> }
//! head = (left_or_first, count, A[0], A[1]),  tail = (A[2], B[0], B[1], B[2])
//! A, B = left and right child box: [min.x | min.y << 16, min.z | max.x << 16, max.y | max.z << 16]
//! ```
//! A leaf (count > 0) keeps only `left_or_first` and `count`; its box is in its parent, the
//! root's is the frame itself.
//!
//! ## Quantisation (conservative: a decoded box contains the exact one)
//! A coordinate q ∈ [0, 65535] decodes as `lo + f32(q) · step` per axis (f32 multiply, then add;
//! [`decode`] is that arithmetic). The frame covers the root box with a margin of
//! 2⁻¹² of its extent plus 2⁻²⁰ of its largest magnitude on every side, so q = 0 and q = 65535
//! lie outside every node. A minimum is encoded one step below the floor of its exact position
//! and a maximum one step above its ceiling, then moved further out while [`decode`] of it is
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

/// The GPU nodes and frame of `bvh`. A BVH without nodes gives one zeroed node (a binding
/// cannot be empty; the kernel skips traversal when there are no triangles). `None` when the
/// scene's bounds do not fit the frame's f32 arithmetic ([`BvhFrame::around`]).
pub fn pack_bvh(bvh: &Bvh) -> Option<(Vec<GpuBvhNode>, BvhFrame)> {
    let Some(root) = bvh.nodes.first() else {
        return Some((vec![GpuBvhNode::default()], BvhFrame::default()));
    };
    let frame = BvhFrame::around(root.min, root.max)?;
    let nodes = bvh
        .nodes
        .iter()
        .map(|n| {
            if n.is_leaf() {
                return GpuBvhNode {
                    head: [n.left_or_first, n.count, 0, 0],
                    tail: [0; 4],
                };
            }
            let l = n.left_or_first as usize;
            let a = bvh
                .nodes
                .get(l)
                .map(|c| frame.encode_box(c))
                .unwrap_or_default();
            let b = bvh
                .nodes
                .get(l + 1)
                .map(|c| frame.encode_box(c))
                .unwrap_or_default();
            GpuBvhNode {
                head: [n.left_or_first, 0, a[0], a[1]],
                tail: [a[2], b[0], b[1], b[2]],
            }
        })
        .collect();
    Some((nodes, frame))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn contains(frame: &BvhFrame, w: [u32; 3], n: &BvhNode) -> bool {
        let (lo, hi) = frame.decode_box(w);
        (0..3).all(|k| lo[k] <= n.min[k] && hi[k] >= n.max[k])
    }

    /// Every child box of a real build decodes to a box that contains it, also with the
    /// decode's multiply-add fused (f64 product, one rounding), and stays within two steps
    /// plus a rounding of the exact one (the bound of the module docs).
    #[test]
    fn decoded_child_boxes_contain_the_exact_ones() {
        let scene = specula_scene::Scene::load(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../assets/cornell.gltf"
        ))
        .expect("cornell box");
        let (nodes, frame) = pack_bvh(&scene.bvh).expect("finite frame");
        assert_eq!(nodes.len(), scene.bvh.nodes.len());
        let mut checked = 0;
        for (g, n) in nodes.iter().zip(&scene.bvh.nodes) {
            assert_eq!(g.head[0], n.left_or_first);
            if n.is_leaf() {
                assert_eq!(g.head[1], n.count);
                continue;
            }
            let l = n.left_or_first as usize;
            for (w, c) in [
                ([g.head[2], g.head[3], g.tail[0]], &scene.bvh.nodes[l]),
                ([g.tail[1], g.tail[2], g.tail[3]], &scene.bvh.nodes[l + 1]),
            ] {
                assert!(contains(&frame, w, c), "child {l} box not contained");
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
                checked += 1;
            }
        }
        assert!(checked > 100, "only {checked} boxes checked");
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
