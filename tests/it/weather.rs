//! Weather readers against values read by hand from the files, and bad weather input.

use std::path::Path;

use habitbot::household::{CsvMapping, DEFAULT_MAX_GAP_HOURS, WeatherTrace, read_weather};
use habitbot::vocab::OutdoorState;

use crate::support::{habitbot, repo};

fn load(file: &str) -> WeatherTrace {
    read_weather(&repo(file), None, DEFAULT_MAX_GAP_HOURS).unwrap()
}

/// The state `hours` after the trace's first record.
fn at_hour(trace: &WeatherTrace, hours: f64) -> OutdoorState {
    trace.at(hours * 3600.0)
}

fn close(a: f32, b: f64, tolerance: f64) -> bool {
    (f64::from(a) - b).abs() < tolerance
}

#[test]
fn jfk_july_matches_hand_read_rows() {
    let trace = load("assets/weather/jfk_2013_07.csv");
    assert_eq!(trace.info().records, 744);
    assert_eq!(trace.info().cadence_secs, 3600.0);
    // Row "JFK,2013,7,1,0,71.96,…,94.06,180,11.5078,NA,0,…": (71.96 − 32)·5/9 = 22.2 °C,
    // 11.5078 mph · 0.44704 = 5.1445 m/s, no rain.
    let first = at_hour(&trace, 0.0);
    assert!(close(first.temperature_c, 22.2, 1e-3) && close(first.humidity_pct, 94.06, 1e-3));
    assert!(close(first.wind_mps, 5.1445, 1e-3));
    assert_eq!(first.rain_mm, Some(0.0));
    // Row "JFK,2013,7,1,11,77,…,93.52,270,14.96014,NA,0.65,…": 25.0 °C, 6.6878 m/s, 16.51 mm.
    let storm = at_hour(&trace, 11.0);
    assert!(close(storm.temperature_c, 25.0, 1e-3) && close(storm.wind_mps, 6.6878, 1e-3));
    assert!(storm.rain_mm.is_some_and(|r| close(r, 16.51, 1e-3)) && storm.is_raining());
    // Row "JFK,2013,7,15,15,91.94,…,50.67,210,5.7539,…" (the heat wave): 33.3 °C.
    let heat = at_hour(&trace, 14.0 * 24.0 + 15.0);
    assert!(close(heat.temperature_c, 33.3, 1e-3) && close(heat.humidity_pct, 50.67, 1e-3));
    // 4 July 06:00 has wind NA between 4.60312 mph (05:00) and 6.90468 mph (07:00): the mean,
    // 5.7539 mph = 2.5722 m/s.
    let filled = at_hour(&trace, 3.0 * 24.0 + 6.0);
    assert!(close(filled.wind_mps, 2.5722, 1e-3), "{filled:?}");
    assert_eq!(trace.info().missing.wind, 2);
    // Half past midnight: wind halfway between 00:00 (11.5078 mph) and 01:00 (10.35702 mph),
    // 10.93241 mph = 4.8872 m/s; rain held from the 00:00 record.
    let half = trace.at(1800.0);
    assert!(close(half.wind_mps, 4.8872, 1e-3), "{half:?}");
    assert_eq!(half.rain_mm, Some(0.0));
    // 1 July 10:30 lies between a dry 10:00 and the 0.65 in at 11:00: rain is held, not blended.
    assert_eq!(trace.at(10.5 * 3600.0).rain_mm, Some(0.0));
}

#[test]
fn tampa_epw_matches_hand_read_rows() {
    let trace = load("assets/weather/tampa_tmy3.epw");
    assert_eq!(trace.info().records, 8760);
    // Hour 1 of 1 January (EPW hours end the interval: 01:00): 19.4 °C, 100 %, 3.6 m/s, 0.0 mm.
    let first = at_hour(&trace, 0.0);
    assert!(close(first.temperature_c, 19.4, 1e-4) && close(first.humidity_pct, 100.0, 1e-4));
    assert!(close(first.wind_mps, 3.6, 1e-4) && first.rain_mm == Some(0.0));
    // 30 June hour 18 (row "1991,6,30,18,…,24.4,22.2,88,…,280,3.6,…,3.0,1.0"): 3.0 mm of rain.
    let june = at_hour(&trace, (180.0 * 24.0 + 18.0) - 1.0);
    assert!(close(june.temperature_c, 24.4, 1e-4) && close(june.humidity_pct, 88.0, 1e-4));
    assert!(june.rain_mm.is_some_and(|r| close(r, 3.0, 1e-4)));
    // 15 July hour 15 (row "1986,7,15,15,…,33.3,22.8,54,…,270,3.6,…,999.0,99.0"): rain missing.
    let july = at_hour(&trace, (195.0 * 24.0 + 15.0) - 1.0);
    assert!(close(july.temperature_c, 33.3, 1e-4) && close(july.humidity_pct, 54.0, 1e-4));
    assert!(close(july.wind_mps, 3.6, 1e-4));
    assert_eq!(july.rain_mm, None, "the file does not observe rain in July; none is invented");
}

#[test]
fn a_mapping_reads_timestamps_and_filters_stations() {
    let mapping = CsvMapping::from_toml_file(&repo("tests/fixtures/weather/jfk_timestamps.toml")).unwrap();
    let trace = read_weather(&repo("assets/weather/jfk_2013_07.csv"), Some(&mapping), 3.0).unwrap();
    // time_hour is UTC: local midnight of 1 July (EDT, UTC−4) is 04:00 UTC.
    assert_eq!(trace.start().to_string(), "2013-07-01 04:00:00");
    assert!(close(trace.at(0.0).temperature_c, 22.2, 1e-3));
}

fn assert_weather_error(args: &[&str], expected: &[&str]) {
    let out = habitbot().args(["weather", "info"]).args(args).current_dir(repo("")).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    for part in expected {
        assert!(stderr.contains(part), "expected {part:?} in {stderr}");
    }
}

#[test]
fn missing_column() {
    assert_weather_error(&["tests/fixtures/weather/missing_column.csv"], &["missing_column.csv", "column \"humid\""]);
}

#[test]
fn a_mapped_column_the_file_lacks_is_named_at_the_mappings_line() {
    // jfk_timestamps.toml with its humidity (line 5) reading a column the file does not have.
    let dir = crate::support::tempdir().unwrap();
    let text = std::fs::read_to_string(repo("tests/fixtures/weather/jfk_timestamps.toml")).unwrap();
    assert!(text.lines().nth(4).unwrap().starts_with("humidity = "), "line 5 is the humidity");
    let mapping = dir.path().join("mapping.toml");
    std::fs::write(&mapping, text.replace("\"humid\"", "\"relh\"")).unwrap();
    assert_weather_error(
        &["assets/weather/jfk_2013_07.csv", "--mapping", mapping.to_str().unwrap()],
        &["mapping.toml: line 5: humidity reads column \"relh\", which is not in the header of", "jfk_2013_07.csv"],
    );
}

#[test]
fn unparseable_number() {
    assert_weather_error(
        &["tests/fixtures/weather/bad_number.csv"],
        &["bad_number.csv", "row 4", "column temp", "\"warm\""],
    );
}

#[test]
fn unknown_unit() {
    assert_weather_error(
        &["assets/weather/jfk_2013_07.csv", "--mapping", "tests/fixtures/weather/unknown_unit.toml"],
        &["unknown_unit.toml", "line 3", "temperature", "kelvin"],
    );
}

#[test]
fn long_gap() {
    // `weather info` lists it; a run over it is refused (below, and in a scenario in
    // a_long_gap_refuses_only_the_runs_that_use_it).
    let out = habitbot().args(["weather", "info"]).arg(repo("tests/fixtures/weather/long_gap.csv")).output().unwrap();
    assert!(out.status.success());
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json["long_gaps"][0]["quantity"], "temperature");
    assert_eq!(json["long_gaps"][0]["row"], 7);
    assert_eq!(json["long_gaps"][0]["hours"], 5.0);
    let trace = load("tests/fixtures/weather/long_gap.csv");
    let err = trace.check_period(0.0, 3600.0, 3.0).unwrap_err().to_string();
    assert!(err.contains("long_gap.csv: row 7: temperature is missing for 5.0 h"), "{err}");
}

/// Hourly weather in the nycflights13 layout for `hours` hours from 1 July 2013, its
/// temperature missing over `gap` (hours from the start).
fn hourly_weather(hours: usize, gap: std::ops::Range<usize>) -> String {
    let mut csv = String::from("origin,year,month,day,hour,temp,humid,wind_speed,precip\n");
    for h in 0..hours {
        let temp = if gap.contains(&h) { "NA".to_string() } else { format!("{:.1}", 70.0 + (h % 24) as f64 / 4.0) };
        csv += &format!("JFK,2013,7,{},{},{temp},60,5,0\n", 1 + h / 24, h % 24);
    }
    csv
}

#[test]
fn a_long_gap_refuses_only_the_runs_that_use_it() {
    // Four days; temperature missing at hours 80–86 of the file (8 h between the known values
    // at 79 and 87). A 1-day patrol from the start runs; one from hour 60 is refused naming the
    // row; with household.max_gap_hours = 8.5 that one runs too.
    let dir = crate::support::tempdir().unwrap();
    std::fs::write(dir.path().join("weather.csv"), hourly_weather(96, 80..87)).unwrap();
    let tiny = std::fs::read_to_string(repo("tests/fixtures/scenarios/tiny_rooms.toml")).unwrap();
    let map = repo("tests/fixtures/maps/tiny_rooms.yaml");
    let scenario = |name: &str, start: &str, extra: &str| {
        let text = tiny.replace("\"../maps/tiny_rooms.yaml\"", &format!("{:?}", map.display().to_string()))
            + &format!("\n[household]\nweather = \"weather.csv\"\nstart = \"{start}\"\n{extra}");
        let path = dir.path().join(format!("{name}.toml"));
        std::fs::write(&path, text).unwrap();
        path
    };
    let patrol = |path: &std::path::Path| {
        habitbot().args(["patrol", "--days", "1", "--rrd", "/dev/null", "--scenario"]).arg(path).output().unwrap()
    };
    let early = patrol(&scenario("early", "2013-07-01T00:00:00", ""));
    assert!(early.status.success(), "{}", String::from_utf8_lossy(&early.stderr));
    let late = patrol(&scenario("late", "2013-07-03T12:00:00", ""));
    let stderr = String::from_utf8_lossy(&late.stderr);
    assert_eq!(late.status.code(), Some(2), "{stderr}");
    // Hour 87 is the file's row 89 (a header, then hour 0 on row 2).
    assert!(stderr.contains("weather.csv: row 89: temperature is missing for 8.0 h"), "{stderr}");
    let allowed = patrol(&scenario("allowed", "2013-07-03T12:00:00", "max_gap_hours = 8.5\n"));
    assert!(allowed.status.success(), "{}", String::from_utf8_lossy(&allowed.stderr));
}

#[test]
fn humidity_from_the_dew_point_and_out_of_range_values() {
    let dir = crate::support::tempdir().unwrap();
    let csv = "time,t_c,dew_c,wind,rain\n2013-07-01 00:00:00,20,10,2,0\n2013-07-01 01:00:00,25,25,2,0\n\
               2013-07-01 02:00:00,25,25.3,2,0\n";
    std::fs::write(dir.path().join("station.csv"), csv).unwrap();
    let mapping = "time = { timestamp = \"time\" }\ntemperature = { column = \"t_c\", unit = \"degC\" }\n\
                   humidity = { dew_point = \"dew_c\", unit = \"degC\" }\nwind = { column = \"wind\", unit = \"m/s\" }\n\
                   rain = { column = \"rain\", unit = \"mm\" }\n";
    std::fs::write(dir.path().join("station.toml"), mapping).unwrap();
    let mapping = CsvMapping::from_toml_file(&dir.path().join("station.toml")).unwrap();
    let trace = read_weather(&dir.path().join("station.csv"), Some(&mapping), 3.0).unwrap();
    // 20 °C with a 10 °C dew point: 52.6 % in the psychrometric tables; saturated at 25/25.
    assert!(close(trace.at(0.0).humidity_pct, 52.6, 0.2), "{}", trace.at(0.0).humidity_pct);
    assert!(close(trace.at(3600.0).humidity_pct, 100.0, 1e-3));
    // A dew point 0.3 °C above the temperature (the station's rounding): saturated, not refused.
    assert!(close(trace.at(7200.0).humidity_pct, 100.0, 1e-3));
    // A unit that is no humidity unit is named as such, at the mapping's line.
    let wrong = std::fs::read_to_string(dir.path().join("station.toml")).unwrap().replace(
        "humidity = { dew_point = \"dew_c\", unit = \"degC\" }",
        "humidity = { column = \"dew_c\", unit = \"percnt\" }",
    );
    std::fs::write(dir.path().join("wrong.toml"), wrong).unwrap();
    let err = CsvMapping::from_toml_file(&dir.path().join("wrong.toml")).unwrap_err().to_string();
    assert!(
        err.contains("line 3") && err.contains("humidity unit \"percnt\" is not one of percent, fraction"),
        "{err}"
    );
    // A humidity of −35 % is refused, naming the row and the column.
    let bad = "origin,year,month,day,hour,temp,humid,wind_speed,precip\nJFK,2013,7,1,0,70,-35,5,0\n";
    std::fs::write(dir.path().join("bad.csv"), bad).unwrap();
    let file = dir.path().join("bad.csv");
    assert_weather_error(
        &[file.to_str().unwrap()],
        &["bad.csv", "row 2", "column humid", "-35.00 % is outside 0..100 %"],
    );
}

#[test]
fn timestamps_out_of_order() {
    assert_weather_error(&["tests/fixtures/weather/out_of_order.csv"], &["out_of_order.csv", "row 3", "not after"]);
}

#[test]
fn weather_info_prints_the_period_and_missing_values() {
    let out = habitbot().args(["weather", "info"]).arg(repo("assets/weather/tampa_tmy3.epw")).output().unwrap();
    assert!(out.status.success());
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json["records"], 8760);
    assert_eq!(json["cadence_secs"], 3600.0);
    // Rain is 999 for April and July–November (30 + 31 + 31 + 30 + 31 + 30 days = 183 × 24 h)
    // and for 8 December hours (the 26th and 31st, hours 21–24), counted with awk.
    assert_eq!(json["missing"]["rain"], 183 * 24 + 8);
    assert!(Path::new(json["file"].as_str().unwrap()).ends_with("tampa_tmy3.epw"));
}

/// A copy of `source` in a fresh folder with its line `line` (1 = the first) replaced by what
/// `edit` makes of it; the folder goes when the guard is dropped.
fn edited(source: &str, line: usize, edit: impl Fn(&str) -> String) -> (crate::support::TempDir, String) {
    let dir = crate::support::tempdir().unwrap();
    let text = std::fs::read_to_string(repo(source)).unwrap();
    let lines: Vec<String> =
        text.lines().enumerate().map(|(i, l)| if i + 1 == line { edit(l) } else { l.to_string() }).collect();
    let name = std::path::Path::new(source).file_name().unwrap();
    let path = dir.path().join(name);
    std::fs::write(&path, lines.join("\n") + "\n").unwrap();
    let path = path.to_str().unwrap().to_string();
    (dir, path)
}

/// Field `index` (0-based) of a comma-separated line set to `value`.
fn with_field(line: &str, index: usize, value: &str) -> String {
    let mut fields: Vec<&str> = line.split(',').collect();
    fields[index] = value;
    fields.join(",")
}

#[test]
fn an_epw_data_line_with_other_than_35_fields_is_refused() {
    // Line 10 is the second hour's row; cut to 6 fields it is no EPW record, not one of
    // missing values.
    let (_dir, path) = edited("assets/weather/tampa_tmy3.epw", 10, |_| "1986,7,1,1,60,broken".into());
    assert_weather_error(&[&path], &["tampa_tmy3.epw: row 10: 6 fields, where an EPW data line has 35"]);
    // One field too many is refused as well.
    let (_dir, path) = edited("assets/weather/tampa_tmy3.epw", 12, |l| format!("{l},0"));
    assert_weather_error(&[&path], &["tampa_tmy3.epw: row 12: 36 fields"]);
}

#[test]
fn an_epw_value_outside_its_unit_s_range_is_refused() {
    // Field 8 is the relative humidity [%]; 500 is below its missing code (999) and no humidity.
    let (_dir, path) = edited("assets/weather/tampa_tmy3.epw", 11, |l| with_field(l, 8, "500"));
    assert_weather_error(&[&path], &["row 11", "relative humidity", "500.00 % is outside 0..100 %"]);
}

#[test]
fn a_number_too_large_is_told_apart_from_text_that_is_no_number() {
    // bad_number.csv's row 4 holds "warm" in `temp` (°F); rows 2 and 3 are good.
    let (_dir, path) = edited("tests/fixtures/weather/bad_number.csv", 3, |l| with_field(l, 5, "1e309"));
    assert_weather_error(&[&path], &["row 3", "column temp", "\"1e309\" is out of range"]);
    // 1e308 is a number (f64 holds it), but no temperature: refused by its unit's range. In °F
    // its conversion, (1e308 − 32)·5/9, passes f64's largest on the way (1e308·5); in °C
    // (the humidity's percent) it is quoted.
    let (_dir, path) = edited("tests/fixtures/weather/bad_number.csv", 3, |l| with_field(l, 5, "1e308"));
    assert_weather_error(&[&path], &["row 3", "column temp", "out of range once converted to °C"]);
    let (_dir, path) = edited("tests/fixtures/weather/bad_number.csv", 3, |l| with_field(l, 7, "1e308"));
    assert_weather_error(&[&path], &["row 3", "column humid", "1.000e308 % is outside 0..100 %"]);
    assert_weather_error(&["tests/fixtures/weather/bad_number.csv"], &["row 4", "\"warm\" is not a number"]);
}
