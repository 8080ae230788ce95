//! Perception: the classifiers read the committed fixtures as labelled, and a fresh render with a
//! seed not used in development meets the accuracy bars.

use habitbot::eval::{HELD_TRANSFORMS, evaluate};
use habitbot::obslog::Percept;
use habitbot::perception::{classify, door_state_of, read_labels};
use habitbot::seed::{Stream, rng_for};
use habitbot::vocab::ObjectKind;

use crate::support::repo;

#[test]
fn every_committed_fixture_is_read_as_labelled() {
    let dir = repo("tests/fixtures/perception");
    let labels = read_labels(&dir).unwrap();
    assert_eq!(labels.len(), 120);
    for label in &labels {
        let image = image::open(dir.join(&label.file)).unwrap().to_rgb8();
        let percept = classify(label.kind, &image).unwrap();
        match (label.kind, percept) {
            (ObjectKind::Door, Percept::Door { state, .. }) => {
                assert_eq!(state, door_state_of(label.value), "{label:?}");
                assert_eq!(format!("{state:?}").to_lowercase().replace("halfopen", "half_open"), label.state);
            }
            (ObjectKind::AcSwitch, Percept::Switch { on, .. }) => assert_eq!(on, label.state == "on", "{label:?}"),
            (ObjectKind::Thermometer, Percept::Thermometer { reading_c, .. }) => {
                assert!((reading_c - label.value).abs() <= 1.5, "{reading_c} for {label:?}");
            }
            (kind, percept) => panic!("{kind:?} read as {percept:?}"),
        }
    }
}

#[test]
fn a_fresh_held_out_render_meets_the_accuracy_bars() {
    // Seed 20261213 was not used while the classifiers were developed.
    let reports = evaluate(2000, 300, &mut rng_for(20261213, Stream::Camera));
    for report in &reports {
        let all = &report.scores[0];
        assert_eq!((all.condition.as_str(), all.patches), ("all", 2000));
        match report.kind {
            ObjectKind::Door | ObjectKind::AcSwitch => {
                assert!(all.accuracy >= 0.995, "{:?}: {all:?}", report.kind);
                let right: usize = (0..report.classes.len()).map(|i| report.confusion[i][i]).sum();
                assert_eq!(right as f64 / 2000.0, all.accuracy, "the confusion matrix agrees");
            }
            ObjectKind::Thermometer => {
                assert!(all.mae_c <= 0.3 && all.max_error_c <= 1.5, "{all:?}");
            }
        }
        // Transformed patches the classifiers were not tuned on: still mostly right (the camera
        // stream's harsher set is measured, not yet held to a bar).
        for score in report.robustness.iter().filter(|s| HELD_TRANSFORMS.contains(&s.condition.as_str())) {
            assert!(score.accuracy >= 0.9, "{:?} {score:?}", report.kind);
        }
    }
}

#[test]
fn a_straight_on_noise_free_patch_reads_as_the_geometry_says() {
    use habitbot::perception::{Conditions, Shown, Viewpoint, render};
    let sharp = Conditions { daylight: 1.0, lamps_on: false, noise_sigma: 0.0, blur_px: 0.0, occlusion: None };
    let view = |d| Viewpoint { distance_m: d, bearing_rad: 0.0, offset_px: [0.0, 0.0] };
    let mut rng = rng_for(1, Stream::Camera);
    // Thermometer at 25 °C from 1 m: the liquid's top is at the board's centre height, so at the
    // patch's middle row: the pixel 8 rows above is glass, 8 below is liquid.
    let patch = render(&Shown::Thermometer { reading_c: 25.0 }, &view(1.0), &sharp, &mut rng);
    let red = |p: image::Rgb<u8>| i32::from(p.0[0]) - i32::from(p.0[1]) > 100;
    assert!(!red(*patch.get_pixel(48, 40)) && red(*patch.get_pixel(48, 56)));
    match classify(ObjectKind::Thermometer, &patch).unwrap() {
        Percept::Thermometer { reading_c, .. } => assert!((reading_c - 25.0).abs() < 0.2, "{reading_c}"),
        other => panic!("{other:?}"),
    }
    // A door from 1.1 m (F = 32 px): the doorway spans 0.9·32/1.1 = 26.2 px about the centre,
    // the trim 3.7 px more; 20 px right of the centre is wall. Half open, the angle comes back
    // within 5°.
    let patch = render(&Shown::Door { angle_deg: 45.0 }, &view(1.1), &sharp, &mut rng);
    let [r, g, b] = patch.get_pixel(68, 48).0;
    // Daylight 1 lights the wall by 0.3 + 0.6 = 0.9: (0.80, 0.76, 0.68) · 0.9 · 255.
    assert!((r, g, b) == (184, 174, 156), "wall at (68, 48): {:?}", (r, g, b));
    match classify(ObjectKind::Door, &patch).unwrap() {
        Percept::Door { angle_deg, .. } => assert!((angle_deg - 45.0).abs() < 5.0, "{angle_deg}"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn patches_changed_by_another_image_library_are_still_read() {
    // Renders from a seed not used in development, changed by Pillow (libjpeg's encoder with
    // its 4:2:0 chroma, Pillow's blur and rotation) rather than by the image/imageproc code the
    // renderer and evaluate-perception's own transforms share.
    let dir = crate::support::tempdir().unwrap();
    let (source, changed) = (dir.path().join("renders"), dir.path().join("stream"));
    let mut rng = rng_for(20261217, Stream::Camera);
    habitbot::perception::write_fixtures(&source, 300, &mut rng).unwrap();
    let out =
        crate::support::pillow_python().arg(repo("tests/camera_stream.py")).args([&source, &changed]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let pixels = |path: std::path::PathBuf| image::open(path).unwrap().to_rgb8().into_raw();
    for transform in ["jpeg_q30", "blur_2px", "half_light", "rotate_plus_5"] {
        let file = "thermometer_0000.png";
        assert_ne!(
            pixels(source.join(file)),
            pixels(changed.join(transform).join(file)),
            "{transform} changed nothing"
        );
    }
    for transform in ["jpeg_q30", "blur_2px", "half_light", "rotate_minus_5", "rotate_plus_5", "dead_pixels_12"] {
        let scores = habitbot::eval::evaluate_labelled(&changed.join(transform)).unwrap();
        assert_eq!(scores.len(), 3, "{transform}");
        for (kind, score) in scores {
            assert_eq!((score.condition.as_str(), score.patches), (transform, 300));
            match kind {
                ObjectKind::Door | ObjectKind::AcSwitch => {
                    assert!(score.accuracy >= 0.99, "{transform} {kind:?}: {score:?}");
                }
                ObjectKind::Thermometer => {
                    assert!(score.unread as f64 <= 0.01 * 300.0 && score.mae_read_c <= 0.5, "{transform}: {score:?}");
                }
            }
        }
    }
}

#[test]
fn a_short_blurred_column_beside_a_person_is_still_found() {
    use habitbot::perception::{Conditions, Occlusion, Shown, Viewpoint, render};
    // A person's purple shirt down the patch's left edge, 2 px of blur: the blurred edge between
    // shirt and beige wall is a little red in every row, more in sum than a column at 15 °C (the
    // liquid 0.045 m tall) — the tube is where red is clear, not where it adds up.
    let conditions = Conditions {
        daylight: 0.0,
        lamps_on: true,
        noise_sigma: 0.003,
        blur_px: 2.0,
        occlusion: Some(Occlusion { from_left: true, width_share: 0.06 }),
    };
    let view = Viewpoint { distance_m: 1.06, bearing_rad: 13.6f32.to_radians(), offset_px: [2.7, 4.4] };
    let patch = render(&Shown::Thermometer { reading_c: 15.1 }, &view, &conditions, &mut rng_for(3, Stream::Camera));
    match classify(ObjectKind::Thermometer, &patch).unwrap() {
        Percept::Thermometer { reading_c, .. } => assert!((reading_c - 15.1).abs() <= 1.0, "{reading_c}"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_closed_door_blurred_by_two_pixels_reads_closed() {
    use habitbot::perception::{Conditions, Shown, Viewpoint, render};
    use habitbot::vocab::DoorState;
    // Blur blends the leaf with the trim at both of the doorway's ends; counting only pixels
    // clearly leaf there took the blend for an opening (24–29° on such patches).
    let conditions = Conditions { daylight: 0.0, lamps_on: false, noise_sigma: 0.01, blur_px: 2.0, occlusion: None };
    let mut rng = rng_for(5, Stream::Camera);
    for (distance_m, bearing_deg) in [(1.28, 10.5), (1.22, 14.3), (1.17, 6.3), (1.21, 8.7)] {
        let view = Viewpoint { distance_m, bearing_rad: f32::to_radians(bearing_deg), offset_px: [0.0, 0.0] };
        let patch = render(&Shown::Door { angle_deg: 1.0 }, &view, &conditions, &mut rng);
        match classify(ObjectKind::Door, &patch).unwrap() {
            Percept::Door { state, angle_deg, .. } => {
                assert_eq!(state, DoorState::Closed, "{angle_deg}° from {distance_m} m, {bearing_deg}°");
            }
            other => panic!("{other:?}"),
        }
    }
}
