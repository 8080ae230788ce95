//! The text of a proposed scenario and of its occupant's habit: commented TOML that runs as it
//! is and says where each choice came from, so the user knows what to move.

use std::fmt::Write as _;

use rapier2d::math::Vector;

use crate::geometry::Pose;
use crate::vocab::ObjectKind;

use super::propose::Layout;

/// The paths a proposed scenario names, as written (relative to the scenario's folder).
#[derive(Debug, Clone)]
pub struct NewScenarioPaths {
    /// The map_server YAML.
    pub map: String,
    /// The weather file.
    pub weather: String,
    /// The habit file, if the objects give the occupant anything to change.
    pub habit: Option<String>,
}

/// A TOML string, quoted and escaped.
fn quoted(text: &str) -> String {
    toml::Value::String(text.to_string()).to_string()
}

fn pose_inline(pose: Pose) -> String {
    format!("{{ x = {:.3}, y = {:.3}, yaw_deg = {:.1} }}", pose.x, pose.y, degrees(pose.yaw_rad))
}

/// A heading in degrees within (−180, 180].
fn degrees(yaw_rad: f32) -> f32 {
    crate::geometry::wrap_angle(yaw_rad).to_degrees()
}

fn point_inline(point: Vector) -> String {
    format!("{{ x = {:.3}, y = {:.3} }}", point.x, point.y)
}

/// The scenario file for `layout`, named `name`, with `seed`; `source` is the map as the user
/// gave it (for the header).
pub fn scenario_text(layout: &Layout, name: &str, seed: u64, source: &str, paths: &NewScenarioPaths) -> String {
    let mut text = String::new();
    let dock = layout.dock;
    // `write!` to a String cannot fail.
    let _ = write!(
        text,
        "# A first scenario for {source}, proposed by `habitbot scenario new` (seed {seed}).\n\
         # Every pose was checked as a run checks it: on the map, free, and reachable from the dock as\n\
         # the planner moves with the robot's inflation. Each object hangs on a straight stretch of wall\n\
         # and is viewed straight on, from a distance inside the range its classifier was developed on.\n\
         # Move the objects to where yours really are (a view must stay free and reachable; a run says\n\
         # which field is wrong if not). Map frame [m]; headings in degrees counter-clockwise from +x.\n\
         # docs/FORMATS.md lists every field and its default.\n\n\
         name = {name}\nseed = {seed}\nmap = {map}\n\n\
         [robot]\nmodel = \"burger\"\nstart = {start}\n\n\
         # The dock: the most open spot nearest the middle of the largest region the robot can move in\n\
         # ({clearance:.2} m from the nearest wall or unknown cell). The robot starts there.\n\
         [dock]\nx = {x:.3}\ny = {y:.3}\nyaw_deg = {yaw:.1}\n",
        name = quoted(name),
        map = quoted(&paths.map),
        start = pose_inline(dock),
        clearance = layout.dock_clearance_m,
        x = dock.x,
        y = dock.y,
        yaw = degrees(dock.yaw_rad),
    );
    for object in &layout.objects {
        let distance = (object.view.position() - object.pose.position()).length();
        let _ = write!(
            text,
            "\n# On the wall's face at ({:.2}, {:.2}), facing {:.0}°; viewed from {distance:.2} m straight in front.\n\
             [[objects]]\nname = {}\nkind = {}\npose = {}\nview = {}\n",
            object.pose.x,
            object.pose.y,
            degrees(object.pose.yaw_rad),
            quoted(&object.name),
            quoted(object.kind.word()),
            pose_inline(object.pose),
            pose_inline(object.view),
        );
    }
    let _ = write!(
        text,
        "\n# The weather outdoors; sim time 0 is its first record (set `start` to begin later).\n\
         [household]\nweather = {}\n",
        quoted(&paths.weather)
    );
    if let Some(habit) = &paths.habit {
        let _ = write!(
            text,
            "\n# The occupant: comes in in front of the first door (or at the first place) and spends time\n\
             # at places spread over the region, none within 0.6 m of a viewing pose or the dock. Their\n\
             # habit is ground truth for the simulated occupant and for scoring only.\n\
             [household.occupant]\nhabit = {}\nentrance = {}\nplaces = [\n",
            quoted(habit),
            point_inline(layout.entrance)
        );
        for (i, place) in layout.places.iter().enumerate() {
            let _ = writeln!(text, "    {{ name = \"place_{}\", x = {:.3}, y = {:.3} }},", i + 1, place.x, place.y);
        }
        text.push_str("]\n");
    }
    text
}

/// The occupant's habit over `layout`'s doors and switches, or none if it has neither: a few
/// threshold rules of the kind the shipped habits use, each switch its own thresholds.
pub fn habit_text(layout: &Layout, name: &str) -> Option<String> {
    let changeable = layout.objects.iter().filter(|o| o.kind != ObjectKind::Thermometer).count();
    if changeable == 0 {
        return None;
    }
    let mut text = format!(
        "# The occupant's habit for {name}, proposed by `habitbot scenario new`: threshold rules on the\n\
         # cues, tried in order; for each object the first rule that holds says what they want.\n\
         # Cues: outdoor_c, humidity_pct (outdoor), wind_mps, rain_mm, indoor_c. Edit freely.\n\
         name = {}\n\
         description = \"Opens the doors when it is mild, dry and calm outside and shuts them otherwise; runs each air conditioner above its own indoor temperature.\"\n",
        quoted(&format!("{name}_habit"))
    );
    let rule = |text: &mut String, object: &str, set: &str, when: &str| {
        let _ = write!(text, "\n[[rules]]\nobject = {}\nset = \"{set}\"\nwhen = {{ {when} }}\n", quoted(object));
    };
    let mut switches = 0;
    for object in &layout.objects {
        match object.kind {
            ObjectKind::Door => {
                rule(&mut text, &object.name, "closed", "rain_mm = { above = 0.0 }");
                rule(&mut text, &object.name, "closed", "wind_mps = { above = 7.0 }");
                rule(
                    &mut text,
                    &object.name,
                    "open",
                    "outdoor_c = { above = 18.0, below = 27.0 }, humidity_pct = { below = 80.0 }",
                );
                rule(&mut text, &object.name, "closed", "outdoor_c = { above = 29.0 }");
            }
            ObjectKind::AcSwitch => {
                let on = 26.5 + switches as f64;
                let off = 25.0 + 0.5 * switches as f64;
                switches += 1;
                rule(&mut text, &object.name, "on", &format!("indoor_c = {{ above = {on:.1} }}"));
                rule(&mut text, &object.name, "off", &format!("indoor_c = {{ below = {off:.1} }}"));
            }
            ObjectKind::Thermometer => {}
        }
    }
    Some(text)
}
