//! The corners each pair of a pose-pairs file was seen with (for the `reprojection` method):
//! from the file's corner file where it has the pair's image, else detected in the image.
//!
//! Pairs are matched to images by id ([`PairViews::images`]) and images to corner-file entries by
//! normalized path ([`crate::board::corner_file::known_or_detected`]), never by position: an
//! image without a board is an error naming its pair, not a shift of the pairing.

use std::path::{Path, PathBuf};

use crate::board::corner_file::{known_or_detected, read_corner_file};
use crate::board::{BoardDetection, BoardSpec};
use crate::camera::CameraModel;
use crate::error::{Error, InputError};
use crate::motion::pairs::PoseSet;
use crate::motion::pairs_file::PairViews;
use crate::motion::reprojection::CornerView;

/// One pair's corners.
#[derive(Debug, Clone, PartialEq)]
pub struct PairCorners {
    /// The pair's id.
    pub id: String,
    /// Its image, as the pairs file names it (joined to the pairs file's folder).
    pub image: PathBuf,
    /// The corners came from the corner file (else from detection in the image).
    pub from_corner_file: bool,
    /// The labelling was chosen from the image (a board symmetric under a half turn).
    pub ambiguous: bool,
    /// Board points (row-major, mm) and their pixels.
    pub view: CornerView,
}

/// The corners of every pair of `set`, in pair order. `pairs_file` names the file in errors;
/// `detect` detects `board` in the images the corner file does not hold (one result per path,
/// in order). Every pair needs an image whose board is found complete, at the camera's image
/// size; otherwise an error lists each failing pair with its image.
pub fn corner_views(
    set: &PoseSet,
    views: &PairViews,
    pairs_file: &Path,
    board: &BoardSpec,
    camera: &CameraModel,
    detect: &dyn Fn(&[PathBuf]) -> Vec<BoardDetection>,
) -> Result<Vec<PairCorners>, Error> {
    if views.images.is_empty() {
        return Err(InputError::new("the pairs file names no images: the reprojection method needs the board's corners at each station")
            .file(pairs_file)
            .help("give each pair an \"image\" (relative to the pairs file; a CSV: a last column `image`), and optionally a top-level \"corners\" file written by `handeye detect --json`")
            .into());
    }
    let missing: Vec<&str> = set
        .pairs
        .iter()
        .filter(|p| !views.images.contains_key(&p.id))
        .map(|p| p.id.as_str())
        .collect();
    if !missing.is_empty() {
        return Err(InputError::new(format!(
            "{} pair(s) name no image: {}",
            missing.len(),
            missing.join(", ")
        ))
        .file(pairs_file)
        .item("image")
        .help("every pair needs its image for the reprojection method")
        .into());
    }
    board.square()?;
    let known: Vec<BoardDetection> = match &views.corners {
        Some(f) => read_corner_file(f, board)?,
        None => Vec::new(),
    };
    let images: Vec<(&str, &PathBuf)> = set
        .pairs
        .iter()
        .filter_map(|p| {
            let (id, image) = views.images.get_key_value(&p.id)?;
            Some((id.as_str(), image))
        })
        .collect();
    let paths: Vec<PathBuf> = images.iter().map(|(_, image)| (*image).clone()).collect();
    let found = known_or_detected(&paths, &known, detect);
    let mut failures = Vec::new();
    let mut out = Vec::with_capacity(images.len());
    for ((id, image), d) in images.into_iter().zip(found) {
        let Some((d, from_corner_file)) = d else {
            failures.push(format!(
                "pair {id}: {}: the detector returned no result",
                image.display()
            ));
            continue;
        };
        let problem = crate::camera::usable_for_pose(&d, camera, board).err();
        if let Some(p) = problem {
            let source = if from_corner_file { " (corner file)" } else { "" };
            failures.push(format!("pair {id}: {}{source}: {p}", image.display()));
            continue;
        }
        out.push(PairCorners {
            id: id.to_string(),
            image: image.clone(),
            from_corner_file,
            ambiguous: d.ambiguous,
            view: CornerView {
                object: d.object_points(board)?,
                image: d.points(),
            },
        });
    }
    if !failures.is_empty() {
        return Err(InputError::new(format!(
            "no corners for {} pair(s):\n  {}",
            failures.len(),
            failures.join("\n  ")
        ))
        .file(pairs_file)
        .help("fix these images, or remove their pairs (pairs are matched by id, so the others keep their images)")
        .into());
    }
    Ok(out)
}
