//! PNG files for [`GrayImage`]: the camera images of the plates domain are stored in
//! `datasets/` as 8-bit greyscale PNGs, and `taskrepair datasets` must regenerate them
//! bit for bit.
//!
//! Determinism: the encoder's settings are fixed here (one filter for every row, one
//! zlib level) instead of the `png` crate's adaptive defaults, and the crate is pinned
//! (`png = "=0.18.1"`; its deflate back end is pinned by `Cargo.lock`), because the
//! crate documents that what a compression level produces may change between
//! semver-compatible releases. No metadata chunk (time, gamma, text) is written, so
//! equal pixels give equal bytes.
//!
//! Reading accepts 8-bit greyscale only (what [`GrayImage::to_png`] writes, interlaced
//! or not) and turns every failure into an [`ImageError`], never a panic; what a file
//! may cost is bounded by [`MAX_PIXELS`] and the decoder's allocation limit.

use super::GrayImage;
use png::{BitDepth, ColorType, Decoder, Limits, Transformations};
use std::io::Cursor;
use thiserror::Error;

/// The largest image [`GrayImage::from_png`] reads (16 Mi pixels, far above 120 × 72).
pub const MAX_PIXELS: usize = 1 << 24;

/// The eight bytes every PNG file starts with.
const SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', b'\r', b'\n', 0x1a, b'\n'];

/// The row filter used for every row: fixed, so the output does not depend on the
/// adaptive filter's heuristics. `Sub` suits the table texture's horizontal grain.
const FILTER: png::Filter = png::Filter::Sub;

/// The zlib level (flate2, miniz_oxide back end): fixed for the same reason.
const DEFLATE_LEVEL: u8 = 6;

/// Why a PNG could not be written or read.
#[derive(Clone, Debug, PartialEq, Eq, Error)]
pub enum ImageError {
    /// The bytes do not start with the PNG signature.
    #[error("not a PNG file (the PNG signature is missing)")]
    NotPng,
    /// The file ends before the image data does.
    #[error("the PNG file is truncated")]
    Truncated,
    /// A valid PNG of another pixel format.
    #[error("the PNG is {color} at {bits} bits per sample; only 8-bit greyscale is read")]
    WrongColorType {
        /// The colour type, as the `png` crate names it.
        color: String,
        /// Bits per sample.
        bits: u8,
    },
    /// Width times height is zero or above [`MAX_PIXELS`].
    #[error("the PNG is {width} x {height} pixels; at most {MAX_PIXELS} pixels are read")]
    TooLarge {
        /// Width in pixels.
        width: u32,
        /// Height in pixels.
        height: u32,
    },
    /// Any other malformation the decoder found (bad CRC, bad chunk order, bad
    /// compressed data, …), with its message.
    #[error("the PNG file is corrupt: {0}")]
    Corrupt(String),
    /// A [`GrayImage`] to write whose pixel count is not width × height, or with a zero
    /// or over-large side.
    #[error("cannot write a {width} x {height} image with {pixels} pixels")]
    BadImage {
        /// Its width.
        width: usize,
        /// Its height.
        height: usize,
        /// The length of its pixel buffer.
        pixels: usize,
    },
}

fn color_name(c: ColorType) -> String {
    format!("{c:?}").to_lowercase()
}

fn from_decoding(e: png::DecodingError) -> ImageError {
    match e {
        png::DecodingError::IoError(io) if io.kind() == std::io::ErrorKind::UnexpectedEof => {
            ImageError::Truncated
        }
        png::DecodingError::LimitsExceeded => {
            ImageError::Corrupt("it needs too much memory".into())
        }
        other => ImageError::Corrupt(other.to_string()),
    }
}

impl GrayImage {
    /// The image as an 8-bit greyscale PNG, byte for byte the same for the same pixels
    /// (see the module comment). An inconsistent image (pixel count not width × height,
    /// or a zero side) gives no bytes, which [`GrayImage::from_png`] rejects; use
    /// [`GrayImage::try_to_png`] to get the reason.
    pub fn to_png(&self) -> Vec<u8> {
        self.try_to_png().unwrap_or_default()
    }

    /// [`GrayImage::to_png`] with the reason it failed, if it did.
    pub fn try_to_png(&self) -> Result<Vec<u8>, ImageError> {
        let bad = || ImageError::BadImage {
            width: self.width,
            height: self.height,
            pixels: self.pixels.len(),
        };
        let n = self.width.checked_mul(self.height).ok_or_else(bad)?;
        if n == 0 || n != self.pixels.len() {
            return Err(bad());
        }
        let w = u32::try_from(self.width).map_err(|_| bad())?;
        let h = u32::try_from(self.height).map_err(|_| bad())?;
        let mut out = Vec::with_capacity(n + 256);
        {
            let mut enc = png::Encoder::new(&mut out, w, h);
            enc.set_color(ColorType::Grayscale);
            enc.set_depth(BitDepth::Eight);
            enc.set_filter(FILTER);
            enc.set_deflate_compression(png::DeflateCompression::Level(DEFLATE_LEVEL));
            // Writing into a Vec cannot fail for I/O reasons; the checks above rule
            // out the format errors, so what remains is reported, not unwrapped.
            let enc_err = |e: png::EncodingError| ImageError::Corrupt(e.to_string());
            let mut writer = enc.write_header().map_err(enc_err)?;
            writer.write_image_data(&self.pixels).map_err(enc_err)?;
            writer.finish().map_err(enc_err)?;
        }
        Ok(out)
    }

    /// Reads an 8-bit greyscale PNG.
    pub fn from_png(bytes: &[u8]) -> Result<GrayImage, ImageError> {
        if bytes.len() < SIGNATURE.len() {
            // A prefix of the signature is a cut-off PNG; anything else is not one.
            return Err(if SIGNATURE.starts_with(bytes) && !bytes.is_empty() {
                ImageError::Truncated
            } else {
                ImageError::NotPng
            });
        }
        if bytes[..SIGNATURE.len()] != SIGNATURE {
            return Err(ImageError::NotPng);
        }
        let limits = Limits {
            bytes: 4 * MAX_PIXELS,
        };
        let mut dec = Decoder::new_with_limits(Cursor::new(bytes), limits);
        dec.set_transformations(Transformations::IDENTITY);
        // The header alone first, so that size and format are refused before the
        // decoder reads on or allocates anything for the pixels.
        let (width, height, color, depth) = {
            let info = dec.read_header_info().map_err(from_decoding)?;
            (info.width, info.height, info.color_type, info.bit_depth)
        };
        if color != ColorType::Grayscale || depth != BitDepth::Eight {
            return Err(ImageError::WrongColorType {
                color: color_name(color),
                bits: depth as u8,
            });
        }
        let pixels = (width as usize).checked_mul(height as usize);
        let n = match pixels {
            Some(n) if n > 0 && n <= MAX_PIXELS => n,
            _ => return Err(ImageError::TooLarge { width, height }),
        };
        let mut reader = dec.read_info().map_err(from_decoding)?;
        let size = reader.output_buffer_size().unwrap_or(n);
        if size != n {
            // 8-bit greyscale without transformations is one byte per pixel.
            return Err(ImageError::Corrupt(format!(
                "expected {n} bytes of pixels, the decoder wants {size}"
            )));
        }
        let mut buf = vec![0u8; n];
        let frame = reader.next_frame(&mut buf).map_err(from_decoding)?;
        buf.truncate(frame.buffer_size());
        if buf.len() != n {
            return Err(ImageError::Truncated);
        }
        // Read on to IEND: a file cut after its pixel data is still a cut file.
        reader.finish().map_err(from_decoding)?;
        Ok(GrayImage {
            width: width as usize,
            height: height as usize,
            pixels: buf,
        })
    }
}

/// Decodes the example images `predicates` name, from PNG files relative to the
/// folder they were read from (the current folder for predicates made in memory);
/// files beyond [`super::dataset::MAX_IMAGE_BYTES`] are refused.
pub fn load_predicate_images(
    predicates: &mut crate::skills::Predicates,
) -> Result<(), crate::skills::ModelError> {
    let dir = predicates.folder().unwrap_or_default();
    predicates.load_images(&mut |name| {
        let path = dir.join(name);
        let bytes = std::fs::File::open(&path)
            .and_then(|f| {
                let mut b = Vec::new();
                std::io::Read::read_to_end(
                    &mut std::io::Read::take(f, super::dataset::MAX_IMAGE_BYTES + 1),
                    &mut b,
                )?;
                Ok(b)
            })
            .map_err(|e| format!("{}: {e}", path.display()))?;
        if bytes.len() as u64 > super::dataset::MAX_IMAGE_BYTES {
            return Err(format!(
                "{}: more than {} bytes",
                path.display(),
                super::dataset::MAX_IMAGE_BYTES
            ));
        }
        let im = GrayImage::from_png(&bytes).map_err(|e| format!("{}: {e}", path.display()))?;
        Ok(crate::skills::predicates::ExampleImage {
            width: im.width,
            height: im.height,
            pixels: im.pixels,
        })
    })
}

/// Decodes the example images `predicates` name from a task's images in memory
/// ([`super::TaskFile::images`]).
pub fn load_task_images(
    predicates: &mut crate::skills::Predicates,
    images: &[(String, GrayImage)],
) -> Result<(), crate::skills::ModelError> {
    predicates.load_images(&mut |name| {
        images
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, im)| crate::skills::predicates::ExampleImage {
                width: im.width,
                height: im.height,
                pixels: im.pixels.clone(),
            })
            .ok_or_else(|| format!("the task has no image `{name}`"))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn noisy(width: usize, height: usize, seed: u64) -> GrayImage {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        GrayImage {
            width,
            height,
            pixels: (0..width * height).map(|_| rng.gen()).collect(),
        }
    }

    #[test]
    fn round_trip_is_exact_and_deterministic() {
        for (w, h, seed) in [(120, 72, 1), (1, 1, 2), (7, 3, 3), (300, 1, 4)] {
            let img = noisy(w, h, seed);
            let bytes = img.to_png();
            assert_eq!(&bytes[..8], &SIGNATURE);
            assert_eq!(GrayImage::from_png(&bytes).as_ref(), Ok(&img));
            assert_eq!(img.to_png(), bytes, "same pixels, same bytes");
        }
    }

    #[test]
    fn fixed_output_for_a_fixed_image() {
        // A change of the png crate, its deflate back end or our settings shows here
        // first, before the datasets test fails on hundreds of files.
        let img = GrayImage {
            width: 4,
            height: 2,
            pixels: vec![0, 10, 20, 30, 255, 128, 64, 1],
        };
        let hex: String = img.to_png().iter().map(|b| format!("{b:02x}")).collect();
        assert_eq!(hex, include_str!("image_fixture.hex").trim());
    }

    #[test]
    fn inconsistent_images_are_refused() {
        let img = GrayImage {
            width: 3,
            height: 3,
            pixels: vec![0; 8],
        };
        assert!(matches!(img.try_to_png(), Err(ImageError::BadImage { .. })));
        assert!(img.to_png().is_empty());
        let empty = GrayImage {
            width: 0,
            height: 5,
            pixels: vec![],
        };
        assert!(empty.try_to_png().is_err());
    }

    #[test]
    fn garbage_gives_errors_not_panics() {
        assert_eq!(GrayImage::from_png(b""), Err(ImageError::NotPng));
        assert_eq!(GrayImage::from_png(b"GIF89a..."), Err(ImageError::NotPng));
        assert_eq!(
            GrayImage::from_png(&SIGNATURE[..5]),
            Err(ImageError::Truncated)
        );
        let good = noisy(40, 30, 7).to_png();
        // Every cut of a valid file is an error (truncated or corrupt), never a panic.
        for cut in 0..good.len() {
            let r = GrayImage::from_png(&good[..cut]);
            assert!(r.is_err(), "cut at {cut} decoded");
        }
        assert_eq!(
            GrayImage::from_png(&good[..good.len() / 2]),
            Err(ImageError::Truncated)
        );
        // Random bytes after a valid signature, and single flipped bytes.
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        for _ in 0..200 {
            let mut b = SIGNATURE.to_vec();
            let n = rng.gen_range(0..200);
            b.extend((0..n).map(|_| rng.gen::<u8>()));
            assert!(GrayImage::from_png(&b).is_err());
        }
        for _ in 0..300 {
            let mut b = good.clone();
            let i = rng.gen_range(8..b.len());
            b[i] ^= 1 << rng.gen_range(0..8);
            // A flip may hit a byte the decoder does not check (none here: every chunk
            // has a CRC), so only "no panic" and "no wrong size" are asserted.
            if let Ok(img) = GrayImage::from_png(&b) {
                assert_eq!(img.pixels.len(), img.width * img.height);
            }
        }
    }

    /// CRC-32 (IEEE), bit by bit: enough to forge a header in a test.
    fn crc32(bytes: &[u8]) -> u32 {
        let mut c = 0xFFFF_FFFFu32;
        for &b in bytes {
            c ^= u32::from(b);
            for _ in 0..8 {
                c = if c & 1 != 0 {
                    (c >> 1) ^ 0xEDB8_8320
                } else {
                    c >> 1
                };
            }
        }
        !c
    }

    #[test]
    fn huge_declared_sizes_are_refused_without_allocating() {
        // A valid IHDR for a 2^20 x 2^20 greyscale image, then nothing.
        let mut chunk = b"IHDR".to_vec();
        chunk.extend((1u32 << 20).to_be_bytes());
        chunk.extend((1u32 << 20).to_be_bytes());
        chunk.extend([8, 0, 0, 0, 0]);
        let mut b = SIGNATURE.to_vec();
        b.extend(13u32.to_be_bytes());
        b.extend(&chunk);
        b.extend(crc32(&chunk).to_be_bytes());
        let r = GrayImage::from_png(&b);
        assert!(matches!(r, Err(ImageError::TooLarge { .. })), "{r:?}");
        // Our own writer's IHDR checks out with this CRC, so the forgery is a real header.
        let good = noisy(3, 2, 1).to_png();
        assert_eq!(crc32(&good[12..29]).to_be_bytes(), good[29..33]);
    }

    #[test]
    fn other_pixel_formats_are_named() {
        let mut out = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut out, 2, 2);
            enc.set_color(ColorType::Rgb);
            enc.set_depth(BitDepth::Eight);
            let mut w = enc.write_header().expect("header");
            w.write_image_data(&[0; 12]).expect("data");
        }
        assert_eq!(
            GrayImage::from_png(&out),
            Err(ImageError::WrongColorType {
                color: "rgb".into(),
                bits: 8
            })
        );
        let mut out16 = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut out16, 2, 2);
            enc.set_color(ColorType::Grayscale);
            enc.set_depth(BitDepth::Sixteen);
            let mut w = enc.write_header().expect("header");
            w.write_image_data(&[0; 8]).expect("data");
        }
        assert!(matches!(
            GrayImage::from_png(&out16),
            Err(ImageError::WrongColorType { bits: 16, .. })
        ));
    }
}
