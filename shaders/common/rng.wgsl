// Counter-based random numbers: pcg4d (Jarzynski & Olano 2020, "Hash Functions for GPU
// Rendering", JCGT 9(3)) of a 4D key (e.g. pixel x, pixel y, sample index, seed) and a
// dimension counter, so a value depends on nothing but its coordinates.

fn pcg4d(v_in: vec4<u32>) -> vec4<u32> {
    var v = v_in * 1664525u + 1013904223u;
    v.x += v.y * v.w;
    v.y += v.z * v.x;
    v.z += v.x * v.y;
    v.w += v.y * v.z;
    v = v ^ (v >> vec4<u32>(16u));
    v.x += v.y * v.w;
    v.y += v.z * v.x;
    v.z += v.x * v.y;
    v.w += v.y * v.z;
    return v;
}

struct Rng {
    key: vec4<u32>,
    dim: u32,
}

// Four uniforms in [0, 1) for the next dimension.
fn rng_next4(rng: ptr<function, Rng>) -> vec4<f32> {
    let k = (*rng).key;
    let h = pcg4d(vec4<u32>(k.x, k.y, k.z, k.w ^ ((*rng).dim * 0x9e3779b9u)));
    (*rng).dim += 1u;
    return vec4<f32>(h >> vec4<u32>(8u)) * (1.0 / 16777216.0);
}
