//! What the recording holds of the lidar and the camera: the scans where the estimate put them,
//! patches that still show what perception read, and the options that choose which go on it.

use std::process::Stdio;

use habitbot::Pose;
use habitbot::log::{PATCH_READING_STEP_C, Recorder, patch_jpeg};
use habitbot::obslog::{Percept, read_observations};
use habitbot::perception::{classify, read_labels};
use habitbot::sim::Scan;

use crate::support::{habitbot, repo, rerun_cli};

#[test]
fn the_recorded_scan_is_each_return_placed_by_the_scans_pose() {
    // The robot-frame points the recording held before (range along the beam's angle), placed by
    // the pose as the viewer did with the estimate's transform, computed here beam by beam with
    // their own sine and cosine; the recorder's points come from rotating one beam to the next.
    let pose = Pose { x: 2.5, y: -1.25, yaw_rad: 2.2 };
    let beams = 360;
    let ranges_m: Vec<f32> = (0..beams)
        .map(|i| match i % 7 {
            0 => f32::INFINITY,
            3 => f32::NAN,
            k => 0.12 + 3.3 * (k as f32 * 0.37 + i as f32 * 0.011).fract(),
        })
        .collect();
    let increment = std::f32::consts::TAU / beams as f32;
    let scan = Scan { time_secs: 0.0, pose, angle_increment_rad: increment, ranges_m: ranges_m.clone() };
    let expected: Vec<[f64; 2]> = ranges_m
        .iter()
        .enumerate()
        .filter(|(_, r)| r.is_finite())
        .map(|(i, &r)| {
            let a = f64::from(pose.yaw_rad) + i as f64 * std::f64::consts::TAU / f64::from(beams);
            [f64::from(pose.x) + f64::from(r) * a.cos(), f64::from(pose.y) + f64::from(r) * a.sin()]
        })
        .collect();
    let recorded: Vec<[f32; 3]> = Recorder::scan_points(&scan).collect();
    assert_eq!(recorded.len(), expected.len(), "one point per valid return, none for the others");
    assert_eq!(expected.len(), 360 - 2 * 52 + 1, "52 beams of 360 are i ≡ 0 and 51 are i ≡ 3 (mod 7)");
    let worst = recorded
        .iter()
        .zip(&expected)
        .map(|(p, e)| (f64::from(p[0]) - e[0]).hypot(f64::from(p[1]) - e[1]))
        .fold(0.0, f64::max);
    assert!(worst < 1e-3, "a point {worst} m from where the pose puts it");
}

#[test]
fn a_patch_on_the_recording_reads_as_the_raw_one() {
    // Every committed fixture, JPEG-encoded as the recording holds it and decoded as a viewer
    // would: the same door state and switch position as the raw patch, a thermometer within the
    // step `--record-patches changes` counts as a change; and at most a quarter of the bytes.
    let dir = repo("tests/fixtures/perception");
    let (mut raw_bytes, mut jpeg_bytes) = (0, 0);
    for label in read_labels(&dir).unwrap() {
        let raw = image::open(dir.join(&label.file)).unwrap().to_rgb8();
        let jpeg = patch_jpeg(&raw).unwrap();
        raw_bytes += raw.as_raw().len();
        jpeg_bytes += jpeg.len();
        let shown = image::load_from_memory_with_format(&jpeg, image::ImageFormat::Jpeg).unwrap().to_rgb8();
        assert_eq!(shown.dimensions(), raw.dimensions());
        match (classify(label.kind, &raw).unwrap(), classify(label.kind, &shown).unwrap()) {
            (Percept::Door { state: a, .. }, Percept::Door { state: b, .. }) => assert_eq!(a, b, "{label:?}"),
            (Percept::Switch { on: a, .. }, Percept::Switch { on: b, .. }) => assert_eq!(a, b, "{label:?}"),
            (Percept::Thermometer { reading_c: a, .. }, Percept::Thermometer { reading_c: b, .. }) => {
                assert!((a - b).abs() < PATCH_READING_STEP_C, "{a} raw, {b} shown: {label:?}");
            }
            (raw, shown) => panic!("{raw:?} raw, {shown:?} shown"),
        }
    }
    assert!(jpeg_bytes * 4 <= raw_bytes, "{jpeg_bytes} B of JPEG for {raw_bytes} B of RGB");
}

/// Patrols a tenth of a day of the small house with `options`; the `rrd print` listing, the
/// summary and the observation log's records.
fn patrol_with(options: &[&str]) -> (String, serde_json::Value, Vec<habitbot::obslog::ObservationRecord>) {
    let dir = crate::support::tempdir().unwrap();
    patrol_into(dir.path(), "0.1", options)
}

/// [`patrol_with`] for `days`, its files in `dir`: `run.rrd`, `observations.csv`.
fn patrol_into(
    dir: &std::path::Path,
    days: &str,
    options: &[&str],
) -> (String, serde_json::Value, Vec<habitbot::obslog::ObservationRecord>) {
    let (rrd, observations) = (dir.join("run.rrd"), dir.join("observations.csv"));
    let out = habitbot()
        .args(["patrol", "--scenario"])
        .arg(repo("assets/scenarios/small_house.toml"))
        .args(["--days", days, "--rrd"])
        .arg(&rrd)
        .arg("--observations")
        .arg(&observations)
        .args(options)
        .stderr(Stdio::null())
        .output()
        .unwrap();
    assert!(out.status.success(), "{options:?}");
    let listing = rerun_cli().args(["rrd", "print"]).arg(&rrd).output().unwrap();
    assert!(listing.status.success());
    let (_, records) = read_observations(&observations).unwrap();
    (String::from_utf8(listing.stdout).unwrap(), serde_json::from_slice(&out.stdout).unwrap(), records)
}

/// The small house's objects, in the scenario's order (the observation log's columns).
const OBJECTS: [&str; 4] = ["front_door", "living_room_ac", "bedroom_ac", "thermometer"];

/// Rows holding `column` of every object's `perception/<object><child>` entity, summed.
fn rows_per_object(listing: &str, child: &str, column: &str) -> usize {
    OBJECTS.iter().map(|o| rows(listing, &format!("/perception/{o}{child}"), column)).sum()
}

/// Rows of `entity` holding `column`, summed over the chunks `rrd print` lists.
fn rows(listing: &str, entity: &str, column: &str) -> usize {
    listing
        .lines()
        .filter(|l| l.contains(&format!(" - {entity} - ")) && l.contains(column))
        .map(|l| l.split(" with ").nth(1).and_then(|r| r.split(' ').next()).unwrap().parse::<usize>().unwrap())
        .sum()
}

#[test]
fn record_lidar_and_record_patches_choose_what_goes_on_the_recording() {
    let (every, summary, records) = patrol_with(&[]);
    let looks = summary["perception"]["observations"].as_u64().unwrap() as usize;
    assert_eq!(summary["perception"]["second_looks"], 0, "the counts below assume one look a visit");
    assert!(looks >= 16, "{looks} looks");
    // By default a scan a second while the robot runs (its moving time, to within a scan a leg)
    // and every look's patch.
    let moving = summary["moving_sim_seconds"].as_f64().unwrap();
    let scans = rows(&every, "/world/lidar", "Points3D:positions");
    assert!((scans as f64 - moving).abs() <= moving * 0.05 + 2.0, "{scans} scans in {moving} s");
    assert_eq!(rows_per_object(&every, "/patch", "EncodedImage:blob"), looks);

    // The scan before each look only, and no patches but every reading.
    let (sparse, ..) = patrol_with(&["--record-lidar", "patrols", "--record-patches", "off"]);
    assert_eq!(rows(&sparse, "/world/lidar", "Points3D:positions"), looks);
    assert!(!sparse.contains("/patch - "), "a patch was recorded with --record-patches off");
    assert_eq!(rows_per_object(&sparse, "", "TextLog:text"), looks);

    // No scans; a patch where the reading changed from the one whose patch was recorded last
    // (another state; a thermometer 0.5 °C or more away), counted here from the observation log.
    let (changes, ..) = patrol_with(&["--record-lidar", "off", "--record-patches", "changes"]);
    assert_eq!(rows(&changes, "/world/lidar", "Points3D:positions"), 0);
    let mut recorded_patches = 0;
    for (k, object) in OBJECTS.iter().enumerate() {
        let mut expected = 0;
        let mut last: Option<Percept> = None;
        for percept in records.iter().filter_map(|r| r.objects[k].1) {
            let changed = match (last, percept) {
                (None, _) => true,
                (Some(Percept::Thermometer { reading_c: a, .. }), Percept::Thermometer { reading_c: b, .. }) => {
                    (a - b).abs() >= 0.5
                }
                (Some(a), b) => a.text() != b.text(),
            };
            if changed {
                expected += 1;
                last = Some(percept);
            }
        }
        let recorded = rows(&changes, &format!("/perception/{object}/patch"), "EncodedImage:blob");
        assert_eq!(recorded, expected, "{object}");
        recorded_patches += recorded;
    }
    assert!(recorded_patches < looks, "{recorded_patches} of {looks} patches: nothing left out");
}

#[test]
fn a_run_across_cuts_records_every_pose_once_and_the_same_for_the_same_seed() {
    // 0.6 days: two 6-hour cuts of the file. The poses (every 0.2 s while the robot runs, or
    // every 1 s as asked) are all there once, and two runs give recordings rerun calls equal.
    let dirs = [crate::support::tempdir().unwrap(), crate::support::tempdir().unwrap()];
    let (listing, summary, _) = patrol_into(dirs[0].path(), "0.6", &[]);
    patrol_into(dirs[1].path(), "0.6", &[]);
    let moving = summary["moving_sim_seconds"].as_f64().unwrap();
    let poses = rows(&listing, "/world/robot", "Transform3D:translation") as f64;
    // One pose at the start, then one every 0.2 s of stepping (a leg's first may come early).
    assert!((poses - moving / 0.2).abs() <= moving / 0.2 * 0.02 + 10.0, "{poses} poses in {moving} s");
    let compare = rerun_cli()
        .args(["rrd", "compare"])
        .arg(dirs[0].path().join("run.rrd"))
        .arg(dirs[1].path().join("run.rrd"))
        .output()
        .unwrap();
    assert!(compare.status.success(), "{}", String::from_utf8_lossy(&compare.stderr));

    let (sparse, summary, _) = patrol_with(&["--record-poses-every", "1"]);
    let moving = summary["moving_sim_seconds"].as_f64().unwrap();
    let poses = rows(&sparse, "/world/robot", "Transform3D:translation") as f64;
    assert!((poses - moving).abs() <= moving * 0.05 + 20.0, "{poses} poses in {moving} s at 1 s");
}

#[test]
fn a_cadence_of_zero_is_refused_naming_the_option() {
    for option in ["--record-poses-every", "--record-particles-every"] {
        let out = habitbot().args(["patrol", "--days", "0.01", option, "0"]).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{option}");
        let message = String::from_utf8_lossy(&out.stderr);
        assert!(message.contains(option), "{option}: {message}");
    }
}
