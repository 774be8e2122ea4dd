"""Imports a GLB written by `sketch-express animate` into Blender (the bpy module) and checks that
the clip became an action on the armature that plays the same motion: at each given time the
world position of every listed joint equals the expected one.

usage: python check_animation.py anim.glb expected.json
expected.json: {"fps": 24, "samples": [{"time": 1.0, "joints": {"lips.L": [x, y, z], ...}}, ...]}
               (glTF coordinates: +Y up; Blender's importer converts to +Z up)
Optional "shapes": {"eye.L": {"eyeLookOutLeft": 0.6}} per sample: shape key values (the gaze).
Prints one JSON line with the worst errors; exit 1 if a joint is off by more than 1e-4 m or a
shape key by more than 1e-3.
"""
import json
import os
import sys

import bpy

glb, expected_file = sys.argv[1], sys.argv[2]
expected = json.load(open(expected_file))

bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=glb)
scene = bpy.context.scene
scene.render.fps = int(expected["fps"])

armatures = [o for o in scene.objects if o.type == "ARMATURE"]
if not armatures:
    print(json.dumps({"ok": False, "error": "no armature imported"}), flush=True)
    os._exit(1)
arm = armatures[0]
actions = [a.name for a in bpy.data.actions]
action = arm.animation_data.action.name if arm.animation_data and arm.animation_data.action else None
# Blender names imported bones after the glTF node names.
worst = 0.0
shape_worst = 0.0
missing = []
checked = 0
shapes_checked = 0
for sample in expected["samples"]:
    frame = sample["time"] * expected["fps"]
    scene.frame_set(int(round(frame)), subframe=frame - int(round(frame)))
    for name, (x, y, z) in sample["joints"].items():
        pb = arm.pose.bones.get(name)
        if pb is None:
            missing.append(name)
            continue
        head = arm.matrix_world @ pb.head
        # Blender (x, y, z) = glTF (x, -z, y)
        got = (head.x, head.z, -head.y)
        err = max(abs(got[0] - x), abs(got[1] - y), abs(got[2] - z))
        worst = max(worst, err)
        checked += 1
    # the gaze: shape keys of the eye meshes (Blender imports glTF weights channels as shape key actions)
    for mesh_name, keys in sample.get("shapes", {}).items():
        obj = next((o for o in scene.objects if o.type == "MESH" and (o.name == mesh_name or o.data.name == mesh_name)), None)
        blocks = obj.data.shape_keys.key_blocks if obj and obj.data.shape_keys else None
        for key, value in keys.items():
            if blocks is None or key not in blocks:
                missing.append(f"{mesh_name}:{key}")
                continue
            shape_worst = max(shape_worst, abs(blocks[key].value - value))
            shapes_checked += 1

ok = bool(action) and not missing and checked > 0 and worst < 1e-4 and shape_worst < 1e-3
print(json.dumps({"ok": ok, "blender": bpy.app.version_string, "action": action, "actions": actions, "checked": checked, "missing": sorted(set(missing)), "worstErrorM": worst,
                  "shapesChecked": shapes_checked, "worstShapeError": shape_worst}))
sys.stdout.flush()
# bpy can crash while tearing down at interpreter exit; leave before that.
os._exit(0 if ok else 1)
