//! Scene files that cannot give an image are refused at load with the key that is wrong, and
//! a loaded scene lists every file it was built from (so no output may overwrite one).

use sharp_spectra::Grid;
use sharp_trace::scene_file::{LoadOptions, load_scene};
use std::path::{Path, PathBuf};

const OBJ: &str = "o quad\nusemtl white\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n\
                   o lamp\nusemtl lamp\nv 0 0 1\nv 1 0 1\nv 0 1 1\nf 1 2 3\n";

/// A one-triangle scene in `dir` with `camera` and `luminance` (TOML values) and a light file.
fn scene(dir: &Path, camera: &str, luminance: &str) -> PathBuf {
    std::fs::write(dir.join("s.obj"), OBJ).unwrap();
    let mut lamp = String::from("wavelength_nm,lamp\n");
    for w in (380..=780).step_by(5) {
        lamp += &format!("{w},1.0\n");
    }
    std::fs::write(dir.join("lamp.csv"), lamp).unwrap();
    let toml = format!(
        "obj = \"s.obj\"\n[camera]\n{camera}\nvfov_deg = 40.0\n\
         [light]\ndefault = \"file\"\nluminance = {luminance}\n\
         [light.choices]\nfile = [\"lamp.csv\"]\nd65 = [\"D65\"]\n\
         [materials.white]\nreflectance = 0.5\n[materials.lamp]\nemission = \"light\"\n\
         [objects]\nquad = \"white\"\nlamp = \"lamp\"\n"
    );
    let p = dir.join("s.toml");
    std::fs::write(&p, toml).unwrap();
    p
}

fn load(path: &Path) -> Result<sharp_trace::scene_file::LoadedScene, String> {
    let opts = LoadOptions {
        grid: Grid::default(),
        light: None,
        observer: "cie1931-2".into(),
    };
    load_scene(path, &opts).map_err(|e| e.to_string())
}

const GOOD_CAMERA: &str = "position = [0.3, 0.3, -3.0]\nlook_at = [0.3, 0.3, 0.0]";

#[test]
fn a_loaded_scene_lists_its_scene_obj_and_spectrum_files() {
    let dir = tempfile::tempdir().unwrap();
    let p = scene(dir.path(), GOOD_CAMERA, "15.0");
    let loaded = load(&p).unwrap();
    let names: Vec<String> = loaded
        .files
        .iter()
        .map(|f| f.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["s.toml", "s.obj", "lamp.csv"]);
}

#[test]
fn degenerate_cameras_and_luminances_are_refused_with_their_key() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            "position = [0.3, 0.3, -3.0]\nlook_at = [0.3, 0.3, -3.0]",
            "15.0",
            "camera.look_at equals camera.position",
        ),
        (
            "position = [1e300, 0.3, -3.0]\nlook_at = [0.3, 0.3, 0.0]",
            "15.0",
            "camera.position",
        ),
        (
            "position = [0.3, 0.3, -3.0]\nlook_at = [0.3, nan, 0.0]",
            "15.0",
            "camera.look_at",
        ),
        (
            "position = [0.3, 0.3, -3.0]\nlook_at = [0.3, 0.3, 0.0]\nup = [0.0, 0.0, 1.0]",
            "15.0",
            "camera.up is zero or parallel",
        ),
        (
            "position = [0.3, 0.3, -3.0]\nlook_at = [0.3, 0.3, 0.0]\nup = [0.0, 0.0, 0.0]",
            "15.0",
            "camera.up is zero or parallel",
        ),
        (GOOD_CAMERA, "1e308", "light.luminance = 1e308"),
        (GOOD_CAMERA, "0.0", "light.luminance = 0e0"),
        (GOOD_CAMERA, "nan", "light.luminance = NaN"),
    ];
    for (camera, luminance, want) in cases {
        let p = scene(dir.path(), camera, luminance);
        let err = load(&p)
            .err()
            .unwrap_or_else(|| panic!("{camera} / {luminance} loaded"));
        assert!(err.contains(want), "{camera} / {luminance}: {err}");
        assert!(err.contains("s.toml"), "{err}");
    }
}
