"""The module demea against the CLI on the same bundle: decode, encode, docstrings, the stub, bad
input and the GIL."""
import ast
import os
import sys
import threading
import time

import numpy as np
import pytest

import demea
from conftest import read_obj_vertices

HERE = os.path.dirname(os.path.abspath(__file__))
STUB = os.path.join(HERE, "..", "..", "python", "demea.pyi")


def diagonal(V):
    return float(np.linalg.norm(V.max(axis=0) - V.min(axis=0)))


def some_latents(model, count):
    stats = model.latent_stats
    rng = np.random.default_rng(7)
    return (stats["mean"] + stats["std"] * rng.standard_normal((count, model.latent_size))).astype(np.float32)


def test_decode_equals_cli(bundle, run_cli, tmp_path):
    model = demea.load(bundle)
    latents = some_latents(model, 2)
    batch = model.decode(latents)
    assert batch.shape == (2, model.template.vertices.shape[0], 3) and batch.dtype == np.float32
    for i, z in enumerate(latents):
        out = tmp_path / f"pose{i}.obj"
        run_cli("decode", bundle, "--latent", ",".join(repr(float(x)) for x in z), "--out", out)
        cli = read_obj_vertices(out)
        tolerance = 1e-6 * diagonal(cli)
        assert np.abs(batch[i] - cli).max() <= tolerance
        assert np.abs(model.decode(z) - cli).max() <= tolerance  # one latent, shape (latent,)


def test_encode_equals_cli_and_round_trip_shapes(bundle, run_cli, tmp_path):
    model = demea.load(bundle)
    meshes = model.decode(some_latents(model, 3))
    out = tmp_path / "mesh.obj"
    run_cli("decode", bundle, "--latent", ",".join(["0.25"] * model.latent_size), "--out", out)
    cli_latent = np.array([float(x) for x in run_cli("encode", bundle, out).strip().split(",")])
    assert np.abs(model.encode(read_obj_vertices(out)) - cli_latent).max() <= 1e-5
    z = model.encode(meshes)
    assert z.shape == (3, model.latent_size) and z.dtype == np.float32
    assert model.encode(meshes[0]).shape == (model.latent_size,)
    assert model.decode(z).shape == meshes.shape
    # float64 input in another memory order encodes the same
    assert np.abs(model.encode(np.asfortranarray(meshes[1].astype(np.float64))) - z[1]).max() <= 1e-6


def test_latent_stats_and_template(bundle):
    model = demea.load(bundle)
    stats = model.latent_stats
    assert set(stats) == {"mean", "std", "min", "max"}
    assert all(v.shape == (model.latent_size,) for v in stats.values())
    assert np.all(stats["min"] <= stats["mean"]) and np.all(stats["mean"] <= stats["max"])
    t = model.template
    assert t.vertices.shape[1] == 3 and t.faces.max() < t.vertices.shape[0]
    assert t.graph_nodes.shape == (len(t.graph_node_vertex), 3) and model.handle_count == len(t.graph_node_vertex)
    assert np.array_equal(t.graph_nodes, t.vertices[t.graph_node_vertex])
    assert t.skinning_nodes.shape == t.skinning_weights.shape and t.skinning_nodes.max() < len(t.graph_nodes)
    assert not t.vertices.flags.writeable and not t.vertices.flags.owndata  # a view, not a copy
    assert model.info["latent"] == model.latent_size and model.units == model.info["units"]


def test_template_from_file_and_arrays_matches_cli(run_cli, bundle):
    import json
    hand = os.path.join(demea.resource_dir(), "hand", "generic-hand-left.glb")
    summary = demea.template(hand, graph_nodes=64).summary()
    cli = json.loads(run_cli("template", hand, "--graph-nodes", 64, "--json"))
    for key in ("vertices", "faces", "graph_nodes", "graph_edges", "levels", "spiral_lengths"):
        assert summary[key] == cli[key], key
    t = demea.load(bundle).template
    again = demea.template(t.vertices, t.faces, graph_nodes=len(t.graph_nodes))
    assert again.vertices.shape == t.vertices.shape and len(again.graph_nodes) == len(t.graph_nodes)


def test_docstrings_quote_the_cli_help(run_cli):
    for function, command in ((demea.Model.decode, ["decode"]), (demea.Model.encode, ["encode"]),
                              (demea.evaluate, ["eval"]), (demea.solve, ["solve"]), (demea.export_mesh, ["export"]),
                              (demea.export_animation, ["interpolate"]), (demea.template, ["template"])):
        assert run_cli(*command, "--help").strip() in function.__doc__, command


def stub_names(tree):
    """Public top-level names of the stub, and for each class its public members."""
    names, members = set(), {}
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            names.add(node.name)
        elif isinstance(node, ast.AnnAssign):
            names.add(node.target.id)
        if isinstance(node, ast.ClassDef):
            members[node.name] = {n.name for n in node.body if isinstance(n, ast.FunctionDef) and not n.name.startswith("_")}
    return {n for n in names if not n.startswith("_") or n == "__version__"}, members


def test_stub_declares_exactly_the_module():
    with open(STUB) as f:
        names, members = stub_names(ast.parse(f.read()))
    module = {n for n in dir(demea) if not n.startswith("_")} | {"__version__"}
    assert names == module
    for cls, declared in members.items():
        public = {n for n in dir(getattr(demea, cls)) if not n.startswith("_")}
        if issubclass(getattr(demea, cls), BaseException):
            public -= set(dir(BaseException))
        assert declared == public, cls


def test_missing_and_damaged_bundles_raise_naming_the_file(bundle, tmp_path):
    missing = str(tmp_path / "nowhere.demea")
    with pytest.raises(demea.Error, match="nowhere.demea"):
        demea.load(missing)
    damaged = tmp_path / "damaged.demea"
    with open(bundle, "rb") as f:
        damaged.write_bytes(f.read()[: os.path.getsize(bundle) // 2])
    with pytest.raises(demea.Error, match="damaged.demea"):
        demea.load(damaged)
    garbage = tmp_path / "garbage.demea"
    garbage.write_bytes(b"\xff" * 4096)
    with pytest.raises(demea.Error, match="garbage.demea"):
        demea.load(garbage)
    with pytest.raises(demea.Error, match="no-such-dir"):
        demea.Dataset(tmp_path / "no-such-dir")


def test_wrong_shapes_raise_naming_the_bundle(bundle):
    model = demea.load(bundle)
    name = os.path.basename(bundle)
    with pytest.raises(ValueError, match=name):
        model.decode(np.zeros(model.latent_size + 1, np.float32))
    with pytest.raises(ValueError, match=name):
        model.decode(np.zeros((2, 3, model.latent_size), np.float32))
    with pytest.raises(ValueError, match=name):
        model.encode(np.zeros((5, 3)))
    with pytest.raises(ValueError, match=name):
        model.encode(np.zeros((2, model.template.vertices.shape[0], 2)))
    with pytest.raises(TypeError):
        demea.load(42)


def test_gil_is_released_during_a_batched_decode(bundle):
    model = demea.load(bundle)
    start = time.perf_counter()
    model.decode(some_latents(model, 20))
    per_latent = (time.perf_counter() - start) / 20
    latents = some_latents(model, int(min(max(1.0 / per_latent, 20), 20000)))  # about a second
    counter = {"n": 0, "stop": False}

    def count():
        while not counter["stop"]:
            counter["n"] += 1

    # With the GIL held through the decode, the counting thread runs only in the switch intervals
    # (5 ms) around the call: under 2% of a call of 1 s or more. Released, it counts throughout.
    interval = sys.getswitchinterval()
    sys.setswitchinterval(0.005)
    thread = threading.Thread(target=count)
    thread.start()
    try:
        before, start = counter["n"], time.perf_counter()
        time.sleep(0.2)  # the counter alone: its rate
        rate = (counter["n"] - before) / (time.perf_counter() - start)
        before, start = counter["n"], time.perf_counter()
        model.decode(latents)
        seconds = time.perf_counter() - start
        during = counter["n"] - before
    finally:
        counter["stop"] = True
        thread.join()
        sys.setswitchinterval(interval)
    assert seconds > 0.5, f"the decode took {seconds:.3f} s: too short to tell"
    assert during > 0.1 * rate * seconds, f"the other thread counted {during} in a {seconds:.2f} s decode ({rate:.0f}/s alone)"
