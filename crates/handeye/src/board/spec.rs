//! Board specifications: `chessboard:COLSxROWS[:SQUARE]`.
//!
//! `COLS × ROWS` are **inner** corners (a board of 10×7 squares is `chessboard:9x6`). `SQUARE` is
//! the side of a square, in millimetres by default or with a unit: `30`, `30mm`, `3cm`, `0.03m`.
//!
//! The board frame (`docs/conventions.md`): origin at inner corner (0, 0), x along the COLS
//! index, y along the ROWS index, z = x × y (into the board when it faces the camera). Corner
//! `(c, r)` is at `(c·s, r·s, 0)`. Which physical corner is (0, 0) is fixed by
//! [`crate::board::label`]: the outer corner square touching it is dark.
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
        Ok(Self { cols, rows, square_mm })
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
    /// is `(c·s, r·s, 0)`.
    pub fn object_points(&self) -> Result<Vec<Point3<f64>>, InputError> {
        let s = self.square()?;
        Ok((0..self.rows)
            .flat_map(|r| (0..self.cols).map(move |c| Point3::new(c as f64 * s, r as f64 * s, 0.0)))
            .collect())
    }

    /// The board's symmetry under in-plane rotations, squares' colours included.
    ///
    /// A half turn maps corner (c, r) to (COLS−1−c, ROWS−1−r) and changes the colour parity of
    /// every square iff COLS + ROWS is odd; a quarter turn needs COLS = ROWS and keeps the colours
    /// iff COLS is odd.
    pub fn symmetry(&self) -> BoardSymmetry {
        if self.cols == self.rows && self.cols % 2 == 1 {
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

    /// Parse `chessboard:COLSxROWS[:SQUARE]`.
    fn from_str(s: &str) -> Result<Self, InputError> {
        let help = "write chessboard:COLSxROWS[:SQUARE], inner corners, e.g. chessboard:9x6:30mm";
        let mut parts = s.trim().splitn(3, ':');
        let kind = parts.next().unwrap_or_default();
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
    fn symmetry_follows_the_square_counts() {
        let sym = |c, r| BoardSpec::chessboard(c, r, None).unwrap().symmetry();
        assert_eq!(sym(9, 6), BoardSymmetry::None); // OpenCV's sample board, 10×7 squares
        assert_eq!(sym(8, 6), BoardSymmetry::HalfTurn); // the paper's 9×7 squares
        assert_eq!(sym(7, 7), BoardSymmetry::QuarterTurn);
        assert_eq!(sym(6, 6), BoardSymmetry::HalfTurn);
    }
}
