//! The editor driven as a user would, by widget labels (egui_kittest + AccessKit): change the
//! distribution and the roughness, undo/redo, save and reload, open a bad file, shortcuts.
//! No GPU is needed: the viewport shows its "no GPU" placeholder.

use egui::{Key, Modifiers};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use specula_brdf::microfacet::DistributionKind;
use specula_brdf::{BsdfKind, MaterialDesc};
use specula_editor::EditorApp;
use specula_editor::files::load_material;
use specula_editor::history::HISTORY_LIMIT;

use eframe::egui;
use egui::accesskit::Role;

fn harness(app: EditorApp) -> Harness<'static, EditorApp> {
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .build_ui_state(|ui, app: &mut EditorApp| app.show(ui), app);
    h.run();
    h
}

fn gold() -> EditorApp {
    let mut app = EditorApp::default();
    app.material =
        MaterialDesc::from_json_str(r#"{"bsdf":"conductor","metal":"Au","alpha":0.04}"#).unwrap();
    app
}

/// Picks `option` in the combo box labelled `label`.
fn choose(h: &mut Harness<'_, EditorApp>, label: &str, option: &str) {
    h.get_by_label(label).click();
    h.run();
    h.get_by_label(option).click();
    h.run();
}

#[test]
fn distribution_roughness_undo_redo() {
    let mut h = harness(gold());
    choose(&mut h, "Distribution", "Beckmann");
    assert_eq!(h.state().material.distribution, DistributionKind::Beckmann);

    h.get_by_role_and_label(Role::Slider, "Roughness α")
        .set_value_accesskit(0.3);
    h.run();
    assert_eq!(h.state().material.alpha, [0.3, 0.3]);

    h.get_by_label("Undo").click();
    h.run();
    assert_eq!(h.state().material.alpha, [0.04, 0.04]);
    assert_eq!(h.state().material.distribution, DistributionKind::Beckmann);
    h.get_by_label("Undo").click();
    h.run();
    assert_eq!(h.state().material.distribution, DistributionKind::Ggx);

    // Ctrl+Y twice redoes both edits.
    h.key_press_modifiers(Modifiers::COMMAND, Key::Y);
    h.run();
    h.key_press_modifiers(Modifiers::COMMAND, Key::Y);
    h.run();
    assert_eq!(h.state().material.distribution, DistributionKind::Beckmann);
    assert_eq!(h.state().material.alpha, [0.3, 0.3]);
    // Ctrl+Z undoes one.
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run();
    assert_eq!(h.state().material.alpha, [0.04, 0.04]);
}

#[test]
fn perceptual_roughness_view_sets_alpha_to_r_squared() {
    let mut h = harness(gold());
    h.get_by_label("glTF r (α = r²)").click();
    h.run();
    h.get_by_role_and_label(Role::Slider, "Roughness r")
        .set_value_accesskit(0.5);
    h.run();
    let a = h.state().material.alpha;
    // α = r² exactly in f32 for r = 0.5.
    assert_eq!(a, [0.25, 0.25]);
}

#[test]
fn save_and_reload() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("saved.json");
    let mut h = harness(gold());
    h.state_mut().file_path = path.display().to_string();
    choose(&mut h, "Distribution", "Blinn–Phong");
    h.get_by_label("Save").click();
    h.run();
    let saved = load_material(&path).unwrap();
    assert_eq!(saved, h.state().material);
    assert_eq!(saved.distribution, DistributionKind::Blinn);
    // Only the target exists: the temporary file was renamed.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);

    choose(&mut h, "Model", "Plastic");
    assert_eq!(h.state().material.bsdf, BsdfKind::Plastic);
    h.get_by_label("Open").click();
    h.run();
    assert_eq!(h.state().material, saved);
    // Opening is an edit too: undo returns to the plastic.
    h.get_by_label("Undo").click();
    h.run();
    assert_eq!(h.state().material.bsdf, BsdfKind::Plastic);

    // Ctrl+S writes the current state.
    h.key_press_modifiers(Modifiers::COMMAND, Key::S);
    h.run();
    assert_eq!(load_material(&path).unwrap().bsdf, BsdfKind::Plastic);
}

/// Issue 12: a save that cannot happen (a missing directory, a path that is a directory, a parent
/// that is a file) shows an error naming the path, changes neither the material nor the history,
/// leaves the previously saved file as it was and creates nothing.
#[test]
fn a_failed_save_shows_the_error_and_keeps_the_old_file() {
    let dir = tempfile::tempdir().unwrap();
    let good = dir.path().join("saved.json");
    let mut h = harness(gold());
    h.state_mut().file_path = good.display().to_string();
    h.get_by_label("Save").click();
    h.run();
    let old = std::fs::read(&good).expect("first save");
    choose(&mut h, "Distribution", "Blinn–Phong");
    let material = h.state().material.clone();
    let history = h.state().history.len();
    for target in [
        dir.path().join("missing").join("m.json"),
        dir.path().to_path_buf(),
        good.join("m.json"),
    ] {
        h.state_mut().file_path = target.display().to_string();
        h.get_by_label("Save").click();
        h.run();
        let status = h.state().status.clone().expect("a status message");
        assert!(status.error, "{}: {status:?}", target.display());
        assert!(
            status.text.contains("could not save")
                && status.text.contains(&target.display().to_string()),
            "{}",
            status.text
        );
        assert!(
            h.query_by_label_contains("could not save").is_some(),
            "on screen"
        );
        assert_eq!(h.state().material, material);
        assert_eq!(h.state().history.len(), history);
        assert_eq!(
            std::fs::read(&good).unwrap(),
            old,
            "the saved file is unchanged"
        );
        // Nothing new beside it: no temporary, no partial file.
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(
            names,
            vec![std::ffi::OsString::from("saved.json")],
            "{}",
            target.display()
        );
    }
}

#[test]
fn a_bad_file_shows_the_error_and_changes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.json");
    std::fs::write(&bad, r#"{"bsdf": "conductor", "alpha": -1}"#).unwrap();
    let mut h = harness(gold());
    let before = h.state().material.clone();
    let history = h.state().history.len();
    h.state_mut().file_path = bad.display().to_string();
    h.get_by_label("Open").click();
    h.run();
    let status = h.state().status.clone().expect("a status message");
    assert!(status.error, "{status:?}");
    assert!(
        status.text.contains("bad.json") && status.text.contains("`alpha`"),
        "{}",
        status.text
    );
    assert_eq!(h.state().material, before);
    assert_eq!(h.state().history.len(), history);
    // The message is on screen.
    assert!(h.query_by_label_contains("bad.json").is_some());

    // A file that does not exist, and one of an unknown type: the same.
    h.state_mut().file_path = dir.path().join("missing.json").display().to_string();
    h.get_by_label("Open").click();
    h.run();
    assert!(h.state().status.as_ref().unwrap().error);
    h.state_mut().file_path = dir.path().join("notes.txt").display().to_string();
    h.get_by_label("Open").click();
    h.run();
    assert!(
        h.state()
            .status
            .as_ref()
            .unwrap()
            .text
            .contains("unsupported")
    );
    assert_eq!(h.state().material, before);
}

#[test]
fn export_writes_extras_brdf() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.gltf");
    let mut h = harness(gold());
    h.state_mut().export_path = out.display().to_string();
    h.get_by_label("Export").click();
    h.run();
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let m = MaterialDesc::from_json(&doc["materials"][0]["extras"]["brdf"]).unwrap();
    assert_eq!(m, h.state().material);
    assert_eq!(
        doc["materials"][0]["pbrMetallicRoughness"]["metallicFactor"],
        1.0
    );
}

#[test]
fn plots_are_cached_and_history_is_bounded() {
    let mut h = harness(gold());
    let n = h.state().plots.computations;
    assert!(n >= 1);
    h.run_steps(10);
    assert_eq!(
        h.state().plots.computations,
        n,
        "unchanged material recomputed its curves"
    );
    h.get_by_role_and_label(Role::Slider, "Roughness α")
        .set_value_accesskit(0.2);
    h.run();
    assert_eq!(h.state().plots.computations, n + 1);

    // Thousands of edits: the undo history stays bounded.
    for i in 0..3000 {
        let mut m = h.state().material.clone();
        m.alpha = [0.01 + (i % 97) as f32 * 0.01; 2];
        h.state_mut().set_material(m, None);
    }
    assert!(h.state().history.len() <= HISTORY_LIMIT);
}

#[test]
fn invalid_combination_is_refused_with_the_schema_message() {
    let mut h = harness(gold());
    let before = h.state().material.clone();
    let mut m = before.clone();
    m.bsdf = BsdfKind::Plastic;
    m.multiscatter = true;
    assert!(!h.state_mut().set_material(m, None));
    assert_eq!(h.state().material, before);
    assert!(
        h.state()
            .status
            .as_ref()
            .unwrap()
            .text
            .contains("`multiscatter`")
    );
}

#[test]
fn mode_switch_and_split_view() {
    use specula_editor::panes::{Slot, SplitMode, ViewMode};
    let mut h = harness(gold());
    // Raster is the default; the switch goes to path traced and back.
    assert_eq!(h.state().mode, ViewMode::Raster);
    assert_eq!(h.state().shown_panes(), ((ViewMode::Raster, Slot::A), None));
    h.get_by_label("Path traced").click();
    h.run();
    assert_eq!(h.state().mode, ViewMode::PathTraced);
    assert_eq!(
        h.state().shown_panes(),
        ((ViewMode::PathTraced, Slot::A), None)
    );

    // Split A | B: materials side by side in the chosen mode; Copy and Swap fill slot B.
    choose(&mut h, "Split", "A | B materials");
    assert_eq!(h.state().split, SplitMode::Materials);
    assert_eq!(
        h.state().shown_panes(),
        (
            (ViewMode::PathTraced, Slot::A),
            Some((ViewMode::PathTraced, Slot::B))
        )
    );
    h.get_by_label("Copy A to B").click();
    h.run();
    assert_eq!(h.state().material_b, h.state().material);
    h.get_by_role_and_label(Role::Slider, "Roughness α")
        .set_value_accesskit(0.3);
    h.run();
    let (a, b) = (h.state().material.clone(), h.state().material_b.clone());
    assert_eq!(a.alpha, [0.3, 0.3]);
    assert_eq!(b.alpha, [0.04, 0.04]);
    h.get_by_label("Swap A/B").click();
    h.run();
    assert_eq!(h.state().material, b);
    assert_eq!(h.state().material_b, a);
    // The swap is one undo step of A.
    h.get_by_label("Undo").click();
    h.run();
    assert_eq!(h.state().material, a);

    // The divider follows a drag: +100 points moves it by 100 / viewport width.
    let rect = h.state().viewport_rect.expect("viewport drawn");
    let before = h.state().divider;
    let start = egui::pos2(rect.min.x + before * rect.width(), rect.center().y);
    h.drag_at(start);
    h.run();
    h.hover_at(start + egui::vec2(50.0, 0.0));
    h.run();
    h.hover_at(start + egui::vec2(100.0, 0.0));
    h.run();
    h.drop_at(start + egui::vec2(100.0, 0.0));
    h.run();
    let moved = h.state().divider - before;
    // The divider follows the pointer (f32 positions: 1e-4 slack).
    assert!(
        (moved - 100.0 / rect.width()).abs() < 1e-4,
        "divider moved by {moved}, expected {}",
        100.0 / rect.width()
    );
    // The drag moved the divider, not the camera.
    assert_eq!(
        h.state().camera,
        specula_editor::viewport::OrbitCamera::default()
    );

    // Raster | path traced of material A.
    choose(&mut h, "Split", "Raster | Path traced");
    assert_eq!(
        h.state().shown_panes(),
        (
            (ViewMode::Raster, Slot::A),
            Some((ViewMode::PathTraced, Slot::A))
        )
    );
}

#[test]
fn preview_objects_tonemap_and_background() {
    use specula_editor::viewport::{PreviewObject, ToneChoice};
    let mut h = harness(gold());
    h.get_by_label("View").click();
    h.run();
    h.get_by_label("Material ball").click();
    h.run();
    assert_eq!(h.state().object, PreviewObject::MaterialBall);
    choose(&mut h, "Tonemap", "Clamp");
    assert_eq!(h.state().tonemap, ToneChoice::Clamp);
    assert!(h.state().background);
    h.get_by_role_and_label(Role::CheckBox, "Background")
        .click();
    h.run();
    assert!(!h.state().background);
}

#[test]
fn f_frames_the_object() {
    use specula_editor::viewport::OrbitCamera;
    let mut h = harness(gold());
    h.state_mut().camera.target = [3.0, -2.0, 1.0];
    h.state_mut().camera.distance = 40.0;
    h.key_press(Key::F);
    h.run();
    // Framing the unit box [-1, 1]³: centred on the origin at 1.15 r / sin(fov/2), r = √3.
    let c = h.state().camera;
    let want = 1.15 * 3f32.sqrt() / (0.5 * OrbitCamera::default().yfov).sin();
    assert_eq!(c.target, [0.0, 0.0, 0.0]);
    assert!((c.distance - want).abs() < 1e-4, "{} vs {want}", c.distance);
}

#[path = "../../scene/tests/data/bad_cases.rs"]
mod bad_cases;

/// The state a failed open must leave as it was.
fn snapshot(app: &EditorApp) -> (MaterialDesc, String, String, usize, bool, bool) {
    (
        app.material.clone(),
        format!("{:?}", app.object),
        format!("{:?}", app.env),
        app.history.len(),
        app.history.can_undo(),
        app.history.can_redo(),
    )
}

/// A file dropped on the window (what egui-winit hands the app natively).
#[derive(Debug)]
struct Dropped(std::path::PathBuf);

impl egui::DroppedFile for Dropped {
    fn path(&self) -> &std::path::Path {
        &self.0
    }

    fn bytes(&self) -> Result<Vec<u8>, String> {
        std::fs::read(&self.0).map_err(|e| e.to_string())
    }
}

/// Opens `path` through the Open button, or (`drop`) by dropping it on the window, and checks
/// that the status shows an error naming the file and that nothing else changed.
fn open_fails(h: &mut Harness<'_, EditorApp>, path: &std::path::Path, drop: bool) -> String {
    let before = snapshot(h.state());
    if drop {
        h.input_mut()
            .dropped_files
            .push(std::sync::Arc::new(Dropped(path.to_path_buf())));
    } else {
        h.state_mut().file_path = path.display().to_string();
        h.get_by_label("Open").click();
    }
    h.run();
    let status = h.state().status.clone().expect("a status message");
    let name = path.file_name().unwrap().to_string_lossy().into_owned();
    assert!(status.error, "{name}: {status:?}");
    assert!(status.text.contains(&name), "{name}: {}", status.text);
    assert_eq!(snapshot(h.state()), before, "{name} changed the state");
    // On screen, not only in the state.
    assert!(
        h.query_by_label_contains(&status.text).is_some(),
        "{name}: message not shown"
    );
    status.text
}

#[test]
fn every_bad_corpus_file_shows_its_error_and_changes_nothing() {
    let corpus = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../scene/tests/data/bad");
    let mut h = harness(gold());
    // A state with an undo and a redo step, so that a change to either would show.
    h.get_by_role_and_label(Role::Slider, "Roughness α")
        .set_value_accesskit(0.3);
    h.run();
    h.get_by_role_and_label(Role::Slider, "Roughness α")
        .set_value_accesskit(0.5);
    h.run();
    h.get_by_label("Undo").click();
    h.run();
    let mut count = 0;
    for (i, (file, expect)) in bad_cases::CASES.iter().enumerate() {
        let path = corpus.join(file);
        // Alternately through Open and drag-and-drop: both call the same loader.
        let text = open_fails(&mut h, &path, i % 2 == 1);
        if specula_editor::files::FileKind::of(&path).is_ok() {
            for e in *expect {
                assert!(text.contains(e), "{file}: `{e}` not in {text}");
            }
        } else {
            assert!(text.contains("unsupported"), "{file}: {text}");
        }
        count += 1;
    }
    assert!(count >= 60, "only {count} corpus files");

    // Bad material JSON of every kind the issue lists, and paths that are not files.
    let dir = tempfile::tempdir().unwrap();
    let materials: &[(&str, &str, &str)] = &[
        ("empty.json", "", "EOF"),
        ("truncated.json", r#"{"bsdf": "conduc"#, "EOF"),
        ("wrong_type.json", r#"{"bsdf": 3}"#, "`bsdf`"),
        (
            "unknown_field.json",
            r#"{"bsdf": "diffuse", "colour": 1}"#,
            "colour",
        ),
        ("nan.json", r#"{"bsdf": "conductor", "alpha": NaN}"#, "json"),
        (
            "huge.json",
            r#"{"bsdf": "conductor", "alpha": 1e300}"#,
            "`alpha`",
        ),
        (
            "negative.json",
            r#"{"bsdf": "dielectric", "int_ior": -1.5}"#,
            "`int_ior`",
        ),
        ("not_an_object.json", "[1, 2, 3]", "json"),
    ];
    for (i, (name, text, expect)) in materials.iter().enumerate() {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        let msg = open_fails(&mut h, &p, i % 2 == 0);
        assert!(
            msg.to_lowercase().contains(&expect.to_lowercase()),
            "{name}: `{expect}` not in {msg}"
        );
    }
    let folder = dir.path().join("folder.gltf");
    std::fs::create_dir(&folder).unwrap();
    open_fails(&mut h, &folder, false);
    let folder = dir.path().join("folder.json");
    std::fs::create_dir(&folder).unwrap();
    open_fails(&mut h, &folder, true);
    open_fails(&mut h, &dir.path().join("missing.hdr"), false);
}

#[test]
fn simplify_toggle_renders_the_simplified_material_and_lists_decisions() {
    // Oren–Nayar at σ = 0.05 rad is within 1e-3 of Lambert (the Oren–Nayar terms are O(σ²))
    // and Lambert's eval is several times cheaper, so that substitution is kept at TOL 0.02.
    let mut app = EditorApp::default();
    app.material =
        MaterialDesc::from_json_str(r#"{"bsdf":"oren_nayar","sigma":0.05,"reflectance":0.5}"#)
            .unwrap();
    let mut h = harness(app);
    let history = h.state().history.len();
    assert_eq!(h.state().rendered_material(), &h.state().material);
    h.get_by_label("Simplify (tol)").click();
    h.run();
    // The run is on a thread: step until it reports (it takes < 1 s on an idle core; 60 s
    // allows for a loaded machine).
    let start = std::time::Instant::now();
    while h.state().simplify.result.is_none() && start.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(20));
        h.step();
    }
    h.run();
    let r = h
        .state()
        .simplify
        .result
        .clone()
        .expect("the simplification finished");
    let tol = h.state().simplify.tol;
    assert!(!r.simplified.decisions.is_empty());
    for d in &r.simplified.decisions {
        // Every kept substitution is within the tolerance, and its row is on screen.
        if d.accepted {
            assert!(d.error.shape < tol && d.error.albedo < tol, "{d:?}");
        }
        let shown = specula_editor::simplify_panel::label(d.change);
        assert!(h.query_by_label_contains(&shown).is_some(), "{shown}");
    }
    let lambert = r
        .simplified
        .decisions
        .iter()
        .find(|d| d.change == "Oren–Nayar → Lambert")
        .expect("the Oren–Nayar decision");
    assert!(lambert.accepted, "{lambert:?}");
    assert!(h.query_by_label_contains("CPU eval").is_some());
    // The viewport renders the simplified material; the edited one and the history are
    // untouched.
    assert_eq!(h.state().rendered_material().bsdf, BsdfKind::Diffuse);
    assert_eq!(h.state().material.bsdf, BsdfKind::OrenNayar);
    assert_eq!(h.state().history.len(), history);
    // Off again: the full material.
    h.get_by_label("Simplify (tol)").click();
    h.run();
    assert_eq!(h.state().rendered_material(), &h.state().material);
}

#[test]
fn the_file_browser_opens_and_saves() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("presets")).unwrap();
    let plastic = dir.path().join("presets").join("red plastic.json");
    std::fs::write(
        &plastic,
        r#"{"bsdf":"plastic","reflectance":[0.8,0.1,0.1],"alpha":0.1}"#,
    )
    .unwrap();
    std::fs::write(dir.path().join("notes.txt"), "not listed").unwrap();
    let mut app = gold();
    app.file_path = dir.path().join("start.json").display().to_string();
    let mut h = harness(app);
    // Browse… lists the directory of the file path: the sub-directory, not the .txt.
    h.get_by_label("Browse…").click();
    h.run();
    assert!(h.query_by_label("notes.txt").is_none());
    h.get_by_label("presets/").click();
    h.run();
    h.get_by_label("red plastic.json").click();
    h.run();
    assert_eq!(h.state().material.bsdf, BsdfKind::Plastic);
    assert!(h.state().browser.mode.is_none(), "the window closes");
    assert!(h.state().history.can_undo());
    // Save as… into a new name in the same directory.
    h.get_by_label("File").click();
    h.run();
    h.get_by_label("Save as…").click();
    h.run();
    assert_eq!(h.state().browser.name, "red plastic.json");
    h.get_by_label("File name").click();
    h.run();
    h.key_press_modifiers(Modifiers::COMMAND, Key::A);
    h.get_by_label("File name").type_text("copy");
    h.run();
    assert_eq!(h.state().browser.name, "copy");
    h.get_by_label("Save here").click();
    h.run();
    // A name without an extension gets ".json".
    let written = dir.path().join("presets").join("copy.json");
    assert_eq!(load_material(&written).unwrap(), h.state().material);
    assert_eq!(h.state().file_path, written.display().to_string());
}
