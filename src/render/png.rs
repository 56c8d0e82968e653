//! A small PNG encoder for 8-bit RGB images, with its own CRC-32, Adler-32
//! and deflate.
//!
//! References: the PNG specification (W3C, 2nd edition, 2003: signature,
//! chunk layout `length · type · data · crc`, IHDR/IDAT/IEND, filter type 0),
//! RFC 1950 (zlib stream: header `0x78 0x01`, big-endian Adler-32 trailer) and
//! RFC 1951 (deflate: stored blocks of at most 65535 bytes, and the fixed
//! Huffman code of section 3.2.6). CRC-32 is the reflected polynomial
//! `0xEDB88320` over chunk type and data (`crc32(b"IEND") = 0xAE426082`).
//!
//! [`Compression::Fixed`] is a greedy LZ77 matcher (hash chains of 3-byte
//! prefixes, window 32 KiB, lengths 3..=258) written as one final
//! fixed-Huffman block; [`Compression::Stored`] writes the bytes verbatim.
//! Every scanline uses filter type 0 (none). Invariant: the output is a
//! complete, valid PNG for any `width, height ≥ 1` with
//! `rgb.len() == 3 · width · height`.

/// How the IDAT payload is deflated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Compression {
    /// Stored (uncompressed) deflate blocks of at most 65535 bytes.
    Stored,
    /// One fixed-Huffman block with greedy LZ77 matches.
    #[default]
    Fixed,
}

/// The eight-byte PNG signature.
pub const SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0D, 0x0A, 0x1A, 0x0A];

const fn crc_table() -> [u32; 256] {
    let mut t = [0u32; 256];
    let mut i = 0;
    while i < 256 {
        let mut c = i as u32;
        let mut k = 0;
        while k < 8 {
            c = if c & 1 != 0 {
                0xEDB8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
            k += 1;
        }
        t[i] = c;
        i += 1;
    }
    t
}

static CRC_TABLE: [u32; 256] = crc_table();

/// Continues a CRC-32 (as used by PNG and zlib's `crc32`) over `bytes`;
/// start from `0`.
pub fn crc32_update(crc: u32, bytes: &[u8]) -> u32 {
    let mut c = !crc;
    for &b in bytes {
        c = CRC_TABLE[((c ^ b as u32) & 0xFF) as usize] ^ (c >> 8);
    }
    !c
}

/// CRC-32 of `bytes`.
pub fn crc32(bytes: &[u8]) -> u32 {
    crc32_update(0, bytes)
}

/// Adler-32 checksum of `bytes` (RFC 1950).
pub fn adler32(bytes: &[u8]) -> u32 {
    const MOD: u32 = 65521;
    let (mut a, mut b) = (1u32, 0u32);
    // 5552 is the largest block for which b cannot overflow u32.
    for chunk in bytes.chunks(5552) {
        for &x in chunk {
            a += x as u32;
            b += a;
        }
        a %= MOD;
        b %= MOD;
    }
    (b << 16) | a
}

/// LSB-first bit writer for deflate.
struct Bits {
    out: Vec<u8>,
    acc: u64,
    n: u32,
}

impl Bits {
    fn put(&mut self, value: u32, bits: u32) {
        debug_assert!(bits <= 32);
        self.acc |= (value as u64) << self.n;
        self.n += bits;
        while self.n >= 8 {
            self.out.push(self.acc as u8);
            self.acc >>= 8;
            self.n -= 8;
        }
    }
    /// A Huffman code, most significant code bit first.
    fn code(&mut self, code: u32, len: u32) {
        self.put(code.reverse_bits() >> (32 - len), len);
    }
    fn finish(mut self) -> Vec<u8> {
        if self.n > 0 {
            self.out.push(self.acc as u8);
        }
        self.out
    }
}

const LEN_BASE: [u16; 29] = [
    3, 4, 5, 6, 7, 8, 9, 10, 11, 13, 15, 17, 19, 23, 27, 31, 35, 43, 51, 59, 67, 83, 99, 115, 131,
    163, 195, 227, 258,
];
const LEN_EXTRA: [u8; 29] = [
    0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0,
];
const DIST_BASE: [u16; 30] = [
    1, 2, 3, 4, 5, 7, 9, 13, 17, 25, 33, 49, 65, 97, 129, 193, 257, 385, 513, 769, 1025, 1537,
    2049, 3073, 4097, 6145, 8193, 12289, 16385, 24577,
];
const DIST_EXTRA: [u8; 30] = [
    0, 0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6, 6, 7, 7, 8, 8, 9, 9, 10, 10, 11, 11, 12, 12, 13,
    13,
];

/// Writes literal/length symbol `sym` (0..=285) in the fixed code.
fn fixed_symbol(b: &mut Bits, sym: u32) {
    match sym {
        0..=143 => b.code(0x30 + sym, 8),
        144..=255 => b.code(0x190 + sym - 144, 9),
        256..=279 => b.code(sym - 256, 7),
        _ => b.code(0xC0 + sym - 280, 8),
    }
}

fn fixed_match(b: &mut Bits, len: usize, dist: usize) {
    let li = LEN_BASE.partition_point(|&x| x as usize <= len) - 1;
    fixed_symbol(b, 257 + li as u32);
    b.put((len - LEN_BASE[li] as usize) as u32, LEN_EXTRA[li] as u32);
    let di = DIST_BASE.partition_point(|&x| x as usize <= dist) - 1;
    b.code(di as u32, 5);
    b.put(
        (dist - DIST_BASE[di] as usize) as u32,
        DIST_EXTRA[di] as u32,
    );
}

/// Raw deflate of `data` as one final fixed-Huffman block.
fn deflate_fixed(data: &[u8]) -> Vec<u8> {
    const WINDOW: usize = 32768;
    const HASH_BITS: u32 = 15;
    const MAX_CHAIN: usize = 32;
    let mut b = Bits {
        out: Vec::with_capacity(data.len() / 4 + 16),
        acc: 0,
        n: 0,
    };
    b.put(1, 1); // BFINAL
    b.put(1, 2); // BTYPE = 01 (fixed)
    let hash = |i: usize| -> usize {
        let v = (data[i] as u32) | (data[i + 1] as u32) << 8 | (data[i + 2] as u32) << 16;
        (v.wrapping_mul(0x9E37_79B1) >> (32 - HASH_BITS)) as usize
    };
    let mut head = vec![usize::MAX; 1 << HASH_BITS];
    let mut prev = vec![usize::MAX; WINDOW];
    let insert = |i: usize, head: &mut [usize], prev: &mut [usize]| {
        if i + 2 < data.len() {
            let h = hash(i);
            prev[i % WINDOW] = head[h];
            head[h] = i;
        }
    };
    let mut i = 0;
    while i < data.len() {
        let mut best_len = 0;
        let mut best_dist = 0;
        if i + 2 < data.len() {
            let max_len = (data.len() - i).min(258);
            let mut cand = head[hash(i)];
            let mut chain = 0;
            while cand != usize::MAX && i - cand <= WINDOW && chain < MAX_CHAIN {
                let l = data[cand..]
                    .iter()
                    .zip(&data[i..i + max_len])
                    .take_while(|(a, b)| a == b)
                    .count();
                if l > best_len {
                    best_len = l;
                    best_dist = i - cand;
                    if l == max_len {
                        break;
                    }
                }
                let p = prev[cand % WINDOW];
                // Chains only go backwards; a stale slot points forward.
                if p == usize::MAX || p >= cand {
                    break;
                }
                cand = p;
                chain += 1;
            }
        }
        if best_len >= 3 {
            fixed_match(&mut b, best_len, best_dist);
            for k in i..i + best_len {
                insert(k, &mut head, &mut prev);
            }
            i += best_len;
        } else {
            fixed_symbol(&mut b, data[i] as u32);
            insert(i, &mut head, &mut prev);
            i += 1;
        }
    }
    fixed_symbol(&mut b, 256);
    b.finish()
}

/// Raw deflate of `data` as stored blocks of at most 65535 bytes.
fn deflate_stored(data: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(data.len() + data.len() / 65535 * 5 + 5);
    let mut chunks = data.chunks(65535).peekable();
    if chunks.peek().is_none() {
        out.extend_from_slice(&[1, 0, 0, 0xFF, 0xFF]);
    }
    while let Some(c) = chunks.next() {
        out.push(u8::from(chunks.peek().is_none())); // BFINAL, BTYPE = 00
        let len = c.len() as u16;
        out.extend_from_slice(&len.to_le_bytes());
        out.extend_from_slice(&(!len).to_le_bytes());
        out.extend_from_slice(c);
    }
    out
}

/// A zlib stream (RFC 1950) of `data`.
pub fn zlib(data: &[u8], compression: Compression) -> Vec<u8> {
    // CMF = 0x78 (deflate, 32 KiB window), FLG = 0x01 (check bits, level 0).
    let mut out = vec![0x78, 0x01];
    out.extend(match compression {
        Compression::Stored => deflate_stored(data),
        Compression::Fixed => deflate_fixed(data),
    });
    out.extend_from_slice(&adler32(data).to_be_bytes());
    out
}

fn chunk(out: &mut Vec<u8>, kind: &[u8; 4], data: &[u8]) {
    out.extend_from_slice(&(data.len() as u32).to_be_bytes());
    out.extend_from_slice(kind);
    out.extend_from_slice(data);
    out.extend_from_slice(&crc32_update(crc32(kind), data).to_be_bytes());
}

/// Encodes an 8-bit RGB image (`rgb` row-major, 3 bytes a pixel) as a PNG.
///
/// # Panics
/// If `rgb.len() != 3 * width * height` or a side is zero.
pub fn encode_rgb8(width: u32, height: u32, rgb: &[u8], compression: Compression) -> Vec<u8> {
    assert!(width > 0 && height > 0, "empty image");
    let stride = width as usize * 3;
    assert_eq!(rgb.len(), stride * height as usize, "pixel buffer size");
    let mut raw = Vec::with_capacity((stride + 1) * height as usize);
    for row in rgb.chunks(stride) {
        raw.push(0); // filter type 0
        raw.extend_from_slice(row);
    }
    let mut out = SIGNATURE.to_vec();
    let mut ihdr = Vec::with_capacity(13);
    ihdr.extend_from_slice(&width.to_be_bytes());
    ihdr.extend_from_slice(&height.to_be_bytes());
    ihdr.extend_from_slice(&[8, 2, 0, 0, 0]); // 8-bit, truecolour, deflate, filter 0, no interlace
    chunk(&mut out, b"IHDR", &ihdr);
    let z = zlib(&raw, compression);
    for part in z.chunks(1 << 20) {
        chunk(&mut out, b"IDAT", part);
    }
    chunk(&mut out, b"IEND", &[]);
    out
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Bitwise CRC-32, independent of the table.
    fn crc_bitwise(bytes: &[u8]) -> u32 {
        let mut c = 0xFFFF_FFFFu32;
        for &b in bytes {
            c ^= b as u32;
            for _ in 0..8 {
                let mask = (c & 1).wrapping_neg();
                c = (c >> 1) ^ (0xEDB8_8320 & mask);
            }
        }
        !c
    }

    /// A chunk list: (type, data).
    pub(crate) fn parse_chunks(png: &[u8]) -> Vec<([u8; 4], Vec<u8>)> {
        assert_eq!(&png[..8], &SIGNATURE);
        let mut i = 8;
        let mut out = Vec::new();
        while i < png.len() {
            let len = u32::from_be_bytes(png[i..i + 4].try_into().unwrap()) as usize;
            let kind: [u8; 4] = png[i + 4..i + 8].try_into().unwrap();
            let data = png[i + 8..i + 8 + len].to_vec();
            let crc = u32::from_be_bytes(png[i + 8 + len..i + 12 + len].try_into().unwrap());
            assert_eq!(crc, crc_bitwise(&png[i + 4..i + 8 + len]), "chunk crc");
            out.push((kind, data));
            i += 12 + len;
        }
        assert_eq!(i, png.len());
        out
    }

    struct BitReader<'a> {
        d: &'a [u8],
        pos: usize, // in bits
    }

    impl BitReader<'_> {
        fn bit(&mut self) -> u32 {
            let b = (self.d[self.pos / 8] >> (self.pos % 8)) & 1;
            self.pos += 1;
            b as u32
        }
        fn bits(&mut self, n: u32) -> u32 {
            (0..n).map(|k| self.bit() << k).sum()
        }
        /// `n` more bits appended to a Huffman code, MSB first.
        fn more(&mut self, code: u32, n: u32) -> u32 {
            (0..n).fold(code, |c, _| (c << 1) | self.bit())
        }
    }

    /// Inflates a zlib stream made of stored and fixed-Huffman blocks.
    pub(crate) fn inflate(z: &[u8]) -> Vec<u8> {
        assert_eq!(
            (z[0] as u32 * 256 + z[1] as u32) % 31,
            0,
            "zlib header check"
        );
        assert_eq!(z[0] & 0x0F, 8, "deflate method");
        let mut r = BitReader { d: &z[2..], pos: 0 };
        let mut out: Vec<u8> = Vec::new();
        loop {
            let last = r.bit();
            match r.bits(2) {
                0 => {
                    r.pos = r.pos.div_ceil(8) * 8;
                    let len = r.bits(16) as usize;
                    let nlen = r.bits(16) as usize;
                    assert_eq!(len ^ 0xFFFF, nlen);
                    let s = r.pos / 8;
                    out.extend_from_slice(&r.d[s..s + len]);
                    r.pos += len * 8;
                }
                1 => loop {
                    let c7 = r.more(0, 7);
                    let sym = if c7 <= 23 {
                        256 + c7
                    } else {
                        let c8 = r.more(c7, 1);
                        match c8 {
                            0x30..=0xBF => c8 - 0x30,
                            0xC0..=0xC7 => 280 + c8 - 0xC0,
                            _ => 144 + r.more(c8, 1) - 0x190,
                        }
                    };
                    if sym < 256 {
                        out.push(sym as u8);
                        continue;
                    }
                    if sym == 256 {
                        break;
                    }
                    let li = (sym - 257) as usize;
                    let len = LEN_BASE[li] as usize + r.bits(LEN_EXTRA[li] as u32) as usize;
                    let di = r.more(0, 5) as usize;
                    let dist = DIST_BASE[di] as usize + r.bits(DIST_EXTRA[di] as u32) as usize;
                    assert!(dist <= out.len());
                    for _ in 0..len {
                        out.push(out[out.len() - dist]);
                    }
                },
                t => panic!("block type {t}"),
            }
            if last == 1 {
                break;
            }
        }
        let s = r.pos.div_ceil(8) + 2;
        let adler = u32::from_be_bytes(z[s..s + 4].try_into().unwrap());
        assert_eq!(adler, adler32(&out));
        assert_eq!(s + 4, z.len(), "trailing bytes");
        out
    }

    /// Decodes one of our PNGs back to (width, height, rgb).
    pub(crate) fn decode(png: &[u8]) -> (u32, u32, Vec<u8>) {
        let chunks = parse_chunks(png);
        assert_eq!(&chunks[0].0, b"IHDR");
        assert_eq!(&chunks.last().unwrap().0, b"IEND");
        let h = &chunks[0].1;
        let width = u32::from_be_bytes(h[0..4].try_into().unwrap());
        let height = u32::from_be_bytes(h[4..8].try_into().unwrap());
        assert_eq!(&h[8..], &[8, 2, 0, 0, 0]);
        let z: Vec<u8> = chunks
            .iter()
            .filter(|c| &c.0 == b"IDAT")
            .flat_map(|c| c.1.clone())
            .collect();
        let raw = inflate(&z);
        let stride = width as usize * 3 + 1;
        assert_eq!(raw.len(), stride * height as usize);
        let mut rgb = Vec::new();
        for row in raw.chunks(stride) {
            assert_eq!(row[0], 0, "filter type");
            rgb.extend_from_slice(&row[1..]);
        }
        (width, height, rgb)
    }

    #[test]
    fn crc_and_adler_known_values() {
        assert_eq!(crc32(b"IEND"), 0xAE42_6082);
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
        assert_eq!(crc32(b""), 0);
        assert_eq!(adler32(b"Wikipedia"), 0x11E6_0398);
        assert_eq!(adler32(b""), 1);
        let big: Vec<u8> = (0..100_000u32).map(|i| (i * 7 + 3) as u8).collect();
        assert_eq!(crc32(&big), crc_bitwise(&big));
        assert_eq!(crc32_update(crc32(&big[..777]), &big[777..]), crc32(&big));
        // Adler against the definition with u64 sums.
        let (mut a, mut b) = (1u64, 0u64);
        for &x in &big {
            a = (a + x as u64) % 65521;
            b = (b + a) % 65521;
        }
        assert_eq!(adler32(&big), ((b << 16) | a) as u32);
    }

    #[test]
    fn tiny_png_round_trips() {
        let rgb = [
            255, 0, 0, 0, 255, 0, 0, 0, 255, 10, 20, 30, 40, 50, 60, 70, 80, 90,
        ];
        for c in [Compression::Stored, Compression::Fixed] {
            let png = encode_rgb8(3, 2, &rgb, c);
            assert_eq!(&png[..8], &[0x89, 0x50, 0x4E, 0x47, 0x0D, 0x0A, 0x1A, 0x0A]);
            let kinds: Vec<_> = parse_chunks(&png).into_iter().map(|c| c.0).collect();
            assert_eq!(kinds, vec![*b"IHDR", *b"IDAT", *b"IEND"]);
            assert_eq!(decode(&png), (3, 2, rgb.to_vec()));
        }
    }

    #[test]
    fn zlib_round_trips_many_shapes() {
        let mut cases: Vec<Vec<u8>> = vec![
            vec![],
            vec![7],
            vec![0; 70_000],
            b"abcabcabcabcabc".to_vec(),
        ];
        // Pseudo-random bytes with repeats at all distances.
        let mut s = 12345u32;
        let mut v = Vec::new();
        for i in 0..150_000usize {
            s = s.wrapping_mul(1_103_515_245).wrapping_add(12345);
            if i > 40_000 && s % 5 == 0 {
                let d = 1 + (s >> 8) as usize % 40_000;
                v.push(v[v.len() - d]);
            } else {
                v.push((s >> 16) as u8 % 16);
            }
        }
        cases.push(v);
        for data in &cases {
            for c in [Compression::Stored, Compression::Fixed] {
                assert_eq!(&inflate(&zlib(data, c)), data);
            }
        }
        // Long runs compress well.
        assert!(zlib(&cases[2], Compression::Fixed).len() < 1000);
        // Stored blocks are at most 65535 bytes: 70000 bytes need two.
        assert_eq!(
            zlib(&cases[2], Compression::Stored).len(),
            2 + 70_000 + 2 * 5 + 4
        );
    }
}
