//! AFL++ target: see `specula_fuzz::eval_line` (fuzz/src/lib.rs) for what it requires.
fn main() {
    afl::fuzz!(|data: &[u8]| {
        specula_fuzz::eval_line(data);
    });
}
