# The DEMEA add-on (blender/demea_addon) in Blender 3.4, background mode, through the module demea
# on PYTHONPATH (ctest test blender_addon):
#   blender -b --factory-startup --python-use-system-env --python check_addon.py -- ADDON_DIR BUNDLE DEMEA_CLI WORK_DIR
# Enables the add-on, imports the bundle, sets two latent sliders and checks the mesh against
# `demea decode` of the same latent (1e-5 of its bbox diagonal), moves a handle empty and checks
# that the mesh moved toward it (its node's vertex at least 20% closer), bakes 12 shape keys, keyframes and a point cache, saves a .blend and checks what reloads.
# Each check prints "ok ..." or "FAIL ..."; the exit status is 1 when any fails.
import os
import subprocess
import sys
import traceback

import addon_utils
import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from addon_checks import diagonal, failures, report, vertices  # noqa: E402


def read_obj(path):
    with open(path) as f:
        return np.array([[float(x) for x in line.split()[1:4]] for line in f if line.startswith("v ")])


def update():
    bpy.context.view_layer.update()  # runs the add-on's depsgraph handler


def main(addon_dir, bundle, cli, work):
    bpy.ops.wm.read_factory_settings(use_empty=True)  # before enabling: it resets the enabled add-ons
    sys.path.insert(0, addon_dir)

    def fail(error):
        raise error

    addon_utils.enable("demea_addon", default_set=True, handle_error=fail)
    import demea_addon.core as core
    report(core.demea is not None, f"add-on enabled with the module demea ({core.MISSING or core.demea.__file__})")
    report(bpy.ops.import_mesh.demea(filepath=bundle) == {"FINISHED"}, f"imported {bundle}")
    obj = bpy.context.active_object
    model = core.demea.load(bundle)
    report(np.array_equal(vertices(obj), model.decode(model.latent_stats["mean"])) and
           len(obj.data.polygons) == len(model.template.faces), "the mesh is the mean pose in the model's vertex order")

    z = model.latent_stats["mean"].copy()
    z[0], z[3] = model.latent_stats["max"][0], model.latent_stats["min"][3]
    obj[core.latent_key(0)], obj[core.latent_key(3)] = float(z[0]), float(z[3])
    obj.update_tag()
    update()
    out = os.path.join(work, "decoded.obj")
    subprocess.run([cli, "decode", bundle, "--latent", ",".join(repr(float(v)) for v in core.latent_of(obj)),
                    "--out", out], check=True, capture_output=True)
    reference = read_obj(out)
    error = np.abs(vertices(obj) - reference).max()
    report(error <= 1e-5 * diagonal(reference), f"two sliders set: the mesh is `demea decode`'s within {error:.3g} "
           f"(diagonal {diagonal(reference):.4g})")

    report(bpy.ops.demea.add_handles(count=8) == {"FINISHED"}, "8 handle empties added")
    empties = core.handle_empties(obj)
    report(len(empties) == 8, f"{len(empties)} handle empties at ED nodes")
    empty = empties[0]
    node = int(empty[core.NODE])
    vertex = int(model.template.graph_node_vertex[node])
    target = np.array(empty.location) + np.array([0.0, 0.1 * diagonal(reference), 0.0])
    before = np.linalg.norm(vertices(obj)[vertex] - target)
    empty.location = target.tolist()
    update()
    after = np.linalg.norm(vertices(obj)[vertex] - target)
    # The learned solve balances the target against the latent prior: the vertex moves toward the
    # target (16.4 to 11.2 mm here), not onto it.
    report(after < 0.8 * before, f"handle on node {node} moved: its vertex went from {before:.4g} to {after:.4g} of the target")
    report(np.abs(vertices(obj) - model.decode(core.latent_of(obj))).max() <= 1e-5 * diagonal(reference),
           "after the solve the sliders hold the latent the mesh shows")

    bpy.ops.demea.store_pose(slot="A")
    bpy.ops.demea.random()
    bpy.ops.demea.store_pose(slot="B")
    scene = bpy.context.scene
    scene.frame_start, scene.frame_end = 1, 12
    report(bpy.ops.demea.bake(target="SHAPE_KEYS") == {"FINISHED"}, "baked shape keys")
    keys = obj.data.shape_keys.key_blocks
    last = np.empty(len(obj.data.vertices) * 3, np.float32)
    keys[-1].data.foreach_get("co", last)
    pose_b = model.decode(np.array(obj[core.POSE_B], np.float32))
    report(len(keys) == 13 and np.abs(last.reshape(-1, 3) - pose_b).max() <= 1e-5 * diagonal(pose_b),
           f"{len(keys) - 1} shape keys, the last one pose B")

    report(bpy.ops.demea.bake(target="KEYFRAMES") == {"FINISHED"}, "baked keyframes")
    scene.frame_set(6)
    expected = model.decode(core.mixed_latent(obj, 5 / 11))
    report(np.abs(vertices(obj) - expected).max() <= 1e-5 * diagonal(expected),
           "at frame 6 of the keyed sliders the mesh is the A-B mix at 5/11")

    cache = os.path.join(work, "walk.pc2")
    report(bpy.ops.demea.bake(target="POINT_CACHE", filepath=cache) == {"FINISHED"} and os.path.isfile(cache),
           f"baked a point cache to {cache}")
    scene.frame_set(9)
    evaluated = obj.evaluated_get(bpy.context.evaluated_depsgraph_get())
    played = np.empty(len(evaluated.data.vertices) * 3, np.float32)
    evaluated.data.vertices.foreach_get("co", played)
    expected = model.decode(core.mixed_latent(obj, 8 / 11))
    error = np.abs(played.reshape(-1, 3) - expected).max()
    report(error <= 1e-5 * diagonal(expected), f"at frame 9 the Mesh Cache modifier plays the A-B mix at 8/11 (within {error:.3g})")
    obj.modifiers.remove(obj.modifiers["DEMEA cache"])

    blend = os.path.join(work, "posed.blend")
    saved_latent = core.latent_of(obj)
    saved_vertices = vertices(obj)
    name = obj.name
    bpy.ops.wm.save_as_mainfile(filepath=blend)
    bpy.ops.wm.open_mainfile(filepath=blend)
    obj = bpy.data.objects[name]
    update()
    report(len(obj.data.shape_keys.key_blocks) == 13 and np.array_equal(core.latent_of(obj), saved_latent) and
           np.abs(vertices(obj) - saved_vertices).max() <= 1e-5 * diagonal(saved_vertices) and
           len(core.handle_empties(obj)) == 8, f"{blend} reloads with its latent, mesh, shape keys and handles")


try:
    main(*sys.argv[sys.argv.index("--") + 1:])
except Exception:
    traceback.print_exc()
    report(False, "the checks raised")
print(f"blender add-on checks: {len(failures)} failed", flush=True)
sys.exit(1 if failures else 0)
