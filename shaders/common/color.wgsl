// Colour: the sRGB transfer function and Rec. 709 luminance (linear RGB).
// Rust: crates/gpu/src/output.rs (srgb_encode), crates/gpu/src/pathtrace/image.rs (luminance).

// sRGB decoding (IEC 61966-2-1), per channel.
fn srgb_decode(c: vec3<f32>) -> vec3<f32> {
    return select(pow((c + 0.055) / 1.055, vec3<f32>(2.4)), c / 12.92, c <= vec3<f32>(0.04045));
}


// Rec. 709 luminance of linear RGB.
fn luminance(c: vec3<f32>) -> f32 {
    return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z;
}

