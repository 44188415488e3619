//! Emissive triangles and the table that picks one in proportion to its power.
//!
//! Every triangle whose material has a non-zero emission is a one-sided Lambertian emitter on
//! the side of its geometric normal `(p1 − p0) × (p2 − p0)` (counter-clockwise winding, as glTF's
//! front face). Its power is Φ = π · A · L̄ with L̄ the luminance of the material's emitted
//! radiance (emission factor × strength × the emissive texture's mean, when it has one).
//!
//! Selection uses Walker's alias method with Vose's O(n) construction (Vose 1991, "A linear
//! algorithm for generating random numbers with a given distribution"; pbrt-v4 `AliasTable`):
//! one uniform picks a slot and a biased coin in O(1), which suits the GPU. The probability of an
//! emitter is `power / total_power` (its `pmf` field); the area density of a point on it is
//! `pmf / area`. Emitters are sorted by triangle index, so a renderer that hits an emissive
//! triangle finds its `pmf` (for MIS) by binary search, on the CPU with [`Emitters::pmf_of_triangle`].

use bytemuck::{Pod, Zeroable};

/// One emissive triangle (16 bytes, `#[repr(C)]`; keep in sync with the WGSL `Emitter`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Emitter {
    /// Triangle index in the scene's (BVH-ordered) triangle arrays.
    pub triangle: u32,
    /// World-space area.
    pub area: f32,
    /// Φ = π A L̄ (luminance-weighted watts).
    pub power: f32,
    /// Selection probability `power / total_power`.
    pub pmf: f32,
}

/// One slot of the alias table (8 bytes, `#[repr(C)]`): keep emitter `i` with probability
/// `prob`, else take `alias`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct AliasSlot {
    pub prob: f32,
    pub alias: u32,
}

/// All emissive triangles with their selection table.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Emitters {
    /// Sorted by `triangle`.
    pub emitters: Vec<Emitter>,
    /// Same length as `emitters`.
    pub alias: Vec<AliasSlot>,
    pub total_power: f32,
}

impl Emitters {
    /// Builds the table from `(triangle, area, power)` triples; entries with zero or
    /// non-finite power are dropped.
    pub fn new(mut items: Vec<(u32, f32, f32)>) -> Self {
        items.retain(|&(_, a, p)| p.is_finite() && p > 0.0 && a.is_finite() && a > 0.0);
        items.sort_by_key(|&(t, _, _)| t);
        let total: f64 = items.iter().map(|&(_, _, p)| f64::from(p)).sum();
        let emitters: Vec<Emitter> = items
            .iter()
            .map(|&(triangle, area, power)| Emitter {
                triangle,
                area,
                power,
                pmf: (f64::from(power) / total) as f32,
            })
            .collect();
        let alias = build_alias(
            &items
                .iter()
                .map(|&(_, _, p)| f64::from(p) / total)
                .collect::<Vec<_>>(),
        );
        Self {
            emitters,
            alias,
            total_power: total as f32,
        }
    }

    /// Number of emissive triangles.
    pub fn len(&self) -> usize {
        self.emitters.len()
    }

    /// True when the scene has no emissive triangle.
    pub fn is_empty(&self) -> bool {
        self.emitters.is_empty()
    }

    /// Picks an emitter from `u ∈ [0, 1)`: returns its index in `emitters` and its probability.
    pub fn sample(&self, u: f32) -> Option<(usize, f32)> {
        let n = self.alias.len();
        if n == 0 {
            return None;
        }
        let x = u.clamp(0.0, 1.0) * n as f32;
        let i = (x as usize).min(n - 1);
        let frac = x - i as f32;
        let slot = self.alias[i];
        let k = if frac < slot.prob {
            i
        } else {
            slot.alias as usize
        };
        Some((k, self.emitters[k].pmf))
    }

    /// Selection probability of the emitter on triangle `tri` (0 if it does not emit).
    pub fn pmf_of_triangle(&self, tri: u32) -> f32 {
        self.emitters
            .binary_search_by_key(&tri, |e| e.triangle)
            .map_or(0.0, |i| self.emitters[i].pmf)
    }
}

/// Vose's alias table for probabilities `p` (summing to 1).
fn build_alias(p: &[f64]) -> Vec<AliasSlot> {
    let n = p.len();
    let mut slots = vec![
        AliasSlot {
            prob: 1.0,
            alias: 0
        };
        n
    ];
    let scaled: Vec<f64> = p.iter().map(|&x| x * n as f64).collect();
    let mut work = scaled.clone();
    let (mut small, mut large): (Vec<usize>, Vec<usize>) = (0..n).partition(|&i| scaled[i] < 1.0);
    while let (Some(s), Some(&l)) = (small.pop(), large.last()) {
        slots[s] = AliasSlot {
            prob: work[s] as f32,
            alias: l as u32,
        };
        work[l] -= 1.0 - work[s];
        if work[l] < 1.0 {
            large.pop();
            small.push(l);
        }
    }
    for i in large.into_iter().chain(small) {
        slots[i] = AliasSlot {
            prob: 1.0,
            alias: i as u32,
        };
    }
    slots
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn alias_frequencies_match_power() {
        let e = Emitters::new(vec![
            (7, 1.0, 1.0),
            (2, 1.0, 3.0),
            (5, 2.0, 0.0),
            (9, 1.0, 6.0),
        ]);
        assert_eq!(e.len(), 3);
        assert_eq!(
            e.emitters.iter().map(|x| x.triangle).collect::<Vec<_>>(),
            vec![2, 7, 9]
        );
        let mut counts = [0usize; 3];
        let n = 100_000;
        for k in 0..n {
            let (i, pmf) = e.sample((k as f32 + 0.5) / n as f32).unwrap();
            assert_eq!(pmf, e.emitters[i].pmf);
            counts[i] += 1;
        }
        for (i, c) in counts.iter().enumerate() {
            let f = *c as f32 / n as f32;
            assert!(
                (f - e.emitters[i].pmf).abs() < 1e-3,
                "{i}: {f} vs {}",
                e.emitters[i].pmf
            );
        }
        assert_eq!(e.pmf_of_triangle(9), 0.6);
        assert_eq!(e.pmf_of_triangle(5), 0.0);
    }

    #[test]
    fn empty_table_samples_nothing() {
        assert!(Emitters::new(vec![]).sample(0.5).is_none());
    }
}
