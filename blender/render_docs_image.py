# docs/images/blender_addon.png: Blender 3.4 with the DEMEA add-on's sidebar panel and the shipped
# hand posed by two latent sliders and one handle (8 handle empties), drawn by Workbench under
# Xvfb (the panel needs Blender's window; background mode has none). Clicks go through Blender's
# own event simulation: one to close the splash, one on the sidebar's DEMEA tab.
#   PYTHONPATH=build/ci/python LIBGL_ALWAYS_SOFTWARE=1 xvfb-run -a -s "-screen 0 1600x900x24" \
#     blender --factory-startup --enable-event-simulate --python-use-system-env \
#     --python blender/render_docs_image.py -- BUNDLE OUT.png
import os
import sys

import addon_utils
import bpy
from mathutils import Vector

bundle, out = sys.argv[sys.argv.index("--") + 1:][:2]
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
addon_utils.enable("demea_addon", default_set=True)
import demea_addon.core as core  # noqa: E402

for o in list(bpy.data.objects):
    bpy.data.objects.remove(o)
bpy.ops.import_mesh.demea(filepath=bundle)
obj = bpy.context.active_object
stats = core.model_of(obj).latent_stats
obj[core.latent_key(0)] = float(stats["max"][0])
obj[core.latent_key(3)] = float(stats["min"][3])
obj.update_tag()
bpy.context.view_layer.update()
bpy.ops.object.shade_smooth()
bpy.ops.demea.add_handles(count=8)
empty = core.handle_empties(obj)[0]
empty.location = Vector(empty.location) + Vector((0.0, 20.0, 0.0))
bpy.context.view_layer.update()
bpy.context.scene.frame_start, bpy.context.scene.frame_end = 1, 12
bpy.context.view_layer.objects.active = obj


def areas(kind):
    window = bpy.context.window_manager.windows[0]
    return window, [a for a in window.screen.areas if a.type == kind]


def click(x, y):
    window = bpy.context.window_manager.windows[0]
    window.event_simulate(type="MOUSEMOVE", value="NOTHING", x=x, y=y)
    window.event_simulate(type="LEFTMOUSE", value="PRESS", x=x, y=y)
    window.event_simulate(type="LEFTMOUSE", value="RELEASE", x=x, y=y)


def frame_hand():
    window, (area, *_) = areas("VIEW_3D")
    area.spaces[0].show_region_ui = True
    area.spaces[0].overlay.show_floor = False
    region = next(r for r in area.regions if r.type == "WINDOW")
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.view3d.view_selected()


def close_splash():
    click(300, 300)


def open_demea_tab():
    _, (area, *_) = areas("VIEW_3D")
    ui = next(r for r in area.regions if r.type == "UI")
    click(ui.x + ui.width - 12, ui.y + ui.height - 166)  # the fourth tab: Item, Tool, View, DEMEA


def shoot():
    window = bpy.context.window_manager.windows[0]
    with bpy.context.temp_override(window=window, area=window.screen.areas[0]):
        bpy.ops.screen.screenshot(filepath=out)
    print(f"wrote {out}", flush=True)
    bpy.ops.wm.quit_blender()


for delay, step in ((2.0, frame_hand), (3.0, close_splash), (4.0, open_demea_tab), (7.0, shoot)):
    bpy.app.timers.register(step, first_interval=delay)
