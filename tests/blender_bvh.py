"""Run by a Python that has bpy (Blender as a module), never by the suite's own: import BVH
files with Blender's own importer and print where it puts every joint.

    python tests/blender_bvh.py REQUEST.json

REQUEST: [{"file": PATH, "frames": [row, ...]}, ...]. Prints one JSON list, per file
{"names": [bone names], "heads": [[[x, y, z] per bone] per frame]}: each bone's head
in world space at Blender frame 1 + row (the importer keys row k at frame 1 + k), the
file's own axes kept (axis_forward Y and axis_up Z: Blender's own frame, so no
conversion), rotations in each joint's own Euler order ('NATIVE'), no frame-rate scaling.
"""

import json
import sys

import bpy


def heads(path: str, frames: list[int]) -> dict:
    bpy.ops.wm.read_factory_settings(use_empty=True)
    result = bpy.ops.import_anim.bvh(filepath=path, axis_forward="Y", axis_up="Z",
                                     rotate_mode="NATIVE", use_fps_scale=False, frame_start=1,
                                     update_scene_fps=False, update_scene_duration=False)
    if result != {"FINISHED"}:
        raise SystemExit(f"Blender did not import {path}: {result}")
    armature = next(o for o in bpy.data.objects if o.type == "ARMATURE")
    bones = list(armature.pose.bones)
    scene = bpy.context.scene
    out = []
    for row in frames:
        scene.frame_set(1 + row)
        out.append([list(armature.matrix_world @ b.head) for b in bones])
    return {"names": [b.name for b in bones], "heads": out}


def main() -> None:
    with open(sys.argv[1]) as f:
        request = json.load(f)
    answers = [heads(item["file"], item["frames"]) for item in request]
    sys.stdout.write("\nBLENDER-JSON " + json.dumps(answers) + "\n")


if __name__ == "__main__":
    main()
