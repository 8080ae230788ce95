//! Pixel shade → cell value, by map_server's rules.
//!
//! For each pixel, shade = mean of its colour channels in 0..1 (in trinary mode the alpha
//! channel is averaged in too, so a transparent pixel reads darker); occupancy
//! occ = negate ? shade : 1 − shade. Then, as in Nav2's `map_io.cpp`:
//!
//! - trinary: occ > occupied_thresh → 100, occ < free_thresh → 0, else −1 (unknown);
//! - scale: a pixel that is not fully opaque is unknown; otherwise as trinary at the ends and
//!   round(100·(occ − free)/(occupied − free)) in between;
//! - raw: round(shade·255) itself if it lies in 0..=100, else unknown.
//!
//! Image row y becomes grid row (height − 1 − y): the image's top edge is the map's +y side.

use image::DynamicImage;

use super::metadata::{MapMetadata, MapMode};

/// Cell value of an occupied cell.
pub const OCCUPIED: i8 = 100;
/// Cell value of a free cell.
pub const FREE: i8 = 0;
/// Cell value of a cell nobody has seen.
pub const UNKNOWN: i8 = -1;

/// Converts an image into cell values (row 0 = bottom of the image), by `meta`'s mode,
/// thresholds and negate flag.
pub fn cells_from_image(image: &DynamicImage, meta: &MapMetadata) -> Vec<i8> {
    let has_alpha = image.color().has_alpha();
    let rgba = image.to_rgba8();
    let (width, height) = rgba.dimensions();
    let mut cells = vec![UNKNOWN; width as usize * height as usize];
    for (x, y, pixel) in rgba.enumerate_pixels() {
        let [r, g, b, a] = pixel.0;
        let row = height - 1 - y;
        cells[row as usize * width as usize + x as usize] = cell_value([r, g, b], has_alpha.then_some(a), meta);
    }
    cells
}

/// One pixel's cell value; `alpha` is `None` for images without an alpha channel.
pub fn cell_value(rgb: [u8; 3], alpha: Option<u8>, meta: &MapMetadata) -> i8 {
    let colour_sum: f64 = rgb.iter().map(|&c| f64::from(c)).sum();
    let shade = match (meta.mode, alpha) {
        (MapMode::Trinary, Some(a)) => (colour_sum + f64::from(a)) / 4.0 / 255.0,
        _ => colour_sum / 3.0 / 255.0,
    };
    let occ = if meta.negate { shade } else { 1.0 - shade };
    match meta.mode {
        MapMode::Trinary => threshold(occ, meta).unwrap_or(UNKNOWN),
        MapMode::Scale => {
            if alpha.is_some_and(|a| a != u8::MAX) {
                return UNKNOWN;
            }
            threshold(occ, meta).unwrap_or_else(|| {
                let scaled = (occ - meta.free_thresh) / (meta.occupied_thresh - meta.free_thresh);
                // In 0..100 by construction: free_thresh <= occ <= occupied_thresh here.
                (scaled * 100.0).round_ties_even() as i8
            })
        }
        MapMode::Raw => {
            let value = (shade * 255.0).round();
            if (0.0..=100.0).contains(&value) { value as i8 } else { UNKNOWN }
        }
    }
}

/// The clear-cut cases shared by trinary and scale modes.
fn threshold(occ: f64, meta: &MapMetadata) -> Option<i8> {
    if occ > meta.occupied_thresh {
        Some(OCCUPIED)
    } else if occ < meta.free_thresh {
        Some(FREE)
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::{GrayImage, Luma, Rgba, RgbaImage};
    use std::path::PathBuf;

    fn meta(mode: MapMode, negate: bool) -> MapMetadata {
        MapMetadata {
            image: PathBuf::new(),
            resolution_m: 0.05,
            origin: [0.0; 3],
            occupied_thresh: 0.65,
            free_thresh: 0.196,
            negate,
            mode,
        }
    }

    #[test]
    fn trinary_reads_map_saver_shades() {
        let m = meta(MapMode::Trinary, false);
        assert_eq!(cell_value([254; 3], None, &m), FREE);
        assert_eq!(cell_value([0; 3], None, &m), OCCUPIED);
        // 205: occ = 1 - 205/255 = 0.19608, just above free_thresh 0.196, so unknown.
        assert_eq!(cell_value([205; 3], None, &m), UNKNOWN);
        // 206: occ = 0.19216 < 0.196, so free.
        assert_eq!(cell_value([206; 3], None, &m), FREE);
    }

    #[test]
    fn negate_swaps_black_and_white() {
        let m = meta(MapMode::Trinary, true);
        assert_eq!(cell_value([254; 3], None, &m), OCCUPIED);
        assert_eq!(cell_value([0; 3], None, &m), FREE);
    }

    #[test]
    fn scale_mode_interpolates_between_thresholds() {
        let m = meta(MapMode::Scale, false);
        // shade 128/255 -> occ 0.49804; (0.49804-0.196)/(0.65-0.196) = 0.66529 -> 67.
        assert_eq!(cell_value([128; 3], None, &m), 67);
        // shade 166/255 -> occ 0.34902; (0.34902-0.196)/0.454 = 0.33705 -> 34.
        assert_eq!(cell_value([166; 3], None, &m), 34);
        assert_eq!(cell_value([0; 3], None, &m), OCCUPIED);
        assert_eq!(cell_value([255; 3], None, &m), FREE);
        // Not fully opaque: unknown in scale mode, whatever the colour.
        assert_eq!(cell_value([0; 3], Some(254), &m), UNKNOWN);
        assert_eq!(cell_value([0; 3], Some(255), &m), OCCUPIED);
    }

    #[test]
    fn raw_mode_takes_the_value_itself() {
        let m = meta(MapMode::Raw, false);
        assert_eq!(cell_value([0; 3], None, &m), 0);
        assert_eq!(cell_value([42; 3], None, &m), 42);
        assert_eq!(cell_value([100; 3], None, &m), 100);
        assert_eq!(cell_value([101; 3], None, &m), UNKNOWN);
        // Mean of channels: (30 + 60 + 90) / 3 = 60.
        assert_eq!(cell_value([30, 60, 90], None, &m), 60);
    }

    #[test]
    fn trinary_averages_alpha_in() {
        let m = meta(MapMode::Trinary, false);
        // Opaque white: (3*255 + 255)/4 = 255 -> free.
        assert_eq!(cell_value([255; 3], Some(255), &m), FREE);
        // Transparent white: (3*255 + 0)/4/255 = 0.75 -> occ 0.25 -> unknown.
        assert_eq!(cell_value([255; 3], Some(0), &m), UNKNOWN);
        // Transparent black: shade 0 -> occupied.
        assert_eq!(cell_value([0; 3], Some(0), &m), OCCUPIED);
    }

    #[test]
    fn rgba_image_rows_are_flipped() {
        // 2x2 RGBA: top row black (occupied), bottom row white (free).
        let mut img = RgbaImage::new(2, 2);
        for x in 0..2 {
            img.put_pixel(x, 0, Rgba([0, 0, 0, 255]));
            img.put_pixel(x, 1, Rgba([255, 255, 255, 255]));
        }
        let cells = cells_from_image(&DynamicImage::ImageRgba8(img), &meta(MapMode::Trinary, false));
        assert_eq!(cells, vec![FREE, FREE, OCCUPIED, OCCUPIED]);
    }

    #[test]
    fn grey_image_keeps_column_order() {
        let mut img = GrayImage::new(3, 1);
        img.put_pixel(0, 0, Luma([0]));
        img.put_pixel(1, 0, Luma([205]));
        img.put_pixel(2, 0, Luma([254]));
        let cells = cells_from_image(&DynamicImage::ImageLuma8(img), &meta(MapMode::Trinary, false));
        assert_eq!(cells, vec![OCCUPIED, UNKNOWN, FREE]);
    }
}
