//! Board specifications: `chessboard:COLSxROWS[:SQUARE]` and
//! `charuco:COLSxROWS:SQUARE:MARKER:DICT`.
//!
//! For a chessboard `COLS × ROWS` are **inner** corners (a board of 10×7 squares is
//! `chessboard:9x6`). `SQUARE` is the side of a square, in millimetres by default or with a unit:
//! `30`, `30mm`, `3cm`, `0.03m`.
//!
//! The chessboard frame (`docs/conventions.md`): origin at inner corner (0, 0), x along the COLS
//! index, y along the ROWS index, z = x × y (into the board when it faces the camera). Corner
//! `(c, r)` is at `(c·s, r·s, 0)`. Which physical corner is (0, 0) is fixed by
//! [`crate::board::label`]: the outer corner square touching it is dark.
//!
//! For a ChArUco board `COLS × ROWS` count **squares**, as OpenCV's
//! `CharucoBoard((COLS, ROWS), SQUARE, MARKER, DICT)` in its layout since 4.6 (square (0, 0)
//! black, marker 0 in square (1, 0)); [`BoardSpec::cols`] and [`BoardSpec::rows`] still count
//! inner corners (`COLS − 1`, `ROWS − 1`). Its frame is OpenCV's: origin at the board's outer
//! top-left corner (of square (0, 0)), x along the columns, y along the rows, z = x × y; inner
//! corner `(c, r)` has ChArUco id `r·(COLS − 1) + c` and lies at `((c + 1)·s, (r + 1)·s, 0)`.
//!
//! The format for users: `docs/formats.md#board-specs`.

use std::fmt;
use std::str::FromStr;

use nalgebra::Point3;

use crate::error::InputError;

/// A planar calibration board.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoardSpec {
    /// Inner corners along the board's x axis (the first index).
    pub cols: usize,
    /// Inner corners along the board's y axis (the second index).
    pub rows: usize,
    /// Side of a square in millimetres, if given.
    pub square_mm: Option<f64>,
    /// A plain chessboard, or a ChArUco board with its markers.
    pub kind: BoardKind,
}

/// What is printed on the board besides its squares.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BoardKind {
    /// A plain chessboard.
    Chessboard,
    /// A ChArUco board (OpenCV ≥ 4.6 layout): ArUco markers in the white squares.
    Charuco(CharucoMarkers),
}

/// The markers of a ChArUco board.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CharucoMarkers {
    /// Side of a marker, mm (smaller than the square).
    pub marker_mm: f64,
    /// The dictionary's name as OpenCV spells it (`DICT_6X6_250`), one of [`DICTIONARIES`].
    pub dictionary: &'static str,
}

/// The marker dictionaries a ChArUco spec may name (those calib-targets 0.16.1 decodes).
pub const DICTIONARIES: [&str; 22] = [
    "DICT_4X4_50",
    "DICT_4X4_100",
    "DICT_4X4_250",
    "DICT_4X4_1000",
    "DICT_5X5_50",
    "DICT_5X5_100",
    "DICT_5X5_250",
    "DICT_5X5_1000",
    "DICT_6X6_50",
    "DICT_6X6_100",
    "DICT_6X6_250",
    "DICT_6X6_1000",
    "DICT_7X7_50",
    "DICT_7X7_100",
    "DICT_7X7_250",
    "DICT_7X7_1000",
    "DICT_ARUCO_ORIGINAL",
    "DICT_APRILTAG_16h5",
    "DICT_APRILTAG_25h9",
    "DICT_APRILTAG_36h10",
    "DICT_APRILTAG_36h11",
    "DICT_ARUCO_MIP_36h12",
];

/// Number of codes of dictionary `name` (its suffix `_250`, or the AprilTag/ArUco family sizes).
fn dictionary_size(name: &str) -> usize {
    match name {
        "DICT_ARUCO_ORIGINAL" => 1024,
        "DICT_APRILTAG_16h5" => 30,
        "DICT_APRILTAG_25h9" => 35,
        "DICT_APRILTAG_36h10" => 2320,
        "DICT_APRILTAG_36h11" => 587,
        "DICT_ARUCO_MIP_36h12" => 250,
        n => n.rsplit('_').next().and_then(|v| v.parse().ok()).unwrap_or(0),
    }
}

/// Which rotations of the board in its own plane map it onto itself, squares' colours included:
/// the labelling of such views cannot be decided from the image.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BoardSymmetry {
    /// No symmetry: corner (0, 0) is always the same physical corner (COLS + ROWS odd, like
    /// OpenCV's 9×6 board of 10×7 squares).
    None,
    /// A half turn maps the board onto itself (COLS + ROWS even, e.g. both square counts odd like
    /// the paper's 9×7-square board): two labellings are possible.
    HalfTurn,
    /// A quarter turn maps the board onto itself (COLS = ROWS, odd): four labellings.
    QuarterTurn,
}

impl BoardSpec {
    /// A chessboard of `cols × rows` inner corners with squares of `square_mm`.
    pub fn chessboard(cols: usize, rows: usize, square_mm: Option<f64>) -> Result<Self, InputError> {
        if cols < 2 || rows < 2 {
            return Err(InputError::new(format!(
                "a chessboard needs at least 2×2 inner corners, got {cols}×{rows}"
            ))
            .help("COLSxROWS counts inner corners: a board of 10×7 squares is chessboard:9x6"));
        }
        if cols > 1000 || rows > 1000 {
            return Err(InputError::new(format!(
                "{cols}×{rows} inner corners is not a plausible board"
            )));
        }
        if let Some(s) = square_mm
            && !(s.is_finite() && s > 0.0)
        {
            return Err(InputError::new(format!(
                "the square size must be a positive length, got {s}"
            )));
        }
        Ok(Self {
            cols,
            rows,
            square_mm,
            kind: BoardKind::Chessboard,
        })
    }

    /// A ChArUco board of `cols × rows` **squares** (OpenCV's `CharucoBoard((cols, rows), …)`),
    /// squares of `square_mm`, markers of `marker_mm` from dictionary `dictionary` (a name of
    /// [`DICTIONARIES`], any case, with or without `DICT_`).
    pub fn charuco(
        cols: usize,
        rows: usize,
        square_mm: f64,
        marker_mm: f64,
        dictionary: &str,
    ) -> Result<Self, InputError> {
        let help = "write charuco:COLSxROWS:SQUARE:MARKER:DICT with COLS×ROWS squares, e.g. charuco:5x7:36.195mm:18.256mm:DICT_6X6_250";
        if cols < 3 || rows < 3 {
            return Err(InputError::new(format!(
                "a ChArUco board needs at least 3×3 squares to have 2×2 inner corners, got {cols}×{rows}"
            ))
            .help(help));
        }
        let mut board = Self::chessboard(cols - 1, rows - 1, Some(square_mm))?;
        if !(marker_mm.is_finite() && marker_mm > 0.0 && marker_mm < square_mm) {
            return Err(InputError::new(format!(
                "the marker side must be positive and smaller than the square ({square_mm} mm), got {marker_mm} mm"
            ))
            .help(help));
        }
        let wanted = dictionary.trim().to_ascii_uppercase();
        let Some(name) = DICTIONARIES.iter().find(|d| {
            let d = d.to_ascii_uppercase();
            d == wanted || d.strip_prefix("DICT_") == Some(wanted.as_str())
        }) else {
            return Err(InputError::new(format!("unknown marker dictionary `{dictionary}`"))
                .help(format!("use one of {}", DICTIONARIES.join(", "))));
        };
        let markers = cols * rows / 2;
        if dictionary_size(name) < markers {
            return Err(InputError::new(format!(
                "{name} has {} markers, fewer than the {markers} of a {cols}×{rows} ChArUco board",
                dictionary_size(name)
            ))
            .help("check the dictionary: a larger one (e.g. _250 or _1000) is needed"));
        }
        board.kind = BoardKind::Charuco(CharucoMarkers {
            marker_mm,
            dictionary: name,
        });
        Ok(board)
    }

    /// The ChArUco markers, or `None` for a chessboard.
    pub fn charuco_markers(&self) -> Option<&CharucoMarkers> {
        match &self.kind {
            BoardKind::Charuco(m) => Some(m),
            BoardKind::Chessboard => None,
        }
    }

    /// The corner's id: `row·cols + col` (OpenCV's ChArUco id; a chessboard's row-major index).
    pub fn corner_id(&self, col: usize, row: usize) -> usize {
        row * self.cols + col
    }

    /// Number of inner corners.
    pub fn corner_count(&self) -> usize {
        self.cols * self.rows
    }

    /// The square size, or an error saying how to give it.
    pub fn square(&self) -> Result<f64, InputError> {
        self.square_mm.ok_or_else(|| {
            InputError::new("the board spec gives no square size, which this command needs")
                .item("--board")
                .help(format!(
                    "append the square side: chessboard:{}x{}:30mm",
                    self.cols, self.rows
                ))
        })
    }

    /// Board-frame coordinates (mm) of every corner, row-major from (0, 0): index `r·cols + c`
    /// is `(c·s, r·s, 0)` on a chessboard, `((c + 1)·s, (r + 1)·s, 0)` on a ChArUco board
    /// (OpenCV's origin at the board's outer corner).
    pub fn object_points(&self) -> Result<Vec<Point3<f64>>, InputError> {
        let s = self.square()?;
        let o = if self.charuco_markers().is_some() { s } else { 0.0 };
        Ok((0..self.rows)
            .flat_map(|r| (0..self.cols).map(move |c| Point3::new(o + c as f64 * s, o + r as f64 * s, 0.0)))
            .collect())
    }

    /// The board's symmetry under in-plane rotations, squares' colours included (none for a
    /// ChArUco board, whose markers differ).
    ///
    /// A half turn maps corner (c, r) to (COLS−1−c, ROWS−1−r) and changes the colour parity of
    /// every square iff COLS + ROWS is odd; a quarter turn needs COLS = ROWS and keeps the colours
    /// iff COLS is odd.
    pub fn symmetry(&self) -> BoardSymmetry {
        if self.charuco_markers().is_some() {
            // The markers' ids tell every corner apart.
            BoardSymmetry::None
        } else if self.cols == self.rows && self.cols % 2 == 1 {
            BoardSymmetry::QuarterTurn
        } else if (self.cols + self.rows).is_multiple_of(2) {
            BoardSymmetry::HalfTurn
        } else {
            BoardSymmetry::None
        }
    }
}

impl fmt::Display for BoardSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let BoardKind::Charuco(m) = &self.kind {
            let s = self.square_mm.unwrap_or_default();
            let (c, r) = (self.cols + 1, self.rows + 1);
            return write!(f, "charuco:{c}x{r}:{s}mm:{}mm:{}", m.marker_mm, m.dictionary);
        }
        write!(f, "chessboard:{}x{}", self.cols, self.rows)?;
        if let Some(s) = self.square_mm {
            write!(f, ":{s}mm")?;
        }
        Ok(())
    }
}

/// A length with an optional unit (`30`, `30mm`, `3cm`, `0.03m`), in millimetres.
pub fn parse_length_mm(text: &str) -> Result<f64, InputError> {
    let t = text.trim();
    let split = t.find(|c: char| c.is_ascii_alphabetic()).unwrap_or(t.len());
    let (number, unit) = t.split_at(split);
    let value: f64 = number
        .trim()
        .parse()
        .map_err(|_| InputError::new(format!("`{text}` is not a length")).help("write e.g. 30, 30mm, 3cm or 0.03m"))?;
    let scale = match unit.trim().to_ascii_lowercase().as_str() {
        "" | "mm" => 1.0,
        "cm" => 10.0,
        "m" => 1000.0,
        "in" => 25.4,
        other => {
            return Err(InputError::new(format!("unknown length unit `{other}` in `{text}`"))
                .help("use mm (the default), cm, m or in"));
        }
    };
    let mm = value * scale;
    if !(mm.is_finite() && mm > 0.0) {
        return Err(InputError::new(format!("the length `{text}` must be positive")));
    }
    Ok(mm)
}

impl FromStr for BoardSpec {
    type Err = InputError;

    /// Parse `chessboard:COLSxROWS[:SQUARE]` or `charuco:COLSxROWS:SQUARE:MARKER:DICT`.
    fn from_str(s: &str) -> Result<Self, InputError> {
        let help = "write chessboard:COLSxROWS[:SQUARE] (inner corners, e.g. chessboard:9x6:30mm) or charuco:COLSxROWS:SQUARE:MARKER:DICT (squares, e.g. charuco:5x7:36.195mm:18.256mm:DICT_6X6_250)";
        let kind = s.trim().split(':').next().unwrap_or_default();
        if kind.eq_ignore_ascii_case("charuco") {
            return parse_charuco(s);
        }
        let mut parts = s.trim().splitn(3, ':');
        parts.next();
        if !kind.eq_ignore_ascii_case("chessboard") && !kind.eq_ignore_ascii_case("checkerboard") {
            return Err(InputError::new(format!("unknown board type `{kind}`")).help(help));
        }
        let dims = parts
            .next()
            .ok_or_else(|| InputError::new(format!("`{s}` gives no size")).help(help))?;
        let (c, r) = dims
            .split_once(['x', 'X', '×'])
            .ok_or_else(|| InputError::new(format!("`{dims}` is not COLSxROWS")).help(help))?;
        let parse = |v: &str| -> Result<usize, InputError> {
            v.trim()
                .parse()
                .map_err(|_| InputError::new(format!("`{v}` is not a whole number of corners")).help(help))
        };
        let square = parts.next().map(parse_length_mm).transpose()?;
        BoardSpec::chessboard(parse(c)?, parse(r)?, square)
    }
}

/// Parse `charuco:COLSxROWS:SQUARE:MARKER:DICT` (squares, as OpenCV's `CharucoBoard`).
fn parse_charuco(s: &str) -> Result<BoardSpec, InputError> {
    let help = "write charuco:COLSxROWS:SQUARE:MARKER:DICT, COLS×ROWS counting squares as OpenCV's CharucoBoard((COLS, ROWS), …), e.g. charuco:5x7:36.195mm:18.256mm:DICT_6X6_250";
    let parts: Vec<&str> = s.trim().split(':').collect();
    let [_, dims, square, marker, dict] = parts[..] else {
        return Err(InputError::new(format!("`{s}` has {} fields, a ChArUco spec has 5", parts.len())).help(help));
    };
    let (c, r) = dims
        .split_once(['x', 'X', '×'])
        .ok_or_else(|| InputError::new(format!("`{dims}` is not COLSxROWS")).help(help))?;
    let parse = |v: &str| -> Result<usize, InputError> {
        v.trim()
            .parse()
            .map_err(|_| InputError::new(format!("`{v}` is not a whole number of squares")).help(help))
    };
    BoardSpec::charuco(
        parse(c)?,
        parse(r)?,
        parse_length_mm(square)?,
        parse_length_mm(marker)?,
        dict,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_specs_with_units() {
        let b: BoardSpec = "chessboard:9x6:30".parse().unwrap();
        assert_eq!((b.cols, b.rows, b.square_mm), (9, 6, Some(30.0)));
        assert_eq!(
            "chessboard:9x6:0.03m".parse::<BoardSpec>().unwrap().square_mm,
            Some(30.0)
        );
        assert_eq!(
            "chessboard:8x6:2.5cm".parse::<BoardSpec>().unwrap().square_mm,
            Some(25.0)
        );
        assert_eq!("chessboard:8x6".parse::<BoardSpec>().unwrap().square_mm, None);
        for bad in [
            "chessboard",
            "chessboard:9",
            "circles:4x11:20",
            "chessboard:1x6",
            "chessboard:9x6:-3",
            "chessboard:9x6:3ft",
        ] {
            assert!(bad.parse::<BoardSpec>().is_err(), "{bad}");
        }
    }

    #[test]
    fn object_points_are_row_major_from_the_origin() {
        let b = BoardSpec::chessboard(3, 2, Some(10.0)).unwrap();
        let p = b.object_points().unwrap();
        assert_eq!(p.len(), 6);
        assert_eq!(p[1], Point3::new(10.0, 0.0, 0.0));
        assert_eq!(p[3], Point3::new(0.0, 10.0, 0.0));
        assert!(BoardSpec::chessboard(3, 2, None).unwrap().object_points().is_err());
    }

    #[test]
    fn parses_charuco_specs_in_squares() {
        let b: BoardSpec = "charuco:5x7:36.195mm:18.256mm:DICT_6X6_250".parse().unwrap();
        assert_eq!((b.cols, b.rows, b.square_mm), (4, 6, Some(36.195)));
        let m = b.charuco_markers().unwrap();
        assert_eq!((m.marker_mm, m.dictionary), (18.256, "DICT_6X6_250"));
        assert_eq!(b.to_string(), "charuco:5x7:36.195mm:18.256mm:DICT_6X6_250");
        assert_eq!(b.to_string().parse::<BoardSpec>().unwrap(), b);
        assert_eq!(b.symmetry(), BoardSymmetry::None);
        let short: BoardSpec = "charuco:5x7:2cm:1cm:6x6_250".parse().unwrap();
        assert_eq!(short.charuco_markers().unwrap().dictionary, "DICT_6X6_250");
        assert_eq!(short.square_mm, Some(20.0));
        // OpenCV's frame: inner corner (c, r) at ((c + 1)·s, (r + 1)·s), id r·4 + c.
        let p = short.object_points().unwrap();
        assert_eq!(p.len(), 24);
        assert_eq!(p[0], Point3::new(20.0, 20.0, 0.0));
        assert_eq!(p[short.corner_id(1, 2)], Point3::new(40.0, 60.0, 0.0));
        for bad in [
            "charuco:5x7:20mm:10mm",
            "charuco:5x7:20mm:25mm:DICT_6X6_250",
            "charuco:2x7:20mm:10mm:DICT_6X6_250",
            "charuco:5x7:20mm:10mm:DICT_6X6_999",
            "charuco:12x12:20mm:10mm:DICT_4X4_50",
            "charuco:5x7::10mm:DICT_6X6_250",
        ] {
            assert!(bad.parse::<BoardSpec>().is_err(), "{bad}");
        }
    }

    #[test]
    fn symmetry_follows_the_square_counts() {
        let sym = |c, r| BoardSpec::chessboard(c, r, None).unwrap().symmetry();
        assert_eq!(sym(9, 6), BoardSymmetry::None); // OpenCV's sample board, 10×7 squares
        assert_eq!(sym(8, 6), BoardSymmetry::HalfTurn); // the paper's 9×7 squares
        assert_eq!(sym(7, 7), BoardSymmetry::QuarterTurn);
        assert_eq!(sym(6, 6), BoardSymmetry::HalfTurn);
    }
}
