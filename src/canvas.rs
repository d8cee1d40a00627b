//! A small RGB canvas for the pictures the commands draw (`simulate --png`, `learn
//! --png`): pixels, filled rectangles, dots and lines, encoded as PNG by the `png`
//! crate. No font is bundled, so pictures carry no text labels.

/// An RGB canvas, white to start with.
pub struct Canvas {
    /// Width in pixels.
    pub w: usize,
    /// Height in pixels.
    pub h: usize,
    px: Vec<[u8; 3]>,
}

impl Canvas {
    /// A white canvas of `w` by `h` pixels.
    pub fn new(w: usize, h: usize) -> Canvas {
        Canvas {
            w,
            h,
            px: vec![[255, 255, 255]; w * h],
        }
    }

    /// Sets one pixel; outside the canvas nothing happens.
    pub fn set(&mut self, x: i64, y: i64, c: [u8; 3]) {
        if x >= 0 && y >= 0 && (x as usize) < self.w && (y as usize) < self.h {
            self.px[y as usize * self.w + x as usize] = c;
        }
    }

    /// A filled rectangle with its top-left corner at (x, y).
    pub fn rect(&mut self, x: usize, y: usize, w: usize, h: usize, c: [u8; 3]) {
        for j in y..y + h {
            for i in x..x + w {
                self.set(i as i64, j as i64, c);
            }
        }
    }

    /// The outline of a rectangle between two corners (in any order).
    pub fn frame(&mut self, (x0, y0): (i64, i64), (x1, y1): (i64, i64), c: [u8; 3]) {
        self.line((x0, y0), (x1, y0), c);
        self.line((x1, y0), (x1, y1), c);
        self.line((x1, y1), (x0, y1), c);
        self.line((x0, y1), (x0, y0), c);
    }

    /// A filled disc of radius `r` around (x, y).
    pub fn dot(&mut self, x: i64, y: i64, r: i64, c: [u8; 3]) {
        for dy in -r..=r {
            for dx in -r..=r {
                if dx * dx + dy * dy <= r * r {
                    self.set(x + dx, y + dy, c);
                }
            }
        }
    }

    /// A straight line between two points.
    pub fn line(&mut self, (x0, y0): (i64, i64), (x1, y1): (i64, i64), c: [u8; 3]) {
        let n = (x1 - x0).abs().max((y1 - y0).abs()).max(1);
        for k in 0..=n {
            self.set(x0 + (x1 - x0) * k / n, y0 + (y1 - y0) * k / n, c);
        }
    }

    /// The canvas as PNG bytes (8-bit RGB).
    pub fn to_png(&self) -> Result<Vec<u8>, String> {
        let mut out = Vec::new();
        {
            let mut e = png::Encoder::new(&mut out, self.w as u32, self.h as u32);
            e.set_color(png::ColorType::Rgb);
            e.set_depth(png::BitDepth::Eight);
            let mut wr = e.write_header().map_err(|e| e.to_string())?;
            let data: Vec<u8> = self.px.iter().flatten().copied().collect();
            wr.write_image_data(&data).map_err(|e| e.to_string())?;
        }
        Ok(out)
    }
}

/// A colour for an object named like a colour, else the `i`-th of a small palette.
pub fn colour(name: &str, i: usize) -> [u8; 3] {
    match name {
        "red" => [210, 40, 40],
        "blue" => [40, 70, 210],
        "green" => [30, 160, 60],
        "yellow" => [225, 180, 0],
        _ => [[120, 60, 160], [0, 150, 160], [160, 100, 40]][i % 3],
    }
}

/// Halfway between `c` and white.
pub fn lighter(c: [u8; 3]) -> [u8; 3] {
    c.map(|v| v + (255 - v) / 2)
}

/// The objects of a state vector named `<object>_x`, `<object>_y`, ...: (name, index of
/// x, index of y).
pub fn objects(vars: &[String]) -> Vec<(String, usize, usize)> {
    let mut out = Vec::new();
    for (i, v) in vars.iter().enumerate() {
        if let Some(o) = v.strip_suffix("_x") {
            if let Some(j) = vars.iter().position(|w| *w == format!("{o}_y")) {
                out.push((o.to_string(), i, j));
            }
        }
    }
    out
}
