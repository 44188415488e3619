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

// Sobol dimensions 1–3 (dimension 0 is reverseBits(index)), 32-bit fixed point, by index nibble:
// entry 16·j + m is the XOR of the direction numbers v_{4j+b} of the bits b set in m (Joe & Kuo
// 2008: primitive polynomials x + 1, x² + x + 1, x³ + x + 1 with initial m = (1), (1, 3),
// (1, 3, 1); v_k = m_k · 2^(32−k−1) and the recurrence of Bratley & Fox 1988), so a point is the
// XOR of 8 entries instead of one per set bit of a 32-bit index. The crate test
// `sobol_nibble_table_matches_direction_numbers` rebuilds this table from the polynomials.
var<private> SOBOL_NIBBLES: array<vec3<u32>, 128> = array<vec3<u32>, 128>(
    // index bits 0–3
    vec3<u32>(0x00000000u, 0x00000000u, 0x00000000u), vec3<u32>(0x80000000u, 0x80000000u, 0x80000000u),
    vec3<u32>(0xc0000000u, 0xc0000000u, 0xc0000000u), vec3<u32>(0x40000000u, 0x40000000u, 0x40000000u),
    vec3<u32>(0xa0000000u, 0x60000000u, 0x20000000u), vec3<u32>(0x20000000u, 0xe0000000u, 0xa0000000u),
    vec3<u32>(0x60000000u, 0xa0000000u, 0xe0000000u), vec3<u32>(0xe0000000u, 0x20000000u, 0x60000000u),
    vec3<u32>(0xf0000000u, 0x90000000u, 0x50000000u), vec3<u32>(0x70000000u, 0x10000000u, 0xd0000000u),
    vec3<u32>(0x30000000u, 0x50000000u, 0x90000000u), vec3<u32>(0xb0000000u, 0xd0000000u, 0x10000000u),
    vec3<u32>(0x50000000u, 0xf0000000u, 0x70000000u), vec3<u32>(0xd0000000u, 0x70000000u, 0xf0000000u),
    vec3<u32>(0x90000000u, 0x30000000u, 0xb0000000u), vec3<u32>(0x10000000u, 0xb0000000u, 0x30000000u),
    // index bits 4–7
    vec3<u32>(0x00000000u, 0x00000000u, 0x00000000u), vec3<u32>(0x88000000u, 0xe8000000u, 0xf8000000u),
    vec3<u32>(0xcc000000u, 0x5c000000u, 0x74000000u), vec3<u32>(0x44000000u, 0xb4000000u, 0x8c000000u),
    vec3<u32>(0xaa000000u, 0x8e000000u, 0xa2000000u), vec3<u32>(0x22000000u, 0x66000000u, 0x5a000000u),
    vec3<u32>(0x66000000u, 0xd2000000u, 0xd6000000u), vec3<u32>(0xee000000u, 0x3a000000u, 0x2e000000u),
    vec3<u32>(0xff000000u, 0xc5000000u, 0x93000000u), vec3<u32>(0x77000000u, 0x2d000000u, 0x6b000000u),
    vec3<u32>(0x33000000u, 0x99000000u, 0xe7000000u), vec3<u32>(0xbb000000u, 0x71000000u, 0x1f000000u),
    vec3<u32>(0x55000000u, 0x4b000000u, 0x31000000u), vec3<u32>(0xdd000000u, 0xa3000000u, 0xc9000000u),
    vec3<u32>(0x99000000u, 0x17000000u, 0x45000000u), vec3<u32>(0x11000000u, 0xff000000u, 0xbd000000u),
    // index bits 8–11
    vec3<u32>(0x00000000u, 0x00000000u, 0x00000000u), vec3<u32>(0x80800000u, 0x68800000u, 0xd8800000u),
    vec3<u32>(0xc0c00000u, 0x9cc00000u, 0x25400000u), vec3<u32>(0x40400000u, 0xf4400000u, 0xfdc00000u),
    vec3<u32>(0xa0a00000u, 0xee600000u, 0x59e00000u), vec3<u32>(0x20200000u, 0x86e00000u, 0x81600000u),
    vec3<u32>(0x60600000u, 0x72a00000u, 0x7ca00000u), vec3<u32>(0xe0e00000u, 0x1a200000u, 0xa4200000u),
    vec3<u32>(0xf0f00000u, 0x55900000u, 0xe6d00000u), vec3<u32>(0x70700000u, 0x3d100000u, 0x3e500000u),
    vec3<u32>(0x30300000u, 0xc9500000u, 0xc3900000u), vec3<u32>(0xb0b00000u, 0xa1d00000u, 0x1b100000u),
    vec3<u32>(0x50500000u, 0xbbf00000u, 0xbf300000u), vec3<u32>(0xd0d00000u, 0xd3700000u, 0x67b00000u),
    vec3<u32>(0x90900000u, 0x27300000u, 0x9a700000u), vec3<u32>(0x10100000u, 0x4fb00000u, 0x42f00000u),
    // index bits 12–15
    vec3<u32>(0x00000000u, 0x00000000u, 0x00000000u), vec3<u32>(0x88880000u, 0x80680000u, 0x78080000u),
    vec3<u32>(0xcccc0000u, 0xc09c0000u, 0xb40c0000u), vec3<u32>(0x44440000u, 0x40f40000u, 0xcc040000u),
    vec3<u32>(0xaaaa0000u, 0x60ee0000u, 0x82020000u), vec3<u32>(0x22220000u, 0xe0860000u, 0xfa0a0000u),
    vec3<u32>(0x66660000u, 0xa0720000u, 0x360e0000u), vec3<u32>(0xeeee0000u, 0x201a0000u, 0x4e060000u),
    vec3<u32>(0xffff0000u, 0x90550000u, 0xc3050000u), vec3<u32>(0x77770000u, 0x103d0000u, 0xbb0d0000u),
    vec3<u32>(0x33330000u, 0x50c90000u, 0x77090000u), vec3<u32>(0xbbbb0000u, 0xd0a10000u, 0x0f010000u),
    vec3<u32>(0x55550000u, 0xf0bb0000u, 0x41070000u), vec3<u32>(0xdddd0000u, 0x70d30000u, 0x390f0000u),
    vec3<u32>(0x99990000u, 0x30270000u, 0xf50b0000u), vec3<u32>(0x11110000u, 0xb04f0000u, 0x8d030000u),
    // index bits 16–19
    vec3<u32>(0x00000000u, 0x00000000u, 0x00000000u), vec3<u32>(0x80008000u, 0xe8808000u, 0x208f8000u),
    vec3<u32>(0xc000c000u, 0x5cc0c000u, 0x51474000u), vec3<u32>(0x40004000u, 0xb4404000u, 0x71c8c000u),
    vec3<u32>(0xa000a000u, 0x8e606000u, 0xfbea2000u), vec3<u32>(0x20002000u, 0x66e0e000u, 0xdb65a000u),
    vec3<u32>(0x60006000u, 0xd2a0a000u, 0xaaad6000u), vec3<u32>(0xe000e000u, 0x3a202000u, 0x8a22e000u),
    vec3<u32>(0xf000f000u, 0xc5909000u, 0x75d93000u), vec3<u32>(0x70007000u, 0x2d101000u, 0x5556b000u),
    vec3<u32>(0x30003000u, 0x99505000u, 0x249e7000u), vec3<u32>(0xb000b000u, 0x71d0d000u, 0x0411f000u),
    vec3<u32>(0x50005000u, 0x4bf0f000u, 0x8e331000u), vec3<u32>(0xd000d000u, 0xa3707000u, 0xaebc9000u),
    vec3<u32>(0x90009000u, 0x17303000u, 0xdf745000u), vec3<u32>(0x10001000u, 0xffb0b000u, 0xfffbd000u),
    // index bits 20–23
    vec3<u32>(0x00000000u, 0x00000000u, 0x00000000u), vec3<u32>(0x88008800u, 0x6868e800u, 0xa0858800u),
    vec3<u32>(0xcc00cc00u, 0x9c9c5c00u, 0x914e5400u), vec3<u32>(0x44004400u, 0xf4f4b400u, 0x31cbdc00u),
    vec3<u32>(0xaa00aa00u, 0xeeee8e00u, 0xdbe79e00u), vec3<u32>(0x22002200u, 0x86866600u, 0x7b621600u),
    vec3<u32>(0x66006600u, 0x7272d200u, 0x4aa9ca00u), vec3<u32>(0xee00ee00u, 0x1a1a3a00u, 0xea2c4200u),
    vec3<u32>(0xff00ff00u, 0x5555c500u, 0x25db6d00u), vec3<u32>(0x77007700u, 0x3d3d2d00u, 0x855ee500u),
    vec3<u32>(0x33003300u, 0xc9c99900u, 0xb4953900u), vec3<u32>(0xbb00bb00u, 0xa1a17100u, 0x1410b100u),
    vec3<u32>(0x55005500u, 0xbbbb4b00u, 0xfe3cf300u), vec3<u32>(0xdd00dd00u, 0xd3d3a300u, 0x5eb97b00u),
    vec3<u32>(0x99009900u, 0x27271700u, 0x6f72a700u), vec3<u32>(0x11001100u, 0x4f4fff00u, 0xcff72f00u),
    // index bits 24–27
    vec3<u32>(0x00000000u, 0x00000000u, 0x00000000u), vec3<u32>(0x80808080u, 0x8000e880u, 0x58800080u),
    vec3<u32>(0xc0c0c0c0u, 0xc0005cc0u, 0xe54000c0u), vec3<u32>(0x40404040u, 0x4000b440u, 0xbdc00040u),
    vec3<u32>(0xa0a0a0a0u, 0x60008e60u, 0x79e00020u), vec3<u32>(0x20202020u, 0xe00066e0u, 0x216000a0u),
    vec3<u32>(0x60606060u, 0xa000d2a0u, 0x9ca000e0u), vec3<u32>(0xe0e0e0e0u, 0x20003a20u, 0xc4200060u),
    vec3<u32>(0xf0f0f0f0u, 0x9000c590u, 0xb6d00050u), vec3<u32>(0x70707070u, 0x10002d10u, 0xee5000d0u),
    vec3<u32>(0x30303030u, 0x50009950u, 0x53900090u), vec3<u32>(0xb0b0b0b0u, 0xd00071d0u, 0x0b100010u),
    vec3<u32>(0x50505050u, 0xf0004bf0u, 0xcf300070u), vec3<u32>(0xd0d0d0d0u, 0x7000a370u, 0x97b000f0u),
    vec3<u32>(0x90909090u, 0x30001730u, 0x2a7000b0u), vec3<u32>(0x10101010u, 0xb000ffb0u, 0x72f00030u),
    // index bits 28–31
    vec3<u32>(0x00000000u, 0x00000000u, 0x00000000u), vec3<u32>(0x88888888u, 0xe8006868u, 0x800800f8u),
    vec3<u32>(0xccccccccu, 0x5c009c9cu, 0xc00c0074u), vec3<u32>(0x44444444u, 0xb400f4f4u, 0x4004008cu),
    vec3<u32>(0xaaaaaaaau, 0x8e00eeeeu, 0x200200a2u), vec3<u32>(0x22222222u, 0x66008686u, 0xa00a005au),
    vec3<u32>(0x66666666u, 0xd2007272u, 0xe00e00d6u), vec3<u32>(0xeeeeeeeeu, 0x3a001a1au, 0x6006002eu),
    vec3<u32>(0xffffffffu, 0xc5005555u, 0x50050093u), vec3<u32>(0x77777777u, 0x2d003d3du, 0xd00d006bu),
    vec3<u32>(0x33333333u, 0x9900c9c9u, 0x900900e7u), vec3<u32>(0xbbbbbbbbu, 0x7100a1a1u, 0x1001001fu),
    vec3<u32>(0x55555555u, 0x4b00bbbbu, 0x70070031u), vec3<u32>(0xddddddddu, 0xa300d3d3u, 0xf00f00c9u),
    vec3<u32>(0x99999999u, 0x17002727u, 0xb00b0045u), vec3<u32>(0x11111111u, 0xff004f4fu, 0x300300bdu),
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
// reverseBits(index)): the XOR over the index's 8 nibbles of SOBOL_NIBBLES.
fn sobol3_u32(index: u32) -> vec3<u32> {
    var v = vec3<u32>(0u);
    for (var j = 0u; j < 8u; j += 1u) {
        v ^= SOBOL_NIBBLES[16u * j + ((index >> (4u * j)) & 15u)];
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
