//! The legend of a picture: a strip at the bottom of the image with a swatch and a count per
//! family, the genus, and a faint swatch for the parts behind the surface, set in the
//! built-in bitmap font ([`super::font`]).

use super::font;
use super::{Image, RenderOptions};
use crate::schema::{HANDLE_COLOR, TUNNEL_COLOR};

/// The scale of the legend's font: 1 font pixel is this many image pixels.
pub(super) fn legend_scale(options: &RenderOptions) -> usize {
    (options.height as usize / 200).clamp(1, 3)
}

/// The height of the legend's strip at the bottom of the image (0 without a legend).
pub fn legend_height(options: &RenderOptions) -> u32 {
    if options.legend {
        ((font::HEIGHT + 6) * legend_scale(options)) as u32
    } else {
        0
    }
}

fn plural(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

/// Sets `text` in the legend's font at `(x, y)` (top left), `s` image pixels per font
/// pixel; returns the x after it.
fn draw_text(image: &mut Image, x: usize, y: usize, s: usize, text: &str, color: [u8; 3]) -> usize {
    let (iw, ih) = (image.width as usize, image.height as usize);
    let mut cx = x;
    for ch in text.chars() {
        for (gy, bits) in font::glyph(ch).iter().enumerate() {
            for gx in 0..font::WIDTH {
                if bits >> (font::WIDTH - 1 - gx) & 1 == 1 {
                    for dy in 0..s {
                        for dx in 0..s {
                            let (px, py) = (cx + gx * s + dx, y + gy * s + dy);
                            if px < iw && py < ih {
                                image.put(px, py, color);
                            }
                        }
                    }
                }
            }
        }
        cx += (font::WIDTH + 1) * s;
    }
    cx
}

/// The legend, a strip of `strip` rows at the bottom: a swatch and a count per family, the
/// genus, and a faint swatch for the hidden parts.
pub(super) fn draw_legend(
    image: &mut Image,
    s: usize,
    strip: usize,
    handles: usize,
    tunnels: usize,
    genus: Option<u64>,
) {
    let (iw, ih) = (image.width as usize, image.height as usize);
    let top = ih - strip + (strip - font::HEIGHT * s) / 2;
    let swatch = font::HEIGHT * s;
    let surface = [200u8, 200, 204];
    let faint = |c: [u8; 3]| -> [u8; 3] {
        [0, 1, 2]
            .map(|k| (surface[k] as f32 + (c[k] as f32 - surface[k] as f32) * 0.45).round() as u8)
    };
    let box_at = |image: &mut Image, x: usize, c: [u8; 3]| {
        for y in top..(top + swatch).min(ih) {
            for xx in x..(x + swatch).min(iw) {
                image.put(xx, y, c);
            }
        }
    };
    let text = [40u8, 40, 40];
    let gap = 4 * font::WIDTH * s;
    let mut x = 3 * s;
    for (c, label) in [
        (HANDLE_COLOR, plural(handles, "handle", "handles")),
        (TUNNEL_COLOR, plural(tunnels, "tunnel", "tunnels")),
    ] {
        box_at(image, x, c);
        x = draw_text(image, x + swatch + 2 * s, top, s, &label, text) + gap;
    }
    if let Some(g) = genus {
        x = draw_text(image, x, top, s, &format!("genus {g}"), text) + gap;
    }
    box_at(image, x, faint(HANDLE_COLOR));
    box_at(image, x + swatch, faint(TUNNEL_COLOR));
    draw_text(
        image,
        x + 2 * swatch + 2 * s,
        top,
        s,
        "behind the surface",
        [110, 110, 110],
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Image pixels of `color`.
    fn count(image: &Image, color: [u8; 3]) -> usize {
        image.rgb.chunks(3).filter(|p| *p == color).count()
    }

    /// Font pixels set in `text`, from the glyph table.
    fn ink(text: &str) -> usize {
        text.chars()
            .map(|c| {
                font::glyph(c)
                    .iter()
                    .map(|b| b.count_ones() as usize)
                    .sum::<usize>()
            })
            .sum()
    }

    #[test]
    fn the_legend_stays_in_its_strip_with_a_swatch_per_family_and_its_text() {
        let white = [255, 255, 255];
        for s in [1, 2, 3] {
            let strip = (font::HEIGHT + 6) * s;
            // Wide enough for the whole legend at every scale (it is clipped at the edge).
            let (w, h) = (2000, 40 + strip as u32);
            let mut image = Image::new(w, h, white);
            draw_legend(&mut image, s, strip, 1, 3, Some(2));
            // Nothing above the strip.
            for y in 0..h - strip as u32 {
                for x in 0..w {
                    assert_eq!(image.pixel(x, y), white, "scale {s}: ({x}, {y})");
                }
            }
            // One full swatch of each family's color.
            let swatch = font::HEIGHT * s;
            assert_eq!(count(&image, HANDLE_COLOR), swatch * swatch, "scale {s}");
            assert_eq!(count(&image, TUNNEL_COLOR), swatch * swatch, "scale {s}");
            // The labels' and the note's ink, each font pixel an s x s square.
            let dark = ink("1 handle") + ink("3 tunnels") + ink("genus 2");
            assert_eq!(count(&image, [40, 40, 40]), dark * s * s, "scale {s}");
            let grey = ink("behind the surface");
            assert_eq!(count(&image, [110, 110, 110]), grey * s * s, "scale {s}");
        }
    }

    #[test]
    fn the_strip_grows_with_the_image_and_vanishes_without_a_legend() {
        let mut options = RenderOptions {
            height: 100,
            legend: true,
            ..Default::default()
        };
        assert_eq!(legend_height(&options), (font::HEIGHT + 6) as u32);
        options.height = 1000;
        assert_eq!(legend_height(&options), 3 * (font::HEIGHT + 6) as u32);
        options.legend = false;
        assert_eq!(legend_height(&options), 0);
    }
}
