# Without the module demea the add-on still enables, says what is missing and runs nothing (ctest
# blender_addon_missing_module). The module is hidden by an import hook, so the check holds on a
# machine where python3-demea is installed too.
#   blender -b --factory-startup --python check_addon_missing_module.py -- ADDON_DIR BUNDLE
import importlib.abc
import os
import sys

import addon_utils
import bpy


class HideDemea(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name == "demea":
            raise ImportError("No module named 'demea'")
        return None


sys.dont_write_bytecode = True  # no __pycache__ in the source tree
addon_dir, bundle = sys.argv[sys.argv.index("--") + 1:][:2]
sys.meta_path.insert(0, HideDemea())
sys.modules.pop("demea", None)
bpy.ops.wm.read_factory_settings(use_empty=True)
sys.path.insert(0, addon_dir)
addon_utils.enable("demea_addon", default_set=True)
import demea_addon.core as core  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from addon_checks import failures, report  # noqa: E402

checks = [
    ("demea_addon" in bpy.context.preferences.addons, "the add-on is enabled"),
    (core.demea is None and "python3-demea" in (core.MISSING or ""), f"it says the module is missing: {core.MISSING}"),
    (not bpy.ops.demea.reset.poll(), "its operators do not run"),
]
try:
    result = bpy.ops.import_mesh.demea(filepath=bundle)
except RuntimeError as error:  # the operator's report of the missing module
    result = {"CANCELLED"} if "python3-demea" in str(error) else {str(error)}
checks.append((result == {"CANCELLED"} and not bpy.data.objects, "importing a bundle is refused with that message"))
for ok, text in checks:
    report(ok, text)
print(f"blender add-on without the module: {len(failures)} failed", flush=True)
sys.exit(1 if failures else 0)
