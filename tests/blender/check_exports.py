# Blender (3.4, background mode) reads what `demea` exports. Run by tests/blender/run_blender_checks.sh:
#   blender -b --factory-startup --python check_exports.py -- CHECK ARGS...
# Checks (each prints one line "ok ..." or "FAIL ..."; the exit status is 1 when any fails):
#   glb FILE FRAMES FPS TARGETS      shape keys (TARGETS + Basis), one action with keys on FRAMES frames
#   cache FORMAT BASE.obj CACHE FRAME REFERENCE.obj
#                                    base mesh + Mesh Cache modifier (PC2 or MDD): the evaluated
#                                    vertices at FRAME equal REFERENCE's within 1e-5 of its bbox diagonal
#   place FORMAT FILE REFERENCE.obj  FBX or Collada import: every vertex, in the file's order, lands
#                                    where REFERENCE (Blender's frame: Z up, metres) has it, within
#                                    1e-5 of its bbox diagonal (the file's axis and unit are honoured)
import math
import sys

import numpy
numpy.bool = bool  # Debian's numpy 1.24 dropped np.bool, which Blender 3.4's glTF importer uses
import bpy

failures = []


def report(ok, text):
    print(("ok " if ok else "FAIL ") + text, flush=True)
    if not ok:
        failures.append(text)


def clear_scene():
    bpy.ops.wm.read_factory_settings(use_empty=True)


def imported_meshes():
    return [o for o in bpy.context.scene.objects if o.type == 'MESH']


def read_obj_vertices(path):
    vertices = []
    with open(path) as f:
        for line in f:
            if line.startswith('v '):
                vertices.append(tuple(float(t) for t in line.split()[1:4]))
    return vertices


def check_glb(path, frames, fps, targets):
    clear_scene()
    bpy.context.scene.render.fps = int(fps)
    bpy.ops.import_scene.gltf(filepath=path)
    meshes = imported_meshes()
    report(len(meshes) == 1, f"glb {path}: {len(meshes)} mesh object(s)")
    if not meshes:
        return
    keys = meshes[0].data.shape_keys
    names = [k.name for k in keys.key_blocks] if keys else []
    report(len(names) == targets + 1, f"glb {path}: {len(names)} shape keys (Basis + {len(names) - 1}), "
           f"expected Basis + {targets}; first named {names[1] if len(names) > 1 else None}")
    actions = list(bpy.data.actions)
    report(len(actions) == 1, f"glb {path}: {len(actions)} action(s) {[a.name for a in actions]}")
    if actions:
        points = {round(p.co[0], 3) for c in actions[0].fcurves for p in c.keyframe_points}
        start, end = actions[0].frame_range
        report(len(points) == frames and round(end - start) == frames - 1,
               f"glb {path}: action keys on {len(points)} frames, frame range {start:g}..{end:g} at {fps} fps, "
               f"expected {frames} frames")


def check_cache(cache_format, base, cache, frame, reference):
    clear_scene()
    bpy.ops.wm.obj_import(filepath=base, forward_axis='Y', up_axis='Z')  # the files' own axes
    meshes = imported_meshes()
    if len(meshes) != 1:
        report(False, f"{cache_format} {cache}: base mesh {base} gave {len(meshes)} objects")
        return
    obj = meshes[0]
    base_positions = [tuple(v.co) for v in obj.data.vertices]
    modifier = obj.modifiers.new("cache", 'MESH_CACHE')
    modifier.cache_format = cache_format
    modifier.filepath = cache
    bpy.context.scene.frame_set(frame)
    evaluated = obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).to_mesh()
    got = [tuple(v.co) for v in evaluated.vertices]
    want = read_obj_vertices(reference)
    if len(got) != len(want):
        report(False, f"{cache_format} {cache}: {len(got)} vertices in Blender, {len(want)} in {reference}")
        return
    lo = [min(v[k] for v in want) for k in range(3)]
    hi = [max(v[k] for v in want) for k in range(3)]
    diagonal = math.dist(lo, hi)
    deviation = max(math.dist(a, b) for a, b in zip(got, want))
    # The base mesh alone must be far from the frame, or a modifier doing nothing would pass.
    moved = max(math.dist(a, b) for a, b in zip(base_positions, want))
    report(deviation <= 1e-5 * diagonal and moved > 1e-3 * diagonal,
           f"{cache_format} {cache}: frame {frame}, {len(got)} vertices, max deviation {deviation:.3g} = "
           f"{deviation / diagonal:.3g} of the bbox diagonal {diagonal:.4g} (limit 1e-5); "
           f"the base mesh is {moved:.3g} away")


def check_place(file_format, path, reference):
    clear_scene()
    if file_format == 'fbx':
        bpy.ops.import_scene.fbx(filepath=path)
    else:
        bpy.ops.wm.collada_import(filepath=path)
    meshes = imported_meshes()
    got = [tuple(o.matrix_world @ v.co) for o in meshes for v in o.data.vertices]
    want = read_obj_vertices(reference)
    if len(meshes) != 1 or len(got) != len(want):
        report(False, f"{file_format} {path}: {len(meshes)} mesh object(s), {len(got)} vertices, "
               f"expected 1 and {len(want)} ({reference})")
        return
    lo = [min(v[k] for v in want) for k in range(3)]
    hi = [max(v[k] for v in want) for k in range(3)]
    diagonal = math.dist(lo, hi)
    deviation = max(math.dist(a, b) for a, b in zip(got, want))
    height = max(v[2] for v in got) - min(v[2] for v in got)
    report(deviation <= 1e-5 * diagonal,
           f"{file_format} {path}: {len(got)} vertices, {height:.4g} m tall in Blender, max deviation "
           f"{deviation:.3g} = {deviation / diagonal:.3g} of the bbox diagonal {diagonal:.4g} (limit 1e-5)")


def main(argv):
    i = 0
    while i < len(argv):
        check = argv[i]
        if check == 'glb':
            check_glb(argv[i + 1], int(argv[i + 2]), float(argv[i + 3]), int(argv[i + 4]))
            i += 5
        elif check == 'cache':
            check_cache(argv[i + 1], argv[i + 2], argv[i + 3], int(argv[i + 4]), argv[i + 5])
            i += 6
        elif check == 'place':
            check_place(argv[i + 1], argv[i + 2], argv[i + 3])
            i += 4
        else:
            report(False, f"unknown check {check}")
            break


main(sys.argv[sys.argv.index('--') + 1:] if '--' in sys.argv else [])
print(f"blender checks: {len(failures)} failed", flush=True)
sys.exit(1 if failures else 0)
