
use super::*;

const MINIMAL: &str = r#"
[board]
spec = "chessboard:8x6:30mm"
[camera]
file = "camera.yaml"
[world]
tracker_from_world = "tw.json"
[board_in_world]
world_from_board = "wb.json"
[configurations.a]
image = "a.png"
tracker_from_flange = "a.json"
[configurations.b]
image = "b.png"
tracker_from_flange = "b.json"
"#;

#[test]
fn parses_and_keeps_configuration_order_and_names() {
    let p = parse_project(MINIMAL, Path::new("/cell/project.toml")).unwrap();
    let names: Vec<&str> = p.configurations.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["a", "b"]);
    assert_eq!(p.configurations[1].image.path, Path::new("/cell/b.png"));
    assert_eq!(p.mean, MeanMethod::Chordal);
    assert!(matches!(p.camera, CameraSource::File(_)));
}

#[test]
fn errors_name_the_file_and_the_field() {
    let bad = MINIMAL.replace("image = \"b.png\"", "imgae = \"b.png\"");
    let e = parse_project(&bad, Path::new("p.toml")).unwrap_err();
    assert_eq!(e.item.as_deref(), Some("configurations.b.imgae"));
    assert_eq!(e.file.as_deref(), Some(Path::new("p.toml")));
    let bad = MINIMAL.replace("tracker_from_flange = \"b.json\"", "");
    let e = parse_project(&bad, Path::new("p.toml")).unwrap_err();
    assert!(e.message.contains("configuration `b`"), "{e}");
    let e = parse_project("[board\nspec = 1", Path::new("p.toml")).unwrap_err();
    assert!(e.message.contains("TOML"), "{e}");
    let bad = MINIMAL.replace("chessboard:8x6:30mm", "chessboard:8x6");
    let e = parse_project(&bad, Path::new("p.toml")).unwrap_err();
    assert_eq!(e.item.as_deref(), Some("board.spec"));
    let bad = MINIMAL.replace(
        "[configurations.a]\nimage = \"a.png\"",
        "[configurations.a]\nimage = \"a.png\"\njoints = [1, 2]",
    );
    let e = parse_project(&bad, Path::new("p.toml")).unwrap_err();
    assert!(e.message.contains("[robot]"), "{e}");
}

#[test]
fn selectors_split_from_paths() {
    let text = MINIMAL.replace(
            "tracker_from_world = \"tw.json\"",
            "primary = \"probe/block.csv#primary\"\nsecondary = \"probe/block.csv#secondary\"\ntertiary = \"probe/block.csv#tertiary\"",
        );
    let p = parse_project(&text, Path::new("/c/p.toml")).unwrap();
    let WorldSource::Probed { primary, .. } = p.world else {
        panic!("probed")
    };
    assert_eq!(primary.path, Path::new("/c/probe/block.csv"));
    assert_eq!(primary.selector.as_deref(), Some("primary"));
    assert_eq!(primary.field, "world.primary");
}
