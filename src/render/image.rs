//! RGBA images and simple 2D drawing on them (anti-aliased lines, blending, supersampling, PNG).

/// An RGBA8 image, rows top to bottom.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Image {
    /// Width, px.
    pub width: u32,
    /// Height, px.
    pub height: u32,
    /// RGBA bytes.
    pub rgba: Vec<u8>,
}

impl Image {
    /// A filled image.
    pub fn new(width: u32, height: u32, rgba: [u8; 4]) -> Self {
        let mut v = Vec::with_capacity((width * height * 4) as usize);
        for _ in 0..width * height {
            v.extend_from_slice(&rgba);
        }
        Self { width, height, rgba: v }
    }

    /// Pixel at (x, y).
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 4] {
        let i = ((y * self.width + x) * 4) as usize;
        [self.rgba[i], self.rgba[i + 1], self.rgba[i + 2], self.rgba[i + 3]]
    }

    /// Sets a pixel (ignored outside).
    pub fn put(&mut self, x: i64, y: i64, c: [u8; 4]) {
        if x < 0 || y < 0 || x >= i64::from(self.width) || y >= i64::from(self.height) {
            return;
        }
        let i = ((y as u32 * self.width + x as u32) * 4) as usize;
        self.rgba[i..i + 4].copy_from_slice(&c);
    }

    /// Fills a rectangle.
    pub fn fill(&mut self, x: i64, y: i64, w: i64, h: i64, c: [u8; 4]) {
        for yy in y..y + h {
            for xx in x..x + w {
                self.put(xx, yy, c);
            }
        }
    }

    /// Copies `other` with its top-left corner at (x, y).
    pub fn blit(&mut self, other: &Image, x: i64, y: i64) {
        for yy in 0..other.height {
            for xx in 0..other.width {
                self.put(x + i64::from(xx), y + i64::from(yy), other.pixel(xx, yy));
            }
        }
    }

    /// Blends colour `c` over the pixel at (x, y) with coverage `alpha` in [0, 1] (ignored outside).
    pub fn blend(&mut self, x: i64, y: i64, c: [u8; 4], alpha: f32) {
        if x < 0 || y < 0 || x >= i64::from(self.width) || y >= i64::from(self.height) {
            return;
        }
        let a = (alpha * f32::from(c[3]) / 255.0).clamp(0.0, 1.0);
        let i = ((y as u32 * self.width + x as u32) * 4) as usize;
        for (dst, src) in self.rgba[i..i + 3].iter_mut().zip(c) {
            let d = f32::from(*dst);
            *dst = (d + (f32::from(src) - d) * a).round() as u8;
        }
        self.rgba[i + 3] = self.rgba[i + 3].max((a * 255.0).round() as u8);
    }

    /// A straight line `width_px` wide from (x0, y0) to (x1, y1), edges anti-aliased.
    pub fn line(&mut self, (x0, y0): (f32, f32), (x1, y1): (f32, f32), width_px: f32, c: [u8; 4]) {
        let half = 0.5 * width_px.max(0.5);
        let (dx, dy) = (x1 - x0, y1 - y0);
        let len2 = (dx * dx + dy * dy).max(1e-12);
        let (lo_x, hi_x) = (x0.min(x1) - half - 1.0, x0.max(x1) + half + 1.0);
        let (lo_y, hi_y) = (y0.min(y1) - half - 1.0, y0.max(y1) + half + 1.0);
        for py in lo_y.floor() as i64..=hi_y.ceil() as i64 {
            for px in lo_x.floor() as i64..=hi_x.ceil() as i64 {
                let (qx, qy) = (px as f32 + 0.5, py as f32 + 0.5);
                let t = (((qx - x0) * dx + (qy - y0) * dy) / len2).clamp(0.0, 1.0);
                let (ex, ey) = (qx - (x0 + t * dx), qy - (y0 + t * dy));
                let cover = (half + 0.5 - (ex * ex + ey * ey).sqrt()).clamp(0.0, 1.0);
                if cover > 0.0 {
                    self.blend(px, py, c, cover);
                }
            }
        }
    }

    /// The image shrunk by `factor` in each direction, each pixel the mean of its `factor`²
    /// samples in linear light (sRGB decoded, averaged, encoded): supersampling anti-aliasing.
    pub fn downsample(&self, factor: u32) -> Self {
        if factor <= 1 {
            return self.clone();
        }
        let (w, h) = (self.width / factor, self.height / factor);
        let lut: Vec<f32> = (0..256).map(|v| srgb_to_linear(v as f32 / 255.0)).collect();
        // Linear to sRGB through a table fine enough that every 8-bit output is exact.
        const STEPS: usize = 1 << 14;
        let enc: Vec<u8> =
            (0..=STEPS).map(|k| (linear_to_srgb(k as f32 / STEPS as f32) * 255.0).round() as u8).collect();
        let n = (factor * factor) as f32;
        let mut rgba = Vec::with_capacity((w * h * 4) as usize);
        for y in 0..h {
            for x in 0..w {
                let mut acc = [0.0f32; 4];
                for sy in 0..factor {
                    let row = ((y * factor + sy) * self.width + x * factor) as usize * 4;
                    for sx in 0..factor as usize {
                        let i = row + sx * 4;
                        for k in 0..3 {
                            acc[k] += lut[self.rgba[i + k] as usize];
                        }
                        acc[3] += f32::from(self.rgba[i + 3]);
                    }
                }
                for v in &acc[..3] {
                    rgba.push(enc[((v / n).clamp(0.0, 1.0) * STEPS as f32).round() as usize]);
                }
                rgba.push((acc[3] / n).round() as u8);
            }
        }
        Self { width: w, height: h, rgba }
    }

    /// Writes the image as PNG.
    pub fn write_png(&self, path: &std::path::Path) -> std::io::Result<()> {
        let file = std::io::BufWriter::new(std::fs::File::create(path)?);
        let mut enc = png::Encoder::new(file, self.width, self.height);
        enc.set_color(png::ColorType::Rgba);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc.write_header().map_err(std::io::Error::other)?;
        w.write_image_data(&self.rgba).map_err(std::io::Error::other)?;
        w.finish().map_err(std::io::Error::other)
    }

    /// Reads an RGBA8 PNG.
    pub fn read_png(path: &std::path::Path) -> std::io::Result<Self> {
        let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path)?));
        let mut reader = dec.read_info().map_err(std::io::Error::other)?;
        let mut buf = vec![0; reader.output_buffer_size().unwrap_or(0)];
        let info = reader.next_frame(&mut buf).map_err(std::io::Error::other)?;
        if info.color_type != png::ColorType::Rgba || info.bit_depth != png::BitDepth::Eight {
            return Err(std::io::Error::other(format!("{}: not an RGBA8 PNG", path.display())));
        }
        buf.truncate(info.buffer_size());
        Ok(Self { width: info.width, height: info.height, rgba: buf })
    }
}

fn srgb_to_linear(v: f32) -> f32 {
    if v <= 0.04045 { v / 12.92 } else { ((v + 0.055) / 1.055).powf(2.4) }
}

fn linear_to_srgb(v: f32) -> f32 {
    let v = v.clamp(0.0, 1.0);
    if v <= 0.003_130_8 { v * 12.92 } else { 1.055 * v.powf(1.0 / 2.4) - 0.055 }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn downsampling_averages_in_linear_light() {
        // A black and white checker of 2×2 cells averages to 50 % linear grey, sRGB 188, not 128.
        let mut img = Image::new(4, 2, [0, 0, 0, 255]);
        for (x, y) in [(0, 0), (1, 1), (2, 0), (3, 1)] {
            img.put(x, y, [255, 255, 255, 255]);
        }
        let small = img.downsample(2);
        assert_eq!((small.width, small.height), (2, 1));
        assert_eq!(small.pixel(0, 0), [188, 188, 188, 255]);
        // Uniform areas keep their value exactly for every 8-bit level.
        for v in 0..=255u8 {
            assert_eq!(Image::new(2, 2, [v, v, v, 255]).downsample(2).pixel(0, 0), [v, v, v, 255], "level {v}");
        }
    }
}
