//! Text on images through a real font rasteriser (ab_glyph, DejaVu Sans shipped in `assets/fonts`).

use std::sync::OnceLock;

use ab_glyph::{Font, FontRef, PxScale, ScaleFont, point};

use super::image::Image;

/// DejaVu Sans (Bitstream Vera licence, `assets/fonts/DejaVuSans-LICENSE.txt`).
const FONT_TTF: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

fn font() -> &'static FontRef<'static> {
    static FONT: OnceLock<FontRef<'static>> = OnceLock::new();
    // The font is compiled in and checked by a unit test; a failure here is a build defect.
    #[allow(clippy::expect_used)]
    FONT.get_or_init(|| FontRef::try_from_slice(FONT_TTF).expect("the shipped font parses"))
}

/// Horizontal alignment of a text run at its anchor.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Align {
    /// The anchor is the left end.
    Left,
    /// The anchor is the centre.
    Center,
    /// The anchor is the right end.
    Right,
}

/// Width of `text` set at `size_px` (the font's em size in pixels), px.
pub fn width_px(text: &str, size_px: f32) -> f32 {
    let f = font().as_scaled(PxScale::from(size_px));
    let mut w = 0.0;
    let mut prev = None;
    for ch in text.chars() {
        let id = f.glyph_id(ch);
        if let Some(p) = prev {
            w += f.kern(p, id);
        }
        w += f.h_advance(id);
        prev = Some(id);
    }
    w
}

/// Height of a line of text at `size_px` (ascent + descent), px.
pub fn line_height_px(size_px: f32) -> f32 {
    let f = font().as_scaled(PxScale::from(size_px));
    f.ascent() - f.descent()
}

impl Image {
    /// Draws `text` at `size_px` with the top of its line box at `y` and `x` placed by `align`;
    /// glyph edges are blended by coverage. Returns the drawn width, px.
    pub fn text(&mut self, x: f32, y: f32, text: &str, size_px: f32, align: Align, c: [u8; 4]) -> f32 {
        let scale = PxScale::from(size_px);
        let f = font().as_scaled(scale);
        let w = width_px(text, size_px);
        let mut pen = match align {
            Align::Left => x,
            Align::Center => x - 0.5 * w,
            Align::Right => x - w,
        };
        let baseline = y + f.ascent();
        let mut prev = None;
        for ch in text.chars() {
            let id = f.glyph_id(ch);
            if let Some(p) = prev {
                pen += f.kern(p, id);
            }
            let glyph = id.with_scale_and_position(scale, point(pen, baseline));
            if let Some(outlined) = font().outline_glyph(glyph) {
                let b = outlined.px_bounds();
                outlined.draw(|gx, gy, cover| {
                    self.blend(b.min.x as i64 + i64::from(gx), b.min.y as i64 + i64::from(gy), c, cover);
                });
            }
            pen += f.h_advance(id);
            prev = Some(id);
        }
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ink_rows(img: &Image) -> (u32, u32) {
        let rows: Vec<u32> = (0..img.height).filter(|&y| (0..img.width).any(|x| img.pixel(x, y)[0] < 128)).collect();
        (rows.first().copied().unwrap_or(0), rows.last().copied().unwrap_or(0))
    }

    #[test]
    fn capitals_are_taller_than_lower_case_and_edges_are_blended() {
        let mut upper = Image::new(200, 60, [255; 4]);
        upper.text(4.0, 4.0, "KN", 32.0, Align::Left, [0, 0, 0, 255]);
        let mut lower = Image::new(200, 60, [255; 4]);
        lower.text(4.0, 4.0, "kn", 32.0, Align::Left, [0, 0, 0, 255]);
        assert_ne!(upper.rgba, lower.rgba, "upper and lower case drawn alike");
        // "N" reaches cap height, "n" only x-height: the ink of "KN" starts higher.
        let (top_upper, bottom_upper) = ink_rows(&upper);
        let (top_n, _) = {
            let mut n = Image::new(200, 60, [255; 4]);
            n.text(4.0, 4.0, "n", 32.0, Align::Left, [0, 0, 0, 255]);
            ink_rows(&n)
        };
        assert!(top_upper + 3 < top_n, "cap top {top_upper} vs x-height top {top_n}");
        // The size is ascent + descent (1.164 em for DejaVu Sans), the cap height 0.729 em: 20 px.
        let cap = bottom_upper - top_upper + 1;
        assert!((19..=21).contains(&cap), "cap height {cap} px");
        let partial = upper.rgba.chunks(4).filter(|p| p[0] > 20 && p[0] < 235).count();
        assert!(partial > 20, "only {partial} anti-aliased edge pixels");
    }

    #[test]
    fn alignment_places_the_run() {
        let w = width_px("belt tension", 20.0);
        assert!(w > 80.0 && w < 160.0, "width {w}");
        let mut img = Image::new(400, 40, [255; 4]);
        let drawn = img.text(300.0, 5.0, "belt tension", 20.0, Align::Right, [0, 0, 0, 255]);
        assert!((drawn - w).abs() < 1e-3);
        let right_ink = (0..img.width).rev().find(|&x| (0..img.height).any(|y| img.pixel(x, y)[0] < 128));
        assert!(right_ink.is_some_and(|x| (296..=300).contains(&x)), "right edge {right_ink:?}");
        assert!((line_height_px(20.0) - 20.0).abs() < 0.5, "line height {}", line_height_px(20.0));
    }
}
