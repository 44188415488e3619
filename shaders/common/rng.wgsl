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

// ## Low-discrepancy samples: Owen-scrambled Sobol (Burley 2020)
// Burley, "Practical Hash-based Owen Scrambling", JCGT 9(4), 2020, listings 1–3: the first four
// Sobol dimensions (direction numbers of Joe & Kuo 2008: dimension 0 van der Corput, then the
// primitive polynomials x + 1, x² + x + 1, x³ + x + 1), each Owen-scrambled by the
// Laine–Karras hash (nested uniform scramble on the bit-reversed value), with the sample index
// itself shuffled by the same scramble. Every 4D draw of a path (`ld_next4`) is its own
// padded sequence (index shuffle and scrambles seeded by pixel, render seed and draw number),
// so dimensions of different draws are decorrelated while each draw's first 2^k samples of a
// pixel are stratified in every dimension and form a (0, k, 2)-net in its first two.
// Checked on the CPU (Python, 2^0 … 2^8 prefixes) when written.

var<private> SOBOL_DIRECTIONS: array<u32, 128> = array<u32, 128>(
    // dimension 0
    0x80000000u, 0x40000000u, 0x20000000u, 0x10000000u, 0x08000000u, 0x04000000u, 0x02000000u, 0x01000000u,
    0x00800000u, 0x00400000u, 0x00200000u, 0x00100000u, 0x00080000u, 0x00040000u, 0x00020000u, 0x00010000u,
    0x00008000u, 0x00004000u, 0x00002000u, 0x00001000u, 0x00000800u, 0x00000400u, 0x00000200u, 0x00000100u,
    0x00000080u, 0x00000040u, 0x00000020u, 0x00000010u, 0x00000008u, 0x00000004u, 0x00000002u, 0x00000001u,
    // dimension 1
    0x80000000u, 0xc0000000u, 0xa0000000u, 0xf0000000u, 0x88000000u, 0xcc000000u, 0xaa000000u, 0xff000000u,
    0x80800000u, 0xc0c00000u, 0xa0a00000u, 0xf0f00000u, 0x88880000u, 0xcccc0000u, 0xaaaa0000u, 0xffff0000u,
    0x80008000u, 0xc000c000u, 0xa000a000u, 0xf000f000u, 0x88008800u, 0xcc00cc00u, 0xaa00aa00u, 0xff00ff00u,
    0x80808080u, 0xc0c0c0c0u, 0xa0a0a0a0u, 0xf0f0f0f0u, 0x88888888u, 0xccccccccu, 0xaaaaaaaau, 0xffffffffu,
    // dimension 2
    0x80000000u, 0xc0000000u, 0x60000000u, 0x90000000u, 0xe8000000u, 0x5c000000u, 0x8e000000u, 0xc5000000u,
    0x68800000u, 0x9cc00000u, 0xee600000u, 0x55900000u, 0x80680000u, 0xc09c0000u, 0x60ee0000u, 0x90550000u,
    0xe8808000u, 0x5cc0c000u, 0x8e606000u, 0xc5909000u, 0x6868e800u, 0x9c9c5c00u, 0xeeee8e00u, 0x5555c500u,
    0x8000e880u, 0xc0005cc0u, 0x60008e60u, 0x9000c590u, 0xe8006868u, 0x5c009c9cu, 0x8e00eeeeu, 0xc5005555u,
    // dimension 3
    0x80000000u, 0xc0000000u, 0x20000000u, 0x50000000u, 0xf8000000u, 0x74000000u, 0xa2000000u, 0x93000000u,
    0xd8800000u, 0x25400000u, 0x59e00000u, 0xe6d00000u, 0x78080000u, 0xb40c0000u, 0x82020000u, 0xc3050000u,
    0x208f8000u, 0x51474000u, 0xfbea2000u, 0x75d93000u, 0xa0858800u, 0x914e5400u, 0xdbe79e00u, 0x25db6d00u,
    0x58800080u, 0xe54000c0u, 0x79e00020u, 0xb6d00050u, 0x800800f8u, 0xc00c0074u, 0x200200a2u, 0x50050093u,
);

// Laine–Karras permutation (Burley 2020 listing 1, his improved constants).
fn laine_karras(x_in: u32, seed: u32) -> u32 {
    var x = x_in + seed;
    x ^= x * 0x6c50b47cu;
    x ^= x * 0xb82f1e52u;
    x ^= x * 0xc7afe638u;
    x ^= x * 0x8d22f6e6u;
    return x;
}

// Owen scrambling of a 32-bit fixed-point value (Burley 2020 listing 2).
fn nested_uniform_scramble(x: u32, seed: u32) -> u32 {
    return reverseBits(laine_karras(reverseBits(x), seed));
}

// Sobol dimensions 1–3 of point `index`, 32-bit fixed point (dimension 0 is
// reverseBits(index)), one pass over the index bits.
fn sobol3_u32(index: u32) -> vec3<u32> {
    var v = vec3<u32>(0u);
    var i = index;
    var b = 32u;
    while i != 0u {
        if (i & 1u) != 0u {
            v ^= vec3<u32>(SOBOL_DIRECTIONS[b], SOBOL_DIRECTIONS[b + 32u], SOBOL_DIRECTIONS[b + 64u]);
        }
        i >>= 1u;
        b += 1u;
    }
    return v;
}

// Four low-discrepancy uniforms in [0, 1) for the next draw: the key's z is the sample index,
// (x, y, w) with the draw number seed the scrambles (Burley 2020 listing 3). `independent`:
// plain Monte Carlo instead, the hash of (key, draw number) alone.
fn ld_next4(rng: ptr<function, Rng>, independent: bool) -> vec4<f32> {
    let k = (*rng).key;
    if independent {
        return rng_next4(rng);
    }
    let h = pcg4d(vec4<u32>(k.x, k.y, k.w, (*rng).dim * 0x9e3779b9u + 0x7f4a7c15u));
    (*rng).dim += 1u;
    let index = nested_uniform_scramble(k.z, h.x);
    let s4 = laine_karras(h.x ^ h.y, 0x68bc21ebu);
    let v = sobol3_u32(index);
    // Dimension 0: the scramble of reverseBits(index) is reverseBits(laine_karras(index)).
    let u = vec4<u32>(
        reverseBits(laine_karras(index, h.y)),
        nested_uniform_scramble(v.x, h.z),
        nested_uniform_scramble(v.y, h.w),
        nested_uniform_scramble(v.z, s4),
    );
    return vec4<f32>(u >> vec4<u32>(8u)) * (1.0 / 16777216.0);
}
