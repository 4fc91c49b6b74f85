//! The mutation of a real serialised state by fuzz bytes, shared by the state fuzz targets and
//! their regression replay (`tests/tests/fuzz_regressions/`).
//!
//! Layout of `fuzz`: two bytes (little endian) `cut`: when `cut < 0x8000` the state is cut to
//! `cut · len / 0x8000` bytes, else kept whole; then up to 16 records of four bytes, a position
//! (24 bits, little endian, taken modulo the length) and a byte XORed into the state there (an
//! XOR with any byte sets the byte to any value). What follows the records is appended.

/// `base` mutated as `fuzz` says (see the module docs).
pub fn mutate(base: &[u8], fuzz: &[u8]) -> Vec<u8> {
    let mut out = base.to_vec();
    let (cut, mut rest) = match fuzz {
        [a, b, rest @ ..] => (u16::from_le_bytes([*a, *b]), rest),
        _ => (0xFFFF, fuzz),
    };
    let mut records = 0;
    while let [a, b, c, x, more @ ..] = rest {
        if records == 16 {
            break;
        }
        if !out.is_empty() {
            let at = u32::from_le_bytes([*a, *b, *c, 0]) as usize % out.len();
            out[at] ^= *x;
        }
        rest = more;
        records += 1;
    }
    if cut < 0x8000 {
        out.truncate(usize::from(cut) * base.len() / 0x8000);
    }
    out.extend_from_slice(rest);
    out
}
