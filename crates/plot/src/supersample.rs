//! Anti-aliased PNG figures by supersampling.
//!
//! plotters' bitmap backend fills wide lines, circles and polygons without
//! anti-aliasing, so a smooth curve drawn 2 px wide comes out ragged, as if the
//! data were noisy. A PNG is therefore drawn [`factor`] times larger in each
//! direction — every size (fonts, line widths, markers, margins) multiplied
//! by the same factor, see [`crate::figure::Sizes`] — and each factor × factor
//! block of pixels averaged (a box filter on the sRGB values) into one pixel of
//! the requested size.

use std::path::Path;

use plotters::prelude::{BitMapBackend, DrawingBackend, IntoDrawingArea};

use crate::text::CrispText;
use crate::{draw_on, Picture, PlotError};

/// The supersampling factor of figures small enough.
const FACTOR: u32 = 3;

/// The largest drawing buffer, in bytes (RGB, 3 bytes a pixel): large figures
/// are drawn at a smaller factor, the largest (`MAX_SIDE` square) at 1, that
/// is directly at their size without anti-aliasing.
const BUFFER_BYTES: u64 = 200 << 20;

/// The supersampling factor of a `width` × `height` figure: [`FACTOR`], or
/// less where the drawing buffer would exceed [`BUFFER_BYTES`].
pub(crate) fn factor((width, height): (u32, u32)) -> u32 {
    let pixels = u64::from(width) * u64::from(height);
    (1..=FACTOR).rev().find(|&k| 3 * pixels * u64::from(k * k) <= BUFFER_BYTES).unwrap_or(1)
}

/// Draws `picture` at `size` pixels into the PNG file `output`.
pub(crate) fn write_png(picture: &Picture, output: &Path, size: (u32, u32)) -> Result<(), PlotError> {
    let rendered = |message: String| PlotError::Render { path: output.to_path_buf(), message };
    let written = |message: String| PlotError::Write { path: output.to_path_buf(), message };
    let k = factor(size);
    if k == 1 {
        // No room for a larger buffer: draw straight into the file's.
        let root = CrispText { inner: BitMapBackend::new(output, size), px: 1 }.into_drawing_area();
        draw_on(picture, &root, 1).map_err(rendered)?;
        return root.present().map_err(|e| written(e.to_string()));
    }
    let large = (size.0 * k, size.1 * k);
    let mut pixels = vec![0u8; 3 * large.0 as usize * large.1 as usize];
    {
        let root = CrispText { inner: BitMapBackend::with_buffer(&mut pixels, large), px: k }.into_drawing_area();
        draw_on(picture, &root, k).map_err(rendered)?;
        root.present().map_err(|e| rendered(e.to_string()))?;
    }
    downsample(&mut pixels, large, k);
    let mut file = BitMapBackend::new(output, size);
    file.blit_bitmap((0, 0), size, &pixels).map_err(|e| rendered(e.to_string()))?;
    drop(pixels);
    file.present().map_err(|e| written(e.to_string()))
}

/// Reduces the RGB image `pixels` of `width` × `height` `k` times in each
/// direction, in place: each `k` × `k` block averaged (rounded) into one
/// pixel; `width` and `height` are multiples of `k`. The buffer is shrunk to
/// the small image, so the file's buffer can be allocated in its room.
pub(crate) fn downsample(pixels: &mut Vec<u8>, (width, height): (u32, u32), k: u32) {
    let (width, height, k) = (width as usize, height as usize, k as usize);
    let (small_width, small_height) = (width / k, height / k);
    // Sums of k rows fit u16 for k ≤ 16; the block's mean, rounded, by table.
    assert!((1..=16).contains(&k), "supersampling factor {k}");
    let count = k * k;
    let mean: Vec<u8> = (0..=255 * count).map(|sum| ((sum + count / 2) / count) as u8).collect();
    let mut columns = vec![0u16; 3 * width];
    for y in 0..small_height {
        columns.fill(0);
        for row in pixels[3 * width * k * y..].chunks_exact(3 * width).take(k) {
            for (sum, &value) in columns.iter_mut().zip(row) {
                *sum += u16::from(value);
            }
        }
        // Row `y` of the small image ends before block row `y` starts (`y` ≥ 1),
        // or, for `y` = 0, overwrites pixels already summed.
        let small_row = &mut pixels[3 * small_width * y..3 * small_width * (y + 1)];
        for (out, block) in small_row.chunks_exact_mut(3).zip(columns.chunks_exact(3 * k)) {
            let (mut r, mut g, mut b) = (0u16, 0u16, 0u16);
            for pixel in block.chunks_exact(3) {
                (r, g, b) = (r + pixel[0], g + pixel[1], b + pixel[2]);
            }
            out[0] = mean[usize::from(r)];
            out[1] = mean[usize::from(g)];
            out[2] = mean[usize::from(b)];
        }
    }
    pixels.truncate(3 * small_width * small_height);
    pixels.shrink_to_fit();
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::MAX_SIDE;

    #[test]
    fn the_factor_keeps_the_buffer_under_its_budget() {
        assert_eq!(factor(crate::DEFAULT_SIZE), FACTOR);
        assert_eq!(factor((64, 64)), FACTOR);
        assert_eq!(factor((4096, 4096)), 2);
        assert_eq!(factor((MAX_SIDE, MAX_SIDE)), 1);
        assert_eq!(factor((MAX_SIDE, 64)), FACTOR);
        for side in (64..=MAX_SIDE).step_by(256) {
            let k = u64::from(factor((side, side)));
            assert!(k == 1 || 3 * k * k * u64::from(side) * u64::from(side) <= BUFFER_BYTES, "{side}");
        }
    }

    #[test]
    fn downsampling_averages_blocks() {
        // 4 × 2 pixels to 2 × 1: a black and white block, and a red and blue one.
        let mut large: Vec<u8> = Vec::new();
        for _ in 0..2 {
            large.extend([0, 0, 0, 255, 255, 255, 255, 0, 0, 0, 0, 255]);
        }
        downsample(&mut large, (4, 2), 2);
        assert_eq!(large, [128, 128, 128, 128, 0, 128]);
        let mut white = vec![255u8; 3 * 6 * 9];
        downsample(&mut white, (6, 9), 3);
        assert_eq!(white, vec![255u8; 3 * 2 * 3]);
        // A 3 × 3 grid of 2 × 2 blocks, block (i, j) of grey level 10 (3 j + i) but
        // for one pixel of 50 more: in place, later rows are not spoiled by earlier ones.
        let mut grid = Vec::new();
        for y in 0..6 {
            for x in 0..6 {
                let level = 10 * (3 * (y / 2) + x / 2) as u8 + if x % 2 == 0 && y % 2 == 0 { 50 } else { 0 };
                grid.extend([level; 3]);
            }
        }
        downsample(&mut grid, (6, 6), 2);
        let expected: Vec<u8> = (0..9).flat_map(|b| [10 * b as u8 + 13; 3]).collect();
        assert_eq!(grid, expected);
    }
}
