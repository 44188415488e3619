//! AFL++ target: see `specula_fuzz` (fuzz/src/lib.rs) for what it requires.
fn main() {
    afl::fuzz!(|data: &[u8]| {
        specula_fuzz::material_json(data);
    });
}
