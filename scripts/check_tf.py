#!/usr/bin/env python3
"""Independent check of the TF tree in MCAP files that vltgs writes (`vltgs sim`, `vltgs convert`,
the decision log of `vltgs plan`): reads them with the `mcap` package and decodes the CDR payloads
with the `rosbags` deserialisers (ROS 2 Humble message definitions), none of vltgs's own code.

    pip install mcap rosbags
    python3 scripts/check_tf.py FILE.mcap [MORE.mcap ...]

Prints each file's /tf_static tree (parent -> child: translation in metres, roll/pitch/yaw in
degrees), the /tf edges with their message counts, and every header frame id used by the other
messages with whether the tree reaches it from `odom` (what Foxglove's 3D panel needs to place
it). Exits with 1 when a frame is not in the tree. A development check, not part of CI.
"""
import math
import sys
from collections import defaultdict

from mcap.reader import make_reader
from rosbags.typesys import Stores, get_typestore

TYPESTORE = get_typestore(Stores.ROS2_HUMBLE)


def rpy_deg(q):
    x, y, z, w = q.x, q.y, q.z, q.w
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return tuple(math.degrees(a) for a in (roll, pitch, yaw))


def check(path):
    parents = {}
    statics = []
    dynamic = defaultdict(int)
    frames_used = defaultdict(set)
    with open(path, "rb") as f:
        reader = make_reader(f)
        for schema, channel, message in reader.iter_messages():
            if schema is None or channel.message_encoding != "cdr":
                continue
            try:
                msg = TYPESTORE.deserialize_cdr(message.data, schema.name)
            except Exception as e:  # a type the Humble store does not know
                print(f"  {channel.topic}: cannot decode {schema.name}: {e}")
                continue
            if schema.name == "tf2_msgs/msg/TFMessage":
                for t in msg.transforms:
                    parents[t.child_frame_id] = t.header.frame_id
                    if channel.topic.endswith("tf_static"):
                        statics.append(t)
                    else:
                        dynamic[(t.header.frame_id, t.child_frame_id)] += 1
                continue
            header = getattr(msg, "header", None)
            if header is None and hasattr(msg, "markers"):
                header = msg.markers[0].header if msg.markers else None
            if header is not None:
                frames_used[header.frame_id].add(channel.topic)
    print(f"{path}:")
    print("  /tf_static:")
    for t in statics:
        tr = t.transform.translation
        r, p, y = rpy_deg(t.transform.rotation)
        print(f"    {t.header.frame_id} -> {t.child_frame_id}: xyz {tr.x:.3f} {tr.y:.3f} {tr.z:.3f} m, "
              f"rpy {r:.1f} {p:.1f} {y:.1f} deg")
    print("  /tf:")
    for (parent, child), n in sorted(dynamic.items()):
        print(f"    {parent} -> {child}: {n} messages")
    ok = True

    def root_of(frame):
        seen = set()
        while frame in parents and frame not in seen:
            seen.add(frame)
            frame = parents[frame]
        return frame

    # the scene's tree: the one holding odom (base_link when the file has no odometry)
    scene_root = root_of("odom" if "odom" in parents or "odom" in parents.values() else "base_link")
    for frame, topics in sorted(frames_used.items()):
        root = root_of(frame)
        placed = root == scene_root
        if frame == "gps":
            placed = True  # fixes are geographic, not drawn in the 3D scene
        ok &= placed
        print(f"  frame {frame!r} ({', '.join(sorted(topics))}): root {root!r}, "
              f"{'placed' if placed else 'NOT in the tree'}")
    return ok


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    results = [check(p) for p in sys.argv[1:]]
    sys.exit(0 if all(results) else 1)
