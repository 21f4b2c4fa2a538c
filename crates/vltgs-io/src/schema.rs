//! `ros2msg` schema texts, as `ros2 bag` writes them into MCAP: the message's own definition,
//! then every type it uses (depth first, each once) after a line of 80 `=` and `MSG: pkg/Type`.

use crate::RosMessage;
use crate::msg::*;

/// The MCAP schema encoding of ROS 2 `.msg` texts.
pub const SCHEMA_ENCODING: &str = "ros2msg";
/// The MCAP message encoding of ROS 2 CDR payloads.
pub const MESSAGE_ENCODING: &str = "cdr";

const SEPARATOR: &str = "================================================================================";

/// Field types that are not messages.
const PRIMITIVES: &[&str] = &[
    "bool", "byte", "char", "int8", "uint8", "int16", "uint16", "int32", "uint32", "int64", "uint64", "float32",
    "float64", "string", "wstring",
];

/// The `.msg` text of a type known to this crate, by `pkg/Type` or `pkg/msg/Type`.
pub fn definition_of(type_name: &str) -> Option<&'static str> {
    let short = short_name(type_name);
    macro_rules! lookup {
        ($($t:ty),* $(,)?) => {
            $(if short_name(<$t as RosMessage>::TYPE_NAME) == short {
                return Some(<$t as RosMessage>::DEFINITION);
            })*
        };
    }
    lookup!(
        Time,
        Duration,
        Header,
        ColorRGBA,
        Point,
        Vector3,
        Quaternion,
        Pose,
        PoseStamped,
        PoseWithCovariance,
        PoseWithCovarianceStamped,
        Twist,
        TwistStamped,
        TwistWithCovariance,
        Odometry,
        Path,
        PointField,
        PointCloud2,
        Image,
        CompressedImage,
        RegionOfInterest,
        CameraInfo,
        NavSatStatus,
        NavSatFix,
        UVCoordinate,
        MeshFile,
        Marker,
        MarkerArray,
        VelodynePacket,
        VelodyneScan,
        Transform,
        TransformStamped,
        TFMessage,
    );
    None
}

/// `pkg/msg/Type` → `pkg/Type`.
fn short_name(type_name: &str) -> String {
    match type_name.split('/').collect::<Vec<_>>().as_slice() {
        [pkg, "msg", ty] => format!("{pkg}/{ty}"),
        _ => type_name.to_string(),
    }
}

/// The message types a `.msg` text refers to, as `pkg/Type`, in field order. Relative names
/// resolve to `package`; `Header` is `std_msgs/Header` as in ROS 1 style files.
pub fn field_types(definition: &str, package: &str) -> Vec<String> {
    let mut out = Vec::new();
    for line in definition.lines() {
        let line = line.split('#').next().unwrap_or("").trim();
        let Some(ty) = line.split_whitespace().next() else { continue };
        let rest = line[ty.len()..].trim_start();
        if rest.split_whitespace().next().is_some_and(|name| name.contains('=')) || rest.starts_with('=') {
            continue; // a constant
        }
        let base = ty.split('[').next().unwrap_or(ty);
        let base = base.split("<=").next().unwrap_or(base);
        if PRIMITIVES.contains(&base) {
            continue;
        }
        let full = if base.contains('/') {
            short_name(base)
        } else if base == "Header" {
            "std_msgs/Header".to_string()
        } else {
            format!("{package}/{base}")
        };
        out.push(full);
    }
    out
}

/// The full `ros2msg` schema text of `M`, with its dependencies.
pub fn schema_text<M: RosMessage>() -> String {
    compose(M::TYPE_NAME, M::DEFINITION)
}

fn compose(type_name: &str, definition: &str) -> String {
    // depth-first in field order, like rosidl's concatenation
    fn visit(name: &str, def: &str, seen: &mut Vec<String>, order: &mut Vec<String>) {
        let pkg = name.split('/').next().unwrap_or("");
        for dep in field_types(def, pkg) {
            if seen.contains(&dep) {
                continue;
            }
            seen.push(dep.clone());
            order.push(dep.clone());
            if let Some(d) = definition_of(&dep) {
                visit(&dep, d, seen, order);
            }
        }
    }
    let mut text = definition.to_string();
    let mut seen = vec![short_name(type_name)];
    let mut order = Vec::new();
    visit(&short_name(type_name), definition, &mut seen, &mut order);
    for dep in order {
        let def = definition_of(&dep).unwrap_or("");
        text.push_str(SEPARATOR);
        text.push_str("\nMSG: ");
        text.push_str(&dep);
        text.push('\n');
        text.push_str(def);
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn odometry_schema_lists_each_dependency_once() {
        let s = schema_text::<Odometry>();
        for dep in [
            "std_msgs/Header",
            "builtin_interfaces/Time",
            "geometry_msgs/PoseWithCovariance",
            "geometry_msgs/Pose",
            "geometry_msgs/Point",
            "geometry_msgs/Quaternion",
            "geometry_msgs/TwistWithCovariance",
            "geometry_msgs/Twist",
            "geometry_msgs/Vector3",
        ] {
            assert_eq!(s.matches(&format!("MSG: {dep}\n")).count(), 1, "{dep} in\n{s}");
        }
        assert!(s.starts_with("std_msgs/Header header\n"));
    }

    #[test]
    fn every_known_schema_is_closed() {
        // every referenced type has a section (so a reader can parse the schema alone)
        for (name, s) in [
            (MarkerArray::TYPE_NAME, schema_text::<MarkerArray>()),
            (PointCloud2::TYPE_NAME, schema_text::<PointCloud2>()),
            (CameraInfo::TYPE_NAME, schema_text::<CameraInfo>()),
            (NavSatFix::TYPE_NAME, schema_text::<NavSatFix>()),
            (Path::TYPE_NAME, schema_text::<Path>()),
            (TwistStamped::TYPE_NAME, schema_text::<TwistStamped>()),
            (VelodyneScan::TYPE_NAME, schema_text::<VelodyneScan>()),
            (TFMessage::TYPE_NAME, schema_text::<TFMessage>()),
        ] {
            let mut sections = vec![(short_name(name), String::new())];
            for line in s.lines() {
                if let Some(dep) = line.strip_prefix("MSG: ") {
                    sections.push((dep.to_string(), String::new()));
                } else if !line.starts_with("====") {
                    let last = sections.last_mut().expect("non-empty");
                    last.1.push_str(line);
                    last.1.push('\n');
                }
            }
            let names: Vec<&String> = sections.iter().map(|(n, _)| n).collect();
            for (sec, body) in &sections {
                let pkg = sec.split('/').next().unwrap_or("");
                for dep in field_types(body, pkg) {
                    assert!(names.contains(&&dep), "{name}: {sec} uses {dep}, missing");
                }
            }
        }
    }

    #[test]
    fn constants_and_bounded_types_are_not_dependencies() {
        let d = "int32 A=0\nuint8 B = 2\nstring<=8 name\nfloat64[<=3] v\nPoint[] pts\nHeader h\n";
        assert_eq!(field_types(d, "geometry_msgs"), ["geometry_msgs/Point", "std_msgs/Header"]);
    }
}
