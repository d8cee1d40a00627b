//! The camera image of a latent plates state: a 120 × 72 greyscale picture of the
//! table from above, as `domains.md` describes it.
//!
//! * The table is a fixed wood texture (planks with seams and grain), a pure function
//!   of the pixel position, so it is the same in every image.
//! * The blue square (side 12 px) and the green oval (semi-axes 9 × 6 px) are filled
//!   shapes of different grey levels (blue is dark in grey, green light), centred at the
//!   state's positions.
//! * Every image gets one global brightness change (uniform in ±[`BRIGHTNESS`] grey
//!   levels, the camera's exposure) and per-pixel noise of sd [`NOISE_SD`].
//!
//! Randomness is drawn in a fixed order (brightness, then one noise value per pixel, row
//! by row) and uses no transcendental functions (see `super::bell`), so a seed gives
//! the same image on every platform.

use super::{bell, HEIGHT, WIDTH};
use crate::domains::GrayImage;
use crate::skills::ChaCha;
use rand::Rng;

/// Per-pixel noise, sd in grey levels.
pub const NOISE_SD: f64 = 3.0;
/// Bound of the global brightness change, in grey levels.
pub const BRIGHTNESS: f64 = 6.0;
/// Half the side of the blue square, in pixels.
pub const BLUE_HALF: f64 = 6.0;
/// Semi-axes (x, y) of the green oval, in pixels.
pub const GREEN_AXES: (f64, f64) = (9.0, 6.0);
/// Grey level of the blue plate.
pub const BLUE_GREY: f64 = 55.0;
/// Grey level of the green plate.
pub const GREEN_GREY: f64 = 200.0;
/// Mean grey level of the table.
const TABLE_GREY: i32 = 110;
/// Height of one plank of the table, in pixels.
const PLANK: usize = 12;

/// A fixed integer hash (splitmix64's finaliser): the texture's only source of variety.
fn hash(a: u64) -> u64 {
    let mut z = a.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The table's grey level at pixel (x, y): a per-plank shade (±6), a dark seam between
/// planks, and grain that runs along the planks (hashed over runs of 4 pixels).
pub fn texture(x: usize, y: usize) -> i32 {
    let plank = (y / PLANK) as u64;
    let shade = (hash(plank) % 13) as i32 - 6;
    if y.is_multiple_of(PLANK) {
        return TABLE_GREY + shade - 18;
    }
    // Grain: streaks 4 px long, each plank offset so that streaks do not line up.
    let run = ((x as u64) + hash(plank) % 4) / 4;
    let grain = (hash(run ^ ((y as u64) << 32)) % 9) as i32 - 4;
    TABLE_GREY + shade + grain
}

/// The noise-free, unlit grey level of pixel (x, y) with the plates at (bx, by) and
/// (gx, gy): a plate where one covers the pixel centre, else the table.
fn scene(x: usize, y: usize, bx: f64, by: f64, gx: f64, gy: f64) -> f64 {
    let (px, py) = (x as f64 + 0.5, y as f64 + 0.5);
    if (px - bx).abs() <= BLUE_HALF && (py - by).abs() <= BLUE_HALF {
        return BLUE_GREY;
    }
    let (ax, ay) = GREEN_AXES;
    let (dx, dy) = ((px - gx) / ax, (py - gy) / ay);
    if dx * dx + dy * dy <= 1.0 {
        return GREEN_GREY;
    }
    f64::from(texture(x, y))
}

/// The image of latent state `blue_x, blue_y, green_x, green_y` (pixels); `None` unless
/// the state is four finite numbers. Plates may lie partly or wholly off the image.
pub fn render(state: &[f64], rng: &mut ChaCha) -> Option<GrayImage> {
    let &[bx, by, gx, gy] = state else {
        return None;
    };
    if !state.iter().all(|v| v.is_finite()) {
        return None;
    }
    let offset = BRIGHTNESS * (2.0 * rng.gen::<f64>() - 1.0);
    let mut pixels = Vec::with_capacity(WIDTH * HEIGHT);
    for y in 0..HEIGHT {
        for x in 0..WIDTH {
            let v = scene(x, y, bx, by, gx, gy) + offset + NOISE_SD * bell(rng, 4);
            // Rounded and clamped: the cast cannot overflow.
            pixels.push(v.round().clamp(0.0, 255.0) as u8);
        }
    }
    Some(GrayImage {
        width: WIDTH,
        height: HEIGHT,
        pixels,
    })
}
