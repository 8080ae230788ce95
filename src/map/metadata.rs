//! The map_server YAML file: which image, how large a pixel is, where the map sits, and how a
//! pixel's shade becomes occupancy.
//!
//! Keys and rules follow Nav2's `nav2_map_server/src/map_io.cpp` (and ROS 1's
//! `map_server/src/image_loader.cpp`): `image` is relative to the YAML's folder, `origin` is the
//! pose of the lower-left pixel, and `mode` defaults to trinary.

use std::path::{Path, PathBuf};

use serde_yaml_ng::Value;

use super::MapError;

/// How pixel shades become cell values (map_server's `mode` key).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum MapMode {
    /// Occupied, free or unknown, by the two thresholds (the default).
    Trinary,
    /// As trinary at the ends; in between, a cost of 1..99 scaled between the thresholds.
    Scale,
    /// The pixel value itself is the occupancy (0..100), anything else unknown.
    Raw,
}

/// The parsed and validated contents of a map_server YAML file.
#[derive(Debug, Clone, PartialEq)]
pub struct MapMetadata {
    /// The image file, resolved against the YAML file's folder.
    pub image: PathBuf,
    /// Edge length of one cell \[m\].
    pub resolution_m: f64,
    /// Pose of the lower-left pixel's corner in the world: x \[m\], y \[m\], yaw \[rad\].
    pub origin: [f64; 3],
    /// Occupancy above which a cell is occupied (0..1).
    pub occupied_thresh: f64,
    /// Occupancy below which a cell is free (0..1).
    pub free_thresh: f64,
    /// Whether white means occupied instead of free.
    pub negate: bool,
    /// How shades map to cell values.
    pub mode: MapMode,
}

impl MapMetadata {
    /// Reads and validates a map_server YAML file. Every error names the file and the key.
    pub fn from_yaml_file(path: &Path) -> Result<Self, MapError> {
        let text = std::fs::read_to_string(path).map_err(|error| MapError::Read { file: path.to_path_buf(), error })?;
        Self::from_yaml_str(&text, path)
    }

    /// Parses YAML text; `path` names the file in errors and anchors the relative image path.
    pub fn from_yaml_str(text: &str, path: &Path) -> Result<Self, MapError> {
        let doc: Value =
            serde_yaml_ng::from_str(text).map_err(|error| MapError::Yaml { file: path.to_path_buf(), error })?;
        let keys = Keys { doc: &doc, file: path };
        if !doc.is_mapping() {
            return Err(keys.bad("(top level)", "must be a mapping of keys to values".into()));
        }

        let image_name = keys.string("image")?;
        if image_name.trim().is_empty() {
            return Err(keys.bad("image", "must name an image file, got an empty string".into()));
        }
        let folder = path.parent().unwrap_or_else(|| Path::new(""));
        let image = folder.join(image_name);

        let resolution_m = keys.number("resolution")?;
        if !(resolution_m.is_finite() && resolution_m > 0.0) {
            return Err(keys.bad("resolution", format!("must be > 0, got {resolution_m}")));
        }

        let origin = keys.origin()?;
        let occupied_thresh = keys.threshold("occupied_thresh")?;
        let free_thresh = keys.threshold("free_thresh")?;
        if free_thresh >= occupied_thresh {
            return Err(keys.bad(
                "free_thresh",
                format!(
                    "must be below occupied_thresh, got free_thresh {free_thresh} >= occupied_thresh {occupied_thresh}"
                ),
            ));
        }
        let negate = keys.negate()?;
        let mode = keys.mode()?;
        Ok(Self { image, resolution_m, origin, occupied_thresh, free_thresh, negate, mode })
    }
}

/// Field access on the YAML document with errors that name the file and key.
struct Keys<'a> {
    doc: &'a Value,
    file: &'a Path,
}

impl Keys<'_> {
    fn bad(&self, field: &str, problem: String) -> MapError {
        MapError::Field { file: self.file.to_path_buf(), field: field.to_string(), problem }
    }

    fn required(&self, key: &str) -> Result<&Value, MapError> {
        self.doc.get(key).ok_or_else(|| self.bad(key, "is missing".into()))
    }

    fn string(&self, key: &str) -> Result<String, MapError> {
        match self.required(key)? {
            Value::String(s) => Ok(s.clone()),
            other => Err(self.bad(key, format!("must be a file name, got {}", describe(other)))),
        }
    }

    fn number(&self, key: &str) -> Result<f64, MapError> {
        let value = self.required(key)?;
        value.as_f64().ok_or_else(|| self.bad(key, format!("must be a number, got {}", describe(value))))
    }

    fn threshold(&self, key: &str) -> Result<f64, MapError> {
        let value = self.number(key)?;
        if !(0.0..=1.0).contains(&value) {
            return Err(self.bad(key, format!("must be in 0..1, got {value}")));
        }
        Ok(value)
    }

    fn origin(&self) -> Result<[f64; 3], MapError> {
        let value = self.required("origin")?;
        let Value::Sequence(items) = value else {
            return Err(self.bad("origin", format!("must be a list [x, y, yaw], got {}", describe(value))));
        };
        if items.len() != 3 {
            return Err(self.bad("origin", format!("must have 3 values [x, y, yaw], got {}", items.len())));
        }
        let mut origin = [0.0; 3];
        for (slot, item) in origin.iter_mut().zip(items) {
            *slot = item
                .as_f64()
                .filter(|v| v.is_finite())
                .ok_or_else(|| self.bad("origin", format!("must hold finite numbers, got {}", describe(item))))?;
        }
        // A rotated origin would turn the grid against the world axes; Nav2's costmap does not
        // support it either, so it is refused rather than silently ignored.
        if origin[2].abs() > 1e-9 {
            return Err(
                self.bad("origin", format!("yaw must be 0 (rotated maps are not supported), got {}", origin[2]))
            );
        }
        Ok(origin)
    }

    fn negate(&self) -> Result<bool, MapError> {
        match self.doc.get("negate") {
            None => Ok(false),
            Some(Value::Bool(b)) => Ok(*b),
            Some(v) => match v.as_i64() {
                Some(0) => Ok(false),
                Some(1) => Ok(true),
                _ => Err(self.bad("negate", format!("must be 0, 1, true or false, got {}", describe(v)))),
            },
        }
    }

    fn mode(&self) -> Result<MapMode, MapError> {
        match self.doc.get("mode") {
            None => Ok(MapMode::Trinary),
            Some(Value::String(s)) => match s.as_str() {
                "trinary" => Ok(MapMode::Trinary),
                "scale" => Ok(MapMode::Scale),
                "raw" => Ok(MapMode::Raw),
                other => Err(self.bad("mode", format!("must be trinary, scale or raw, got \"{other}\""))),
            },
            Some(v) => Err(self.bad("mode", format!("must be trinary, scale or raw, got {}", describe(v)))),
        }
    }
}

/// A short rendering of a YAML value for error messages.
fn describe(value: &Value) -> String {
    match value {
        Value::Null => "nothing".into(),
        Value::Bool(b) => b.to_string(),
        Value::Number(n) => n.to_string(),
        Value::String(s) => format!("\"{s}\""),
        Value::Sequence(s) => format!("a list of {}", s.len()),
        Value::Mapping(_) => "a mapping".into(),
        Value::Tagged(t) => format!("a value tagged {}", t.tag),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<MapMetadata, MapError> {
        MapMetadata::from_yaml_str(text, Path::new("maps/test/map.yaml"))
    }

    const GOOD: &str = "image: map.pgm\nresolution: 0.05\norigin: [-1.0, -2.0, 0.0]\n\
                        occupied_thresh: 0.65\nfree_thresh: 0.196\nnegate: 0\n";

    #[test]
    fn reads_the_standard_keys() {
        let meta = parse(GOOD).unwrap();
        assert_eq!(meta.image, Path::new("maps/test/map.pgm"));
        assert_eq!(meta.resolution_m, 0.05);
        assert_eq!(meta.origin, [-1.0, -2.0, 0.0]);
        assert!(!meta.negate);
        assert_eq!(meta.mode, MapMode::Trinary);
    }

    #[test]
    fn negate_accepts_booleans_and_mode_is_read() {
        let meta = parse(&GOOD.replace("negate: 0", "negate: true\nmode: scale")).unwrap();
        assert!(meta.negate);
        assert_eq!(meta.mode, MapMode::Scale);
    }

    #[test]
    fn errors_name_the_file_and_key() {
        let err = parse(&GOOD.replace("0.05", "-0.05")).unwrap_err().to_string();
        assert_eq!(err, "maps/test/map.yaml: resolution must be > 0, got -0.05");
        let err = parse(&GOOD.replace("negate: 0", "negate: 2")).unwrap_err().to_string();
        assert!(err.contains("negate"), "{err}");
    }
}
