//! Measuring the classifiers: fresh renders across the full range of conditions, scored against
//! what was rendered, with confusion matrices, errors by condition, and the same patches after
//! blur, darkening, a small rotation and JPEG compression (changes the classifiers were not
//! tuned on).

use image::RgbImage;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use crate::obslog::Percept;
use crate::perception::{FixtureError, Shot, Shown, classify, door_state_of, random_shot, read_labels, render};
use crate::vocab::{DoorState, ObjectKind};

/// How well one kind was read under one condition (or overall).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Score {
    /// What the patches have in common (`all`, `night, lamps off`, `blurred`, …).
    pub condition: String,
    /// Patches scored.
    pub patches: usize,
    /// Door and switch: share read right. Thermometer: share within 1.5 °C.
    pub accuracy: f64,
    /// Thermometer: mean absolute error \[°C\] (0 for the others).
    pub mae_c: f64,
    /// Thermometer: largest error \[°C\] (an unreadable patch counts as 30).
    pub max_error_c: f64,
    /// Patches read with confidence below 0.5 (the patrol would look again).
    pub low_confidence: usize,
    /// Thermometer: patches that gave no reading at all.
    pub unread: usize,
    /// Thermometer: mean absolute error over the patches that gave a reading \[°C\].
    pub mae_read_c: f64,
}

/// The report for one kind of object.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KindReport {
    /// The kind.
    pub kind: ObjectKind,
    /// Door: closed, half open, open; switch: off, on.
    pub classes: Vec<String>,
    /// Rows: what was shown; columns: what was read (door and switch).
    pub confusion: Vec<Vec<usize>>,
    /// Overall and by condition.
    pub scores: Vec<Score>,
    /// The same patches transformed.
    pub robustness: Vec<Score>,
}

/// One scored patch.
struct Outcome {
    right: bool,
    /// No reading (a thermometer's NaN, or no classification).
    unread: bool,
    error_c: f64,
    low_confidence: bool,
    truth_class: usize,
    read_class: usize,
}

fn score(shown: &Shown, percept: &Percept) -> Outcome {
    let low_confidence = percept.confidence() < 0.5;
    let door_class = DoorState::level;
    match (*shown, *percept) {
        (Shown::Door { angle_deg }, Percept::Door { state, .. }) => {
            let (t, r) = (door_class(door_state_of(angle_deg)), door_class(state));
            Outcome { right: t == r, unread: false, error_c: 0.0, low_confidence, truth_class: t, read_class: r }
        }
        (Shown::Switch { on }, Percept::Switch { on: read, .. }) => Outcome {
            right: on == read,
            unread: false,
            error_c: 0.0,
            low_confidence,
            truth_class: usize::from(on),
            read_class: usize::from(read),
        },
        (Shown::Thermometer { reading_c }, Percept::Thermometer { reading_c: read, .. }) => {
            let error = if read.is_finite() { f64::from((read - reading_c).abs()) } else { 30.0 };
            let unread = !read.is_finite();
            Outcome { right: error <= 1.5, unread, error_c: error, low_confidence, truth_class: 0, read_class: 0 }
        }
        _ => Outcome { right: false, unread: true, error_c: 30.0, low_confidence, truth_class: 0, read_class: 0 },
    }
}

/// Classifies a patch and scores it; a patch that cannot be classified (not the camera's size,
/// which a render and these transforms never produce) scores as wrong.
fn read_and_score(kind: ObjectKind, image: &RgbImage, shown: &Shown) -> Outcome {
    classify(kind, image).map_or(
        Outcome { right: false, unread: true, error_c: 30.0, low_confidence: true, truth_class: 0, read_class: 0 },
        |p| score(shown, &p),
    )
}

fn summarise(condition: &str, outcomes: &[&Outcome], thermometer: bool) -> Score {
    let n = outcomes.len().max(1) as f64;
    Score {
        condition: condition.to_string(),
        patches: outcomes.len(),
        accuracy: outcomes.iter().filter(|o| o.right).count() as f64 / n,
        mae_c: if thermometer { outcomes.iter().map(|o| o.error_c).sum::<f64>() / n } else { 0.0 },
        max_error_c: outcomes.iter().map(|o| o.error_c).fold(0.0, f64::max),
        low_confidence: outcomes.iter().filter(|o| o.low_confidence).count(),
        unread: outcomes.iter().filter(|o| o.unread).count(),
        mae_read_c: if thermometer {
            let read: Vec<f64> = outcomes.iter().filter(|o| !o.unread).map(|o| o.error_c).collect();
            read.iter().sum::<f64>() / read.len().max(1) as f64
        } else {
            0.0
        },
    }
}

/// The conditions a shot is scored under besides `all`.
fn conditions_of(shot: &Shot) -> Vec<String> {
    let c = &shot.conditions;
    let light = match (c.daylight > 0.0, c.lamps_on) {
        (true, _) => "day",
        (false, true) => "night, lamps on",
        (false, false) => "night, lamps off (robot's lamp only)",
    };
    let distance = format!("distance {:.1} m", (shot.view.distance_m * 5.0).floor() / 5.0);
    let mut conditions = vec![light.to_string(), distance];
    conditions.push(if c.occlusion.is_some() { "occupant in view" } else { "unoccluded" }.to_string());
    conditions.push(if c.blur_px > 0.0 { "blurred" } else { "sharp" }.to_string());
    conditions.push(if c.noise_sigma > 0.02 { "noise σ > 0.02" } else { "noise σ ≤ 0.02" }.to_string());
    conditions
}

/// A change applied to a rendered patch.
type Transform = fn(&RgbImage) -> RgbImage;

/// Changes the patches were not tuned on, by name.
fn transforms() -> Vec<(&'static str, Transform)> {
    vec![
        ("blurred (σ 1.5 px more)", |img| imageproc::filter::gaussian_blur_f32(img, 1.5)),
        ("darkened (× 0.5)", |img| {
            let mut out = img.clone();
            out.pixels_mut().for_each(|p| p.0 = p.0.map(|c| c / 2));
            out
        }),
        ("rotated 3°", |img| rotated(img, 3.0)),
        ("JPEG quality 60", |img| jpeg_round_trip(img, 60)),
        // What a cheap camera's stream does (issue 17's set).
        ("JPEG quality 30", |img| jpeg_round_trip(img, 30)),
        ("blurred (σ 2 px more)", |img| imageproc::filter::gaussian_blur_f32(img, 2.0)),
        ("rotated −5°", |img| rotated(img, -5.0)),
        ("rotated +5°", |img| rotated(img, 5.0)),
        ("12 dead pixels", dead_pixels),
    ]
}

/// The names of the transforms the classifiers are held to 90 % under.
pub const HELD_TRANSFORMS: [&str; 4] = ["blurred (σ 1.5 px more)", "darkened (× 0.5)", "rotated 3°", "JPEG quality 60"];

fn rotated(img: &RgbImage, degrees: f32) -> RgbImage {
    imageproc::geometric_transformations::rotate_about_center(
        img,
        degrees.to_radians(),
        imageproc::geometric_transformations::Interpolation::Bilinear,
        imageproc::geometric_transformations::Border::Replicate,
    )
}

/// Twelve pixels stuck black or white, at places spread by a fixed step (a sensor's dead pixels
/// stay where they are).
fn dead_pixels(img: &RgbImage) -> RgbImage {
    let mut out = img.clone();
    let (w, h) = out.dimensions();
    for k in 0..12u32 {
        let (x, y) = ((k * 37 + 11) % w, (k * 53 + 7) % h);
        out.put_pixel(x, y, image::Rgb(if k % 2 == 0 { [0, 0, 0] } else { [255, 255, 255] }));
    }
    out
}

fn jpeg_round_trip(img: &RgbImage, quality: u8) -> RgbImage {
    let mut bytes = Vec::new();
    let encoded = image::codecs::jpeg::JpegEncoder::new_with_quality(&mut bytes, quality).encode_image(img);
    match encoded.ok().and_then(|()| image::load_from_memory(&bytes).ok()) {
        Some(decoded) => decoded.to_rgb8(),
        // An encoder failure leaves the patch as it was (and is visible in the score: none).
        None => img.clone(),
    }
}

/// Renders `count` patches of each kind from `rng`, scores them, and scores the first
/// `robustness_count` of them again after each transform.
pub fn evaluate(count: usize, robustness_count: usize, rng: &mut ChaCha8Rng) -> Vec<KindReport> {
    let mut reports = Vec::new();
    for kind in [ObjectKind::Door, ObjectKind::AcSwitch, ObjectKind::Thermometer] {
        let thermometer = kind == ObjectKind::Thermometer;
        let mut shots = Vec::with_capacity(count);
        let mut outcomes = Vec::with_capacity(count);
        let mut images = Vec::with_capacity(robustness_count);
        for i in 0..count {
            let shot = random_shot(kind, rng);
            let image = render(&shot.shown, &shot.view, &shot.conditions, rng);
            outcomes.push(read_and_score(kind, &image, &shot.shown));
            shots.push(shot);
            if i < robustness_count {
                images.push(image);
            }
        }
        let classes: Vec<String> = match kind {
            ObjectKind::Door => DoorState::ALL.map(|s| s.text().to_string()).to_vec(),
            ObjectKind::AcSwitch => vec!["off".into(), "on".into()],
            ObjectKind::Thermometer => Vec::new(),
        };
        let mut confusion = vec![vec![0usize; classes.len()]; classes.len()];
        if !thermometer {
            for o in &outcomes {
                confusion[o.truth_class][o.read_class] += 1;
            }
        }
        let all: Vec<&Outcome> = outcomes.iter().collect();
        let mut scores = vec![summarise("all", &all, thermometer)];
        let mut names: Vec<String> = shots.iter().flat_map(conditions_of).collect();
        names.sort();
        names.dedup();
        for name in names {
            let subset: Vec<&Outcome> =
                shots.iter().zip(&outcomes).filter(|(s, _)| conditions_of(s).contains(&name)).map(|(_, o)| o).collect();
            scores.push(summarise(&name, &subset, thermometer));
        }
        let robustness = transforms()
            .into_iter()
            .map(|(name, transform)| {
                let transformed: Vec<Outcome> = images
                    .iter()
                    .zip(&shots)
                    .map(|(image, shot)| read_and_score(kind, &transform(image), &shot.shown))
                    .collect();
                summarise(name, &transformed.iter().collect::<Vec<_>>(), thermometer)
            })
            .collect();
        reports.push(KindReport { kind, classes, confusion, scores, robustness });
    }
    reports
}

/// The score of each kind of object on a folder of labelled patches (`labels.csv` beside the
/// PNGs, as `render-fixtures` writes): patches made or changed by any other tool — another
/// image library's JPEG, blur or rotation, or a real camera's crops — scored as the renders are.
pub fn evaluate_labelled(dir: &std::path::Path) -> Result<Vec<(ObjectKind, Score)>, FixtureError> {
    let labels = read_labels(dir)?;
    let mut scores = Vec::new();
    for kind in [ObjectKind::Door, ObjectKind::AcSwitch, ObjectKind::Thermometer] {
        let mut outcomes = Vec::new();
        for label in labels.iter().filter(|l| l.kind == kind) {
            let path = dir.join(&label.file);
            let image = image::open(&path).map_err(|error| FixtureError::Image { path, error })?.to_rgb8();
            let shown = match kind {
                ObjectKind::Door => Shown::Door { angle_deg: label.value },
                ObjectKind::AcSwitch => Shown::Switch { on: label.state == "on" },
                ObjectKind::Thermometer => Shown::Thermometer { reading_c: label.value },
            };
            outcomes.push(read_and_score(kind, &image, &shown));
        }
        if !outcomes.is_empty() {
            let name = dir.file_name().map_or_else(|| "all".into(), |n| n.to_string_lossy().into_owned());
            scores
                .push((kind, summarise(&name, &outcomes.iter().collect::<Vec<_>>(), kind == ObjectKind::Thermometer)));
        }
    }
    Ok(scores)
}
