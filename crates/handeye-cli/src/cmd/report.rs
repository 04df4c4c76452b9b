//! `handeye report`: results.json to one self-contained HTML page.

use std::path::{Path, PathBuf};

use handeye::io::OutputSet;
use handeye::project::RunResults;
use handeye::report::{ReportOptions, read_results, report_html};
use handeye::{Error, InputError};

#[derive(clap::Args)]
pub struct Args {
    /// The results.json written by `handeye run` (or `handeye demo`).
    results: PathBuf,
    /// The HTML file to write.
    #[arg(short, long, value_name = "FILE")]
    out: PathBuf,
    /// The project folder that the image paths in results.json are relative to (default: the
    /// folder above results.json's when the images are there, as for `handeye run`'s default
    /// `results` folder, else results.json's own folder).
    #[arg(long, value_name = "DIR")]
    images: Option<PathBuf>,
}

/// The report of `doc` as HTML text; image paths are relative to `image_root`.
pub fn report_text(doc: &RunResults, image_root: Option<&Path>) -> Result<String, Error> {
    Ok(report_html(
        doc,
        &ReportOptions {
            image_root: image_root.map(Path::to_path_buf),
        },
    ))
}

/// The folder the images of `doc` (read from `results`) are relative to.
fn guess_image_root(doc: &RunResults, results: &Path) -> Option<PathBuf> {
    let dir = results.parent().map_or_else(|| PathBuf::from("."), Path::to_path_buf);
    let dir = if dir.as_os_str().is_empty() {
        PathBuf::from(".")
    } else {
        dir
    };
    let first = &doc.configurations.first()?.image;
    [dir.join(".."), dir].into_iter().find(|d| d.join(first).is_file())
}

pub fn run(args: &Args) -> Result<(), Error> {
    let mut outputs = OutputSet::new();
    outputs.protect(&args.results);
    outputs.add(&args.out, Vec::new());
    outputs.check()?;
    let text = handeye::io::document::read_text(&args.results)
        .map_err(|e| Error::from(e.help("pass the results.json written by `handeye run`")))?;
    // Duplicate keys are refused before the typed read.
    handeye::io::document::parse_json_strict(&text).map_err(|e| {
        Error::from(
            InputError::new(format!("not JSON: {e}"))
                .file(&args.results)
                .item(format!("line {}, column {}", e.line(), e.column()))
                .help("pass the results.json written by `handeye run`"),
        )
    })?;
    let doc = read_results(&text).map_err(|e| Error::from(e.file(&args.results)))?;
    let root = match &args.images {
        Some(d) => Some(d.clone()),
        None => guess_image_root(&doc, &args.results),
    };
    let html = report_text(&doc, root.as_deref()).map_err(|e| match e {
        Error::Input(ie) if ie.file.is_none() => Error::Input(ie.file(&args.results)),
        other => other,
    })?;
    let mut outputs = OutputSet::new();
    outputs.protect(&args.results);
    outputs.add(&args.out, html);
    outputs.commit()?;
    println!("report: {}", args.out.display());
    Ok(())
}
