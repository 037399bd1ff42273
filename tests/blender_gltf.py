"""Run by a Python that has bpy (Blender as a module), never by the suite's own: import a
glTF file with Blender's own importer and print, at each requested frame, the bounds of
every skinned mesh as Blender deforms it.

    python tests/blender_gltf.py FILE.glb FRAME [FRAME ...]

Prints one JSON object: {"bones": [names], "actions": [names], "fps": scene fps,
"bounds": [[[min x, y, z], [max x, y, z]] per frame]}, in glTF's axes (y up: Blender's z
turned back).
"""

import json
import sys

import bpy


def main(path: str, frames: list[int]) -> None:
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.import_scene.gltf(filepath=path)
    armature = next(o for o in bpy.data.objects if o.type == "ARMATURE")
    meshes = [o for o in bpy.data.objects if o.type == "MESH" and o.find_armature()]
    scene = bpy.context.scene
    bounds = []
    for frame in frames:
        scene.frame_set(frame)
        graph = bpy.context.evaluated_depsgraph_get()
        points = []
        for obj in meshes:
            mesh = obj.evaluated_get(graph).to_mesh()
            points += [obj.matrix_world @ v.co for v in mesh.vertices]
        # Blender's z up, -y forward back to glTF's y up, +z forward.
        xyz = [(p.x, p.z, -p.y) for p in points]
        bounds.append([[min(c[i] for c in xyz) for i in range(3)],
                       [max(c[i] for c in xyz) for i in range(3)]])
    print(json.dumps({"bones": [b.name for b in armature.data.bones],
                      "actions": [a.name for a in bpy.data.actions],
                      "fps": scene.render.fps / scene.render.fps_base, "bounds": bounds}))


if __name__ == "__main__":
    main(sys.argv[1], [int(f) for f in sys.argv[2:]])
