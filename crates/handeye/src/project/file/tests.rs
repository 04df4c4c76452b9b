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

fn error(text: &str) -> InputError {
    parse_project(text, Path::new("p.toml")).expect_err("refused")
}

/// The 1-based line of `text` that starts with `start`.
fn line(text: &str, start: &str) -> usize {
    text.lines().position(|l| l.starts_with(start)).expect("the line") + 1
}

fn says_line(e: &InputError, n: usize) {
    assert!(e.message.starts_with(&format!("line {n}: ")), "not line {n}: {e}");
    assert_eq!(e.file.as_deref(), Some(Path::new("p.toml")), "{e}");
}

#[test]
fn errors_say_the_line_of_the_value() {
    // A value the validation refuses.
    let text = MINIMAL.replace(
        "world_from_board = \"wb.json\"",
        "world_from_board = \"wb.json\"\nplacement_sigma_mm = -1",
    );
    let e = error(&text);
    assert_eq!(e.item.as_deref(), Some("board_in_world.placement_sigma_mm"));
    says_line(&e, line(&text, "placement_sigma_mm"));
    assert!(
        e.help.as_deref().is_some_and(|h| h.contains("placement_sigma_mm = [")),
        "{e}"
    );
    // A value another parser refuses.
    let text = MINIMAL.replace("chessboard:8x6:30mm", "chessboard:8x6");
    let e = error(&text);
    assert_eq!(e.item.as_deref(), Some("board.spec"));
    says_line(&e, line(&text, "spec ="));
    // A missing key: the line of its table.
    let text = MINIMAL.replace("image = \"b.png\"\n", "");
    let e = error(&text);
    assert_eq!(e.item.as_deref(), Some("configurations.b.image"));
    assert!(e.message.contains("missing `image`"), "{e}");
    says_line(&e, line(&text, "[configurations.b]"));
}

#[test]
fn unknown_keys_in_nested_tables_are_refused_naming_the_path_and_the_allowed_keys() {
    let text = MINIMAL.replace("image = \"b.png\"", "imgae = \"b.png\"");
    let e = error(&text);
    assert_eq!(e.item.as_deref(), Some("configurations.b.imgae"));
    says_line(&e, line(&text, "imgae"));
    for allowed in [
        "image",
        "flange_markers",
        "tracker_from_flange",
        "joints",
        "base_from_flange",
    ] {
        assert!(e.message.contains(&format!("`{allowed}`")), "{allowed}: {e}");
    }
    // In an inline table, and at the top.
    let text = MINIMAL.replace(
        "[board]\nspec = \"chessboard:8x6:30mm\"",
        "board = { spec = \"chessboard:8x6:30mm\", size = 3 }",
    );
    let e = error(&text);
    assert_eq!(e.item.as_deref(), Some("board.size"), "{e}");
    assert!(
        e.message.contains("unknown field `size`") && e.message.contains("`spec`"),
        "{e}"
    );
    let e = error(&format!("unit = \"mm\"\n{MINIMAL}"));
    assert_eq!(e.item.as_deref(), Some("unit"), "{e}");
    says_line(&e, 1);
    assert!(
        e.message.contains("`units`") && e.message.contains("`configurations`"),
        "{e}"
    );
}

#[test]
fn wrong_types_are_refused_naming_the_field_and_the_line() {
    let text = format!("{MINIMAL}[probe]\nsigma = \"small\"\n");
    let e = error(&text);
    assert_eq!(e.item.as_deref(), Some("probe.sigma"));
    says_line(&e, line(&text, "sigma ="));
    assert!(e.message.contains("string"), "{e}");
    let text = MINIMAL.replace(
        "[configurations.a]\nimage = \"a.png\"",
        "[configurations.a]\nimage = \"a.png\"\njoints = [1, \"two\", 3]",
    );
    let e = error(&text);
    assert_eq!(e.item.as_deref(), Some("configurations.a.joints[1]"), "{e}");
    says_line(&e, line(&text, "joints ="));
    let e = error(&format!(
        "camera = 3\n{}",
        MINIMAL.replace("[camera]\nfile = \"camera.yaml\"", "")
    ));
    assert_eq!(e.item.as_deref(), Some("camera"), "{e}");
    // Numbers TOML allows but a project does not.
    let text = format!("{MINIMAL}[probe]\nmarker_sigma = nan\n");
    let e = error(&text);
    assert_eq!(e.item.as_deref(), Some("probe.marker_sigma"));
    says_line(&e, line(&text, "marker_sigma"));
    let text = format!("{MINIMAL}[robot]\nmodel = \"ur5e\"\njoint_sigma_deg = -0.1\n");
    let e = error(&text);
    assert_eq!(e.item.as_deref(), Some("robot.joint_sigma_deg"));
    assert!(e.message.contains("negative"), "{e}");
}

#[test]
fn duplicate_keys_and_tables_are_refused_with_their_line() {
    let text = MINIMAL.replace("image = \"a.png\"", "image = \"a.png\"\nimage = \"c.png\"");
    let e = error(&text);
    assert!(
        e.message.contains("not a valid TOML file") && e.message.contains("duplicate"),
        "{e}"
    );
    says_line(&e, line(&text, "image = \"c.png\""));
    let text = format!("{MINIMAL}[configurations.a]\nimage = \"c.png\"\n");
    let e = error(&text);
    assert!(e.message.contains("duplicate"), "{e}");
    let lines: Vec<&str> = text.lines().collect();
    let second = lines.iter().rposition(|l| *l == "[configurations.a]").expect("header") + 1;
    says_line(&e, second);
}

#[test]
fn option_field_errors_of_other_parsers_name_the_project_field() {
    let text = MINIMAL.replace(
        "[camera]\nfile = \"camera.yaml\"",
        "[camera]\nimages = [\"i1.png\", \"i2.png\"]\nfix = [\"k9\"]",
    );
    let e = error(&text);
    assert_eq!(e.item.as_deref(), Some("camera.fix"), "{e}");
    assert!(!e.to_string().contains("--"), "names a flag: {e}");
}

/// Parse `text` at `path`, write the raw file back as TOML and parse that: the same project.
fn round_trip(text: &str, path: &Path) -> Project {
    let p = parse_project(text, path).unwrap_or_else(|e| panic!("{e}"));
    let raw: super::raw::RawProject = toml::from_str(text).expect("raw");
    let again = toml::to_string(&raw).expect("TOML");
    let q = parse_project(&again, path).unwrap_or_else(|e| panic!("{e}\n{again}"));
    assert_eq!(p, q, "{again}");
    p
}

#[cfg(feature = "images")]
#[test]
fn every_simulated_project_and_the_documented_one_round_trip() {
    use crate::sim::{CellSpec, Preset, Views, project_toml, write_project_with};
    let dir = tempfile::tempdir().expect("tmp");
    let cell = crate::sim::build(&CellSpec::preset(Preset::Paper).expect("spec"), 3).expect("cell");
    let written = write_project_with(&cell, dir.path(), Views::Corners { sigma_px: 0.1 }).expect("write");
    let mut texts = vec![std::fs::read_to_string(&written.project).expect("project")];
    texts.push(project_toml(&cell, Views::Rendered));
    for text in &texts {
        let p = round_trip(text, &written.project);
        let names: Vec<&str> = p.configurations.iter().map(|c| c.name.as_str()).collect();
        let expected: Vec<&str> = cell.configurations.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(names, expected);
        let CameraSource::Images { images, options, .. } = &p.camera else {
            panic!("intrinsics images")
        };
        assert_eq!(images.len(), cell.intrinsics.len());
        assert_eq!(options.fixed, ["k3"]);
        assert_eq!(
            p.robot.as_ref().map(|r| r.model.as_str()),
            Some(cell.robot_nominal.name.as_str())
        );
        assert!(
            p.configurations
                .iter()
                .all(|c| matches!(c.robot, Some(RobotPose::Joints(..))))
        );
        assert!(p.probe_sigma.is_some() && p.board_placement_sigma.is_some());
    }
    assert!(
        parse_project(&texts[0], &written.project)
            .expect("parses")
            .detections
            .is_some()
    );

    // docs/formats.md's commented project (its joint table written for its two configurations).
    let docs = include_str!("../../../../../docs/formats.md");
    let start = docs.find("## Project files").expect("section");
    let block = &docs[start..];
    let block = &block[block.find("```toml\n").expect("toml block") + 8..];
    let block = &block[..block.find("```").expect("block end")];
    let docs_dir = tempfile::tempdir().expect("tmp");
    std::fs::create_dir_all(docs_dir.path().join("robot")).expect("mkdir");
    std::fs::write(
        docs_dir.path().join("robot/joints.csv"),
        "c1,0,1,2,3,4,5\nc2,5,4,3,2,1,0\n",
    )
    .expect("joints");
    let p = round_trip(block, &docs_dir.path().join("project.toml"));
    assert_eq!(p.configurations.len(), 2);
    assert_eq!(p.mean, MeanMethod::Chordal);

    // Every project under examples/ (none today).
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    for entry in std::fs::read_dir(&examples).expect("examples").flatten() {
        for f in std::fs::read_dir(entry.path()).into_iter().flatten().flatten() {
            if f.path().extension().is_some_and(|e| e == "toml") {
                let text = std::fs::read_to_string(f.path()).expect("example");
                round_trip(&text, &f.path());
            }
        }
    }
}

/// Issue 16 item 8: a placement σ of 1e200 mm gave a covariance of `null`; σ beyond a plausible
/// placement uncertainty is refused where it is read, naming the field and its line.
#[test]
fn implausible_placement_sigmas_are_refused() {
    for (key, value) in [
        ("placement_sigma_mm", "1e200"),
        ("placement_sigma_mm", "[0.03, 0.03, 5000.0]"),
        ("placement_sigma_deg", "[0.0, 0.0, 200.0]"),
    ] {
        let text = MINIMAL.replace(
            "world_from_board = \"wb.json\"",
            &format!("world_from_board = \"wb.json\"\n{key} = {value}"),
        );
        let e = error(&text);
        assert_eq!(e.item.as_deref(), Some(format!("board_in_world.{key}").as_str()));
        says_line(&e, line(&text, key));
        assert!(e.message.contains("is not a placement uncertainty"), "{e}");
    }
    let text = MINIMAL.replace(
        "world_from_board = \"wb.json\"",
        "world_from_board = \"wb.json\"\nplacement_sigma_mm = [0.03, 0.03, 0.0]\nplacement_sigma_deg = 0.01",
    );
    assert!(parse_project(&text, Path::new("p.toml")).is_ok());
}
