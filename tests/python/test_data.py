"""demea.Dataset, evaluate, solve, export_mesh and export_animation against the CLI on the same
bundle and a small generated hand dataset."""
import json
import math
import os
import shutil
import struct

import numpy as np
import pytest

import demea
from conftest import read_obj_vertices


def close(a, b, path="result"):
    """Recursive comparison of two JSON documents, numbers to a relative 1e-9."""
    if isinstance(a, dict):
        assert set(a) == set(b), path
        for k in a:
            close(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list):
        assert len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            close(x, y, f"{path}[{i}]")
    elif isinstance(a, float) or isinstance(b, float):
        assert math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12), f"{path}: {a} != {b}"
    else:
        assert a == b, path


def test_dataset_splits_are_the_npy_files_without_a_copy(hand_data):
    data = demea.Dataset(hand_data)
    train, test = np.load(hand_data / "train.npy"), np.load(hand_data / "test.npy")
    assert data.train.shape == train.shape and data.test.shape == test.shape
    assert np.array_equal(data.train, train) and np.array_equal(data.test, test)
    assert not data.train.flags.owndata and not data.train.flags.writeable
    assert data.units == json.load(open(hand_data / "meta.json"))["units"]
    assert len(data.training_indices) + len(data.validation_indices) == len(train)
    assert data.template_vertices.shape == (train.shape[1], 3)
    assert data.check()["ok"] is True
    split = data.test
    del data  # the view keeps the mapped file alive
    assert np.array_equal(split, test)


def test_evaluate_equals_cli_eval_json(bundle, hand_data, run_cli):
    # One compute thread in both: the float32 sums of the network depend on the thread count.
    cli = json.loads(run_cli("eval", bundle, "--data", hand_data, "--json", "--fit-samples", 4, "--threads", 1))
    demea.set_threads(1)
    model = demea.load(bundle)
    close(demea.evaluate(model, demea.Dataset(hand_data), fit_samples=4), cli)
    assert "fit_floor" in cli and cli["samples"] == len(np.load(hand_data / "test.npy"))
    assert "fit_floor" not in demea.evaluate(model, str(hand_data), fit_samples=0)


def test_evaluate_on_a_dataset_of_other_meshes_names_it(bundle, hand_data, tmp_path):
    other = tmp_path / "other-meshes"
    shutil.copytree(hand_data, other)
    for split in ("train", "test"):
        np.save(other / f"{split}.npy", np.zeros((40 if split == "train" else 4, 10, 3), np.float32))
    with pytest.raises(demea.Error, match="other-meshes"):
        demea.evaluate(demea.load(bundle), other)


def test_solve_equals_cli_solve(bundle, run_cli, tmp_path):
    model = demea.load(bundle)
    start = model.deformed_nodes(model.latent_stats["mean"])
    node, pin = 10, 200
    target = start[node] + np.array([0.0, 5.0, 0.0])
    (tmp_path / "h.json").write_text(json.dumps([{"node": node, "target": target.tolist()}, {"node": pin, "pin": True}]))
    cli = json.loads(run_cli("solve", bundle, "--handles", tmp_path / "h.json", "--out", tmp_path / "s.obj", "--json"))
    result = demea.solve(model, {node: target}, [pin])
    assert result["solver"] == cli["solver"] == "learned"
    assert np.abs(result["latent"] - np.array(cli["latent"])).max() <= 1e-5
    assert np.abs(result["vertices"] - read_obj_vertices(tmp_path / "s.obj")).max() <= 1e-4
    moved = np.linalg.norm(result["nodes"][node] - target)
    assert moved < np.linalg.norm(start[node] - target)  # the handle went toward its target
    with pytest.raises(demea.Error, match=os.path.basename(bundle)):
        demea.solve(model, [(model.handle_count, target)])  # a node out of range
    with pytest.raises(demea.Error, match="learned"):
        demea.solve(model, {node: target}, solver="magic")


def test_export_mesh_writes_what_cli_export_writes(bundle, run_cli, tmp_path):
    model = demea.load(bundle)
    z = np.linspace(-1, 1, model.latent_size).astype(np.float32)
    run_cli("export", bundle, "--latent", ",".join(repr(float(x)) for x in z), "--out", tmp_path / "cli.obj", "--scale", "cm")
    demea.export_mesh(model, tmp_path / "py.obj", z, scale="cm")
    assert (tmp_path / "py.obj").read_bytes() == (tmp_path / "cli.obj").read_bytes()
    demea.export_mesh(model, tmp_path / "v.obj", model.decode(z), scale="cm")  # vertices instead of a latent
    assert np.abs(read_obj_vertices(tmp_path / "v.obj") - read_obj_vertices(tmp_path / "cli.obj")).max() <= 1e-4
    with pytest.raises(demea.Error, match="unknown-format"):
        demea.export_mesh(model, tmp_path / "x.unknown-format", z)


def test_export_animation_writes_the_decoded_frames(bundle, tmp_path):
    model = demea.load(bundle)
    latents = np.stack([np.full(model.latent_size, t, np.float32) for t in (-1.0, 0.0, 1.0)])
    written = demea.export_animation(model, tmp_path / "anim.pc2", latents, up="y", scale=1.0)
    assert written[0].endswith("anim.pc2") and all(os.path.isfile(p) for p in written)
    with open(written[0], "rb") as f:
        blob = f.read()
    assert blob[:12] == b"POINTCACHE2\0"
    points, _, _, samples = struct.unpack("<iffi", blob[16:32])
    frames = np.frombuffer(blob[32:], np.float32).reshape(samples, points, 3)
    assert (samples, points) == (3, model.template.vertices.shape[0])
    assert np.abs(frames - model.decode(latents)).max() <= 1e-4
