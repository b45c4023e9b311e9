//! The page's numeric data: channels of quantised, delta-coded 32-bit integers, gzipped, in base64.
//!
//! A channel is one scalar per display frame (a coordinate of a link's position, a quaternion component, a
//! force component, a logged series). Its value `x` is stored as `round(x / scale)` (`scale`: the channel's
//! resolution, e.g. 1e-5 m for positions), `i32::MIN` standing for a value that is not finite; the frames
//! of a channel follow one another as wrapping differences of those integers, so that smooth motion gives
//! small numbers that gzip packs tightly. All channels of a run are concatenated (channel-major) as
//! little-endian bytes. The page undoes this exactly: wrapping prefix sums, then `× scale`.

use std::io::Write;

use flate2::Compression;
use flate2::write::GzEncoder;

/// The integer that stands for a value that is not finite.
pub(crate) const NOT_FINITE: i32 = i32::MIN;

/// The channels of one run, built frame-major by the caller one channel at a time.
#[derive(Debug, Default)]
pub(crate) struct Channels {
    /// Frames per channel.
    pub frames: usize,
    /// The scale of each channel.
    pub scales: Vec<f64>,
    /// Values clamped because they did not fit the channel's range.
    pub clamped: usize,
    data: Vec<i32>,
}

impl Channels {
    pub fn new(frames: usize) -> Self {
        Channels {
            frames,
            ..Default::default()
        }
    }

    /// Number of channels.
    pub fn len(&self) -> usize {
        self.scales.len()
    }

    /// Appends a channel (`values.len()` must be `frames`; shorter input is padded with non-finite values)
    /// and returns its index.
    pub fn push(&mut self, values: &[f64], scale: f64) -> usize {
        let mut prev = 0i32;
        let limit = f64::from(i32::MAX - 1);
        for k in 0..self.frames {
            let x = values.get(k).copied().unwrap_or(f64::NAN);
            let q = if x.is_finite() {
                let r = (x / scale).round();
                if r.abs() > limit {
                    self.clamped += 1;
                }
                // In range after the clamp: the cast cannot saturate.
                r.clamp(-limit, limit) as i32
            } else {
                NOT_FINITE
            };
            self.data.push(q.wrapping_sub(prev));
            prev = q;
        }
        self.scales.push(scale);
        self.scales.len() - 1
    }

    /// The little-endian bytes of every channel.
    pub fn bytes(&self) -> Vec<u8> {
        self.data.iter().flat_map(|d| d.to_le_bytes()).collect()
    }

    /// Decodes channel `c` back to values (what the page computes).
    #[cfg(test)]
    pub fn decode(&self, c: usize) -> Vec<f64> {
        let mut acc = 0i32;
        self.data[c * self.frames..(c + 1) * self.frames]
            .iter()
            .map(|d| {
                acc = acc.wrapping_add(*d);
                if acc == NOT_FINITE {
                    f64::NAN
                } else {
                    f64::from(acc) * self.scales[c]
                }
            })
            .collect()
    }
}

/// gzip (level 9) of `bytes`.
pub(crate) fn gzip(bytes: &[u8]) -> Vec<u8> {
    let mut e = GzEncoder::new(Vec::with_capacity(bytes.len() / 3), Compression::best());
    // Writing into a Vec cannot fail.
    let _ = e.write_all(bytes);
    e.finish().unwrap_or_default()
}

const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

/// Standard base64 (RFC 4648, with padding).
pub(crate) fn base64(bytes: &[u8]) -> String {
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [chunk[0], *chunk.get(1).unwrap_or(&0), *chunk.get(2).unwrap_or(&0)];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for i in 0..4 {
            if i <= chunk.len() {
                out.push(char::from(ALPHABET[((n >> (18 - 6 * i)) & 63) as usize]));
            } else {
                out.push('=');
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_of_known_strings() {
        assert_eq!(base64(b""), "");
        assert_eq!(base64(b"f"), "Zg==");
        assert_eq!(base64(b"fo"), "Zm8=");
        assert_eq!(base64(b"foo"), "Zm9v");
        assert_eq!(base64(b"foobar"), "Zm9vYmFy");
        assert_eq!(base64(&[0xff, 0xfe, 0x00]), "//4A");
    }

    #[test]
    fn channels_round_trip_to_their_resolution_with_nan_and_clamping() {
        let mut c = Channels::new(5);
        let xs = [0.123456789, -1.5, f64::NAN, 2.0e-6, f64::INFINITY];
        let a = c.push(&xs, 1e-5);
        let b = c.push(&[1e30, -1e30], 1.0);
        let back = c.decode(a);
        for (x, y) in xs.iter().zip(&back) {
            if x.is_finite() {
                assert!((x - y).abs() <= 0.5e-5 + 1e-15, "{x} {y}");
            } else {
                assert!(y.is_nan());
            }
        }
        let back = c.decode(b);
        assert_eq!(back[0], f64::from(i32::MAX - 1));
        assert_eq!(back[1], -f64::from(i32::MAX - 1));
        assert!(back[2].is_nan(), "missing frames are padded as not finite");
        assert_eq!(c.clamped, 2);
        assert_eq!(c.bytes().len(), 2 * 5 * 4);
    }

    #[test]
    fn gzip_is_a_valid_stream() {
        use std::io::Read;
        let data: Vec<u8> = (0..10_000u32).map(|i| (i % 7) as u8).collect();
        let z = gzip(&data);
        assert!(z.len() < data.len() / 10);
        let mut back = Vec::new();
        flate2::read::GzDecoder::new(z.as_slice())
            .read_to_end(&mut back)
            .unwrap();
        assert_eq!(back, data);
    }
}
