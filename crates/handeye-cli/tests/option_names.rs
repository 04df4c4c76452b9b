//! The library's errors name its option fields (`allow_partial`, `board`, `fix`, `setup`,
//! `import`); each command renders them as its own flags.

mod common;
use common::{handeye, shared_data};

fn stdout_and_stderr(out: &std::process::Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

#[test]
fn detect_names_allow_partial_and_board_as_flags() {
    let Some(dir) = shared_data("visp-franka-eye-in-hand") else {
        return;
    };
    // A 9×6 board searched as 10×7: only part of that board is in the image.
    let out = handeye()
        .args(["detect", "--board", "chessboard:10x7"])
        .arg(dir.join("franka_image-1.png"))
        .output()
        .expect("runs");
    let text = stdout_and_stderr(&out);
    assert!(text.contains("--allow-partial"), "{text}");
    assert!(
        !text.contains("allow_partial") && !text.contains("the option"),
        "{text}"
    );
    let json = handeye()
        .args(["detect", "--json", "--board", "chessboard:10x7"])
        .arg(dir.join("franka_image-1.png"))
        .output()
        .expect("runs");
    let text = stdout_and_stderr(&json);
    assert!(text.contains("--allow-partial"), "{text}");
}

#[test]
fn intrinsics_and_axxb_name_fix_setup_and_import_as_flags() {
    let tmp = tempfile::tempdir().expect("tmp");
    let image = tmp.path().join("view.png");
    std::fs::write(&image, b"not read: the list is refused first").expect("write");
    let out = handeye()
        .args(["intrinsics", "--board", "chessboard:9x6:20mm", "--fix", "k9"])
        .arg(&image)
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(2));
    let text = stdout_and_stderr(&out);
    assert!(
        text.contains("--fix") && text.contains("k9") && !text.contains("`fix`"),
        "{text}"
    );

    let out = handeye()
        .args(["axxb", "--import", "visp", "--setup", "eye_in_hand", "--pairs"])
        .arg(tmp.path().join("no-such-folder"))
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(2));
    let text = stdout_and_stderr(&out);
    assert!(text.contains("--import") && !text.contains("the option"), "{text}");

    let pairs = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/axxb/pairs.json");
    let out = handeye()
        .args(["axxb", "--import", "moveit", "--pairs"])
        .arg(&pairs)
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(2));
    let text = stdout_and_stderr(&out);
    assert!(text.contains("--setup") && !text.contains("the option"), "{text}");
}
