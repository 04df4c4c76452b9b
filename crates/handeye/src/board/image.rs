//! Decoding calibration images to 8-bit grey (feature `images`).
//!
//! PNG, JPEG, TIFF and BMP, 8 or 16 bits, grey or colour. Colour becomes grey by the Rec. 601
//! luma weights (as OpenCV's `cvtColor`); 16-bit images are scaled by their own maximum so that
//! 12-bit data in 16-bit containers keeps its contrast. EXIF orientation is never applied: the
//! pixels are used as stored, which is what the camera measured.

use std::path::Path;

use image::{DynamicImage, GrayImage, ImageReader, Luma};

use crate::error::InputError;

/// The largest image file read, in bytes (256 MiB: a 16-bit 8k × 6k TIFF is about 100 MB).
pub const MAX_IMAGE_BYTES: u64 = 256 * 1024 * 1024;

/// Read and decode an image file to 8-bit grey. Refused (exit 2): anything that is not a
/// regular file (a device, a FIFO, a folder), files over [`MAX_IMAGE_BYTES`], and files that do
/// not decode (see [`decode_gray`]).
pub fn read_gray(path: &Path) -> Result<GrayImage, InputError> {
    let bytes = crate::io::document::read_bytes(path, MAX_IMAGE_BYTES, "image")?;
    decode_gray(&bytes).map_err(|e| e.file(path))
}

/// Decode an image held in memory to 8-bit grey. Never panics: a decoder panic on a corrupt
/// file is turned into an error.
pub fn decode_gray(bytes: &[u8]) -> Result<GrayImage, InputError> {
    let help = "the file must be a PNG, JPEG, TIFF or BMP image; re-export it if it is damaged";
    let decoded = std::panic::catch_unwind(|| -> Result<DynamicImage, String> {
        let reader = ImageReader::new(std::io::Cursor::new(bytes))
            .with_guessed_format()
            .map_err(|e| e.to_string())?;
        match reader.format() {
            None => return Err("the file is not an image in a known format".to_string()),
            Some(image::ImageFormat::Jpeg) if !jpeg_is_complete(bytes) => {
                return Err(
                    "the JPEG file is truncated (its last scan has no end-of-image marker): \
                     the decoder would fill the missing part with grey"
                        .to_string(),
                );
            }
            Some(_) => {}
        }
        reader.decode().map_err(|e| e.to_string())
    })
    .map_err(|_| InputError::new("the image decoder failed on this file").help(help))?
    .map_err(|e| InputError::new(format!("cannot decode the image: {e}")).help(help))?;
    if decoded.width() == 0 || decoded.height() == 0 {
        return Err(InputError::new("the image is empty (0 pixels)").help(help));
    }
    Ok(to_gray8(decoded))
}

/// `true` if a JPEG stream has an end-of-image marker (`FF D9`) after the start of its last scan
/// (`FF DA`). Inside a scan `FF` is always followed by `00` or a restart marker, so the marker
/// cannot occur by chance; an embedded thumbnail's end marker comes before the main scans, and
/// data after the end marker (camera trailers) is allowed.
fn jpeg_is_complete(bytes: &[u8]) -> bool {
    let last_scan = bytes.windows(2).rposition(|w| w == [0xFF, 0xDA]);
    let last_end = bytes.windows(2).rposition(|w| w == [0xFF, 0xD9]);
    matches!((last_scan, last_end), (Some(s), Some(e)) if e > s)
}

fn to_gray8(img: DynamicImage) -> GrayImage {
    match img {
        DynamicImage::ImageLuma8(g) => g,
        DynamicImage::ImageLuma16(_)
        | DynamicImage::ImageLumaA16(_)
        | DynamicImage::ImageRgb16(_)
        | DynamicImage::ImageRgba16(_)
        | DynamicImage::ImageRgb32F(_)
        | DynamicImage::ImageRgba32F(_) => {
            let g16 = img.to_luma16();
            let max = g16.pixels().map(|p| p.0[0]).max().unwrap_or(0).max(1) as f64;
            let (w, h) = g16.dimensions();
            GrayImage::from_fn(w, h, |x, y| {
                let v = g16.get_pixel(x, y).0[0] as f64 / max * 255.0;
                Luma([v.round().clamp(0.0, 255.0) as u8])
            })
        }
        other => other.to_luma8(),
    }
}

/// `image` at half its resolution: each pixel the mean of a 2 × 2 block, rounded (an odd last
/// row or column dropped). Pixel `(i, j)` of the result is centred at `(2i + ½, 2j + ½)` of
/// `image` (pixel centres at integers). `None` for an image narrower or lower than 2 px.
pub fn halve(image: &GrayImage) -> Option<GrayImage> {
    let (w, h) = (image.width() as usize / 2, image.height() as usize / 2);
    if w == 0 || h == 0 {
        return None;
    }
    let (raw, stride) = (image.as_raw(), image.width() as usize);
    let mut out = Vec::with_capacity(w * h);
    for j in 0..h {
        let (top, bottom) = (&raw[2 * j * stride..], &raw[(2 * j + 1) * stride..]);
        out.extend((0..w).map(|i| {
            let s = top[2 * i] as u32 + top[2 * i + 1] as u32 + bottom[2 * i] as u32 + bottom[2 * i + 1] as u32;
            ((s + 2) / 4) as u8
        }));
    }
    GrayImage::from_raw(w as u32, h as u32, out)
}

/// Bilinear grey level at `(u, v)` (pixel centres at integers), `None` outside the image.
pub fn bilinear(img: &GrayImage, u: f64, v: f64) -> Option<f64> {
    let (w, h) = img.dimensions();
    if !(u >= 0.0 && v >= 0.0 && u <= (w - 1) as f64 && v <= (h - 1) as f64) {
        return None;
    }
    // u, v ≥ 0 here, so truncation is the floor (and no libm call on baseline x86-64).
    let (x0, y0) = (u as usize, v as usize);
    let (x1, y1) = ((x0 + 1).min(w as usize - 1), (y0 + 1).min(h as usize - 1));
    let (fx, fy) = (u - x0 as f64, v - y0 as f64);
    let (raw, row) = (img.as_raw(), w as usize);
    let p = |x: usize, y: usize| raw[y * row + x] as f64;
    Some((1.0 - fy) * ((1.0 - fx) * p(x0, y0) + fx * p(x1, y0)) + fy * ((1.0 - fx) * p(x0, y1) + fx * p(x1, y1)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn encode(img: DynamicImage, format: image::ImageFormat) -> Vec<u8> {
        let mut out = std::io::Cursor::new(Vec::new());
        img.write_to(&mut out, format).unwrap();
        out.into_inner()
    }

    #[test]
    fn halving_averages_2_by_2_blocks_and_drops_an_odd_edge() {
        let g = GrayImage::from_fn(5, 3, |x, y| Luma([(10 * x + 100 * y) as u8]));
        let h = halve(&g).unwrap();
        assert_eq!(h.dimensions(), (2, 1));
        // (0 + 10 + 100 + 110) / 4 = 55; (20 + 30 + 120 + 130) / 4 = 75.
        assert_eq!(h.as_raw(), &[55, 75]);
        assert!(halve(&GrayImage::new(1, 9)).is_none());
    }

    #[test]
    fn decodes_8_and_16_bit_grey_and_colour() {
        let g = GrayImage::from_fn(8, 4, |x, _| Luma([(x * 30) as u8]));
        let png = encode(DynamicImage::ImageLuma8(g.clone()), image::ImageFormat::Png);
        assert_eq!(decode_gray(&png).unwrap(), g);
        // 12-bit data in a 16-bit PNG keeps its contrast.
        let g16 = image::ImageBuffer::<Luma<u16>, _>::from_fn(8, 4, |x, _| Luma([(x * 585) as u16]));
        let png16 = encode(DynamicImage::ImageLuma16(g16), image::ImageFormat::Png);
        let d = decode_gray(&png16).unwrap();
        assert_eq!(d.get_pixel(7, 0).0[0], 255);
        assert_eq!(d.get_pixel(0, 0).0[0], 0);
        let rgb = image::RgbImage::from_fn(8, 4, |_, _| image::Rgb([255, 0, 0]));
        let bmp = encode(DynamicImage::ImageRgb8(rgb), image::ImageFormat::Bmp);
        let d = decode_gray(&bmp).unwrap();
        assert!(
            (d.get_pixel(0, 0).0[0] as i32 - 54).abs() <= 23,
            "{}",
            d.get_pixel(0, 0).0[0]
        );
        let tif = encode(DynamicImage::ImageLuma8(g.clone()), image::ImageFormat::Tiff);
        assert_eq!(decode_gray(&tif).unwrap(), g);
    }

    #[test]
    fn devices_folders_and_missing_files_are_refused_before_reading() {
        let dir = std::env::temp_dir();
        let e = read_gray(&dir).unwrap_err().to_string();
        assert!(e.contains("not a regular file (a folder)"), "{e}");
        #[cfg(unix)]
        {
            let e = read_gray(Path::new("/dev/zero")).unwrap_err().to_string();
            assert!(
                e.contains("not a regular file (a device)") && e.contains("/dev/zero"),
                "{e}"
            );
        }
        let e = read_gray(&dir.join("handeye-no-such-image.png"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("handeye-no-such-image.png") && e.contains("check the path"),
            "{e}"
        );
    }

    #[test]
    fn corrupt_truncated_and_empty_files_are_errors() {
        let g = GrayImage::from_fn(64, 48, |x, y| Luma([((x ^ y) * 4) as u8]));
        let png = encode(DynamicImage::ImageLuma8(g.clone()), image::ImageFormat::Png);
        let jpg = encode(DynamicImage::ImageLuma8(g), image::ImageFormat::Jpeg);
        assert!(decode_gray(&png[..png.len() / 2]).is_err());
        assert!(decode_gray(b"").is_err());
        assert!(decode_gray(b"not an image at all").is_err());
        let mut garbled = png.clone();
        for b in garbled.iter_mut().skip(40).step_by(7) {
            *b ^= 0x5a;
        }
        assert!(decode_gray(&garbled).is_err());
        // A truncated JPEG fails (the decoder would fill the rest with grey): never a panic.
        for cut in [10, jpg.len() / 3, jpg.len() - 2] {
            assert!(decode_gray(&jpg[..cut]).is_err(), "cut at {cut}");
        }
        // Data after the end-of-image marker (camera trailers) is allowed.
        let mut trailer = jpg.clone();
        trailer.extend_from_slice(b"trailer");
        assert_eq!(decode_gray(&trailer).unwrap().dimensions(), (64, 48));
    }

    #[test]
    fn a_truncated_jpeg_file_is_refused_naming_the_file() {
        let g = GrayImage::from_fn(320, 240, |x, y| Luma([((x / 8 + y / 8) % 2 * 200) as u8]));
        let jpg = encode(DynamicImage::ImageLuma8(g), image::ImageFormat::Jpeg);
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("cut.jpg");
        std::fs::write(&path, &jpg[..jpg.len() / 2]).unwrap();
        let e = read_gray(&path).unwrap_err();
        assert_eq!(e.file.as_deref(), Some(path.as_path()));
        assert!(e.message.contains("truncated"), "{e}");
        let whole = dir.path().join("whole.jpg");
        std::fs::write(&whole, &jpg).unwrap();
        assert_eq!(read_gray(&whole).unwrap().dimensions(), (320, 240));
    }

    #[test]
    fn bilinear_interpolates_and_refuses_outside() {
        let g = GrayImage::from_fn(3, 3, |x, y| Luma([(10 * x + 100 * y) as u8]));
        assert_eq!(bilinear(&g, 0.5, 0.5), Some(55.0));
        assert_eq!(bilinear(&g, 2.0, 2.0), Some(220.0));
        assert_eq!(bilinear(&g, -0.1, 1.0), None);
        assert_eq!(bilinear(&g, 1.0, f64::NAN), None);
    }
}
