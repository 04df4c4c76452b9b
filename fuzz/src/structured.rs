//! Structured inputs: valid-looking files built from the fuzzer's bytes with `arbitrary`, with
//! hostile values (huge, tiny, NaN, inf, negative, empty, repeated ids, wrong units) among
//! plausible ones. Each `*_structured` function builds a file and runs the same check as the
//! byte-level target ([`crate::checks`]); shared with the replay test by path.

use arbitrary::{Result, Unstructured};

use crate::checks;

/// A hostile number as written in a file.
fn hostile(u: &mut Unstructured, yaml: bool) -> Result<String> {
    const HOSTILE: [&str; 20] = [
        "NaN",
        "nan",
        "inf",
        "-inf",
        "1e308",
        "-1.7e308",
        "1e-320",
        "0",
        "-0",
        "1e7",
        "10000000.000001",
        "",
        "1e999",
        "-1",
        "4.9e-324",
        "1e200",
        "0.0000001",
        "18446744073709551616",
        "-9223372036854775809",
        "1e-7",
    ];
    const YAML_ONLY: [&str; 4] = [".nan", ".inf", "-.inf", "~"];
    Ok(match u.int_in_range(0..=5u8)? {
        0 => format!("{:e}", f64::from_bits(u.arbitrary::<u64>()?)),
        1 if yaml => u.choose(&YAML_ONLY)?.to_string(),
        _ => u.choose(&HOSTILE)?.to_string(),
    })
}

/// `true` one time in `n`, and never once the fuzzer's bytes run out (`ratio` would say `true`).
fn rarely(u: &mut Unstructured, n: u8) -> Result<bool> {
    Ok(!u.ratio(n - 1, n)?)
}

/// A length unit: mostly `mm` or `m`, sometimes a wrong one.
fn unit(u: &mut Unstructured) -> Result<&'static str> {
    Ok(if rarely(u, 6)? {
        u.choose(&UNITS)?
    } else {
        u.choose(&["mm", "m"])?
    })
}

/// A pair id: `p{i}`, sometimes an earlier one repeated.
fn id(u: &mut Unstructured, i: usize) -> Result<String> {
    Ok(format!("p{}", if rarely(u, 8)? { u.int_in_range(0..=i)? } else { i }))
}

/// `value` as written, or (one time in 16) a hostile number instead.
fn number_or(u: &mut Unstructured, value: f64, yaml: bool) -> Result<String> {
    if u.ratio(1u8, 16)? {
        hostile(u, yaml)
    } else {
        Ok(format!("{value}"))
    }
}

/// A plausible number in `[-scale, scale]` (steps of scale/1024), sometimes hostile.
fn number(u: &mut Unstructured, scale: f64, yaml: bool) -> Result<String> {
    let v = f64::from(u.int_in_range(-1024i32..=1024)?) / 1024.0 * scale;
    number_or(u, v, yaml)
}

/// Numbers as a list `[a, b, …]`, sometimes with one too few or too many.
fn list_of(u: &mut Unstructured, values: &[f64], yaml: bool) -> Result<String> {
    let mut items = Vec::new();
    for v in values {
        items.push(number_or(u, *v, yaml)?);
    }
    if rarely(u, 16)? {
        items.pop();
    } else if rarely(u, 16)? {
        items.push(hostile(u, yaml)?);
    }
    Ok(format!("[{}]", items.join(", ")))
}

/// `n` plausible numbers in `[-scale, scale]` as a list (see [`list_of`]).
fn list(u: &mut Unstructured, n: usize, scale: f64, yaml: bool) -> Result<String> {
    let mut values = Vec::with_capacity(n);
    for _ in 0..n {
        values.push(f64::from(u.int_in_range(-1024i32..=1024)?) / 1024.0 * scale);
    }
    list_of(u, &values, yaml)
}

/// A rotation about z by a random angle, as matrix rows (3×3, or 4×4 with a translation), some
/// entries possibly hostile.
fn matrix(u: &mut Unstructured, homogeneous: bool, yaml: bool) -> Result<String> {
    let a = f64::from(u.int_in_range(0..=359u16)?).to_radians();
    let (s, c) = a.sin_cos();
    let base = [
        [c, -s, 0.0, 10.0],
        [s, c, 0.0, -20.0],
        [0.0, 0.0, 1.0, 700.0],
        [0.0, 0.0, 0.0, 1.0],
    ];
    let n = if homogeneous { 4 } else { 3 };
    let mut rows = Vec::new();
    for row in base.iter().take(n) {
        rows.push(list_of(u, &row[..n], yaml)?);
    }
    Ok(format!("[{}]", rows.join(", ")))
}

/// A unit quaternion `[a, b, c, d]` from four plausible numbers (sometimes not normalized).
fn quaternion(u: &mut Unstructured, yaml: bool) -> Result<String> {
    let mut q = [0.0f64; 4];
    for x in &mut q {
        *x = f64::from(u.int_in_range(-100i32..=100)?);
    }
    let norm = q.iter().map(|x| x * x).sum::<f64>().sqrt();
    if norm > 0.0 && !rarely(u, 8)? {
        q.iter_mut().for_each(|x| *x /= norm);
    }
    list_of(u, &q, yaml)
}

const UNITS: [&str; 8] = ["mm", "m", "cm", "in", "", "km", "furlong", "MM"];
const NAMES: [&str; 5] = ["tracker_from_flange", "a_from_b", "world_from_board", "a_from_b", "x"];

/// One transform object's fields (JSON syntax, which YAML reads too), in a random rotation form.
fn transform_fields(u: &mut Unstructured, yaml: bool) -> Result<Vec<String>> {
    let mut f = Vec::new();
    if u.ratio(1u8, 3)? {
        f.push(format!("\"units\": \"{}\"", unit(u)?));
    }
    let rotations = if rarely(u, 8)? { 2 } else { 1 };
    let mut has_matrix4 = false;
    for _ in 0..rotations {
        match u.int_in_range(0..=6u8)? {
            0 => {
                has_matrix4 = true;
                f.push(format!("\"matrix\": {}", matrix(u, true, yaml)?));
            }
            1 => f.push(format!("\"matrix\": {}", matrix(u, false, yaml)?)),
            2 => f.push(format!("\"rotvec\": {}", list(u, 3, 3.0, yaml)?)),
            3 => f.push(format!("\"quaternion_wxyz\": {}", quaternion(u, yaml)?)),
            4 => f.push(format!("\"quaternion_xyzw\": {}", quaternion(u, yaml)?)),
            5 => {
                let seq = u.choose(&["xyz", "ZYX", "zyz", "XYZ", "xyx", "abc", ""])?;
                let key = u.choose(&["angles_deg", "angles_rad"])?;
                f.push(format!(
                    "\"euler\": {{\"sequence\": \"{seq}\", \"{key}\": {}}}",
                    list(u, 3, 180.0, yaml)?
                ));
            }
            _ => {
                let brand = u.choose(&["kuka", "abb", "fanuc", "ur", "yaskawa", "staubli", "nobody"])?;
                let n = *u.choose(&[3usize, 4, 6, 7])?;
                f.push(format!(
                    "\"vendor\": {{\"format\": \"{brand}\", \"values\": {}}}",
                    list(u, n, 180.0, yaml)?
                ));
            }
        }
    }
    if !has_matrix4 || rarely(u, 8)? {
        f.push(format!("\"translation\": {}", list(u, 3, 2000.0, yaml)?));
    }
    if rarely(u, 8)? {
        f.push(format!(
            "\"parent\": \"{}\", \"child\": \"{}\"",
            u.choose(&["a", "tracker", ""])?,
            u.choose(&["b", "flange", "a"])?
        ));
    }
    Ok(f)
}

fn object(fields: &[String]) -> String {
    format!("{{{}}}", fields.join(", "))
}

/// A transform file: one transform, a map of named transforms, or a `transforms` list.
pub fn transform_text(u: &mut Unstructured) -> Result<String> {
    let yaml = u.arbitrary()?;
    let text = match u.int_in_range(0..=2u8)? {
        0 => object(&transform_fields(u, yaml)?),
        1 => {
            let mut entries = Vec::new();
            for _ in 0..u.int_in_range(1..=4u8)? {
                entries.push(format!(
                    "\"{}\": {}",
                    u.choose(&NAMES)?,
                    object(&transform_fields(u, yaml)?)
                ));
            }
            if u.ratio(1u8, 3)? {
                entries.push(format!("\"units\": \"{}\"", unit(u)?));
            }
            object(&entries)
        }
        _ => {
            let mut items = Vec::new();
            for _ in 0..u.int_in_range(1..=4u8)? {
                let mut f = transform_fields(u, yaml)?;
                if u.arbitrary()? {
                    f.push(format!("\"name\": \"{}\"", u.choose(&NAMES)?));
                }
                items.push(object(&f));
            }
            format!("{{\"transforms\": [{}]}}", items.join(", "))
        }
    };
    Ok(if yaml {
        format!("%YAML:1.0\n---\n{text}\n")
    } else {
        text
    })
}

/// The structured transform target.
pub fn transform_structured(data: &[u8]) {
    if let Ok(text) = transform_text(&mut Unstructured::new(data)) {
        checks::transform_file(text.as_bytes());
    }
}

/// A point file: CSV or whitespace with an optional header, ids (repeated), labels, a unit line,
/// or a NIST count line that may not match.
pub fn points_text(u: &mut Unstructured) -> Result<String> {
    let sep = *u.choose(&[",", " ", "\t", ";"])?;
    let mut lines = Vec::new();
    if u.arbitrary()? {
        lines.push(format!("# units: {}", unit(u)?));
    }
    let n = u.int_in_range(0..=12usize)?;
    let layout = u.int_in_range(0..=3u8)?;
    match layout {
        0 => lines.push(["x", "y", "z"].join(sep)),
        1 => lines.push(["id", "x", "y", "z", "label"].join(sep)),
        2 => lines.push(format!("{}", n + u.int_in_range(0..=2usize)?)),
        _ => {}
    }
    for i in 0..n {
        let mut cells = Vec::new();
        if layout == 1 {
            cells.push(id(u, i)?);
        }
        for _ in 0..u.int_in_range(2..=3u8)? + 1 {
            cells.push(number(u, 3000.0, false)?);
        }
        if layout == 1 {
            cells.push(u.choose(&["primary", "", "secondary"])?.to_string());
        }
        lines.push(cells.join(sep));
    }
    Ok(lines.join("\n"))
}

/// The structured points target.
pub fn points_structured(data: &[u8]) {
    if let Ok(text) = points_text(&mut Unstructured::new(data)) {
        checks::points(text.as_bytes());
    }
}

/// The values of a rotation in a CSV format: plausible, sometimes hostile.
fn rotation_cells(u: &mut Unstructured, format: &str) -> Result<Vec<String>> {
    let text = match format {
        "matrix" => matrix(u, false, false)?.replace(['[', ']'], ""),
        "quaternion_wxyz" | "quaternion_xyzw" | "abb" => quaternion(u, false)?,
        "rotvec" => list(u, 3, 3.0, false)?,
        _ => list(u, 3, 180.0, false)?,
    };
    Ok(text.trim_matches(['[', ']']).split(", ").map(str::to_string).collect())
}

/// A pose-pairs file: JSON/YAML with `pairs` (repeated ids, hostile transforms), or a CSV.
pub fn pairs_text(u: &mut Unstructured) -> Result<String> {
    let n = u.int_in_range(0..=6usize)?;
    if u.arbitrary()? {
        let yaml = u.arbitrary()?;
        let mut items = Vec::new();
        for i in 0..n {
            let id = id(u, i)?;
            let robot = object(&transform_fields(u, yaml)?);
            let camera = object(&transform_fields(u, yaml)?);
            items.push(format!(
                "{{\"id\": \"{id}\", \"base_from_flange\": {robot}, \"camera_from_target\": {camera}}}"
            ));
        }
        let setup = u.choose(&["eye_in_hand", "eye_to_hand", "eye_in_hand", ""])?;
        let units = unit(u)?;
        return Ok(format!(
            "{{\"setup\": \"{setup}\", \"units\": \"{units}\", \"pairs\": [{}]}}",
            items.join(", ")
        ));
    }
    let formats = [
        "rotvec",
        "quaternion_wxyz",
        "quaternion_xyzw",
        "matrix",
        "euler:ZYX",
        "kuka",
        "abb",
    ];
    let (fa, fb) = (*u.choose(&formats)?, *u.choose(&formats)?);
    let mut lines = vec![
        format!("# setup: {}", u.choose(&["eye_in_hand", "eye_to_hand"])?),
        format!("# units: {}", unit(u)?),
        format!("# base_from_flange: {fa}"),
        format!("# camera_from_target: {fb}"),
    ];
    let mut rows = Vec::new();
    for i in 0..n {
        let mut cells = vec![id(u, i)?];
        for format in [fa, fb] {
            for _ in 0..3 {
                cells.push(number(u, 1000.0, false)?);
            }
            cells.extend(rotation_cells(u, format)?);
        }
        rows.push(cells.join(","));
    }
    let columns = rows.first().map_or(1, |r| r.split(',').count());
    let header: Vec<String> = (0..columns)
        .map(|c| if c == 0 { "id".to_string() } else { format!("v{c}") })
        .collect();
    lines.push(header.join(","));
    lines.extend(rows);
    Ok(lines.join("\n"))
}

/// The structured pairs target.
pub fn pairs_structured(data: &[u8]) {
    if let Ok(text) = pairs_text(&mut Unstructured::new(data)) {
        checks::pairs(text.as_bytes());
    }
}

/// An OpenCV matrix node holding `values` (see [`list_of`]).
fn opencv_matrix(u: &mut Unstructured, rows: usize, cols: usize, values: &[f64]) -> Result<String> {
    Ok(format!(
        "!!opencv-matrix\n   rows: {rows}\n   cols: {cols}\n   dt: d\n   data: {}",
        list_of(u, values, true)?
    ))
}

/// A plausible camera matrix `[fx 0 cx; 0 fy cy; 0 0 1]`, row-major.
fn camera_values(u: &mut Unstructured) -> Result<[f64; 9]> {
    let fx = f64::from(u.int_in_range(100u16..=3000)?);
    let fy = fx + f64::from(u.int_in_range(-10i8..=10)?);
    let (cx, cy) = (
        f64::from(u.int_in_range(0u16..=1000)?),
        f64::from(u.int_in_range(0u16..=800)?),
    );
    Ok([fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0])
}

/// A camera matrix as rows (JSON) or a flat list (YAML), some entries possibly hostile.
fn camera_matrix(u: &mut Unstructured, yaml: bool) -> Result<String> {
    let m = camera_values(u)?;
    if yaml {
        return list_of(u, &m, true);
    }
    let rows: Result<Vec<String>> = m.chunks(3).map(|r| list_of(u, r, false)).collect();
    Ok(format!("[{}]", rows?.join(", ")))
}

/// `n` distortion coefficients, sometimes hostile.
fn distortion(u: &mut Unstructured, n: usize, yaml: bool) -> Result<String> {
    list(u, n, 0.5, yaml)
}

/// A camera file: OpenCV YAML, ROS YAML, JSON or ViSP XML, with hostile values and sizes.
pub fn camera_text(u: &mut Unstructured) -> Result<String> {
    let (w, h) = (number_or(u, 640.0, true)?, number_or(u, 480.0, true)?);
    let nd = *u.choose(&[4usize, 5, 8, 14, 0, 3])?;
    let k = camera_values(u)?;
    Ok(match u.int_in_range(0..=3u8)? {
        0 => format!(
            "%YAML:1.0\n---\nimage_width: {w}\nimage_height: {h}\ncamera_matrix: {}\ndistortion_coefficients: {}\navg_reprojection_error: {}\n",
            opencv_matrix(u, 3, 3, &k)?,
            opencv_matrix(u, 1, nd, &[0.0; 14][..nd])?,
            number(u, 2.0, true)?
        ),
        1 => format!(
            "image_width: {w}\nimage_height: {h}\ncamera_name: c\ncamera_matrix:\n  rows: 3\n  cols: 3\n  data: {}\ndistortion_model: {}\ndistortion_coefficients:\n  rows: 1\n  cols: {nd}\n  data: {}\n",
            camera_matrix(u, true)?,
            u.choose(&["plumb_bob", "rational_polynomial", "equidistant", ""])?,
            distortion(u, nd, true)?
        ),
        2 => {
            let m = camera_matrix(u, false)?;
            format!(
                "{{\"image_width\": {w}, \"image_height\": {h}, \"camera_matrix\": {m}, \"distortion_model\": \"{}\", \"dist_coeffs\": {}, \"rms_px\": {}}}",
                u.choose(&["plumb_bob", "rational_polynomial", ""])?,
                distortion(u, nd, false)?,
                number(u, 2.0, false)?
            )
        }
        _ => {
            let mut model = String::new();
            for tag in ["px", "py", "u0", "v0", "kud", "kdu"] {
                if u.ratio(5u8, 6)? {
                    model.push_str(&format!("<{tag}>{}</{tag}>", number(u, 1000.0, false)?));
                }
            }
            let kind = u.choose(&["perspectiveProjWithDistortion", "perspectiveProjWithoutDistortion", "x"])?;
            let cameras = if u.ratio(1u8, 5)? { 2 } else { 1 };
            let one = format!(
                "<camera><name>c</name><image_width>{w}</image_width><image_height>{h}</image_height><model><type>{kind}</type>{model}</model></camera>"
            );
            format!("<?xml version=\"1.0\"?>\n<root>{}</root>\n", one.repeat(cameras))
        }
    })
}

/// The structured camera target.
pub fn camera_structured(data: &[u8]) {
    if let Ok(text) = camera_text(&mut Unstructured::new(data)) {
        checks::camera(text.as_bytes());
    }
}
