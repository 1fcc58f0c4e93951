# The add-on's handle edit is undone by Blender's own undo (ctest blender_addon_undo). Undo needs
# Blender's window (background mode has no undo stack), so this runs under Xvfb:
#   xvfb-run -a blender --factory-startup --python-use-system-env --python check_addon_undo.py -- ADDON_DIR BUNDLE
# Imports the bundle, adds handles, moves one (the mesh follows), undoes the move, and checks that
# the mesh, the latent sliders and the empty are back where they were. Exit status 1 on a failure.
import os
import sys
import traceback

import addon_utils
import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from addon_checks import failures, report, vertices  # noqa: E402

addon_dir, bundle = sys.argv[sys.argv.index("--") + 1:][:2]
state = {}


def finish():
    print(f"blender add-on undo checks: {len(failures)} failed", flush=True)
    os._exit(1 if failures else 0)  # from a timer: sys.exit would only end the timer


def move_and_undo():
    try:
        sys.path.insert(0, addon_dir)
        addon_utils.enable("demea_addon", default_set=True)
        import demea_addon.core as core
        state["core"] = core
        window = bpy.context.window_manager.windows[0]
        with bpy.context.temp_override(window=window, area=window.screen.areas[0]):
            for o in list(bpy.data.objects):
                bpy.data.objects.remove(o)
            bpy.ops.import_mesh.demea(filepath=bundle)
            obj = bpy.context.active_object
            bpy.ops.demea.add_handles(count=8)
            bpy.ops.ed.undo_push(message="handles")
            empty = core.handle_empties(obj)[0]
            state.update(name=obj.name, empty=empty.name, vertices=vertices(obj).copy(), latent=core.latent_of(obj),
                         location=tuple(empty.location))
            empty.location = (empty.location[0], empty.location[1] + 20.0, empty.location[2])
            bpy.context.view_layer.update()
            bpy.ops.ed.undo_push(message="move handle")
            moved = np.abs(vertices(obj) - state["vertices"]).max()
            report(moved > 1.0, f"moving a handle moved the mesh (by up to {moved:.3g})")
            report(bpy.ops.ed.undo() == {"FINISHED"}, "undo")
    except Exception:
        traceback.print_exc()
        report(False, "the move raised")
        finish()


def check():
    try:
        core = state["core"]
        obj = bpy.data.objects[state["name"]]
        bpy.context.view_layer.update()
        empty = bpy.data.objects[state["empty"]]
        report(np.array_equal(vertices(obj), state["vertices"]), "after undo the mesh is the one before the move")
        report(np.array_equal(core.latent_of(obj), state["latent"]), "after undo the latent sliders are back")
        report(np.allclose(tuple(empty.location), state["location"]), "after undo the handle is back")
    except Exception:
        traceback.print_exc()
        report(False, "the checks raised")
    finish()


bpy.app.timers.register(move_and_undo, first_interval=1.0)
bpy.app.timers.register(check, first_interval=4.0)
