//! Thumbnails: an image scaled down to an inline PNG, with its detected corners drawn over it
//! in SVG.

use std::path::Path;

use super::html::{base64, esc};

/// Width of a thumbnail, px.
pub const WIDTH: u32 = 240;

/// An inline SVG of the image at `path` scaled to [`WIDTH`], with `corners` (px of the full
/// image, board order) as rings and corner (0, 0) in red with an arrow to corner (1, 0) (the
/// board's x axis). `Err` says why there is no thumbnail.
pub fn thumbnail(path: &Path, corners: &[(f64, f64)], caption: &str) -> Result<String, String> {
    let img = image::ImageReader::open(path)
        .map_err(|e| format!("cannot open {}: {e}", path.display()))?
        .with_guessed_format()
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?
        .decode()
        .map_err(|e| format!("cannot decode {}: {e}", path.display()))?;
    let (w, h) = (img.width().max(1), img.height().max(1));
    let tw = WIDTH.min(w);
    let th = ((h as f64 * tw as f64 / w as f64).round() as u32).max(1);
    let small = image::imageops::resize(&img.to_luma8(), tw, th, image::imageops::FilterType::Triangle);
    let mut png = Vec::new();
    small
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .map_err(|e| format!("cannot encode the thumbnail: {e}"))?;
    let k = tw as f64 / w as f64;
    let mut svg = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{tw}\" height=\"{th}\" viewBox=\"0 0 {tw} {th}\" role=\"img\" aria-label=\"{}\">\
         <image width=\"{tw}\" height=\"{th}\" href=\"data:image/png;base64,{}\"/>",
        esc(caption),
        base64(&png)
    );
    for &(x, y) in corners.iter().skip(1) {
        svg += &format!(
            "<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"2\" fill=\"none\" stroke=\"#2ca02c\" stroke-width=\"1\"/>",
            x * k,
            y * k
        );
    }
    if let Some(&(x0, y0)) = corners.first() {
        if let Some(&(x1, y1)) = corners.get(1) {
            svg += &format!(
                "<line x1=\"{:.1}\" y1=\"{:.1}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"#d62728\" stroke-width=\"2\"/>",
                x0 * k,
                y0 * k,
                x1 * k,
                y1 * k
            );
        }
        svg += &format!(
            "<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"4\" fill=\"#d62728\"/>",
            x0 * k,
            y0 * k
        );
    }
    svg += "</svg>";
    Ok(svg)
}
