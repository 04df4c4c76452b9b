//! Camera files against files written by OpenCV 5.1's `cv2.FileStorage`
//! (`tools/golden/camera_yaml.py` → `tests/data/opencv_camera*.yaml`).

mod common;

use std::path::Path;

use handeye::camera::{CameraFormat, opencv_yaml_text, read_camera_file};

fn golden(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(name)
}

#[test]
fn reads_what_cv2_filestorage_writes() {
    let f = read_camera_file(&golden("opencv_camera.yaml")).unwrap();
    assert_eq!(f.format, CameraFormat::OpenCv);
    let c = f.camera;
    assert_eq!(
        (c.fx, c.fy, c.cx, c.cy),
        (
            536.0733525695812,
            536.016274321127,
            342.37049026731523,
            235.53690922554156
        )
    );
    assert_eq!(
        c.coefficients(),
        [
            -0.26508923084796127,
            -0.046748192568001494,
            0.0018330363813870412,
            -0.00031466515210715873,
            0.252321354698738
        ]
    );
    assert_eq!(c.image_size, Some((640, 480)));
    assert_eq!(f.rms_px, Some(0.4086951461990947));
    let r = read_camera_file(&golden("opencv_camera_rational.yaml")).unwrap();
    assert_eq!(r.camera.coefficients().len(), 8);
    assert_eq!(r.camera.distortion[7], 0.003);
}

/// Our writer produces cv2's text exactly, but for the header: `%YAML:1.0` (read by every
/// OpenCV version) where OpenCV 5.1 writes `%YAML 1.2`.
#[test]
fn writes_the_structure_cv2_writes() {
    for name in ["opencv_camera.yaml", "opencv_camera_rational.yaml"] {
        let expected = std::fs::read_to_string(golden(name)).unwrap();
        let f = read_camera_file(&golden(name)).unwrap();
        let ours = opencv_yaml_text(&f.camera, f.rms_px).unwrap();
        let (our_header, our_body) = ours.split_once('\n').unwrap();
        let (_, their_body) = expected.split_once('\n').unwrap();
        assert_eq!(our_header, "%YAML:1.0");
        assert_eq!(our_body, their_body, "{name}");
    }
}

#[test]
fn reads_the_visp_camera_of_the_franka_data() {
    let Some(dir) = common::shared_data("visp-franka-eye-in-hand") else {
        return;
    };
    let f = read_camera_file(&dir.join("franka_camera.xml")).unwrap();
    assert_eq!(f.format, CameraFormat::Visp);
    let c = f.camera;
    assert_eq!(
        (c.fx, c.fy, c.cx, c.cy),
        (
            607.5931396484375,
            607.574951171875,
            323.46282958984375,
            243.2552947998047
        )
    );
    assert_eq!(c.distortion[0], 0.0);
    assert_eq!(c.image_size, Some((640, 480)));
}
